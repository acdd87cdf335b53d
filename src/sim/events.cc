#include "roadschool/sim/events.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "roadschool/sim/world.h"
#include "roadschool/traffic/traffic.h"

namespace roadschool::sim {
namespace {

// ---------------------------------------------------------------- the types

// The CARLA Leaderboard 2.0 scenario types roadschool plays (carla-simulator/scenario_runner,
// srunner/scenarios/: route_obstacles.py, construction_crash_vehicle.py, hard_break.py, cut_in*.py,
// highway_cut_in.py, object_crash_vehicle.py, opposite_vehicle_taking_priority.py,
// yield_to_emergency_vehicle.py), each with the keys it takes.
const std::vector<ScenarioType> kTypes = {
    {"ParkedObstacle", "a parked car stands on the ego's lane at `at`; the way round is the lane beside", "side"},
    {"ParkedObstacleTwoWays", "a parked car on the ego's lane; the way round is the oncoming lane, when free", ""},
    {"Accident", "a police car and two crashed cars stand on the ego's lane; round by the lane beside", "side"},
    {"AccidentTwoWays", "an accident on the ego's lane; round by the oncoming lane, when free", ""},
    {"ConstructionObstacle", "roadworks close the ego's lane; round by the lane beside", "side"},
    {"ConstructionObstacleTwoWays", "roadworks close the ego's lane; round by the oncoming lane, when free", ""},
    {"HardBreakRoute", "the leader, placed `distance` ahead at the start, brakes at `decel` when the ego passes `at`",
     "decel distance duration"},
    {"StaticCutIn", "a car standing on the lane beside pulls into the ego's lane when the ego is `distance` from it",
     "side distance"},
    {"HighwayCutIn", "a car on the lane beside cuts into the ego's lane `gap` ahead of its front", "side gap speed"},
    {"DynamicObjectCrossing",
     "a pedestrian hidden behind a van parked at the kerb crosses the road when the ego is `distance` away",
     "distance speed"},
    {"ParkingCrossingPedestrian",
     "a pedestrian steps out between two cars parked at the kerb when the ego is `distance` away", "distance speed"},
    {"OppositeVehicleRunningRedLight",
     "at the signalled junction at or after `at`, a crossing car runs its red as the ego arrives on green",
     "side speed duration"},
    {"OppositeVehicleTakingPriority",
     "at the unsignalled junction at or after `at`, a crossing car ignores its yield line as the ego arrives",
     "side speed"},
    {"YieldToEmergencyVehicle",
     "an ambulance comes up from `distance` behind on the ego's lane; the ego must make room (penalty 0.7)",
     "distance speed"},
};

bool IsObstacle(const std::string& t) {
  return t.rfind("ParkedObstacle", 0) == 0 || t.rfind("Accident", 0) == 0 || t.rfind("ConstructionObstacle", 0) == 0;
}
bool IsPedestrianCrossing(const std::string& t) {
  return t == "DynamicObjectCrossing" || t == "ParkingCrossingPedestrian";
}
bool IsRunner(const std::string& t) { return t.rfind("OppositeVehicle", 0) == 0; }

// defaults, each stated in docs/suites.md
constexpr double kObstacleLead_m = 40.0;       // obstacles stand from the start; their event starts this far before
constexpr double kObstacleRoom_m = 25.0;       // ... with the lane to go round by beside the route this far before
constexpr double kHardBrakeDecel_mps2 = 6.0;   // HardBreakRoute's deceleration
constexpr double kLeaderAhead_m = 25.0;        // ... its leader's start ahead of the ego's front
constexpr double kLeaderSpeedFactor = 0.85;    // ... of the limit, so that the ego closes up behind it
constexpr double kLeaderStand_s = 5.0;         // ... stands this long after the brake, then drives on
constexpr double kLeaderNear_m = 60.0;         // ... brakes only with the ego this near behind it
constexpr double kStaticCutInDistance_m = 15.0;  // StaticCutIn: the ego's front this near starts it
constexpr double kCutInSwerve_s = 2.5;         // a cut-in's swerve into the lane takes this long
constexpr double kStaticCutInAccel_mps2 = 2.5; // ... pulling away from standing at this
constexpr double kHighwayCutInGap_m = 6.0;     // HighwayCutIn: its rear this far ahead of the ego's front
constexpr double kHighwayCutInLead_m = 60.0;   // ... triggered this far before `at`
constexpr double kHighwayCutInFaster_mps = 2.0;  // ... at the ego's speed plus this
constexpr double kCrossingDistance_m = 25.0;   // a pedestrian steps out with the ego's front this far away
constexpr double kWalkSpeed_mps = 1.8;         // ... walking at this
constexpr double kKerbGap_m = 0.1;             // a car parked at the kerb: its inner side this far off the lane
constexpr double kRunnerLead_m = 45.0;         // a red-light runner is sent with the ego this far from the line
constexpr double kRunnerForce_s = 20.0;        // ... and the lights held (ego green, runner red) this long
constexpr double kRunnerMinSpeed_mps = 8.0;    // ... it drives at least this fast
constexpr double kJunctionSearch_m = 60.0;     // the junction is the first at or this far after `at`
constexpr double kEmergencyDistance_m = 70.0;  // the ambulance starts this far behind the ego's front
constexpr double kEmergencyFaster = 1.4;       // ... at this times the limit
constexpr double kEmergencyLead_m = 10.0;      // ... triggered with the ego's front this far before `at`
constexpr double kEmergencyWindow_s = 40.0;    // ... and the ego has this long to let it pass
constexpr double kEmergencyPassed_m = 10.0;    // ... passed: its rear this far ahead of the ego's front
constexpr double kScenarioTimeout_s = 180.0;   // an event the ego has not got past in this long times out
constexpr double kEndMargin_m = 10.0;          // the event is over this far past its actors
constexpr double kObstacleEnd_m = 50.0;        // ... an obstacle's this far past it (route_obstacles.py _end_distance)
constexpr double kPassedBeside_m = 1.5;        // an obstacle passed this far off the route's line: passed beside
constexpr double kPlaceRetry_s = 3.0;          // an actor SUMO has not inserted by then is not placed
constexpr double kQueueCleared_m = 60.0;       // background cars standing this far before an obstacle...
constexpr double kQueueSpeed_mps = 1.0;        // ... at most this fast, in the ego's lane, are taken out
constexpr double kQueueLateral_m = 1.5;        // ... (within this of the route's line)

// the obstacle's vehicles, nearest first, with the gaps between them
struct ObstaclePart {
  const char* kind;
  double length_m, gap_after_m;
};
std::vector<ObstaclePart> ObstacleParts(const std::string& type) {
  // SUMO inserts a standing car only this far behind another (its minGap, 2.5 m)
  if (type.rfind("Accident", 0) == 0) return {{"police", 4.9, 4.0}, {"sedan", 4.7, 3.0}, {"sedan", 4.7, 0.0}};
  if (type.rfind("Construction", 0) == 0) return {{"roadworks", 4.0, 3.0}, {"roadworks", 4.0, 0.0}};
  return {{"sedan", 4.7, 0.0}};
}
double ObstacleLength(const std::string& type) {
  double len = 0.0;
  for (const ObstaclePart& p : ObstacleParts(type)) len += p.length_m + p.gap_after_m;
  return len;
}

std::string Fmt(const char* format, double a, double b = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, format, a, b);
  return buf;
}

// ---------------------------------------------------------------- geometry of the route


// a point `lat` to the left of the route at s, and the route's heading there
Vec2 Beside(const map::LanePath& path, double s, double lat, double* heading) {
  const Vec2 p = path.PointAt(s, heading);
  return p + lat * Vec2{-std::sin(*heading), std::cos(*heading)};
}

// how far left of the route's centreline `lane` runs at route s (signed; left +)
double LateralOf(const map::RoadNetwork& net, const map::LanePath& path, int lane, double s) {
  double heading;
  const Vec2 p = path.PointAt(s, &heading);
  const map::Lane& l = net.lanes()[lane];
  const Vec2 q = l.PointAt(l.Project(p));
  return Cross(Vec2{std::cos(heading), std::sin(heading)}, q - p);
}

// the route's edges from the edge of `lane` on (an event actor following the ego's route)
std::vector<std::string> RouteFrom(const map::RoadNetwork& net, const map::LanePath& path, int lane) {
  std::vector<std::string> out;
  const int edge = net.lanes()[lane].edge;
  bool on = false;
  for (int e : path.edges()) {
    on = on || e == edge;
    if (on) out.push_back(net.edges()[e].id);
  }
  if (out.empty()) out.push_back(net.edges()[edge].id);
  return out;
}

// ---------------------------------------------------------------- planning

struct Planner {
  const map::RoadNetwork& net;
  const map::LanePath& path;
  const ScenarioEvent& spec;

