#include "roadschool/sim/world.h"

#include <gtest/gtest.h>

#include <type_traits>
#include <cmath>

#include "roadschool/agents/builtin.h"
#include "roadschool/core/timer.h"
#include "test_util.h"

namespace roadschool::sim {
namespace {

using roadschool::testing::Net;
using roadschool::testing::Route;

// a Simulation keeps a reference to its model: a temporary does not compile
static_assert(std::is_constructible_v<Simulation, const WorldModel&>);
static_assert(!std::is_constructible_v<Simulation, WorldModel&&>);
static_assert(!std::is_constructible_v<Simulation, WorldModel>);

RouteSpec Busy(uint64_t seed) {
  RouteSpec r = Route("grid", "A0B0", "B1C1", seed);
  r.traffic = "regular";
  r.pedestrians = "low";
  return r;
}

uint64_t HashAfter(const RouteSpec& r, int steps, const std::string& agent) {
  const WorldModel model = BuildWorldModel(r, Net(r.map));
  Simulation sim(model);
  auto a = agents::MakeAgent(agent);
  agents::AgentDriver driver(a.get(), model);
  for (int i = 0; i < steps; ++i) sim.Step(driver);
  return sim.StateHash();
}

// The same suite route and seed give the same state, bit for bit. The pinned
// value changes only when the maps, SUMO or the step change: update it then.
constexpr uint64_t kExpectedHash = 0x7d97ba56a6621daULL;

TEST(Simulation, SameSeedSameHash) {
  const std::string agent = "scripted:0,0.4,0@6;0.2,0.2,0@3";
  const uint64_t a = HashAfter(Busy(7), 300, agent);
  const uint64_t b = HashAfter(Busy(7), 300, agent);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, HashAfter(Busy(8), 300, agent));
  EXPECT_EQ(a, kExpectedHash) << "pinned hash changed: 0x" << std::hex << a;
}

// The step in two halves (BeginStep, the caller's controls, EndStep: the Python Env's way) is
// the step: the pinned hash again; out of turn, each half refuses.
TEST(Simulation, TheStepInTwoHalvesIsTheStep) {
  const WorldModel model = BuildWorldModel(Busy(7), Net("grid"));
  Simulation sim(model);
  auto a = agents::MakeAgent("scripted:0,0.4,0@6;0.2,0.2,0@3");
  agents::AgentDriver driver(a.get(), model);
  EXPECT_THROW(sim.EndStep({}), std::logic_error);
  for (int i = 0; i < 300; ++i) {
    const WorldState& s = sim.BeginStep();
    sim.EndStep(driver.Act(model, s));
  }
  EXPECT_EQ(sim.StateHash(), kExpectedHash) << "0x" << std::hex << sim.StateHash();
  sim.BeginStep();
  EXPECT_THROW(sim.BeginStep(), std::logic_error);
  EXPECT_GT(sim.state().phase_s[kPhaseAct], 0.0);
}

TEST(Simulation, ModelHasRouteLimitsAndDensity) {
  const WorldModel m = BuildWorldModel(Busy(1), Net("grid"));
  EXPECT_GT(m.path.length_m(), 100.0);
  // the CARLA Leaderboard 1.0's route timeout: int(0.8 s/m x length + 5 s)
  EXPECT_DOUBLE_EQ(m.time_limit_s, std::floor(0.8 * m.path.length_m() + 5.0));
  EXPECT_EQ(m.traffic.vehicles, static_cast<int>(std::lround(5.0 * Net("grid")->CarLaneLength_m() / 1000)));
  EXPECT_GT(m.traffic.pedestrians, 0);
  EXPECT_EQ(m.route_edges.front(), "A0B0");
  EXPECT_EQ(m.route_edges.back(), "B1C1");
}

TEST(Simulation, IdleEgoStaysAndTimesOutOrBlocks) {
  RouteSpec r = Route("grid", "A0B0", "B1C1");
  r.time_limit.policy = "fixed";
  r.time_limit.fixed_s = 5.0;
  const WorldModel model = BuildWorldModel(r, Net("grid"));
  Simulation sim(model);
  agents::IdleAgent idle_agent;
  agents::AgentDriver idle(&idle_agent, model);
  sim.Run(idle);
  EXPECT_EQ(sim.state().end, EndReason::kTimeout);
  EXPECT_EQ(sim.state().step, 100);
  EXPECT_NEAR(sim.state().time_s, 5.0, 1e-9);
  EXPECT_NEAR(sim.state().distance_m, 0.0, 1e-6);
}

TEST(Simulation, DrivingStraightMakesProgressAlongTheRoute) {
  RouteSpec r = Route("grid", "A0B0", "B0C0");
  const WorldModel model = BuildWorldModel(r, Net("grid"));
  Simulation sim(model);
  auto agent = agents::MakeAgent("scripted:0,0.6,0@4;0,0,0@4");
  agents::AgentDriver driver(agent.get(), model);
  Timer wall;
  sim.Run(driver, 160);
  const double wall_s = wall.Seconds();
  const WorldState& s = sim.state();
  EXPECT_GT(s.progress_m, 30.0);
  EXPECT_NEAR(s.progress_m, s.distance_m, 2.0);
  EXPECT_LT(std::abs(s.route_lateral_m), 1.0);
  EXPECT_EQ(s.collisions, 0);
  // every phase ran 160 times and is timed: each took some time, together no more than the run
  double phases_s = 0.0;
  for (double t : s.phase_s) {
    EXPECT_GT(t, 0.0);
    phases_s += t;
  }
  EXPECT_LE(phases_s, wall_s);
  EXPECT_GT(phases_s, 0.5 * wall_s) << "the phases leave most of the step untimed";
}

TEST(Simulation, DrivingThroughParkedCarsCountsEachOnce) {
  RouteSpec r = Route("suburb", "J2K2", "K2C");
  r.start.pos_m = 20.0;
  const WorldModel model = BuildWorldModel(r, Net("suburb"));
  Simulation sim(model);
  sim.traffic().AddStoppedVehicle("J2K2", 1, 80.0, 1000.0);
  sim.traffic().AddStoppedVehicle("J2K2", 1, 110.0, 1000.0);
  auto agent = agents::MakeAgent("scripted:0,0.5,0@20");
  agents::AgentDriver driver(agent.get(), model);
  std::vector<ActorHandle> hit;
  for (int i = 0; i < 400 && !sim.done(); ++i) {
    sim.Step(driver);
    for (const auto& c : sim.state().contacts) {
      EXPECT_EQ(c.kind, ActorKind::kVehicle);
      hit.push_back(c.actor);
    }
  }
  // the ego passes through both (mirrored actors are sensors), one event each
  ASSERT_EQ(hit.size(), 2u);
  EXPECT_NE(hit[0], hit[1]);
  EXPECT_EQ(sim.state().collisions, 2);
  EXPECT_GT(sim.state().route_s_m, 110.0);
}

// scenario_runner's RouteTimeoutBehavior: the limit starts at 300 s and each metre of new
// progress adds 1 / (10% of the lane's speed limit): 0.72 s a metre on the grid's 13.89 m/s streets
TEST(Simulation, AGrowingTimeoutAddsTimeForEachMetreOfProgress) {
  WorldModel model = BuildWorldModel(Route("grid", "A0B0", "B0C0"), Net("grid"));
  model.time_limit_s = 300.0;
  model.timeout_speed_fraction = 0.10;
  for (const map::PathSegment& seg : model.path.segments()) ASSERT_NEAR(model.net->lanes()[seg.lane].speed_mps, 13.89, 1e-9);
  EXPECT_NEAR(MaxTimeLimit(model), 300.0 + model.path.length_m() / 1.389, 1e-6);
  Simulation sim(model);
  auto agent = agents::MakeAgent("scripted:0,0.6,0@6");
  agents::AgentDriver driver(agent.get(), model);
  sim.Run(driver, 120);
  const WorldState& s = sim.state();
  ASSERT_GT(s.progress_m, 20.0);
  EXPECT_NEAR(s.time_limit_s, 300.0 + s.progress_m / 1.389, 1e-6);
  EXPECT_EQ(s.end, EndReason::kRunning);
}

// InRouteTest's second rule: progress made 15 m or more off the route counts; past 30% of the
// route's length the route ends as deviated, though the ego never was 30 m off
TEST(Simulation, ProgressFarOffTheRouteEndsItPast30Percent) {
  WorldModel model = BuildWorldModel(Route("grid", "A0B0", "B0C0"), Net("grid"));
  model.far_from_route_m = 0.0;  // every metre counts: the rule alone, without steering 15 m off
  Simulation sim(model);
  auto agent = agents::MakeAgent("scripted:0,0.6,0@60");
  agents::AgentDriver driver(agent.get(), model);
  sim.Run(driver, 4000);
  const WorldState& s = sim.state();
  EXPECT_EQ(s.end, EndReason::kDeviated);
  EXPECT_GT(s.far_progress_m, 0.30 * model.path.length_m());
  EXPECT_LT(s.far_progress_m, 0.30 * model.path.length_m() + 1.0);  // it ended at the step that passed 30%
  EXPECT_NEAR(s.progress_m, s.far_progress_m, 1e-9);
}

// When SUMO drops the ego the episode ends (before, it went on with traffic blind to the ego).
// Run in a child process: SUMO 1.15 may keep the removed ego in its remote-control list, which
// would crash the next simulation of this process.
TEST(SimulationDeathTest, EndsWhenSumoRemovesTheEgo) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const auto run = [] {
    const WorldModel model = BuildWorldModel(Route("grid", "A0B0", "C0D0"), Net("grid"));
    Simulation sim(model);
    auto agent = agents::MakeAgent("scripted:0,0.6,0@60");
    agents::AgentDriver driver(agent.get(), model);
    sim.Run(driver, 40);
    if (sim.done() || !sim.traffic().ego_in_sumo()) std::exit(3);  // nothing lost yet
    sim.traffic().RemoveEgo();
    sim.Run(driver, 40);
    const WorldState& s = sim.state();
    std::fprintf(stderr, "end: %s after %lld steps\n", EndReasonName(s.end), static_cast<long long>(s.step));
    std::exit(s.end == EndReason::kEgoLost && s.step <= 42 && !sim.traffic().ego_in_sumo() ? 0 : 1);
  };
  EXPECT_EXIT(run(), ::testing::ExitedWithCode(0), "end: ego lost by SUMO after 4[12] steps");
}

}  // namespace
}  // namespace roadschool::sim
