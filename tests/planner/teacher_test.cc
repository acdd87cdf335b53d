// The teacher's behaviours in isolation: red and green lights, stop signs,
// pedestrians, a braking leader, a ramp merge; and the controllers.

#include "roadschool/planner/teacher.h"

#include <gtest/gtest.h>

#include <cmath>
#include <type_traits>

#include "roadschool/agents/builtin.h"
#include "roadschool/eval/criteria.h"
#include "test_util.h"

namespace roadschool::planner {
namespace {

using roadschool::testing::Net;
using roadschool::testing::Route;

// the teacher keeps a reference to its model: a temporary does not compile
static_assert(std::is_constructible_v<Teacher, const sim::WorldModel&>);
static_assert(!std::is_constructible_v<Teacher, sim::WorldModel&&>);
static_assert(!std::is_constructible_v<Teacher, sim::WorldModel&&, TeacherConfig>);

// closed loop in the real co-simulation, with the criteria watching
struct Drive {
  std::vector<eval::Event> events;
  sim::EndReason end = sim::EndReason::kRunning;
  bool stopped_at_red = false, went_on_green = false, stopped_at_stop = false;
};

// `plan`: the teacher's waypoints driven by the students' controller (agents::TeacherPlanAgent)
Drive RunTeacher(const sim::RouteSpec& r, int max_steps = 8000, bool plan = false) {
  const sim::WorldModel model = sim::BuildWorldModel(r, Net(r.map));
  sim::Simulation sim(model);
  agents::TeacherAgent own;
  agents::TeacherPlanAgent planned;
  agents::AgentDriver driver(plan ? &planned : &own, model);
  eval::Criteria criteria(model);
  Drive d;
  for (int i = 0; i < max_steps && !sim.done(); ++i) {
    sim.Step(driver);
    criteria.Update(sim.state());
    const sim::WorldState& s = sim.state();
    const double front = s.route_s_m + 0.5 * model.vehicle.length_m;
    for (const map::JunctionEntry& j : model.path.junctions()) {
      const double to_line = j.s_m - front;
      if (j.control == map::Control::kTrafficLight && to_line > -0.5 && to_line < 4.0) {
        const Light light = sim::LinkState(s.lights, j.tl, j.link_index);
        if (light == Light::kRed && std::abs(s.ego.speed_mps) < 0.1) d.stopped_at_red = true;
        if (ShowsColour(light) == LightColour::kGreen && s.ego.speed_mps > 1.0 && to_line < 0.5) d.went_on_green = true;
      }
      if (j.control == map::Control::kStop && to_line > 0.0 && to_line < 4.0 && std::abs(s.ego.speed_mps) < 0.05) {
        d.stopped_at_stop = true;
      }
    }
  }
  criteria.Finish(sim.state());
  d.events = criteria.events();
  d.end = sim.state().end;
  return d;
}

int Scored(const std::vector<eval::Event>& events) {
  int n = 0;
  for (const auto& e : events) n += e.type != eval::EventType::kMinSpeed;
  return n;
}

TEST(Teacher, StopsAtRedAndGoesAtGreen) {
  sim::RouteSpec r = Route("grid", "W1A1", "D1E1");  // four signals
  r.traffic = "regular";
  const Drive d = RunTeacher(r);
  EXPECT_EQ(d.end, sim::EndReason::kCompleted);
  EXPECT_TRUE(d.stopped_at_red);
  EXPECT_TRUE(d.went_on_green);
  EXPECT_EQ(Scored(d.events), 0) << d.events.front().message;
}

// the students' controller on the teacher's own waypoints drives as the teacher: a student that
// predicted them without error would lose nothing to its controller (with the earlier one, a
// proportional loop on the mean speed to the second waypoint, it ran red lights: 81 DS on val)
TEST(Teacher, ItsWaypointsThroughTheStudentsControllerStopAtRedAndGoAtGreen) {
  sim::RouteSpec r = Route("grid", "W1A1", "D1E1");
  r.traffic = "regular";
  const Drive d = RunTeacher(r, 8000, true);
  EXPECT_EQ(d.end, sim::EndReason::kCompleted);
  EXPECT_TRUE(d.stopped_at_red);
  EXPECT_TRUE(d.went_on_green);
  EXPECT_EQ(Scored(d.events), 0) << d.events.front().message;
}

TEST(Teacher, StopsFullyAtAStopSign) {
  sim::RouteSpec r = Route("suburb", "SL", "K2C");  // stop sign at J2
  r.traffic = "regular";
  const Drive d = RunTeacher(r);
  EXPECT_EQ(d.end, sim::EndReason::kCompleted);
  EXPECT_TRUE(d.stopped_at_stop);
  EXPECT_EQ(Scored(d.events), 0) << d.events.front().message;
}

TEST(Teacher, MergesFromARampIntoDenseTraffic) {
  sim::RouteSpec r = Route("highway", "ASfAS", "EB2");
  r.traffic = "dense";
  const Drive d = RunTeacher(r);
  EXPECT_EQ(d.end, sim::EndReason::kCompleted);
  EXPECT_EQ(Scored(d.events), 0) << d.events.front().message;
}

// over the bridge at interchange A and onto the westbound ramp: the motorway traffic 5.5 m below
// neither stops the teacher nor touches it (with seed 137 it once braked to a stand on the
// bridge for cars passing under it, and they were counted as collisions)
TEST(Teacher, CrossesABridgeOverTheMotorwayAsIfTheTrafficBelowWereNotThere) {
  sim::RouteSpec r = Route("highway", "ASfAS", "WB3a");
  r.traffic = "dense";
  r.seed = 137;
  const Drive d = RunTeacher(r);
  EXPECT_EQ(d.end, sim::EndReason::kCompleted);
  EXPECT_EQ(Scored(d.events), 0) << d.events.front().message;
}

TEST(Teacher, DrivesAmongPedestriansWithoutTouchingThem) {
  sim::RouteSpec r = Route("grid", "B1C1", "B1B2");  // around the block: crossings at every turn
  r.pedestrians = "high";
  const Drive d = RunTeacher(r);
  EXPECT_EQ(d.end, sim::EndReason::kCompleted);
  for (const auto& e : d.events) EXPECT_NE(e.type, eval::EventType::kCollisionPedestrian) << e.message;
}

// open loop on a hand-made world: the ego moves as the teacher's acceleration says
struct Kinematic {
  const sim::WorldModel& model;
  sim::WorldState state;
  Teacher teacher;
  explicit Kinematic(const sim::WorldModel& m, double speed) : model(m), teacher(m) {
    state.ego.pose = m.start_pose;
    state.ego.speed_mps = speed;
  }
  TeacherOutput Step() {
    const TeacherOutput out = teacher.Plan(state);
    const double dt = model.dt_s;
    state.ego.speed_mps = std::max(0.0, state.ego.speed_mps + out.target_accel_mps2 * dt);
    state.route_s_m += state.ego.speed_mps * dt;
    double heading;
    const Vec2 p = model.path.PointAt(state.route_s_m, &heading);
    state.ego.pose = {p.x, p.y, heading};
    state.time_s += dt;
    return out;
  }
};

Actor OnPath(const sim::WorldModel& m, double s, ActorKind kind, double speed) {
  double heading;
  const Vec2 p = m.path.PointAt(s, &heading);
  Actor a;
  a.handle = 1;
  a.kind = kind;
  a.pose = {p.x, p.y, heading};
  a.speed_mps = speed;
  a.length_m = kind == ActorKind::kPedestrian ? 0.3 : 4.6;
  a.width_m = kind == ActorKind::kPedestrian ? 0.5 : 1.8;
  return a;
}

TEST(Teacher, YieldsToAPedestrianInItsWay) {
  const sim::WorldModel m = sim::BuildWorldModel(Route("grid", "W1A1", "D1E1"), Net("grid"));
  Kinematic k(m, 10.0);
  const double ped_s = 40.0;
  Reason reason = Reason::kFreeRoad;
  for (int i = 0; i < 400; ++i) {
    Actor ped = OnPath(m, ped_s, ActorKind::kPedestrian, 0.0);
    ped.pose.yaw_rad += kPi / 2;  // facing across the road
    k.state.actors = {ped};
    const TeacherOutput out = k.Step();
    if (out.reason == Reason::kPedestrian) reason = out.reason;
  }
  EXPECT_EQ(reason, Reason::kPedestrian);
  EXPECT_LT(k.state.ego.speed_mps, 0.05);
  const double gap = ped_s - (k.state.route_s_m + 0.5 * m.vehicle.length_m);
  EXPECT_GT(gap, 1.0);  // stopped short of it
  EXPECT_LT(gap, 6.0);  // and not absurdly far
}

// a pedestrian standing still at the kerb just past a crossing's end (waiting for its own green)
// does not hold the teacher; the same pedestrian standing on the crossing's end does
TEST(Teacher, PassesAPedestrianWaitingAtTheKerbButNotOneOnTheCrossing) {
  const sim::WorldModel m = sim::BuildWorldModel(Route("grid", "W1A1", "D1E1"), Net("grid"));
  ASSERT_FALSE(m.path.crossings().empty());
  const map::CrossingOnPath& c = m.path.crossings().front();
  const map::Lane& crossing = m.net->lanes()[c.crossing_lane];
  // from the crossing's end on our side of the road (nearer to where we cross it)
  const Vec2 meet = m.path.PointAt(c.s_m);
  const double length = crossing.shape_s.back();
  const bool from_start = Norm(crossing.PointAt(0.0) - meet) < Norm(crossing.PointAt(length) - meet);
  double heading;
  const Vec2 end = crossing.PointAt(from_start ? 0.0 : length, &heading);
  const Vec2 inward = from_start ? Vec2{std::cos(heading), std::sin(heading)} : Vec2{-std::cos(heading), -std::sin(heading)};
  const auto standing_at = [&](double along_m) {
    // along the crossing from that end, negative: before it, on the kerb
    Actor a;
    a.handle = 1;
    a.kind = ActorKind::kPedestrian;
    a.pose = {end.x + along_m * inward.x, end.y + along_m * inward.y, heading};
    a.length_m = 0.3, a.width_m = 0.5;
    return a;
  };
  for (const double along : {-1.0, 0.6}) {
    Kinematic k(m, 8.0);
    bool held = false;
    for (int i = 0; i < 600 && k.state.route_s_m < c.s_m + 10.0; ++i) {
      k.state.actors = {standing_at(along)};
      held |= k.Step().reason == Reason::kPedestrian;
    }
    if (along < 0) {
      EXPECT_FALSE(held) << "held by a pedestrian on the kerb";
      EXPECT_GT(k.state.route_s_m, c.s_m + 10.0);
    } else {
      EXPECT_TRUE(held) << "not held by a pedestrian on the crossing";
      EXPECT_LT(k.state.route_s_m + 0.5 * m.vehicle.length_m, c.s_m);
    }
  }
}

// pulling away from a green light toward a crossing just past the junction: someone walking up
// to that crossing holds the teacher only while the crossing may be green for them before we are
// over it (at red, SUMO's pedestrians wait at the kerb: holding for them held us a whole cycle)
TEST(Teacher, EntersTheJunctionWhenThePedestriansPastItHaveALongRed) {
  const sim::WorldModel m = sim::BuildWorldModel(Route("grid", "W1A1", "D1E1"), Net("grid"));
  // the first signalled junction with a crossing at its exit (past the junction's box)
  const map::JunctionEntry* signal = nullptr;
  const map::CrossingOnPath* exit = nullptr;
  for (const map::JunctionEntry& e : m.path.junctions()) {
    for (const map::CrossingOnPath& c : m.path.crossings()) {
      if (!exit && e.control == map::Control::kTrafficLight && c.s_m > e.exit_s_m - 6.0 && c.s_m < e.exit_s_m + 6.0) {
        signal = &e, exit = &c;
      }
    }
  }
  ASSERT_NE(exit, nullptr);
  const map::JunctionEntry& j = *signal;
  ASSERT_FALSE(exit->tl.empty());
  ASSERT_GE(exit->link_index, 0);
  const map::Lane& crossing = m.net->lanes()[exit->crossing_lane];
  // 2 m from the crossing's nearer end, off it, walking toward it
  const Vec2 meet = m.path.PointAt(exit->s_m);
  const double length = crossing.shape_s.back();
  const bool from_start = Norm(crossing.PointAt(0.0) - meet) < Norm(crossing.PointAt(length) - meet);
  double heading;
  const Vec2 end = crossing.PointAt(from_start ? 0.0 : length, &heading);
  const Vec2 inward = from_start ? Vec2{std::cos(heading), std::sin(heading)} : Vec2{-std::cos(heading), -std::sin(heading)};
  Actor ped;
  ped.handle = 1;
  ped.kind = ActorKind::kPedestrian;
  ped.pose = {end.x - 2.0 * inward.x, end.y - 2.0 * inward.y, std::atan2(inward.y, inward.x)};
  ped.speed_mps = 1.2;
  ped.length_m = 0.3, ped.width_m = 0.5;
  // on the walking area it enters the crossing from (as SUMO places it)
  double nearest = 1e9;
  for (const map::Connection& conn : m.net->connections()) {
    for (const int l : {conn.from_lane, conn.to_lane}) {
      if (conn.to_lane != exit->crossing_lane && conn.from_lane != exit->crossing_lane) continue;
      if (m.net->edges()[m.net->lanes()[l].edge].function != map::EdgeFunction::kWalkingArea) continue;
      double d;
      m.net->lanes()[l].Project(ped.pose.Position(), &d);
      if (d < nearest) nearest = d, ped.lane = l;
    }
  }
  ASSERT_GE(ped.lane, 0);

  // (the crossing's state, seconds to the light's next switch) -> held by the pedestrian?
  const auto held = [&](Light walk, double switch_in_s) {
    Kinematic k(m, 0.0);
    k.state.route_s_m = j.s_m - 0.5 * m.vehicle.length_m - 2.0;  // at the stop line
    const Vec2 p = m.path.PointAt(k.state.route_s_m, &heading);
    k.state.ego.pose = {p.x, p.y, heading};
    bool by_pedestrian = false;
    for (int i = 0; i < 200 && k.state.route_s_m < exit->s_m + 10.0; ++i) {
      LightState light;
      light.id = j.tl;
      light.state.assign(64, Light::kRed);
      light.state[j.link_index] = Light::kGreenPriority;
      light.state[exit->link_index] = walk;
      light.next_switch_s = k.state.time_s + switch_in_s;  // it never comes, here
      k.state.lights = {light};
      k.state.actors = {ped};
      by_pedestrian |= k.Step().reason == Reason::kPedestrian;
    }
    return by_pedestrian;
  };
  EXPECT_FALSE(held(Light::kRed, 30.0)) << "held by a pedestrian who has red for a long while";
  EXPECT_TRUE(held(Light::kGreenPriority, 30.0)) << "not held by a pedestrian who has green";
  EXPECT_TRUE(held(Light::kRed, 1.0)) << "not held by a pedestrian whose light may turn before we are over";
}

TEST(Teacher, FollowsABrakingLeaderWithoutTouchingIt) {
  const sim::WorldModel m = sim::BuildWorldModel(Route("highway", "EB1a", "EBoffB"), Net("highway"));
  Kinematic k(m, 20.0);
  double lead_s = 35.0, lead_v = 20.0, min_gap = 1e9;
  for (int i = 0; i < 600; ++i) {
    if (i > 60) lead_v = std::max(0.0, lead_v - 6.0 * m.dt_s);  // it brakes hard to a stop
    lead_s += lead_v * m.dt_s;
    k.state.actors = {OnPath(m, lead_s, ActorKind::kVehicle, lead_v)};
    k.Step();
    min_gap = std::min(min_gap, lead_s - k.state.route_s_m - 0.5 * (m.vehicle.length_m + 4.6));
  }
  EXPECT_GT(min_gap, 1.0);
  EXPECT_LT(k.state.ego.speed_mps, 0.05);
}

// a car standing just past the route's end is still ahead of us (the end's projection is no
// "beside"): the teacher stops behind it (train suburb_right_before_left, dense, once drove into one)
TEST(Teacher, StopsBehindACarStandingJustPastTheRouteEnd) {
  const sim::WorldModel m = sim::BuildWorldModel(Route("grid", "W1A1", "D1E1"), Net("grid"));
  Kinematic k(m, 8.0);
  k.state.route_s_m = m.path.length_m() - 40.0;
  double heading;
  const Vec2 p = m.path.PointAt(k.state.route_s_m, &heading);
  k.state.ego.pose = {p.x, p.y, heading};
  const Vec2 end = m.path.PointAt(m.path.length_m(), &heading);
  Actor car;
  car.handle = 1;
  car.kind = ActorKind::kVehicle;
  car.pose = {end.x + 3.5 * std::cos(heading), end.y + 3.5 * std::sin(heading), heading};
  car.length_m = 4.6, car.width_m = 1.8;
  double min_gap = 1e9;
  for (int i = 0; i < 600; ++i) {
    k.state.actors = {car};
    k.Step();
    min_gap = std::min(min_gap, m.path.length_m() + 3.5 - k.state.route_s_m - 0.5 * (m.vehicle.length_m + car.length_m));
  }
  EXPECT_GT(min_gap, 0.5);
  EXPECT_LT(k.state.ego.speed_mps, 0.05);
}

// past the route's end the path goes on straight along its last heading: at the end of a
// straight lane, aligned with it, the teacher steers straight (the heading there was once read
// before the call that sets it: the first point past the end pointed elsewhere, smoke grid_left)
TEST(Teacher, SteersStraightOnPastTheRouteEnd) {
  const sim::WorldModel m = sim::BuildWorldModel(Route("grid", "W0A0", "B0B1"), Net("grid"));
  Kinematic k(m, 2.5);
  k.state.route_s_m = m.path.length_m() - 2.8;
  double heading;
  const Vec2 p = m.path.PointAt(k.state.route_s_m, &heading);
  double end_heading;
  m.path.PointAt(m.path.length_m(), &end_heading);
  ASSERT_NEAR(heading, end_heading, 1e-9) << "the route's last metres are straight";
  k.state.ego.pose = {p.x, p.y, heading};
  EXPECT_LT(std::abs(k.teacher.Plan(k.state).controls.steer), 1e-3);
}

// held on its lane by a car beside it on the target lane, past the point where the route's
// path has moved over: the teacher keeps steering along its own lane (it once followed the path
// there and cut into the car: SUMO's OpenStreetMap network, osm_c)
TEST(Teacher, StaysInItsLaneWhileTheTargetLaneIsTakenEvenPastTheChangePoint) {
  // the left turn at B0 leaves from the left-most lane: the route changes lanes to it
  const sim::WorldModel m = sim::BuildWorldModel(Route("grid", "A0B0", "B1C1"), Net("grid"));
  ASSERT_FALSE(m.path.lane_changes().empty());
  const map::LaneChange& lc = m.path.lane_changes().front();
  const map::Lane& from = m.net->lanes()[lc.from_lane];
  const double s = lc.s_m + 20.0;  // the path is on the target lane here
  const Vec2 on_path = m.path.PointAt(s);
  double heading;
  const Vec2 p = from.PointAt(from.Project(on_path), &heading);
  ASSERT_LT(from.Project(on_path) + 10.0, from.length_m);  // still on the old lane's edge
  const auto steer = [&](bool car_beside) {
    Kinematic k(m, 20.0);
    k.state.route_s_m = s;
    k.state.ego.pose = {p.x, p.y, heading};
    if (car_beside) {
      Actor car = OnPath(m, s, ActorKind::kVehicle, 20.0);
      car.lane = lc.to_lane;
      k.state.actors = {car};
    }
    const TeacherOutput out = k.teacher.Plan(k.state);
    // and its plan, the students' label, says so: the last waypoint's offset across
    return std::pair{out.controls.steer, out.waypoints.back().y};
  };
  const auto [free, free_y] = steer(false);
  const auto [held, held_y] = steer(true);
  EXPECT_GT(std::abs(free), 0.05) << "the free road's steer does not head for the new lane";
  EXPECT_LT(std::abs(held), 0.02) << "it steers toward the taken lane";
  EXPECT_GT(std::abs(free_y), 2.0) << "the free road's plan does not move over";
  EXPECT_LT(std::abs(held_y), 0.5) << "the held plan moves over to the taken lane";
}

TEST(Teacher, PlansEightWaypointsAheadInTheEgoFrame) {
  const sim::WorldModel m = sim::BuildWorldModel(Route("grid", "W1A1", "D1E1"), Net("grid"));
  Kinematic k(m, 8.0);
  const TeacherOutput out = k.Step();
  ASSERT_EQ(out.waypoints.size(), 8u);
  for (size_t i = 1; i < out.waypoints.size(); ++i) EXPECT_GT(out.waypoints[i].x, out.waypoints[i - 1].x);
  // 4 s from 8 m/s, accelerating toward the limit at most at 2 m/s^2: 32 to 48 m
  EXPECT_GT(out.waypoints.back().x, 8.0 * 4.0 - 0.5);
  EXPECT_LT(out.waypoints.back().x, 8.0 * 4.0 + 0.5 * 2.0 * 16.0 + 0.5);
  EXPECT_LT(std::abs(out.waypoints.back().y), 1.0);
}

TEST(Controllers, PurePursuitSteersTowardTheWaypointsAndTheSpeedLoopTracks) {
  const vehicle::VehicleParams car;
  const LateralController lateral;
  EXPECT_GT(lateral.Steer({{5, 1}, {10, 3}}, 5.0, car), 0.0);   // left
  EXPECT_LT(lateral.Steer({{5, -1}, {10, -3}}, 5.0, car), 0.0);  // right
  EXPECT_NEAR(lateral.Steer({{5, 0}, {10, 0}}, 5.0, car), 0.0, 1e-9);
  const LongitudinalController lon;
  const auto go = lon.Accelerate(1.5, 10.0, car);
  EXPECT_GT(go.throttle, 0.0);
  EXPECT_EQ(go.brake, 0.0);
  const auto stop = lon.Accelerate(-4.0, 10.0, car);
  EXPECT_GT(stop.brake, 0.0);
  EXPECT_EQ(stop.throttle, 0.0);
  // on the Box2D car the feedforward gives about the acceleration asked for
  vehicle::PhysicsWorld w(car, {0, 0, 0}, 10.0);
  for (int i = 0; i < 20; ++i) w.Step(lon.Accelerate(1.0, w.ego().speed_mps, car), 0.05);
  EXPECT_NEAR(w.ego().speed_mps, 11.0, 0.15);
}

}  // namespace
}  // namespace roadschool::planner