  [[noreturn]] void Fail(const std::string& what) const { throw InputError(spec.source + ": " + what); }

  // the route's lane at s, which must be a road's (not a junction's)
  int RoadLaneAt(double s, const char* what) const {
    const map::PathSegment& seg = path.SegmentAt(s);
    if (net.edges()[net.lanes()[seg.lane].edge].function != map::EdgeFunction::kNormal) {
      Fail(std::string(what) + Fmt(" at %.1f m lies inside a junction; move `at` onto a road", s));
    }
    return seg.lane;
  }
  bool Left() const { return spec.side != "right"; }  // "" and "either": left first

  // the way round (the oncoming lane, the lane beside on its side, or both sides at a choice
  // point) runs beside the route for kObstacleRoom_m before the obstacle at least (junctions let
  // be), so that there is room to go out round it
  void RoomToGoRound(const PlannedEvent& e) const {
    constexpr double kStep_m = 1.0;
    const bool left = net.lanes()[e.side_lane].index > net.lanes()[e.lane].index;
    for (double s = e.at_m; s >= e.at_m - kObstacleRoom_m; s -= kStep_m) {
      if (s < 0.0) Fail(Fmt("the obstacle stands %.1f m after the route's start", e.at_m) +
                        Fmt(" (at least %.0f m: room to go round it); move `at` on", kObstacleRoom_m));
      const int lane = path.SegmentAt(s).lane;
      if (net.edges()[net.lanes()[lane].edge].function != map::EdgeFunction::kNormal) continue;
      const bool room = e.two_ways ? net.OncomingCarLane(lane) >= 0
                        : e.choice ? net.CarLaneBeside(lane, true) >= 0 && net.CarLaneBeside(lane, false) >= 0
                                   : net.CarLaneBeside(lane, left) >= 0;
      if (!room) {
        Fail(Fmt("the lane to go round by begins %.1f m before the obstacle", e.at_m - s) + " (on '" +
             net.edges()[net.lanes()[lane].edge].id + Fmt("' there is none; at least %.0f m needed); move `at` on",
                                                          kObstacleRoom_m));
      }
    }
  }

