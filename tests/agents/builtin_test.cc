#include "roadschool/agents/builtin.h"

#include <gtest/gtest.h>

#include <type_traits>

#include "test_util.h"

namespace roadschool::agents {
namespace {

using roadschool::testing::Net;
using roadschool::testing::Route;

// the driver keeps pointers into its model: a temporary does not compile
static_assert(std::is_constructible_v<AgentDriver, Agent*, const sim::WorldModel&>);
static_assert(!std::is_constructible_v<AgentDriver, Agent*, sim::WorldModel&&>);
static_assert(!std::is_constructible_v<AgentDriver, Agent*, sim::WorldModel&&, const std::vector<render::Image>*>);

TEST(ScriptedAgent, ParsesSegments) {
  const auto segs = ScriptedAgent::Parse("0,0.5,0@2;-0.25,0,1@1.5");
  ASSERT_EQ(segs.size(), 2u);
  EXPECT_DOUBLE_EQ(segs[0].controls.throttle, 0.5);
  EXPECT_DOUBLE_EQ(segs[1].controls.steer, -0.25);
  EXPECT_DOUBLE_EQ(segs[1].duration_s, 1.5);
}

TEST(ScriptedAgent, RejectsBadSegmentsWithTheFix) {
  for (const char* bad : {"", "0,0.5@2", "0,2,0@1", "0,0,0@0", "a,b,c@1", "0,0,0@1x"}) {
    try {
      ScriptedAgent::Parse(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("scripted"), std::string::npos);
    }
  }
}

TEST(ScriptedAgent, PlaysSegmentsInTimeThenBrakes) {
  ScriptedAgent d(ScriptedAgent::Parse("0,1,0@0.1;0.5,0,0@0.1"));
  std::vector<double> throttle, steer, brake;
  for (int i = 1; i <= 5; ++i) {
    const auto c = d.RunStep(Observation{}, i * sim::kDefaultDt_s);
    throttle.push_back(c.throttle), steer.push_back(c.steer), brake.push_back(c.brake);
  }
  EXPECT_EQ(throttle, (std::vector<double>{1, 1, 0, 0, 0}));
  EXPECT_EQ(steer, (std::vector<double>{0, 0, 0.5, 0.5, 0}));
  EXPECT_EQ(brake, (std::vector<double>{0, 0, 0, 0, 1}));
}

TEST(MakeAgent, KnowsTheBuiltInsAndRefusesOthers) {
  EXPECT_NE(MakeAgent("idle"), nullptr);
  EXPECT_NE(dynamic_cast<TeacherPlanAgent*>(MakeAgent("teacher-plan").get()), nullptr);
  EXPECT_NE(MakeAgent("scripted:0,0,1@1"), nullptr);
  EXPECT_THROW(MakeAgent("teacher-from-the-future"), InputError);
}

// an agent that wants the world
class Peeker : public IdleAgent {
 public:
  Track track() const override { return Track::kPrivileged; }
  SensorSpec sensors() const override { return {true, false, 0}; }
  vehicle::Controls RunStep(const Observation& obs, double) override {
    saw_world = obs.world != nullptr && obs.model != nullptr;
    return {0, 0, 1};
  }
  bool saw_world = false;
};

TEST(CheckTrack, RefusesPrivilegedAgentsOnTheSensorsTrack) {
  Peeker peeker;
  EXPECT_THROW(CheckTrack(peeker, Track::kSensors, "peeker"), InputError);
  EXPECT_NO_THROW(CheckTrack(peeker, Track::kPrivileged, "peeker"));
  IdleAgent idle;
  EXPECT_NO_THROW(CheckTrack(idle, Track::kSensors, "idle"));
}

TEST(AgentDriver, GivesTheWorldOnlyToPrivilegedAgents) {
  const sim::WorldModel model = sim::BuildWorldModel(Route("grid", "W0A0", "B0B1"), Net("grid"));
  sim::WorldState state;
  Peeker peeker;
  AgentDriver d1(&peeker, model);
  d1.Act(model, state);
  EXPECT_TRUE(peeker.saw_world);
  struct Blind : IdleAgent {
    vehicle::Controls RunStep(const Observation& obs, double) override {
      saw_world = obs.world != nullptr || obs.model != nullptr;
      has_plan = obs.plan != nullptr && !obs.plan->empty();
      return {0, 0, 1};
    }
    bool saw_world = true, has_plan = false;
  } blind;
  AgentDriver d2(&blind, model);
  d2.Act(model, state);
  EXPECT_FALSE(blind.saw_world);
  EXPECT_TRUE(blind.has_plan);
}

TEST(RoutePlan, IsSparseAndCommandsTheTurns) {
  // straight at A0, then a left turn from the bay at B0
  const sim::WorldModel model = sim::BuildWorldModel(Route("grid", "W0A0", "B0B1"), Net("grid"));
  const auto plan = MakeRoutePlan(model);
  ASSERT_GE(plan.size(), 3u);
  for (size_t i = 1; i < plan.size(); ++i) {
    EXPECT_GT(plan[i].s_m, plan[i - 1].s_m);
    EXPECT_LE(plan[i].s_m - plan[i - 1].s_m, 50.0 + 1e-6);
  }
  int lefts = 0, straights = 0;
  for (const auto& p : plan) {
    lefts += p.command == Command::kLeft;
    straights += p.command == Command::kStraight;
  }
  EXPECT_GE(lefts, 1);
  EXPECT_GE(straights, 1);
  EXPECT_NEAR(plan.back().s_m, model.path.length_m(), 1e-6);

  // the driver's measurements: the command ahead and the target point in the ego frame
  IdleAgent idle;
  AgentDriver driver(&idle, model);
  sim::WorldState state;
  state.ego.pose = model.start_pose;
  driver.Act(model, state);
  const Measurements& m = driver.last_measurements();
  EXPECT_GT(m.target_point.x, 0.0);           // ahead
  EXPECT_LT(std::abs(m.target_point.y), 3.0);  // along the lane
  // and the legal limit of the route's lane there (the map's; the grid's streets are 50 km/h)
  EXPECT_EQ(m.speed_limit_mps, model.net->lanes()[model.path.SegmentAt(0.0).lane].speed_mps);
  EXPECT_NEAR(m.speed_limit_mps, 50 / 3.6, 0.01);
}

}  // namespace
}  // namespace roadschool::agents