namespace roadschool::planner {
namespace {

// waypoints `step` m apart along a line at `angle` rad from the heading
std::vector<Vec2> Line(double step, double angle) {
  std::vector<Vec2> w;
  for (int k = 1; k <= 8; ++k) w.push_back({k * step * std::cos(angle), k * step * std::sin(angle)});
  return w;
}

TEST(WaypointFollower, TurnsWaypointsIntoControls) {
  const WaypointFollower f;
  const vehicle::VehicleParams car;
  // 5 m every 0.5 s ahead (10 m/s) while at 5 m/s: throttle, no brake, straight
  vehicle::Controls c = f.Follow(Line(5.0, 0.0), 0.5, 5.0, car);
  EXPECT_GT(c.throttle, 0.2);
  EXPECT_EQ(c.brake, 0.0);
  EXPECT_NEAR(c.steer, 0.0, 1e-9);
  // the same points bending left: steer left (positive); right: negative
  EXPECT_GT(f.Follow(Line(5.0, 0.3), 0.5, 5.0, car).steer, 0.05);
  EXPECT_LT(f.Follow(Line(5.0, -0.3), 0.5, 5.0, car).steer, -0.05);
  // slower points than the car: brake; points at the car: stop and hold
  c = f.Follow(Line(1.0, 0.0), 0.5, 10.0, car);
  EXPECT_EQ(c.throttle, 0.0);
  EXPECT_GT(c.brake, 0.0);
  c = f.Follow(Line(0.05, 0.0), 0.5, 0.0, car);
  EXPECT_EQ(c.throttle, 0.0);
  EXPECT_GE(c.brake, 0.5);
  EXPECT_EQ(c.steer, 0.0);  // no direction in points this near
  // points at 10 m/s under a 5 m/s limit, at 8 m/s: brake toward the limit, steering the same
  c = f.Follow(Line(5.0, 0.3), 0.5, 8.0, car, 5.0);
  EXPECT_EQ(c.throttle, 0.0);
  EXPECT_GT(c.brake, 0.0);
  EXPECT_EQ(c.steer, f.Follow(Line(5.0, 0.3), 0.5, 8.0, car).steer);
  EXPECT_GT(f.Follow(Line(5.0, 0.3), 0.5, 8.0, car).throttle, 0.0);  // without the limit: speed up
}

// waypoints of a constant acceleration `a` from `v` (as the teacher plans them) are driven with
// that acceleration: the same controls as the longitudinal controller's for `a`
TEST(WaypointFollower, DrivesTheAccelerationThePointsWerePlannedWith) {
  const WaypointFollower f;
  const vehicle::VehicleParams car;
  for (const double v : {4.0, 10.0, 20.0}) {
    for (const double a : {-6.0, -3.0, -1.0, 0.0, 1.0, 2.0}) {
      std::vector<Vec2> w;
      for (int k = 1; k <= 8; ++k) w.push_back({v * 0.5 * k + 0.5 * a * 0.25 * k * k, 0.0});
      if (v + a < 0.5) continue;  // the plan stops within the second: the stop rule, tested above
      const vehicle::Controls c = f.Follow(w, 0.5, v, car), want = f.longitudinal.Accelerate(a, v, car);
      EXPECT_NEAR(c.throttle, want.throttle, 1e-9) << v << " m/s, " << a << " m/s^2";
      EXPECT_NEAR(c.brake, want.brake, 1e-9) << v << " m/s, " << a << " m/s^2";
    }
  }
}

}  // namespace
}  // namespace roadschool::planner