  void Obstacle(PlannedEvent* e) const {
    const double len = ObstacleLength(spec.type);
    e->lane = RoadLaneAt(e->at_m, "the obstacle");
    RoadLaneAt(std::min(e->at_m + len, path.length_m()), "the obstacle's far end");
    const map::Lane& l = net.lanes()[e->lane];
    e->lane_s_m = path.SegmentAt(e->at_m).LaneS(e->at_m);
    if (e->lane_s_m + len > l.length_m - 1.0) {
      Fail(Fmt("the obstacle (%.1f m long) does not fit on edge '", len) + net.edges()[l.edge].id +
           Fmt("' from %.1f m (the lane ends at %.1f m); move `at` back", e->lane_s_m, l.length_m));
    }
    if (e->at_m + len + kEndMargin_m > path.length_m()) Fail("the obstacle stands past the route's end; move `at` back");
    e->two_ways = spec.type.find("TwoWays") != std::string::npos;
    if (e->two_ways) {
      e->side_lane = net.OncomingCarLane(e->lane);
      if (e->side_lane < 0) {
        Fail("no oncoming lane beside the route's lane '" + l.id + "' to go round by; use " +
             spec.type.substr(0, spec.type.size() - 7) + " on a road with a lane beside, or move `at`");
      }
    } else if (spec.side == "either") {
      // a choice point: round by the left or the right, both right
      e->side_lane = net.CarLaneBeside(e->lane, true);
      e->other_side_lane = net.CarLaneBeside(e->lane, false);
      e->choice = true;
      if (e->side_lane < 0 || e->other_side_lane < 0) {
        Fail("side: either needs a lane on both sides of the route's lane '" + l.id +
             "' (it is not a middle lane there); move `at` or give left or right");
      }
    } else {
      e->side_lane = net.CarLaneBeside(e->lane, Left());
      if (e->side_lane < 0 && spec.side.empty()) e->side_lane = net.CarLaneBeside(e->lane, false);
      if (e->side_lane < 0) {
        Fail("no lane beside the route's lane '" + l.id + "' (" + (spec.side.empty() ? "either side" : spec.side) +
             ") to go round by; use " + spec.type + "TwoWays on a two-way road, or move `at`");
      }
    }
    RoomToGoRound(*e);
    e->trigger_m = std::max(0.0, e->at_m - kObstacleLead_m);
    e->end_m = e->at_m + len + kObstacleEnd_m;  // the way round rejoins by here (clamped to the route)
  }

  void CutIn(PlannedEvent* e, bool highway) const {
    e->lane = RoadLaneAt(e->at_m, spec.type.c_str());
    e->lane_s_m = path.SegmentAt(e->at_m).LaneS(e->at_m);
    // StaticCutIn from the right by default (CARLA's parked cars), HighwayCutIn from the left
    bool left = spec.side.empty() ? highway : spec.side == "left";
    e->side_lane = net.CarLaneBeside(e->lane, left);
    if (e->side_lane < 0 && spec.side.empty()) e->side_lane = net.CarLaneBeside(e->lane, left = !left);
    if (e->side_lane < 0) {
      Fail("no lane beside the route's lane '" + net.lanes()[e->lane].id + "' " + (spec.side.empty() ? std::string("on either side") : "on the " + spec.side) +
           " for the car to cut in from; give side, or move `at` to a road with two lanes");
    }
    const double lead = highway ? kHighwayCutInLead_m : e->spec.distance_m;
    e->trigger_m = e->at_m - lead;
    e->end_m = e->at_m + kEndMargin_m;
  }

  void Crossing(PlannedEvent* e) const {
    e->lane = RoadLaneAt(e->at_m, "the crossing pedestrian");
    e->lane_s_m = path.SegmentAt(e->at_m).LaneS(e->at_m);
    const map::Lane& l = net.lanes()[e->lane];
    const auto& lanes = net.edges()[l.edge].lanes;
    const map::Lane& kerb = net.lanes()[lanes.front()];
    if (!kerb.allows_pedestrian || kerb.allows_car) {
      Fail("edge '" + net.edges()[l.edge].id + "' has no sidewalk on the right for the pedestrian to start from; "
           "move `at` to a street with sidewalks");
    }
    if (net.CarLaneBeside(e->lane, false) >= 0) {
      Fail("the route's lane '" + l.id + "' is not the kerb lane: the pedestrian would be hidden by nothing; "
           "move `at` where the route keeps to the right");
    }
    e->side_lane = lanes.front();  // the sidewalk
    e->trigger_m = e->at_m - e->spec.distance_m;
    e->end_m = e->at_m + kEndMargin_m;
  }

  void Runner(PlannedEvent* e) const {
    const bool signalled = spec.type == "OppositeVehicleRunningRedLight";
    const auto& js = path.junctions();
    for (size_t i = 0; i < js.size() && e->junction < 0; ++i) {
      if (js[i].s_m >= e->at_m && js[i].s_m <= e->at_m + kJunctionSearch_m) e->junction = static_cast<int>(i);
    }
    if (e->junction < 0) Fail(Fmt("no junction on the route from %.1f m to %.1f m; move `at` before one", e->at_m, e->at_m + kJunctionSearch_m));
    const map::JunctionEntry& j = js[e->junction];
    if (signalled && j.control != map::Control::kTrafficLight) {
      Fail("the junction '" + j.junction + "' after `at` has no traffic light; use OppositeVehicleTakingPriority");
    }
    if (!signalled && j.control != map::Control::kPriority && j.control != map::Control::kUncontrolled) {
      Fail("the route does not have the right of way at junction '" + j.junction +
           "'; OppositeVehicleTakingPriority needs a junction where the crossing car must yield");
    }
    e->foe_connection = CrossingLink(j);
    if (e->foe_connection < 0) {
      Fail("no road crosses the route straight at junction '" + j.junction + "' (" + (spec.side.empty() ? "either side" : spec.side) +
           ") for a car to come from; move `at` before a crossroads");
    }
    e->lane = net.connections()[e->foe_connection].from_lane;
    e->at_m = j.s_m;
    e->trigger_m = j.s_m - kRunnerLead_m;
    e->end_m = j.exit_s_m + kEndMargin_m;
  }

