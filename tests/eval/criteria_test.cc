// Every event type, triggered on purpose, with its exact penalty; and normal
// driving that triggers none.

#include "roadschool/eval/criteria.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <type_traits>

#include "roadschool/agents/builtin.h"
#include "test_util.h"

namespace roadschool::eval {
namespace {

using roadschool::testing::Net;
using roadschool::testing::Route;

// the criteria keep a reference to their model: a temporary does not compile
static_assert(std::is_constructible_v<Criteria, const sim::WorldModel&>);
static_assert(!std::is_constructible_v<Criteria, sim::WorldModel&&>);
static_assert(!std::is_constructible_v<Criteria, sim::WorldModel&&, CriteriaConfig>);

// A test driver with privileged knowledge: follows the route's centreline
// (plus a lateral offset) at a target speed, stops at stop lines and waits at
// lights that are not green. Optionally runs lights and stops on purpose.
class Follower : public sim::Driver {
 public:
  double speed_mps = 8.0;
  double offset_m = 0.0;          // left of the centreline
  bool obey_lights = true;
  bool obey_stops = true;
  bool run_only_on_red = false;   // wait for red, then go
  double offset_from_s = 0.0, offset_to_s = 1e9;

  vehicle::Controls Act(const sim::WorldModel& m, const sim::WorldState& s) override {
    const double front_s = s.route_s_m + 0.5 * m.vehicle.length_m;
    double target = speed_mps;
    for (size_t i = 0; i < m.path.junctions().size(); ++i) {
      const map::JunctionEntry& j = m.path.junctions()[i];
      const double gap = j.s_m - front_s;
      if (gap < -0.5 || gap > 40.0) continue;
      const bool stop_sign = j.control == map::Control::kStop || j.control == map::Control::kAllWayStop;
      if (stop_sign && obey_stops && !stopped_at_[i]) {
        target = std::min(target, std::max(0.0, 0.6 * gap));  // creep to the line
        if (gap < 1.5 && std::abs(s.ego.speed_mps) < 0.05) stopped_at_[i] = true;
      }
      if (j.control == map::Control::kTrafficLight) {
        const char light = Light(s, j);
        const bool green = light == 'G' || light == 'g';
        if (run_only_on_red) {
          if (light != 'r' && gap > 0.0) target = std::min(target, std::max(0.0, 0.5 * (gap - 15.0)));
          if (light == 'r') target = 15.0;
        } else if (obey_lights && !green && gap > 0.0) {
          target = std::min(target, std::max(0.0, 0.6 * (gap - 1.0)));
        }
      }
    }
    // pure pursuit on a point 6 m ahead
    const double ahead = std::max(6.0, 0.8 * s.ego.speed_mps);
    double heading;
    const double s_target = s.route_s_m + ahead;
    Vec2 p = m.path.PointAt(s_target, &heading);
    if (s_target >= offset_from_s && s_target <= offset_to_s) {
      p = p + offset_m * Vec2{-std::sin(heading), std::cos(heading)};
    }
    const Vec2 b = s.ego.pose.ToBody(p);
    const double curvature = 2.0 * b.y / std::max(Dot(b, b), 1.0);
    vehicle::Controls c;
    c.steer = std::clamp(std::atan(curvature * m.vehicle.wheelbase_m) / m.vehicle.max_steer_rad, -1.0, 1.0);
    const double dv = target - s.ego.speed_mps;
    c.throttle = dv > 0 ? std::clamp(0.5 * dv, 0.0, 1.0) : 0.0;
    c.brake = dv < -0.3 || target < 0.05 ? std::clamp(-0.4 * dv, 0.3, 1.0) : 0.0;
    return c;
  }

  static char Light(const sim::WorldState& s, const map::JunctionEntry& j) {
    return sim::LinkState(s.lights, j.tl, j.link_index);
  }

