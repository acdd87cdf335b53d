// The teacher in scenario events (sim/events.h), closed loop in the real co-simulation with the
// criteria watching: it goes round obstacles (by the lane beside, or the oncoming lane when it is
// free), makes room for an ambulance, answers cut-ins, red-light runners and pedestrians that
// step out, and does it the same way on every run.

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "roadschool/eval/criteria.h"
#include "roadschool/planner/teacher.h"
#include "test_util.h"

namespace roadschool::planner {
namespace {

using roadschool::testing::Net;
using roadschool::testing::Route;

constexpr double kInf = std::numeric_limits<double>::infinity();

sim::ScenarioEvent Event(const std::string& type, double at_m) {
  sim::ScenarioEvent e;
  e.type = type;
  e.at_m = at_m;
  e.source = "test: events[0]";
  return e;
}

// the teacher, with a config of the test's, as the simulation's driver
class TeacherDriver : public sim::Driver {
 public:
  TeacherDriver(const sim::WorldModel& model, TeacherConfig config) : teacher_(model, config) {}
  vehicle::Controls Act(const sim::WorldModel&, const sim::WorldState& s) override {
    last_ = teacher_.Plan(s);
    return last_.controls;
  }
  const TeacherOutput& last() const { return last_; }

 private:
  Teacher teacher_;
  TeacherOutput last_;
};

struct Outcome {
  sim::EndReason end = sim::EndReason::kRunning;
  std::vector<eval::Event> events;        // the criteria's, minimum speed left out
  std::vector<sim::EventStatus> status;   // the scenario events', at the end
  // per step: along the route [m], across it (left +) [m], speed [m/s], acceleration [m/s^2],
  // heading off the route's [rad]
  std::vector<double> s, lateral, speed, accel, heading_error;
  uint64_t hash = 0;
};

using StepHook = std::function<void(sim::Simulation&, const sim::WorldModel&)>;

Outcome RunEvents(const sim::RouteSpec& r, TeacherConfig config = {}, int max_steps = 8000, const StepHook& hook = {}) {
  const sim::WorldModel model = sim::BuildWorldModel(r, Net(r.map));
  sim::Simulation sim(model);
  TeacherDriver driver(model, config);
  eval::Criteria criteria(model);
  Outcome run;
  double prev_speed = 0.0;
  for (int i = 0; i < max_steps && !sim.done(); ++i) {
    if (hook) hook(sim, model);
    sim.Step(driver);
    criteria.Update(sim.state());
    const sim::WorldState& s = sim.state();
    run.accel.push_back(i > 0 ? (s.ego.speed_mps - prev_speed) / model.dt_s : 0.0);
    prev_speed = s.ego.speed_mps;
    double heading;
    model.path.PointAt(s.route_s_m, &heading);
    run.heading_error.push_back(std::abs(WrapAngle(s.ego.pose.yaw_rad - heading)));
    run.s.push_back(s.route_s_m);
    run.lateral.push_back(s.route_lateral_m);
    run.speed.push_back(s.ego.speed_mps);
  }
  criteria.Finish(sim.state());
  for (const eval::Event& e : criteria.events()) {
    if (e.type != eval::EventType::kMinSpeed) run.events.push_back(e);
  }
  run.end = sim.state().end;
  run.status = sim.state().events;
  run.hash = sim.StateHash();
  return run;
}

std::string Messages(const Outcome& run) {
  std::string out;
  for (const eval::Event& e : run.events) out += e.message + "; ";
  return out;
}

// the least (`sign` -1) or the most (+1) of a per-step value between route s0 and s1
double Extreme(const Outcome& run, const std::vector<double>& v, double s0, double s1, double sign) {
  double best = -sign * kInf;
  for (size_t i = 0; i < run.s.size(); ++i) {
    if (run.s[i] >= s0 && run.s[i] <= s1 && sign * v[i] > sign * best) best = v[i];
  }
  return best;
}

// the most the ego stood off the route's line (signed, the larger side) between route s0 and s1
double MaxLateral(const Outcome& run, double s0, double s1) {
  double best = 0.0;
  for (size_t i = 0; i < run.s.size(); ++i) {
    if (run.s[i] >= s0 && run.s[i] <= s1 && std::abs(run.lateral[i]) > std::abs(best)) best = run.lateral[i];
  }
  return best;
}

// ---------------------------------------------------------------- obstacles

// ParkedObstacle mid-edge on the grid (route's right lane, a lane our way on its left): a lane
// change out, past it, and back; before, the teacher stood behind it until blocked
TEST(TeacherEvents, PassesAParkedCarOnTheLaneBesideWithoutCollisionAndCompletes) {
  sim::RouteSpec r = Route("grid", "W1A1", "D1E1");
  r.events = {Event("ParkedObstacle", 150.0)};
  const Outcome run = RunEvents(r);
  EXPECT_EQ(run.end, sim::EndReason::kCompleted) << sim::EndReasonName(run.end);
  EXPECT_TRUE(run.events.empty()) << Messages(run);
  // beside the parked car (4.7 m from 150 m), on the lane to the left, its centre 3.2 m over
  const double beside = MaxLateral(run, 150.0, 154.7);
  EXPECT_GT(beside, 2.7);
  EXPECT_LT(beside, 3.7);
  // and back on the route's lane well before the next edge's junction
  EXPECT_LT(std::abs(MaxLateral(run, 225.0, 240.0)), 0.4);
}

// a side preference that has no lane there falls back to the lane there is (pass_side is a
// style: where both sides have a lane, it chooses)
TEST(TeacherEvents, PassesOnTheOnlySideThereIsWhateverTheSidePreference) {
  sim::RouteSpec r = Route("grid", "W1A1", "D1E1");
  r.events = {Event("ParkedObstacle", 150.0)};
  TeacherConfig right;
  right.pass_side = PassSide::kRight;
  const Outcome run = RunEvents(r, right);
  EXPECT_EQ(run.end, sim::EndReason::kCompleted) << sim::EndReasonName(run.end);
  EXPECT_TRUE(run.events.empty()) << Messages(run);
  EXPECT_GT(MaxLateral(run, 150.0, 154.7), 2.7);
  PassSide side;
  EXPECT_TRUE(ParsePassSide("either", &side));
  EXPECT_EQ(side, PassSide::kEither);
  EXPECT_FALSE(ParsePassSide("middle", &side));
  EXPECT_STREQ(PassSideName(PassSide::kRight), "right");
}

// the lane beside taken: a car coming up on it, faster than we drive, is let by first (the gap
// as for a lane change), then the teacher changes lanes behind it
TEST(TeacherEvents, KeepsBehindTheObstacleUntilTheCarOnTheLaneBesideHasGoneBy) {
  sim::RouteSpec r = Route("grid", "W1A1", "D1E1");
  r.events = {Event("ConstructionObstacle", 150.0)};
  ActorHandle side_car = -1;
  double side_car_s_when_out = -kInf, ego_s_when_out = kInf;
  const Outcome run = RunEvents(r, {}, 8000, [&](sim::Simulation& sim, const sim::WorldModel& m) {
    const sim::WorldState& s = sim.state();
    // once the ego is 60 m before the roadworks, a car 25 m behind it on the lane to its left,
    // at 15 m/s (it stays beside the teacher as it slows for the roadworks)
    if (side_car < 0 && s.route_s_m > 150.0 - 60.0) {
      const map::PathSegment& seg = m.path.SegmentAt(s.route_s_m - 25.0);
      const map::Lane& l = m.net->lanes()[seg.lane];
      traffic::EventVehicle v;
      bool on = false;
      for (const std::string& e : m.route_edges) {
        on = on || e == m.net->edges()[l.edge].id;
        if (on) v.edges.push_back(e);
      }
      v.lane_index = l.index + 1;
      v.front_s_m = seg.LaneS(s.route_s_m - 25.0);
      v.speed_mps = 15.0;
      v.role = ActorRole::kTraffic;
      side_car = sim.traffic().AddEventVehicle(v);
    }
    // where both were when the ego's centre first left its lane for the one beside
    if (ego_s_when_out == kInf && s.route_lateral_m > 1.6) {
      ego_s_when_out = s.route_s_m;
      for (const Actor& a : s.actors) {
        if (a.handle == side_car) side_car_s_when_out = m.path.Project(a.pose.Position(), s.route_s_m);
      }
    }
  });
  EXPECT_EQ(run.end, sim::EndReason::kCompleted) << sim::EndReasonName(run.end);
  EXPECT_TRUE(run.events.empty()) << Messages(run);
  ASSERT_LT(ego_s_when_out, kInf) << "never went round";
  EXPECT_GT(side_car_s_when_out, ego_s_when_out + 10.0) << "changed lanes in front of the car beside";
}

// ParkedObstacleTwoWays on one-lane Elm Street (suburb with SUMO's opposite lanes): an oncoming
// car sent as the teacher comes up is waited for behind the obstacle; then the teacher goes round
// by the oncoming lane and is back before the event's end
TEST(TeacherEvents, WaitsBehindATwoWaysObstacleWhileAnOncomingCarComesThenPasses) {
  sim::RouteSpec r = Route("suburb_overtaking", "SL", "K2C");
  r.events = {Event("ParkedObstacleTwoWays", 220.0)};
  ActorHandle oncoming = -1;
  bool waited_for_it = false;
  double ego_s_when_out = kInf, oncoming_s_when_out = kInf;
  const Outcome run = RunEvents(r, {}, 8000, [&](sim::Simulation& sim, const sim::WorldModel& m) {
    const sim::WorldState& s = sim.state();
    if (oncoming < 0 && s.route_s_m > 170.0) {
      traffic::EventVehicle v;
      v.edges = {"J2L", "LS"};
      v.lane_index = 1;
      v.front_s_m = 60.0;  // about 105 m beyond the parked car, on the oncoming lane
      v.speed_mps = 10.0;
      v.role = ActorRole::kTraffic;
      oncoming = sim.traffic().AddEventVehicle(v);
    }
    double oncoming_s = -kInf;
    for (const Actor& a : s.actors) {
      if (a.handle == oncoming) oncoming_s = m.path.Project(a.pose.Position(), s.route_s_m, nullptr, 20.0, 150.0);
    }
    if (oncoming_s > s.route_s_m && std::abs(s.ego.speed_mps) < 0.1 && s.route_s_m < 220.0) waited_for_it = true;
    if (ego_s_when_out == kInf && s.route_lateral_m > 1.7) ego_s_when_out = s.route_s_m, oncoming_s_when_out = oncoming_s;
  });
  EXPECT_EQ(run.end, sim::EndReason::kCompleted) << sim::EndReasonName(run.end);
  EXPECT_TRUE(run.events.empty()) << Messages(run);
  EXPECT_TRUE(waited_for_it) << "did not stand behind the obstacle while the oncoming car came";
  ASSERT_LT(ego_s_when_out, kInf) << "never went round";
  EXPECT_LT(oncoming_s_when_out, ego_s_when_out) << "took the oncoming lane before the oncoming car had gone by";
  EXPECT_GT(MaxLateral(run, 220.0, 224.7), 2.2);                // beside it, well clear
  EXPECT_LT(std::abs(MaxLateral(run, 270.0, 280.0)), 1.7);      // in its own lane by the event's end
}

// the same run twice: the same trajectory and the same state
TEST(TeacherEvents, TwoRunsOfAnObstacleGiveIdenticalResults) {
  sim::RouteSpec r = Route("suburb_overtaking", "SL", "K2C");
  r.traffic = "regular";
  r.events = {Event("AccidentTwoWays", 220.0)};
  const Outcome a = RunEvents(r, {}, 2400), b = RunEvents(r, {}, 2400);
  EXPECT_EQ(a.hash, b.hash);
  ASSERT_EQ(a.s.size(), b.s.size());
  for (size_t i = 0; i < a.s.size(); ++i) {
    ASSERT_EQ(a.s[i], b.s[i]) << "step " << i;
    ASSERT_EQ(a.lateral[i], b.lateral[i]) << "step " << i;
  }
  EXPECT_GT(MaxLateral(a, 220.0, 230.0), 2.2) << "the runs did not go round the accident";
}

// ---------------------------------------------------------------- an emergency vehicle

// on Grand Avenue's left lane, an ambulance from behind: the teacher moves to the lane on its
// right, lets it by and comes back; without making room (emergency_near_m = 0) it fails to yield
TEST(TeacherEvents, LetsTheAmbulanceBy) {
  sim::RouteSpec r = Route("roundabout", "AWT1", "T2X");
  r.events = {Event("YieldToEmergencyVehicle", 650.0)};
  const Outcome run = RunEvents(r);
  EXPECT_EQ(run.end, sim::EndReason::kCompleted) << sim::EndReasonName(run.end);
  EXPECT_TRUE(run.events.empty()) << Messages(run);
  ASSERT_EQ(run.status.size(), 1u);
  EXPECT_EQ(run.status[0].outcome, "made room");
  EXPECT_LT(MaxLateral(run, 640.0, 720.0), -2.5) << "did not move to the lane on the right";
  TeacherConfig stubborn;
  stubborn.emergency_near_m = 0.0;
  const Outcome no_room = RunEvents(r, stubborn);
  ASSERT_EQ(no_room.status.size(), 1u);
  EXPECT_EQ(no_room.status[0].outcome, "failed to yield") << "the scenario does not need room made";
}

// ---------------------------------------------------------------- cut-ins, hard brakes

// HighwayCutIn during the ramp merge: the IDM's answer to a car 6 m ahead was an emergency stop,
// which spun the car (it drove backwards, off its lanes); the ACC model's answer brakes gently
TEST(TeacherEvents, AnswersAHighwayCutInWithoutBrakingHard) {
  sim::RouteSpec r = Route("highway", "ASfAS", "EB2");
  r.events = {Event("HighwayCutIn", 700.0)};
  const Outcome run = RunEvents(r);
  EXPECT_EQ(run.end, sim::EndReason::kCompleted) << sim::EndReasonName(run.end);
  EXPECT_TRUE(run.events.empty()) << Messages(run);
  // from the trigger (60 m before `at`) on: no hard braking, no spin
  EXPECT_GT(Extreme(run, run.accel, 640.0, 800.0, -1), -4.5);
  EXPECT_LT(Extreme(run, run.heading_error, 640.0, 800.0, +1), 0.3);
  ASSERT_EQ(run.status.size(), 1u);
  EXPECT_TRUE(run.status[0].placed);
}

// StaticCutIn on Grand Avenue (60 km/h): the car pulls out when the ego is 15 m from it, too
// near to stop from 15.8 m/s; the teacher passes standing scenario cars at wary_mps
TEST(TeacherEvents, PassesACarAboutToPullOutSlowEnoughToStop) {
  sim::RouteSpec r = Route("roundabout", "AWT1", "T2X");
  r.events = {Event("StaticCutIn", 600.0)};
  const Outcome run = RunEvents(r);
  EXPECT_EQ(run.end, sim::EndReason::kCompleted) << sim::EndReasonName(run.end);
  EXPECT_TRUE(run.events.empty()) << Messages(run);
  ASSERT_EQ(run.status.size(), 1u);
  EXPECT_EQ(run.status[0].outcome, "cut in");
}

TEST(TeacherEvents, StopsBehindALeaderThatBrakesHard) {
  sim::RouteSpec r = Route("suburb_overtaking", "WJ1", "J3E");
  sim::ScenarioEvent e = Event("HardBreakRoute", 150.0);
  e.decel_mps2 = 8.0;
  r.events = {e};
  const Outcome run = RunEvents(r);
  EXPECT_EQ(run.end, sim::EndReason::kCompleted) << sim::EndReasonName(run.end);
  EXPECT_TRUE(run.events.empty()) << Messages(run);
  ASSERT_EQ(run.status.size(), 1u);
  EXPECT_EQ(run.status[0].outcome, "the leader braked");
}

// ---------------------------------------------------------------- crossing actors

// a car runs its red across our green: it crosses ahead of the teacher, which neither touches it
// nor brakes for it as for a car standing in its way (it leaves the corridor before we get there)
TEST(TeacherEvents, LetsARedLightRunnerCrossWithoutTouchingIt) {
  sim::RouteSpec r = Route("grid", "W1A1", "D1E1");
  sim::ScenarioEvent e = Event("OppositeVehicleRunningRedLight", 200.0);
  e.speed_mps = 12.0;
  r.events = {e};
  const Outcome run = RunEvents(r);
  EXPECT_EQ(run.end, sim::EndReason::kCompleted) << sim::EndReasonName(run.end);
  EXPECT_TRUE(run.events.empty()) << Messages(run);
  ASSERT_EQ(run.status.size(), 1u);
  EXPECT_TRUE(run.status[0].placed);
  EXPECT_GT(Extreme(run, run.accel, 150.0, 260.0, -1), -5.0);
}

// a pedestrian steps out between two parked cars (hidden from the road until then): the teacher
// comes by at wary_mps (the pedestrian is a scenario actor) and lets them cross
TEST(TeacherEvents, StopsForAPedestrianSteppingOutBetweenParkedCars) {
  sim::RouteSpec r = Route("suburb", "SL", "K2C");
  r.events = {Event("ParkingCrossingPedestrian", 100.0)};
  const Outcome run = RunEvents(r);
  EXPECT_EQ(run.end, sim::EndReason::kCompleted) << sim::EndReasonName(run.end);
  EXPECT_TRUE(run.events.empty()) << Messages(run);
  ASSERT_EQ(run.status.size(), 1u);
  EXPECT_EQ(run.status[0].outcome, "stepped out");
  double slowest = kInf;
  for (size_t i = 0; i < run.s.size(); ++i) {
    if (run.s[i] > 80.0 && run.s[i] < 100.0) slowest = std::min(slowest, run.speed[i]);
  }
  EXPECT_LT(slowest, TeacherConfig{}.wary_mps) << "came by the parked cars fast";
}

}  // namespace
}  // namespace roadschool::planner