  // a straight link of another road whose way through the junction crosses ours, from the side asked
  int CrossingLink(const map::JunctionEntry& j) const {
    const map::Connection& ours = net.connections()[j.connection];
    const Vec2 in = net.lanes()[ours.from_lane].shape.back();
    double heading;
    path.PointAt(j.s_m, &heading);
    const Vec2 dir{std::cos(heading), std::sin(heading)};
    int best = -1;
    for (size_t c = 0; c < net.connections().size(); ++c) {
      const map::Connection& k = net.connections()[c];
      const map::Lane& from = net.lanes()[k.from_lane];
      if (k.dir != 's' || !from.allows_car || k.via.empty() || net.lanes()[k.via.front()].edge < 0) continue;
      if (net.edges()[from.edge].to_junction != j.junction) continue;
      if (net.edges()[from.edge].function != map::EdgeFunction::kNormal) continue;
      // from the side: its approach runs across ours
      const Vec2 a = from.shape.back() - in;
      const double side = Cross(dir, a);
      const double across = std::abs(Cross(dir, net.lanes()[k.via.front()].shape.back() - from.shape.back()));
      if (across < 1.0) continue;  // parallel to us: the oncoming or our own road
      if (!spec.side.empty() && (side > 0) != (spec.side == "left")) continue;
      if (best < 0 || c < static_cast<size_t>(best)) best = static_cast<int>(c);
      if (from.length_m >= 20.0) return static_cast<int>(c);
    }
    return best;
  }

  void Emergency(PlannedEvent* e) const {
    e->lane = RoadLaneAt(e->at_m, "the ego's place when the ambulance comes");
    e->lane_s_m = path.SegmentAt(e->at_m).LaneS(e->at_m);
    e->side_lane = net.CarLaneBeside(e->lane, true);
    if (e->side_lane < 0) e->side_lane = net.CarLaneBeside(e->lane, false);
    if (e->side_lane < 0) {
      Fail("no lane beside the route's lane '" + net.lanes()[e->lane].id +
           "' to make room on; move `at` to a road with two lanes or more");
    }
    e->trigger_m = e->at_m - kEmergencyLead_m;
    if (e->trigger_m - spec.distance_m < 0.0) {
      Fail(Fmt("the ambulance would start %.1f m behind the route's start; move `at` on or lower distance",
               spec.distance_m - e->trigger_m));
    }
    e->end_m = e->at_m + kEndMargin_m;
  }
};

void FillDefaults(ScenarioEvent* s) {
  if (s->type == "HardBreakRoute") {
    if (s->decel_mps2 < 0) s->decel_mps2 = kHardBrakeDecel_mps2;
    if (s->distance_m < 0) s->distance_m = kLeaderAhead_m;
    if (s->duration_s < 0) s->duration_s = kLeaderStand_s;
  } else if (s->type == "StaticCutIn") {
    if (s->distance_m < 0) s->distance_m = kStaticCutInDistance_m;
  } else if (s->type == "HighwayCutIn") {
    if (s->gap_m < 0) s->gap_m = kHighwayCutInGap_m;
  } else if (IsPedestrianCrossing(s->type)) {
    if (s->distance_m < 0) s->distance_m = kCrossingDistance_m;
    if (s->speed_mps < 0) s->speed_mps = kWalkSpeed_mps;
  } else if (IsRunner(s->type)) {
    if (s->duration_s < 0) s->duration_s = kRunnerForce_s;
  } else if (s->type == "YieldToEmergencyVehicle") {
    if (s->distance_m < 0) s->distance_m = kEmergencyDistance_m;
  }
}

}  // namespace

const std::vector<ScenarioType>& ScenarioTypes() { return kTypes; }

const ScenarioType* FindScenarioType(const std::string& name) {
  for (const ScenarioType& t : kTypes) {
    if (name == t.name) return &t;
  }
  return nullptr;
}