 private:
  std::map<size_t, bool> stopped_at_;
};

struct Outcome {
  std::vector<Event> events;
  Scores scores;
  sim::EndReason end = sim::EndReason::kRunning;
  int count(EventType t) const {
    int n = 0;
    for (const Event& e : events) n += e.type == t;
    return n;
  }
};

// runs a route with a driver until it ends or max_steps, with set-up hooks
template <typename Setup>
Outcome RunEpisode(const sim::RouteSpec& r, sim::Driver& driver, int max_steps, Setup setup) {
  const sim::WorldModel model = sim::BuildWorldModel(r, Net(r.map));
  sim::Simulation sim(model);
  setup(sim, model);
  Criteria criteria(model);
  for (int i = 0; i < max_steps && !sim.done(); ++i) {
    sim.Step(driver);
    criteria.Update(sim.state());
  }
  criteria.Finish(sim.state());
  Outcome o;
  o.events = criteria.events();
  o.scores = ScoreRoute(o.events, criteria.route_completion());
  o.end = sim.state().end;
  return o;
}
Outcome RunEpisode(const sim::RouteSpec& r, sim::Driver& driver, int max_steps) {
  return RunEpisode(r, driver, max_steps, [](sim::Simulation&, const sim::WorldModel&) {});
}

TEST(PenaltyTable, IsTheLeaderboards) {
  EXPECT_DOUBLE_EQ(Rule(EventType::kCollisionPedestrian).factor, 0.50);
  EXPECT_DOUBLE_EQ(Rule(EventType::kCollisionVehicle).factor, 0.60);
  EXPECT_DOUBLE_EQ(Rule(EventType::kCollisionStatic).factor, 0.65);
  EXPECT_DOUBLE_EQ(Rule(EventType::kRedLight).factor, 0.70);
  EXPECT_DOUBLE_EQ(Rule(EventType::kStopSign).factor, 0.80);
  EXPECT_EQ(Rule(EventType::kOutsideRouteLanes).kind, PenaltyKind::kPercentIncreases);
  EXPECT_EQ(Rule(EventType::kMinSpeed).kind, PenaltyKind::kUnused);
  for (size_t i = 0; i < PenaltyTable().size(); ++i) EXPECT_EQ(static_cast<size_t>(PenaltyTable()[i].type), i);
  // two collisions multiply
  std::vector<Event> two(2);
  two[0].type = two[1].type = EventType::kCollisionVehicle;
  EXPECT_NEAR(ScoreRoute(two, 80.0).penalty, 0.36, 1e-12);
  EXPECT_NEAR(ScoreRoute(two, 80.0).composed, 28.8, 1e-9);
}

TEST(Criteria, NormalDrivingTriggersNothing) {
  Follower f;  // obeys lights and stops
  // signalized grid: straight through four lights
  const Outcome grid = RunEpisode(Route("grid", "W1A1", "D1E1"), f, 6000);
  EXPECT_EQ(grid.end, sim::EndReason::kCompleted);
  EXPECT_TRUE(grid.events.empty()) << grid.events.front().message;
  EXPECT_DOUBLE_EQ(grid.scores.composed, 100.0);
  // suburb: a stop sign, curves
  Follower g;
  const Outcome suburb = RunEpisode(Route("suburb", "SL", "K2C"), g, 6000);
  EXPECT_EQ(suburb.end, sim::EndReason::kCompleted);
  EXPECT_TRUE(suburb.events.empty()) << suburb.events.front().message;
}

TEST(Criteria, CollisionWithAVehicle) {
  Follower f;
  const Outcome o = RunEpisode(Route("grid", "A0B0", "B0C0"), f, 400, [](sim::Simulation& sim, const sim::WorldModel& m) {
    sim.traffic().AddStoppedVehicle("A0B0", m.net->lanes()[m.path.segments().front().lane].index, 60.0, 1e4);
  });
  ASSERT_EQ(o.count(EventType::kCollisionVehicle), 1);
  EXPECT_EQ(o.events.size(), 1u);
  EXPECT_DOUBLE_EQ(o.scores.penalty, 0.60);
}

TEST(Criteria, CollisionWithStaticLayout) {
  Follower f;
  const Outcome o = RunEpisode(Route("grid", "A0B0", "B0C0"), f, 300, [](sim::Simulation& sim, const sim::WorldModel&) {
    sim.AddStaticObstacle({{60, -12}, {61, -12}, {61, 0}, {60, 0}});  // a barrier across the road
  });
  ASSERT_EQ(o.count(EventType::kCollisionStatic), 1);
  EXPECT_EQ(o.events.size(), 1u);
  EXPECT_DOUBLE_EQ(o.scores.penalty, 0.65);
}

TEST(Criteria, CollisionWithAPedestrianOnTheSidewalk) {
  Follower f;
  f.speed_mps = 5.0;
  f.offset_m = -5.7;  // swerve over the sidewalk, on the right, where SUMO keeps waiting people
  f.offset_from_s = 30.0;
  f.offset_to_s = 70.0;
  const Outcome o = RunEpisode(Route("grid", "A0B0", "B0C0"), f, 400, [](sim::Simulation& sim, const sim::WorldModel&) {
    sim.traffic().AddStandingPedestrian("A0B0", 55.0, 1e4);
  });
  ASSERT_EQ(o.count(EventType::kCollisionPedestrian), 1);
  ASSERT_EQ(o.count(EventType::kOutsideRouteLanes), 1);  // the sidewalk is not a route lane
  EXPECT_EQ(o.events.size(), 2u);
  double pct = 0;
  for (const Event& e : o.events) pct = e.type == EventType::kOutsideRouteLanes ? e.value : pct;
  EXPECT_NEAR(o.scores.penalty, 0.5 * (1.0 - pct / 100.0), 1e-12);
}

TEST(Criteria, RunningARedLight) {
  Follower f;
  f.run_only_on_red = true;
  const Outcome o = RunEpisode(Route("grid", "A0B0", "B0C0"), f, 2400);
  ASSERT_EQ(o.count(EventType::kRedLight), 1);
  EXPECT_EQ(o.events.size(), 1u) << o.events.back().message;
  EXPECT_DOUBLE_EQ(o.scores.penalty, 0.70);
}

TEST(Criteria, RunningAStopSign) {
  Follower f;
  f.obey_stops = false;
  const Outcome o = RunEpisode(Route("suburb", "SL", "K2C"), f, 6000);
  ASSERT_GE(o.count(EventType::kStopSign), 1);
  EXPECT_EQ(o.count(EventType::kStopSign), static_cast<int>(o.events.size()));
  EXPECT_NEAR(o.scores.penalty, std::pow(0.8, o.count(EventType::kStopSign)), 1e-12);
}

TEST(Criteria, DrivingOutsideTheRouteLanes) {
  Follower f;
  f.offset_m = 6.4;  // two lanes to the left: the oncoming lanes
  f.offset_from_s = 20.0;
  f.offset_to_s = 60.0;
  const Outcome o = RunEpisode(Route("grid", "A0B0", "B0C0"), f, 300);
  ASSERT_EQ(o.count(EventType::kOutsideRouteLanes), 1);
  EXPECT_EQ(o.events.size(), 1u);
  const double pct = o.events[0].value;
  EXPECT_GT(pct, 5.0);
  EXPECT_LT(pct, 60.0);
  EXPECT_NEAR(o.scores.penalty, 1.0 - pct / 100.0, 1e-12);
}

TEST(Criteria, DeviatingFromTheRouteFailsIt) {
  agents::ScriptedAgent agent(agents::ScriptedAgent::Parse("0,0.5,0@2;0.5,0.3,0@2;0,0.5,0@30"));
  sim::RouteSpec r = Route("grid", "A0B0", "B0C0");
  const sim::WorldModel model = sim::BuildWorldModel(r, Net("grid"));
  agents::AgentDriver driver(&agent, model);
  const Outcome o = RunEpisode(r, driver, 2000);
  EXPECT_EQ(o.end, sim::EndReason::kDeviated);
  EXPECT_EQ(o.count(EventType::kRouteDeviation), 1);
  EXPECT_LT(o.scores.route, 100.0);
}

TEST(Criteria, BlockedFailsTheRoute) {
  agents::IdleAgent idle;
  sim::RouteSpec r = Route("grid", "A0B0", "B0C0");
  const sim::WorldModel model = sim::BuildWorldModel(r, Net("grid"));
  agents::AgentDriver driver(&idle, model);
  const Outcome o = RunEpisode(r, driver, 5000);
  EXPECT_EQ(o.end, sim::EndReason::kBlocked);
  ASSERT_EQ(o.count(EventType::kVehicleBlocked), 1);
  EXPECT_DOUBLE_EQ(o.scores.route, 0.0);
  EXPECT_DOUBLE_EQ(o.scores.penalty, 1.0);  // no penalty: the route fails instead
}

TEST(Criteria, TimeoutFailsTheRoute) {
  agents::ScriptedAgent slow(agents::ScriptedAgent::Parse("0,0.1,0@100"));
  sim::RouteSpec r = Route("grid", "A0B0", "B0C0");
  r.time_limit.policy = "fixed";
  r.time_limit.fixed_s = 6.0;
  const sim::WorldModel model = sim::BuildWorldModel(r, Net("grid"));
  agents::AgentDriver driver(&slow, model);
  const Outcome o = RunEpisode(r, driver, 1000);
  EXPECT_EQ(o.end, sim::EndReason::kTimeout);
  ASSERT_EQ(o.count(EventType::kRouteTimeout), 1);
  EXPECT_GT(o.scores.route, 0.0);
  EXPECT_LT(o.scores.route, 100.0);
}

// issue 27: a NaN time limit made the comfort buffers' reserve throw (every route crashed); the
// suite loader refuses it now, and the criteria stay safe for a model built in code
TEST(Criteria, ANonFiniteTimeLimitDoesNotBreakTheCriteria) {
  sim::WorldModel model = sim::BuildWorldModel(Route("grid", "A0B0", "B0C0"), Net("grid"));
  for (double limit : {std::nan(""), std::numeric_limits<double>::infinity(), 1e308, -5.0}) {
    model.time_limit_s = limit;
    EXPECT_NO_THROW(Criteria{model}) << limit;
  }
}

TEST(Criteria, MinimumSpeedIsRecordedNotScored) {
  Follower f;
  f.speed_mps = 1.5;  // far below the traffic around
  sim::RouteSpec r = Route("grid", "W1A1", "D1E1");
  r.traffic = "dense";
  const Outcome o = RunEpisode(r, f, 2400);
  ASSERT_GE(o.count(EventType::kMinSpeed), 1);
  for (const Event& e : o.events) {
    if (e.type == EventType::kMinSpeed) {
      EXPECT_GT(e.value, 0.0);
      EXPECT_LT(e.value, 100.0);
    }
  }
  // the Leaderboard's current rule: min speed is reported, not penalised
  std::vector<Event> only_min;
  for (const Event& e : o.events) {
    if (e.type == EventType::kMinSpeed) only_min.push_back(e);
  }
  EXPECT_DOUBLE_EQ(ScoreRoute(only_min, 50.0).penalty, 1.0);
}

TEST(Criteria, ComfortAndTimeToCollision) {
  Follower f;
  const sim::WorldModel model = sim::BuildWorldModel(Route("grid", "A0B0", "B0C0"), Net("grid"));
  sim::Simulation sim(model);
  sim.traffic().AddStoppedVehicle("A0B0", model.net->lanes()[model.path.segments().front().lane].index, 80.0, 1e4);
  Criteria c(model);
  for (int i = 0; i < 300; ++i) {
    sim.Step(f);
    c.Update(sim.state());
  }
  EXPECT_GT(c.min_ttc_s(), 0.0);
  EXPECT_LT(c.min_ttc_s(), 10.0);  // it drove at a standing car
  const Comfort comfort = c.comfort();
  EXPECT_GT(comfort.comfortable_fraction, 0.5);
  EXPECT_LE(comfort.comfortable_fraction, 1.0);
  EXPECT_GT(comfort.max_lon_accel_mps2, 0.0);
}

}  // namespace
}  // namespace roadschool::eval
