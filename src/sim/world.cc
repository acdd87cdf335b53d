#include "roadschool/sim/world.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "ego_in_the_way.h"
#include "roadschool/core/timer.h"
#include "roadschool/map/signals.h"

namespace roadschool::sim {
namespace {

constexpr double kStoppedSpeed_mps = 0.1;   // below this the ego counts as stopped
constexpr double kCompletionSlack_m = 2.0;  // reaching this close to the end completes the route
constexpr double kMaxSnap_m = 20.0;         // a map point may lie this far from a car lane
constexpr double kMinTimeoutSpeed_mps = 1.0;  // a growing timeout counts a lane at least this fast
constexpr double kOnRouteLateral_m = 1.2;   // the ego this close to its path is on its route's lanes (SUMO)

struct Resolved {
  int edge;
  double s_m;
};

Resolved Resolve(const map::RoadNetwork& net, const Place& place, const RouteSpec& route,
                 const char* role, bool is_end) {
  Resolved r{-1, place.pos_m};
  // name the place's own line when the suite gave one
  const std::string where = place.source.empty() ? route.source + ": " + role : place.source;
  if (place.has_xy) {
    double s, d;
    const int lane = net.NearestCarLane(place.xy, &s, &d);
    if (lane < 0 || d > kMaxSnap_m) {
      throw InputError(where + " point (" + std::to_string(place.xy.x) + ", " +
                       std::to_string(place.xy.y) + ") is not within " + std::to_string(int(kMaxSnap_m)) +
                       " m of a car lane of map '" + route.map + "'");
    }
    r.edge = net.lanes()[lane].edge;
    if (r.s_m < 0.0) r.s_m = s;
  } else {
    r.edge = net.FindEdge(place.edge);
    if (r.edge < 0) {
      throw InputError(where + ": edge '" + place.edge + "' is not in map '" +
                       route.map + "' (roadschool maps lists its edges' file)");
    }
    if (!net.edges()[r.edge].allows_car || net.edges()[r.edge].function != map::EdgeFunction::kNormal) {
      throw InputError(where + ": edge '" + place.edge + "' has no lane for cars; pick a road edge");
    }
  }
  const double len = net.edges()[r.edge].length_m;
  if (r.s_m < 0.0) r.s_m = is_end ? std::max(0.5 * len, len - 5.0) : std::min(10.0, 0.3 * len);
  if (r.s_m > len) {
    throw InputError(where + ": pos " + std::to_string(r.s_m) +
                     " m is beyond the end of edge '" + net.edges()[r.edge].id + "' (" +
                     std::to_string(len) + " m)");
  }
  return r;
}

}  // namespace

double VehiclesPerLaneKm(const std::string& density) {
  if (density == "empty") return 0.0;
  if (density == "dense") return 12.0;
  return 5.0;  // regular
}

double PedestriansPerSidewalkKm(const std::string& density) {
  if (density == "none") return 0.0;
  if (density == "regular") return 5.0;
  if (density == "high") return 12.0;
  return 2.0;  // low
}

Light LinkState(const std::vector<LightState>& lights, const std::string& tl, int link_index) {
  for (const LightState& l : lights) {
    if (l.id != tl) continue;
    return link_index >= 0 && link_index < static_cast<int>(l.state.size()) ? l.state[link_index] : Light::kOff;
  }
  return Light::kOff;
}

const char* EndReasonName(EndReason r) {
  switch (r) {
    case EndReason::kRunning: return "running";
    case EndReason::kCompleted: return "route completed";
    case EndReason::kTimeout: return "timeout";
    case EndReason::kDeviated: return "deviated from the route";
    case EndReason::kBlocked: return "blocked";
    case EndReason::kEgoLost: return "ego lost by SUMO";
  }
  return "?";
}

const char* PhaseName(int phase) {
  static const char* kNames[kPhaseCount] = {"sumo", "read", "mirror", "act", "dynamics", "push", "criteria"};
  return phase >= 0 && phase < kPhaseCount ? kNames[phase] : "?";
}

double RouteSpeedLimit(const WorldModel& model, double route_s_m) {
  if (model.path.segments().empty()) return 0.0;
  const int lane = model.path.SegmentAt(route_s_m).lane;
  return lane >= 0 ? model.net->lanes()[lane].speed_mps : 0.0;
}

WorldModel BuildWorldModel(const RouteSpec& route, std::shared_ptr<const map::RoadNetwork> net) {
  WorldModel m;
  m.route = route;
  m.net = net;

  // places -> edges, then the fastest route through them in order
  std::vector<Resolved> places;
  places.push_back(Resolve(*net, route.start, route, "start", false));
  for (const Place& w : route.waypoints) places.push_back(Resolve(*net, w, route, "waypoint", false));
  places.push_back(Resolve(*net, route.end, route, "end", true));
  std::vector<int> edges = {places[0].edge};
  for (size_t i = 1; i < places.size(); ++i) {
    const Resolved& a = places[i - 1];
    const Resolved& b = places[i];
    if (a.edge == b.edge && b.s_m >= a.s_m) continue;
    if (a.edge == b.edge) {
      throw InputError(route.source + ": the end lies behind the start on edge '" +
                       net->edges()[a.edge].id + "'; give a waypoint or another end");
    }
    const std::vector<int> leg = net->FastestCarRoute(a.edge, b.edge);
    if (leg.empty()) {
      throw InputError(route.source + ": edge '" + net->edges()[b.edge].id +
                       "' cannot be reached by car from edge '" + net->edges()[a.edge].id +
                       "' in map '" + route.map + "'");
    }
    edges.insert(edges.end(), leg.begin() + 1, leg.end());
  }
  try {
    int start_lane = -1;  // the suite's start lane, as an index into the network's lanes
    if (route.start.lane >= 0) {
      const map::Edge& first = net->edges()[edges.front()];
      if (route.start.lane >= static_cast<int>(first.lanes.size()) ||
          !net->lanes()[first.lanes[route.start.lane]].allows_car) {
        throw InputError(route.start.source + ".lane: edge '" + first.id + "' has no car lane " +
                         std::to_string(route.start.lane) + " (lane 0 is the rightmost; roadschool maps lists lanes)");
      }
      start_lane = first.lanes[route.start.lane];
    }
    m.path = map::LanePath::Build(*net, edges, places.front().s_m, places.back().s_m, start_lane);
  } catch (const InputError& e) {
    throw InputError(route.source + ": " + e.what());
  }
  for (int e : edges) m.route_edges.push_back(net->edges()[e].id);
  m.events = PlanEvents(route.events, *net, m.path);

  double heading;
  const Vec2 start = m.path.PointAt(0.0, &heading);
  m.start_pose = {start.x, start.y, heading};

  m.traffic.net_file = net->path();
  m.traffic.seed = route.seed;
  m.traffic.dt_s = m.dt_s;
  m.traffic.vehicles = route.vehicles >= 0
                           ? route.vehicles
                           : static_cast<int>(std::lround(VehiclesPerLaneKm(route.traffic) *
                                                          net->CarLaneLength_m() / 1000.0));
  m.traffic.pedestrians =
      route.pedestrian_count >= 0
          ? route.pedestrian_count
          : static_cast<int>(std::lround(PedestriansPerSidewalkKm(route.pedestrians) *
                                         net->SidewalkLength_m() / 1000.0));
  m.traffic.flows = route.flows;
  if (route.signals == "default_timing") {
    for (const map::FrozenPhase& f : map::FrozenSignals(*net)) m.traffic.signal_programs.push_back(f.signal);
    if (!m.traffic.signal_programs.empty()) {
      try {
        m.traffic.signal_programs_file = map::DefaultSignalPrograms(net->path(), m.traffic.signal_programs);
      } catch (const InputError& e) {
        throw InputError(route.source + ": signals: " + e.what());
      }
    }
  }

  // the Leaderboard 1.0's route timeout, int(0.8 s/m x length + 5 s), unless the suite fixes one;
  // eval::ApplyRules puts another rule set's in
  m.time_limit_s = route.time_limit.policy == "fixed"
                       ? route.time_limit.fixed_s
                       : std::floor(route.time_limit.seconds_per_m * m.path.length_m() + route.time_limit.initial_s);
  return m;
}

double MaxTimeLimit(const WorldModel& m) {
  if (m.timeout_speed_fraction <= 0.0) return m.time_limit_s;
  double limit = m.time_limit_s;
  for (const map::PathSegment& seg : m.path.segments()) {
    const double speed = seg.lane >= 0 ? m.net->lanes()[seg.lane].speed_mps : 0.0;
    limit += (seg.lane_s1_m - seg.lane_s0_m) / (m.timeout_speed_fraction * std::max(speed, kMinTimeoutSpeed_mps));
  }
  return limit;
}

Simulation::Simulation(const WorldModel& model) : model_(model) {
  traffic_ = std::make_unique<traffic::TrafficSim>(model.traffic, *model.net);
  const map::Lane& first = model.net->lanes()[model.path.segments().front().lane];
  traffic::EgoSpec ego;
  ego.edges = model.route_edges;
  ego.lane_index = first.index;
  ego.front_s_m = std::min(model.path.segments().front().lane_s0_m + 0.5 * model.vehicle.length_m,
                           first.length_m);
  ego.speed_mps = model.start_speed_mps;
  ego.length_m = model.vehicle.length_m;
  ego.width_m = model.vehicle.width_m;
  traffic_->AddEgo(ego);
  events_ = std::make_unique<EventDirector>(model, *traffic_);
  state_.events.resize(model.events.size());
  physics_ = std::make_unique<vehicle::PhysicsWorld>(model.vehicle, model.start_pose,
                                                     model.start_speed_mps);
  state_.ego = physics_->ego();
  state_.time_limit_s = model.time_limit_s;
  PlaceOnRoute();
  state_.actors.reserve(model.traffic.vehicles + model.traffic.pedestrians + 64);
  state_.contacts.reserve(16);
}

Simulation::~Simulation() = default;

void Simulation::PlaceOnRoute() {
  static const std::string kNoHint;
  edge_hint_ = &kNoHint;
  state_.ego_z_m = 0.0;
  if (!model_.net->has_elevation()) return;  // flat: no lookup (this runs every step)
  const map::PathSegment& seg = model_.path.SegmentAt(state_.route_s_m);
  const map::Lane& lane = model_.net->lanes()[seg.lane];
  state_.ego_z_m = lane.ZAt(seg.LaneS(state_.route_s_m));
  // on a network with bridges SUMO is told the ego's route edge (it could match the road under it)
  const map::Edge& e = model_.net->edges()[lane.edge];
  if (e.function == map::EdgeFunction::kNormal) edge_hint_ = &e.id;
}

void Simulation::Step(Driver& driver) {
  if (done()) return;
  const WorldState& s = BeginStep();
  EndStep(driver.Act(model_, s));
}

const WorldState& Simulation::BeginStep() {
  if (in_step_) throw std::logic_error("Simulation::BeginStep twice without EndStep");
  if (done()) throw std::logic_error("Simulation::BeginStep after the episode ended");
  WorldState& s = state_;
  Timer timer;
  const auto lap = [&](Phase phase) {
    const double now = timer.Seconds();
    s.phase_s[phase] += now;
    timer.Reset();
  };

  // 1. sumo: the scenario events command their actors; background traffic, pedestrians and
  // lights advance one dt
  events_->Update(s, &s.events);
  traffic_->Step();
  lap(kPhaseSumo);
  traffic_->ReadActors(&s.actors);
  events_->AddProps(&s.actors);
  traffic_->ReadLights(&s.lights);
  s.time_s = static_cast<double>(s.step + 1) * model_.dt_s;
  lap(kPhaseRead);

  // 2. mirror: every actor becomes a kinematic body at its pose
  physics_->MirrorActors(s.actors);
  physics_->SetEgoElevation(s.ego_z_m);
  lap(kPhaseMirror);

  // 3-4. observe and act (the caller's, until EndStep): the driver sees the world after traffic moved
  in_step_ = true;
  act_timer_.Reset();
  return s;
}

void Simulation::EndStep(const vehicle::Controls& controls) {
  if (!in_step_) throw std::logic_error("Simulation::EndStep without BeginStep");
  in_step_ = false;
  WorldState& s = state_;
  s.phase_s[kPhaseAct] += act_timer_.Seconds();
  Timer timer;
  const auto lap = [&](Phase phase) {
    const double now = timer.Seconds();
    s.phase_s[phase] += now;
    timer.Reset();
  };
  s.controls = controls;

  // 5. dynamics: the ego integrates the controls
  physics_->Step(s.controls, model_.dt_s);
  const Vec2 before = s.ego.pose.Position();
  s.ego = physics_->ego();
  s.contacts = physics_->new_contacts();
  lap(kPhaseDynamics);

  // 6. push: SUMO learns where the ego is, so traffic reacts to it
  // (near its path: within a lane's half width of it at the last projection)
  traffic_->PushEgo(s.ego.pose, *edge_hint_, std::abs(s.route_lateral_m) < kOnRouteLateral_m);
  // and cars whose way ahead the ego's footprint lies across brake for it (ego_in_the_way.h)
  if (traffic_->ego_in_sumo()) {
    traffic_->CapSpeeds(CapsForEgoInTheWay(*model_.net, s.ego, s.ego_z_m, model_.vehicle, s.actors));
  }
  lap(kPhasePush);

  // 7. criteria: progress, collisions, and the end of the episode
  s.distance_m += Norm(s.ego.pose.Position() - before);
  // a short window around the last projection keeps s continuous where the route passes near itself
  s.route_s_m = model_.path.Project(s.ego.pose.Position(), s.route_s_m, &s.route_lateral_m, 5.0, 25.0);
  const double advanced_m = std::max(0.0, s.route_s_m - s.progress_m);
  s.progress_m = std::max(s.progress_m, s.route_s_m);
  // progress made far off the route counts towards a deviation (InRouteTest)
  if (std::abs(s.route_lateral_m) >= model_.far_from_route_m) s.far_progress_m += advanced_m;
  // a growing timeout: each new metre adds its time at a share of the lane's speed limit
  if (model_.timeout_speed_fraction > 0.0 && advanced_m > 0.0) {
    const double limit_mps = std::max(RouteSpeedLimit(model_, s.route_s_m), kMinTimeoutSpeed_mps);
    s.time_limit_s += advanced_m / (model_.timeout_speed_fraction * limit_mps);
  }
  PlaceOnRoute();
  s.collisions += static_cast<int>(s.contacts.size());
  s.stopped_s = std::abs(s.ego.speed_mps) < kStoppedSpeed_mps ? s.stopped_s + model_.dt_s : 0.0;
  ++s.step;
  if (s.progress_m >= model_.path.length_m() - kCompletionSlack_m) {
    s.end = EndReason::kCompleted;
  } else if (!traffic_->ego_in_sumo()) {
    s.end = EndReason::kEgoLost;  // SUMO removed it: traffic would no longer see it
  } else if (std::abs(s.route_lateral_m) > model_.deviation_limit_m ||
             s.far_progress_m > model_.far_from_route_fraction * model_.path.length_m()) {
    s.end = EndReason::kDeviated;
  } else if (s.stopped_s >= model_.blocked_limit_s) {
    s.end = EndReason::kBlocked;
  } else if (s.time_s >= s.time_limit_s) {
    s.end = EndReason::kTimeout;
  }
  lap(kPhaseCriteria);
}

void Simulation::Run(Driver& driver, int64_t max_steps) {
  for (int64_t i = 0; !done() && (max_steps <= 0 || i < max_steps); ++i) Step(driver);
}

uint64_t Simulation::StateHash() const {
  const WorldState& s = state_;
  Hasher h;
  h.Add(s.step);
  h.Add(s.time_s);
  h.Add(s.ego.pose.x);
  h.Add(s.ego.pose.y);
  h.Add(s.ego.pose.yaw_rad);
  h.Add(s.ego.speed_mps);
  h.Add(s.ego.lateral_mps);
  h.Add(s.ego.yaw_rate_radps);
  h.Add(s.ego.steer_rad);
  for (const Actor& a : s.actors) {
    h.Add(static_cast<int64_t>(a.handle));
    h.Add(static_cast<int64_t>(a.kind));
    h.Add(a.pose.x);
    h.Add(a.pose.y);
    h.Add(a.pose.yaw_rad);
    h.Add(a.speed_mps);
  }
  for (const LightState& l : s.lights) {
    h.Add(l.id);
    // SUMO's letters, as before the lights were decoded (the pinned hash stays)
    std::string letters(l.state.size(), 'O');
    for (size_t k = 0; k < l.state.size(); ++k) letters[k] = traffic::SignalLetter(l.state[k]);
    h.Add(letters);
    h.Add(l.next_switch_s);
  }
  h.Add(static_cast<int64_t>(s.collisions));
  h.Add(s.progress_m);
  return h.value();
}

}  // namespace roadschool::sim