std::vector<PlannedEvent> PlanEvents(const std::vector<ScenarioEvent>& events, const map::RoadNetwork& net,
                                     const map::LanePath& path) {
  std::vector<PlannedEvent> out;
  for (const ScenarioEvent& given : events) {
    PlannedEvent e;
    e.spec = given;
    FillDefaults(&e.spec);
    const Planner p{net, path, e.spec};
    if (!FindScenarioType(e.spec.type)) p.Fail("unknown event type '" + e.spec.type + "'");
    if (e.spec.at_m < 0.0 || e.spec.at_m > path.length_m()) {
      p.Fail(Fmt("at: %.1f m is off the route (0 to %.1f m)", e.spec.at_m, path.length_m()));
    }
    e.at_m = e.spec.at_m;
    const std::string& t = e.spec.type;
    if (IsObstacle(t)) {
      p.Obstacle(&e);
    } else if (t == "HardBreakRoute") {
      e.lane = path.SegmentAt(e.at_m).lane;  // the ego may be anywhere when its leader brakes
      e.trigger_m = e.at_m;
      e.end_m = e.at_m + kEndMargin_m;
    } else if (t == "StaticCutIn" || t == "HighwayCutIn") {
      p.CutIn(&e, t == "HighwayCutIn");
    } else if (IsPedestrianCrossing(t)) {
      p.Crossing(&e);
    } else if (IsRunner(t)) {
      p.Runner(&e);
    } else {
      p.Emergency(&e);
    }
    if (e.spec.trigger_route_m >= 0.0) e.trigger_m = e.spec.trigger_route_m;
    e.trigger_time_s = e.spec.trigger_time_s;
    if (e.trigger_m < 0.0 && e.trigger_time_s < 0.0) {
      p.Fail(Fmt("its trigger would be %.1f m before the route's start; move `at` on or give trigger", -e.trigger_m));
    }
    if (e.trigger_m > path.length_m()) p.Fail(Fmt("trigger: %.1f m is past the route's end (%.1f m)", e.trigger_m, path.length_m()));
    e.end_m = std::min(e.end_m, path.length_m());
    out.push_back(std::move(e));
  }
  return out;
}

// ---------------------------------------------------------------- the director

struct EventDirector::Running {
  enum class Phase { kWaiting, kPlacing, kActing, kHolding, kDone };
  Phase phase = Phase::kWaiting;
  double t0_s = 0.0;                 // [s] when the current phase began
  std::vector<ActorHandle> actors;   // SUMO's actors of the event
  std::vector<Actor> props;          // cars the director draws at the kerb
  double start_lat_m = 0.0;          // [m] a swerve's start, left of the route
  double actor_s_m = 0.0;            // [m] a scripted actor's place along the route
  double actor_speed_mps = 0.0;      // [m/s]
  double end_lat_m = 0.0;            // [m] a crossing's far kerb, left of the route
  std::string tl;                    // a light forced for the event
  std::string failure;               // why SUMO could not place its actors ("": it could)
};

namespace {

// where the ego's front is along the route
double FrontS(const WorldModel& m, const WorldState& s) { return s.route_s_m + 0.5 * m.vehicle.length_m; }

// an actor's place along the route, and whether it is in the simulation and read this step
bool FindActor(const WorldState& s, ActorHandle h, const Actor** out) {
  for (const Actor& a : s.actors) {
    if (a.handle == h) {
      *out = &a;
      return true;
    }
  }
  return false;
}

}  // namespace

EventDirector::EventDirector(const WorldModel& model, traffic::TrafficSim& traffic)
    : model_(model), traffic_(traffic), running_(model.events.size()) {
  for (size_t i = 0; i < model.events.size(); ++i) {
    try {
      Place(i);
    } catch (const std::runtime_error& err) {
      running_[i].failure = err.what();
      running_[i].phase = Running::Phase::kDone;
    }
  }
}

void EventDirector::Place(size_t i) {
  const WorldModel& model = model_;
  traffic::TrafficSim& traffic = traffic_;
  const map::RoadNetwork& net = *model.net;
  const map::LanePath& path = model.path;
  {
    const PlannedEvent& e = model.events[i];
    Running& r = running_[i];
    const std::string& t = e.spec.type;
    if (IsObstacle(t)) {
      // the obstacle's vehicles, standing for the whole run, nearest first
      double lane_s = e.lane_s_m;
      for (const ObstaclePart& part : ObstacleParts(t)) {
        traffic::EventVehicle v;
        v.edges = {net.edges()[net.lanes()[e.lane].edge].id};
        v.lane_index = net.lanes()[e.lane].index;
        v.front_s_m = lane_s + part.length_m;
        v.kind = part.kind;
        v.role = ActorRole::kObstacle;
        v.stand_s = kMaxTimeLimit_s;
        r.actors.push_back(traffic.AddEventVehicle(v));
        lane_s += part.length_m + part.gap_after_m;
      }
    } else if (t == "HardBreakRoute") {
      // the leader: on the route ahead of the ego's start, slower than the limit
      const double s = std::min(0.5 * model.vehicle.length_m + e.spec.distance_m, path.length_m());
      const map::PathSegment& seg = path.SegmentAt(s);
      traffic::EventVehicle v;
      v.edges = RouteFrom(net, path, seg.lane);
      v.lane_index = net.lanes()[seg.lane].index;
      v.front_s_m = std::min(seg.LaneS(s) + 4.7, net.lanes()[seg.lane].length_m);
      v.speed_mps = model.start_speed_mps;
      v.speed_factor = kLeaderSpeedFactor;
      r.actors.push_back(traffic.AddEventVehicle(v));
    } else if (t == "StaticCutIn") {
      const map::Lane& side = net.lanes()[e.side_lane];
      traffic::EventVehicle v;
      v.edges = RouteFrom(net, path, e.side_lane);
      v.lane_index = side.index;
      double heading;
      v.front_s_m = std::min(side.Project(path.PointAt(e.at_m, &heading)) + 4.7, side.length_m);
      v.stand_s = kMaxTimeLimit_s;
      r.actors.push_back(traffic.AddEventVehicle(v));
    } else if (IsPedestrianCrossing(t)) {
      // the parked cars at the kerb, hiding the pedestrian from the road behind them
      const map::Lane& lane = net.lanes()[e.lane];
      const double half_lane = 0.5 * lane.width_m;
      const bool two = t == "ParkingCrossingPedestrian";
      const double lengths[2] = {two ? 4.7 : 5.5, 4.7};
      double s_front = e.at_m - 0.8;  // the pedestrian stands just past the first car's front
      for (int k = 0; k < (two ? 2 : 1); ++k) {
        Actor a;
        a.handle = traffic.ReserveHandle();
        a.kind = ActorKind::kVehicle;
        a.role = ActorRole::kObstacle;
        a.length_m = lengths[k];
        a.width_m = k == 0 && !two ? 2.05 : 1.85;
        const double centre_s = k == 0 ? s_front - 0.5 * a.length_m : e.at_m + 0.8 + 0.5 * a.length_m;
        double heading;
        const Vec2 p = Beside(path, centre_s, -(half_lane + kKerbGap_m + 0.5 * a.width_m), &heading);
        a.pose = {p.x, p.y, heading};
        a.lane = e.lane;
        r.props.push_back(a);
      }
      const map::Lane& walk = net.lanes()[e.side_lane];
      r.actors.push_back(traffic.AddEventPedestrian(net.edges()[walk.edge].id,
                                                    walk.Project(path.PointAt(e.at_m))));
    }
  }
}

