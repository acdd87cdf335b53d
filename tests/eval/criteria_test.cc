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
        const Light light = LightOf(s, j);
        const bool green = ShowsColour(light) == LightColour::kGreen;
        if (run_only_on_red) {
          if (light != Light::kRed && gap > 0.0) target = std::min(target, std::max(0.0, 0.5 * (gap - 15.0)));
          if (light == Light::kRed) target = 15.0;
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

  static Light LightOf(const sim::WorldState& s, const map::JunctionEntry& j) {
    return sim::LinkState(s.lights, j.tl, j.link_index);
  }

 private:
  std::map<size_t, bool> stopped_at_;
};

struct Outcome {
  std::vector<Event> events;
  Scores scores;
  sim::EndReason end = sim::EndReason::kRunning;
  double time_s = 0.0, time_limit_s = 0.0, progress_m = 0.0, length_m = 0.0;
  int count(EventType t) const {
    int n = 0;
    for (const Event& e : events) n += e.type == t;
    return n;
  }
};

// runs a route with a driver until it ends or max_steps, with set-up hooks
template <typename Setup>
Outcome RunEpisode(const sim::RouteSpec& r, sim::Driver& driver, int max_steps, Setup setup,
                   const RuleSet& rules = DefaultRules()) {
  sim::WorldModel model = sim::BuildWorldModel(r, Net(r.map));
  ApplyRules(rules, &model);
  sim::Simulation sim(model);
  setup(sim, model);
  Criteria criteria(model, rules);
  for (int i = 0; i < max_steps && !sim.done(); ++i) {
    sim.Step(driver);
    criteria.Update(sim.state());
  }
  criteria.Finish(sim.state());
  Outcome o;
  o.events = criteria.events();
  o.scores = ScoreRoute(o.events, criteria.route_completion(), rules);
  o.end = sim.state().end;
  o.time_s = sim.state().time_s;
  o.time_limit_s = sim.state().time_limit_s;
  o.progress_m = sim.state().progress_m;
  o.length_m = model.path.length_m();
  return o;
}
Outcome RunEpisode(const sim::RouteSpec& r, sim::Driver& driver, int max_steps, const RuleSet& rules = DefaultRules()) {
  return RunEpisode(r, driver, max_steps, [](sim::Simulation&, const sim::WorldModel&) {}, rules);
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

// The three rule sets score one list of events as their sources do (hand-computed):
// a vehicle collision (0.6), a red light (0.7), 10% outside the route's lanes (x 0.9) and two
// minimum-speed checkpoints at 80% and 50%
TEST(RuleSets, ScoreAsTheirSources) {
  std::vector<Event> e(5);
  e[0].type = EventType::kCollisionVehicle;
  e[1].type = EventType::kRedLight;
  e[2].type = EventType::kOutsideRouteLanes, e[2].value = 10.0;
  e[3].type = EventType::kMinSpeed, e[3].value = 80.0;
  e[4].type = EventType::kMinSpeed, e[4].value = 50.0;
  // Leaderboard 1.0: no minimum speed; outside lanes x (1 - 10/100)
  EXPECT_NEAR(ScoreRoute(e, 80.0, Rules("leaderboard-1.0")).penalty, 0.6 * 0.7 * 0.9, 1e-12);
  // Leaderboard 2.0: min speed 'decreases' at 0.7: x (1 - 0.3 x (1 - 0.8)) x (1 - 0.3 x (1 - 0.5))
  const Scores lb2 = ScoreRoute(e, 80.0, Rules("leaderboard-2.0"));
  EXPECT_NEAR(lb2.penalty, 0.6 * 0.7 * 0.9 * 0.94 * 0.85, 1e-12);
  EXPECT_NEAR(lb2.penalty, 0.302022, 1e-12);
  EXPECT_NEAR(lb2.composed, 80.0 * 0.302022, 1e-9);
  // Bench2Drive: min speed 'unused'
  EXPECT_NEAR(ScoreRoute(e, 80.0, Rules("bench2drive")).penalty, 0.378, 1e-12);
  EXPECT_EQ(ScoreRoute(e, 80.0).penalty, ScoreRoute(e, 80.0, Rules("leaderboard-1.0")).penalty);  // the default
  EXPECT_STREQ(DefaultRules().name, "leaderboard-1.0");
  EXPECT_EQ(RuleSetNames(), (std::vector<std::string>{"leaderboard-1.0", "leaderboard-2.0", "bench2drive"}));
  EXPECT_THROW(Rules("leaderboard"), InputError);
}

// Route timeout and blocked limit per rule set: Leaderboard 1.0 int(0.8 s/m x L + 5 s), 180 s;
// Leaderboard 2.0 and Bench2Drive 300 s growing by a metre's time at 10% of the speed limit,
// blocked after 180 s and 60 s; a suite's fixed limit is kept
TEST(RuleSets, TimeoutsAndBlockedLimitsAreTheSources) {
  const sim::RouteSpec r = Route("grid", "A0B0", "B0C0");
  const sim::WorldModel base = sim::BuildWorldModel(r, Net("grid"));
  const double L = base.path.length_m();
  sim::WorldModel m = base;
  ApplyRules(Rules("leaderboard-1.0"), &m);
  EXPECT_DOUBLE_EQ(m.time_limit_s, std::floor(0.8 * L + 5.0));
  EXPECT_DOUBLE_EQ(m.timeout_speed_fraction, 0.0);
  EXPECT_DOUBLE_EQ(m.blocked_limit_s, 180.0);
  m = base;
  ApplyRules(Rules("leaderboard-2.0"), &m);
  EXPECT_DOUBLE_EQ(m.time_limit_s, 300.0);
  EXPECT_DOUBLE_EQ(m.timeout_speed_fraction, 0.10);
  EXPECT_NEAR(sim::MaxTimeLimit(m), 300.0 + L / (0.10 * 13.89), 1e-6);  // the grid's streets: 13.89 m/s
  EXPECT_DOUBLE_EQ(m.blocked_limit_s, 180.0);
  m = base;
  ApplyRules(Rules("bench2drive"), &m);
  EXPECT_DOUBLE_EQ(m.time_limit_s, 300.0);
  EXPECT_DOUBLE_EQ(m.blocked_limit_s, 60.0);
  sim::RouteSpec fixed = r;
  fixed.time_limit.policy = "fixed";
  fixed.time_limit.fixed_s = 42.0;
  m = sim::BuildWorldModel(fixed, Net("grid"));
  ApplyRules(Rules("leaderboard-2.0"), &m);
  EXPECT_DOUBLE_EQ(m.time_limit_s, 42.0);
  EXPECT_DOUBLE_EQ(m.timeout_speed_fraction, 0.0);
  // an idle agent under Bench2Drive's rules: blocked after 60 s, not 180 s
  agents::IdleAgent idle;
  agents::AgentDriver driver(&idle, base);
  const Outcome o = RunEpisode(r, driver, 5000, Rules("bench2drive"));
  EXPECT_EQ(o.end, sim::EndReason::kBlocked);
  EXPECT_NEAR(o.time_s, 60.0, 0.051);
  EXPECT_EQ(o.count(EventType::kVehicleBlocked), 1);
}

// MinimumSpeedRouteTest: a slow ego in dense traffic. Leaderboard 2.0: 4 checkpoints, an event
// for each below 100%, scored; Bench2Drive: 20 checkpoints, an event at every one, not scored;
// Leaderboard 1.0: no such criterion
TEST(RuleSets, MinimumSpeedPerRuleSet) {
  sim::RouteSpec r = Route("grid", "A0B0", "B0C0");
  r.traffic = "regular";
  const auto run = [&](const RuleSet& rules) {
    Follower f;
    f.speed_mps = 5.0;  // below the traffic around
    return RunEpisode(r, f, 4000, rules);
  };
  const Outcome lb2 = run(Rules("leaderboard-2.0"));
  ASSERT_EQ(lb2.end, sim::EndReason::kCompleted);
  // 4 checkpoints, an event for those below 100% (a car may also run into the slow ego)
  EXPECT_GE(lb2.count(EventType::kMinSpeed), 1);
  EXPECT_LE(lb2.count(EventType::kMinSpeed), 4);
  double expected = 1.0;
  for (const Event& e : lb2.events) {
    if (e.type != EventType::kMinSpeed) {
      ASSERT_EQ(Rules("leaderboard-2.0").penalties[static_cast<size_t>(e.type)].kind, PenaltyKind::kFactor) << e.message;
      expected *= Rules("leaderboard-2.0").penalties[static_cast<size_t>(e.type)].factor;
      continue;
    }
    EXPECT_GT(e.value, 0.0);
    EXPECT_LT(e.value, 100.0);
    EXPECT_DOUBLE_EQ(e.value, std::round(e.value * 100.0) / 100.0);  // rounded to 2 digits, as CARLA
    expected *= 1.0 - 0.3 * (1.0 - e.value / 100.0);
  }
  EXPECT_NEAR(lb2.scores.penalty, expected, 1e-12);
  EXPECT_LT(lb2.scores.penalty, 1.0);
  const Outcome b2d = run(Rules("bench2drive"));
  ASSERT_EQ(b2d.end, sim::EndReason::kCompleted);
  EXPECT_EQ(b2d.count(EventType::kMinSpeed), 20);
  for (const Event& e : b2d.events) {
    if (e.type != EventType::kMinSpeed) continue;
    // the message Bench2Drive's efficiency script parses (r"\b\d+\.?\d*%")
    EXPECT_NE(e.message.find("Average speed is "), std::string::npos);
    EXPECT_NE(e.message.find("% of the surrounding traffic's one"), std::string::npos);
  }
  // recorded, not scored: the penalty is the other events' alone, the same as Leaderboard 1.0's
  std::vector<Event> others;
  for (const Event& e : b2d.events) {
    if (e.type != EventType::kMinSpeed) others.push_back(e);
  }
  EXPECT_DOUBLE_EQ(b2d.scores.penalty, ScoreRoute(others, 100.0, Rules("leaderboard-1.0")).penalty);
  const Outcome lb1 = run(Rules("leaderboard-1.0"));
  EXPECT_EQ(lb1.count(EventType::kMinSpeed), 0);
}

// InRouteTest: 30% of the route driven 15 m or more off it fails the route, though the ego was
// never 30 m off (before, only the 30 m rule: it drove on to the end)
TEST(Criteria, DrivingFarOffTheRouteForLongFailsIt) {
  Follower f;
  f.offset_m = 20.0;  // parallel to the route, 20 m to its left
  f.offset_from_s = 0.0;
  const Outcome o = RunEpisode(Route("grid", "A0B0", "B0C0"), f, 4000);
  EXPECT_EQ(o.end, sim::EndReason::kDeviated);
  EXPECT_EQ(o.count(EventType::kRouteDeviation), 1);
  EXPECT_GT(o.progress_m, 0.30 * o.length_m);
  EXPECT_LT(o.progress_m, 0.60 * o.length_m);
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