EventDirector::~EventDirector() = default;

void EventDirector::AddProps(std::vector<Actor>* actors) const {
  for (const Running& r : running_) actors->insert(actors->end(), r.props.begin(), r.props.end());
}

void EventDirector::Update(const WorldState& s, std::vector<EventStatus>* status) {
  const double front_s = FrontS(model_, s), now = s.time_s;
  status->resize(running_.size());
  for (size_t i = 0; i < running_.size(); ++i) {
    const PlannedEvent& e = model_.events[i];
    Running& r = running_[i];
    EventStatus& st = (*status)[i];
    if (st.actors.size() != r.actors.size()) st.actors = r.actors;  // actors are only ever added
    if (!r.failure.empty() && st.outcome.empty()) st.outcome = "not placed: " + r.failure;
    // what stands from the start is placed once SUMO has it
    if (!st.placed && !r.actors.empty() && r.phase == Running::Phase::kWaiting &&
        std::all_of(r.actors.begin(), r.actors.end(), [&](ActorHandle h) { return traffic_.is_present(h); })) {
      st.placed = true;
    }
        if (IsObstacle(e.spec.type) && st.placed && front_s < e.at_m) ClearQueue(e, s, front_s);
    if (r.phase == Running::Phase::kWaiting) {
      const bool due = e.trigger_time_s >= 0.0 ? now >= e.trigger_time_s : front_s >= e.trigger_m;
      if (!due) continue;
      st.triggered = true;
      st.triggered_s = now;
      st.triggered_route_m = front_s;
      r.t0_s = now;
      r.phase = Running::Phase::kActing;
      try {
        Start(i, s, &st);
      } catch (const std::runtime_error& err) {
        st.outcome = std::string("not placed: ") + err.what();
        r.phase = Running::Phase::kDone;
      }
    }
    if (r.phase != Running::Phase::kDone) {
      try {
        Act(i, s, &st);
      } catch (const std::runtime_error& err) {
        st.outcome = std::string("failed: ") + err.what();
        r.phase = Running::Phase::kDone;
      }
    }
    if (st.actors.size() != r.actors.size()) st.actors = r.actors;  // Start may have added some
    Observe(e, s, &st);
    if (st.triggered && !st.done && front_s >= e.end_m) st.done = true;
    // an obstacle the ego has not got past in this long (CARLA's ScenarioTimeoutTest)
    if (st.triggered && !st.done && st.outcome.empty() && IsObstacle(e.spec.type) &&
        now - st.triggered_s > kScenarioTimeout_s) {
      st.outcome = "scenario timeout";
    }
  }
}

// SUMO's cars do not pass an obstacle by the oncoming lane (nor, in a jam, by the lane beside):
// they would queue behind it for good, and the ego, behind them, never reach it. Those standing in
// the ego's lane just before the obstacle, ahead of the ego, are taken out, as the Leaderboard's
// obstacle scenarios empty the obstacle's lane of background traffic (RemoveRoadLane).
void EventDirector::ClearQueue(const PlannedEvent& e, const WorldState& s, double front_s) {
  const map::LanePath& path = model_.path;
  const Vec2 at = path.PointAt(e.at_m);
  std::vector<ActorHandle> queued;
  for (const Actor& a : s.actors) {
    if (a.role != ActorRole::kTraffic || a.kind != ActorKind::kVehicle || std::abs(a.speed_mps) > kQueueSpeed_mps ||
        Norm(a.pose.Position() - at) > kQueueCleared_m + 5.0) {
      continue;
    }
    double lateral = 0.0;
    const double a_s = path.Project(a.pose.Position(), e.at_m, &lateral, kQueueCleared_m + 5.0, 5.0);
    if (a_s >= e.at_m - kQueueCleared_m && a_s <= e.at_m && a_s > front_s + 0.5 * a.length_m &&
        std::abs(lateral) < kQueueLateral_m) {
      queued.push_back(a.handle);
    }
  }
  if (!queued.empty()) traffic_.RemoveBackgroundVehicles(queued);
}

// what the ego did at the event: hit one of its actors; took a way round an obstacle
void EventDirector::Observe(const PlannedEvent& e, const WorldState& s, EventStatus* st) const {
  for (const vehicle::Contact& c : s.contacts) {
    if (std::find(st->actors.begin(), st->actors.end(), c.actor) != st->actors.end()) st->collided = true;
  }
  if (!IsObstacle(e.spec.type) || !st->mode.empty()) return;
  // the way round, as the ego's centre passes the obstacle's middle
  const double middle = e.at_m + 0.5 * ObstacleLength(e.spec.type);
  if (s.route_s_m >= middle && s.route_s_m < middle + kEndMargin_m) {
    st->mode = s.route_lateral_m > kPassedBeside_m ? "left" : s.route_lateral_m < -kPassedBeside_m ? "right" : "through";
  }
}

void EventDirector::Start(size_t i, const WorldState& s, EventStatus* st) {
  const map::RoadNetwork& net = *model_.net;
  const map::LanePath& path = model_.path;
  const PlannedEvent& e = model_.events[i];
  Running& r = running_[i];
  const std::string& t = e.spec.type;
  const double front_s = FrontS(model_, s);
  if (IsObstacle(t)) {
    r.phase = Running::Phase::kHolding;  // nothing moves: the ego has to get past
  } else if (t == "HardBreakRoute") {
    const Actor* leader = nullptr;
    const bool near = FindActor(s, r.actors.front(), &leader) &&
                      path.Project(leader->pose.Position(), s.route_s_m, nullptr, 5.0, kLeaderNear_m + 10.0) -
                              front_s < kLeaderNear_m;
    if (!near) {
      st->outcome = "no brake: the leader was not within 60 m ahead";
      r.phase = Running::Phase::kDone;
      return;
    }
    traffic_.BrakeEventVehicle(r.actors.front(), e.spec.decel_mps2);
    st->outcome = "the leader braked";
  } else if (t == "StaticCutIn") {
    traffic_.ReleaseEventVehicle(r.actors.front());
    r.start_lat_m = LateralOf(net, path, e.side_lane, e.at_m);
    r.actor_s_m = e.at_m + 0.5 * 4.7;
    r.actor_speed_mps = 0.0;
    st->outcome = "cut in";
  } else if (t == "HighwayCutIn") {
    const map::Lane& side = net.lanes()[e.side_lane];
    r.actor_s_m = front_s + e.spec.gap_m + 0.5 * 4.7;
    r.actor_speed_mps =
        e.spec.speed_mps >= 0 ? e.spec.speed_mps : std::abs(s.ego.speed_mps) + kHighwayCutInFaster_mps;
    traffic::EventVehicle v;
    v.edges = RouteFrom(net, path, e.side_lane);
    v.lane_index = side.index;
    v.front_s_m = std::min(side.Project(path.PointAt(r.actor_s_m + 2.35)), side.length_m);
    v.speed_mps = r.actor_speed_mps;
    r.actors.push_back(traffic_.AddEventVehicle(v));
    r.start_lat_m = LateralOf(net, path, e.side_lane, r.actor_s_m);
    r.phase = Running::Phase::kPlacing;
    st->outcome = "cut in";
  } else if (IsPedestrianCrossing(t)) {
    r.start_lat_m = LateralOf(net, path, e.side_lane, e.at_m);
    // the far kerb: across every car lane of the road, this edge's and the oncoming one's
    const map::Lane& lane = net.lanes()[e.lane];
    double far = 0.5 * lane.width_m;
    const auto& lanes = net.edges()[lane.edge].lanes;
    for (size_t k = lane.index + 1; k < lanes.size(); ++k) far += net.lanes()[lanes[k]].width_m;
    if (const int oncoming = net.OncomingCarLane(e.lane); oncoming >= 0) {
      for (int l : net.edges()[net.lanes()[oncoming].edge].lanes) {
        if (net.lanes()[l].allows_car) far += net.lanes()[l].width_m;
      }
    }
    r.end_lat_m = far + 1.0;
    r.actor_s_m = e.at_m;
    r.actor_speed_mps = e.spec.speed_mps;
    st->outcome = "stepped out";
  } else if (IsRunner(t)) {
    StartRunner(i, s, st);
  } else {
    StartEmergency(i, s, st);
  }
}

void EventDirector::StartRunner(size_t i, const WorldState& s, EventStatus* st) {
  const map::RoadNetwork& net = *model_.net;
  const PlannedEvent& e = model_.events[i];
  Running& r = running_[i];
  const map::JunctionEntry& j = model_.path.junctions()[e.junction];
  const map::Connection& link = net.connections()[e.foe_connection];
  const map::Lane& from = net.lanes()[link.from_lane];
  // sent so as to reach its line when the ego reaches its own, at the speeds they have now
  const double v_ego = std::max(std::abs(s.ego.speed_mps), 5.0);
  const double v = e.spec.speed_mps >= 0 ? e.spec.speed_mps : std::max(from.speed_mps, kRunnerMinSpeed_mps);
  const double ahead_s = (j.s_m - FrontS(model_, s)) / v_ego;
  traffic::EventVehicle car;
  car.edges = {net.edges()[from.edge].id, net.edges()[net.lanes()[link.to_lane].edge].id};
  car.lane_index = from.index;
  car.front_s_m = std::clamp(from.length_m - v * ahead_s, 5.0, from.length_m);
  car.speed_mps = v;
  car.ignore_signals = true;
  r.actors.push_back(traffic_.AddEventVehicle(car));
  r.actor_speed_mps = v;
  if (e.spec.type == "OppositeVehicleRunningRedLight") {
    // the ego's link green, every other red (the runner's too), while the runner crosses
    for (const LightState& l : s.lights) {
      if (l.id != j.tl) continue;
      std::string letters(l.state.size(), 'r');
      if (j.link_index >= 0 && j.link_index < static_cast<int>(letters.size())) letters[j.link_index] = 'G';
      traffic_.ForceSignal(j.tl, letters);
      r.tl = j.tl;
    }
  }
  r.phase = Running::Phase::kPlacing;
  st->outcome = "sent";
}

void EventDirector::StartEmergency(size_t i, const WorldState& s, EventStatus* st) {
  const map::RoadNetwork& net = *model_.net;
  const map::LanePath& path = model_.path;
  const PlannedEvent& e = model_.events[i];
  Running& r = running_[i];
  // on the road behind the ego, `distance` back or, inside a junction, from the road before it
  double start_s = std::max(0.0, FrontS(model_, s) - e.spec.distance_m);
  while (start_s > 1.0 && net.edges()[net.lanes()[path.SegmentAt(start_s).lane].edge].function !=
                              map::EdgeFunction::kNormal) {
    start_s -= 1.0;
  }
  const map::PathSegment& seg = path.SegmentAt(start_s);
  const map::Lane& lane = net.lanes()[seg.lane];
  traffic::EventVehicle car;
  car.edges = RouteFrom(net, path, seg.lane);
  car.lane_index = lane.index;
  car.front_s_m = std::min(seg.LaneS(start_s), lane.length_m);
  car.kind = "ambulance";
  car.role = ActorRole::kEmergency;
  car.speed_mps = e.spec.speed_mps >= 0 ? e.spec.speed_mps : lane.speed_mps;
  car.speed_factor = kEmergencyFaster;
  car.ignore_signals = true;
  r.actors.push_back(traffic_.AddEventVehicle(car));
  r.phase = Running::Phase::kPlacing;
  st->outcome = "coming";
}

void EventDirector::Act(size_t i, const WorldState& s, EventStatus* st) {
  const map::LanePath& path = model_.path;
  const PlannedEvent& e = model_.events[i];
  Running& r = running_[i];
  const std::string& t = e.spec.type;
  const double now = s.time_s, dt = model_.dt_s, front_s = FrontS(model_, s);
  if (r.phase == Running::Phase::kPlacing) {
    if (traffic_.is_present(r.actors.back())) {
      st->placed = true;
      r.phase = Running::Phase::kActing;
      r.t0_s = now;
    } else if (now - r.t0_s > kPlaceRetry_s) {
      st->outcome = "not placed: SUMO found no room for its vehicle";
      r.phase = Running::Phase::kDone;
      if (!r.tl.empty()) traffic_.RestoreSignal(r.tl);
    }
    return;
  }
  const double elapsed = now - r.t0_s;
  const Actor* a = nullptr;
  if (t == "HardBreakRoute") {
    if (!FindActor(s, r.actors.front(), &a)) {
      r.phase = Running::Phase::kDone;
    } else if (r.phase == Running::Phase::kActing && a->speed_mps < 0.1) {
      r.phase = Running::Phase::kHolding;
      r.t0_s = now;
    } else if (r.phase == Running::Phase::kHolding && elapsed >= e.spec.duration_s) {
      traffic_.ReleaseEventVehicle(r.actors.front());
      r.phase = Running::Phase::kDone;
    }
  } else if (t == "StaticCutIn" || t == "HighwayCutIn") {
    // the swerve: along the route at its speed, across it on a smooth step into the ego's lane
    const double T = kCutInSwerve_s;
    if (t == "StaticCutIn") r.actor_speed_mps = kStaticCutInAccel_mps2 * std::min(elapsed, T);
    r.actor_s_m += r.actor_speed_mps * dt;
    const double u = std::clamp(elapsed / T, 0.0, 1.0);
    const double lat = r.start_lat_m * (1.0 - u * u * (3.0 - 2.0 * u));
    const double lat_rate = -r.start_lat_m * 6.0 * u * (1.0 - u) / T;
    double heading;
    const Vec2 p = Beside(path, r.actor_s_m, lat, &heading);
    const double yaw = heading + std::atan2(lat_rate, std::max(r.actor_speed_mps, 1.0));
    traffic_.PlaceEventActor(r.actors.back(), {p.x, p.y, yaw}, r.actor_speed_mps);
    if (u >= 1.0) r.phase = Running::Phase::kDone;
  } else if (IsPedestrianCrossing(t)) {
    const double lat = r.start_lat_m + r.actor_speed_mps * elapsed;
    double heading;
    const Vec2 p = Beside(path, r.actor_s_m, lat, &heading);
    if (lat > r.end_lat_m) {
      traffic_.RemoveEventActor(r.actors.front());
      r.phase = Running::Phase::kDone;
    } else {
      traffic_.PlaceEventActor(r.actors.front(), {p.x, p.y, heading + 0.5 * kPi}, r.actor_speed_mps);
    }
  } else if (IsRunner(t)) {
    if (elapsed >= e.spec.duration_s || !traffic_.is_present(r.actors.back())) {
      if (!r.tl.empty()) traffic_.RestoreSignal(r.tl);
      r.phase = Running::Phase::kDone;
    }
  } else if (t == "YieldToEmergencyVehicle") {
    if (FindActor(s, r.actors.back(), &a)) {
      const double ev_s = path.Project(a->pose.Position(), s.route_s_m, nullptr, e.spec.distance_m + 20.0, 200.0);
      if (ev_s - 0.5 * a->length_m - front_s > kEmergencyPassed_m) {
        st->outcome = "made room";
        r.phase = Running::Phase::kDone;
        return;
      }
    }
    if (elapsed > kEmergencyWindow_s) {
      st->outcome = "failed to yield";  // the criteria make it CARLA's infraction
      r.phase = Running::Phase::kDone;
    }
  }
}

}  // namespace roadschool::sim
