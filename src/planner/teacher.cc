#include "roadschool/planner/teacher.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "teacher_frame.h"

namespace roadschool::planner {
namespace {

using map::Control;

bool SegmentsCross(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  const Vec2 r = b - a, s = d - c;
  const double denom = Cross(r, s);
  if (std::abs(denom) < 1e-12) return false;
  const double t = Cross(c - a, s) / denom, u = Cross(c - a, r) / denom;
  return t >= 0.0 && t <= 1.0 && u >= 0.0 && u <= 1.0;
}

bool ShapesCross(const std::vector<Vec2>& p, const std::vector<Vec2>& q) {
  for (size_t i = 1; i < p.size(); ++i) {
    for (size_t k = 1; k < q.size(); ++k) {
      if (SegmentsCross(p[i - 1], p[i], q[k - 1], q[k])) return true;
    }
  }
  return false;
}

}  // namespace

const char* ReasonName(Reason r) {
  switch (r) {
    case Reason::kFreeRoad: return "free road";
    case Reason::kCurve: return "curve";
    case Reason::kLeader: return "leader";
    case Reason::kRedLight: return "red light";
    case Reason::kStopSign: return "stop sign";
    case Reason::kYield: return "yield";
    case Reason::kPedestrian: return "pedestrian";
    case Reason::kRouteEnd: return "route end";
  }
  return "?";
}

const char* PassSideName(PassSide s) {
  switch (s) {
    case PassSide::kLeft: return "left";
    case PassSide::kRight: return "right";
    case PassSide::kEither: return "either";
  }
  return "?";
}

bool ParsePassSide(std::string_view name, PassSide* out) {
  for (PassSide s : {PassSide::kLeft, PassSide::kRight, PassSide::kEither}) {
    if (name == PassSideName(s)) {
      *out = s;
      return true;
    }
  }
  return false;
}

Teacher::Teacher(const sim::WorldModel& model, TeacherConfig config) : model_(model), config_(config) {
  const map::RoadNetwork& net = *model.net;
  const auto& junctions = model.path.junctions();
  foe_lanes_.resize(junctions.size());
  stop_done_.assign(junctions.size(), 0);
  waiting_s_.assign(junctions.size(), 0.0);
  // the lanes whose links cross or merge with ours at each junction of the route
  for (size_t i = 0; i < junctions.size(); ++i) {
    const map::Connection& ours = net.connections()[junctions[i].connection];
    const int our_from_edge = net.lanes()[ours.from_lane].edge;
    std::vector<int>& foes = foe_lanes_[i];
    for (size_t e = 0; e < net.edges().size(); ++e) {
      const map::Edge& edge = net.edges()[e];
      if (edge.to_junction != junctions[i].junction || static_cast<int>(e) == our_from_edge) continue;
      if (edge.function != map::EdgeFunction::kNormal) continue;
      for (int l : edge.lanes) {
        if (!net.lanes()[l].allows_car) continue;
        for (int c : net.lanes()[l].outgoing) {
          const map::Connection& theirs = net.connections()[c];
          bool conflict = theirs.to_lane == ours.to_lane;
          for (int a : ours.via) {
            for (int b : theirs.via) conflict = conflict || ShapesCross(net.lanes()[a].shape, net.lanes()[b].shape);
          }
          if (!conflict) continue;
          foes.push_back(l);
          foes.insert(foes.end(), theirs.via.begin(), theirs.via.end());
        }
      }
    }
    std::sort(foes.begin(), foes.end());
    foes.erase(std::unique(foes.begin(), foes.end()), foes.end());
  }
  FindFoeApproaches();
  centreline_.reserve(64);
  obstacles_.reserve(8);
  scenario_speeds_.reserve(8);
}

void Teacher::FindFoeApproaches() {
  const map::RoadNetwork& net = *model_.net;
  const auto& lanes = net.lanes();
  // the car links into each lane: from which lane, and the length through the junction
  std::vector<std::vector<std::pair<int, double>>> into(lanes.size());
  for (const map::Connection& c : net.connections()) {
    if (!lanes[c.from_lane].allows_car || !lanes[c.to_lane].allows_car) continue;
    double via_m = 0.0;
    for (int v : c.via) via_m += lanes[v].length_m;
    into[c.to_lane].push_back({c.from_lane, via_m});
  }
  foe_approaches_.assign(foe_lanes_.size(), {});
  for (size_t i = 0; i < foe_lanes_.size(); ++i) {
    std::vector<std::pair<int, double>> frontier, found;
    for (int l : foe_lanes_[i]) {
      if (net.edges()[lanes[l].edge].function == map::EdgeFunction::kNormal) frontier.push_back({l, 0.0});
    }
    // breadth first up the foes' approaches, to config_.foe_approach_m before their lines
    while (!frontier.empty()) {
      const auto [lane, ahead_m] = frontier.back();
      frontier.pop_back();
      const double start_m = ahead_m + lanes[lane].length_m;  // this lane's start to the foe's line
      for (const auto& [from, via_m] : into[lane]) {
        const double end_m = start_m + via_m;
        if (end_m >= config_.foe_approach_m || std::binary_search(foe_lanes_[i].begin(), foe_lanes_[i].end(), from)) continue;
        auto seen = std::find_if(found.begin(), found.end(), [&](const auto& p) { return p.first == from; });
        if (seen != found.end() && seen->second <= end_m) continue;
        if (seen != found.end()) {
          seen->second = end_m;
        } else {
          found.push_back({from, end_m});
        }
        frontier.push_back({from, end_m});
      }
    }
    std::sort(found.begin(), found.end());
    foe_approaches_[i] = std::move(found);
  }
}

double Teacher::Idm(double v, double v0, double gap, double lead_speed, double s0) const {
  const double a = config_.accel_max_mps2, b = config_.decel_comfort_mps2;
  const double s_star = s0 + std::max(0.0, v * config_.time_headway_s + v * (v - lead_speed) / (2.0 * std::sqrt(a * b)));
  const double free = 1.0 - std::pow(std::max(v, 0.0) / std::max(v0, 0.1), 4);
  const double g = std::max(gap, 0.1);
  return a * (free - (s_star / g) * (s_star / g));
}

// a leader of role kScenario (a car that has cut in close ahead) that is not braking: the IDM's
// answer to the small gap is an emergency stop, which no driver makes, and which spun the car out
// of its merge on the highway. Treiber and Kesting's ACC model ("Traffic Flow Dynamics", 11.3.7)
// blends the IDM with the constant-acceleration heuristic (CAH: what keeps us off a leader that
// keeps its acceleration, here never taken as more than none) with coolness c; its tanh term,
// here of amplitude cut_in_decel_mps2, is the gentle braking that opens the gap again.
double Teacher::CutIn(double v, double v0, double gap, double lead_speed, double lead_accel, double s0) const {
  const double a_idm = Idm(v, v0, gap, lead_speed, s0);
  const double a_l = std::min(lead_accel, 0.0), s = std::max(gap, 0.1);
  const double a_cah = lead_speed * (v - lead_speed) <= -2.0 * s * a_l
                           ? v * v * a_l / std::max(lead_speed * lead_speed - 2.0 * s * a_l, 1e-6)
                           : a_l - (v > lead_speed ? (v - lead_speed) * (v - lead_speed) / (2.0 * s) : 0.0);
  if (a_idm >= a_cah) return a_idm;
  const double c = config_.cut_in_coolness, b = config_.cut_in_decel_mps2;
  return (1.0 - c) * std::max(a_idm, -config_.decel_max_mps2) + c * (a_cah + b * std::tanh((a_idm - a_cah) / b));
}

double Teacher::SpeedLimitAhead(double ego_s, double v, Reason* reason) const {
  // the accel that meets every lower speed ahead (limits of lanes, curvature) in time
  const map::LanePath& path = model_.path;
  const auto& lanes = model_.net->lanes();
  const double horizon = v * v / (2.0 * config_.decel_comfort_mps2) + config_.limit_horizon_margin_m;
  double accel = kInf;
  *reason = Reason::kFreeRoad;
  const double v_here = config_.speed_fraction * lanes[path.SegmentAt(ego_s).lane].speed_mps;
  accel = std::min(accel, longitudinal_.TowardSpeed(v_here, v, config_.accel_max_mps2, config_.decel_comfort_mps2));
  for (double d = config_.limit_step_m; d <= horizon; d += config_.limit_step_m) {
    const double s = ego_s + d;
    if (s > path.length_m()) break;
    double v_lim = config_.speed_fraction * lanes[path.SegmentAt(s).lane].speed_mps;
    // curvature of the lane itself (a lane change's blend is no curve), from three points a chord apart
    const map::PathSegment& seg = path.SegmentAt(s);
    const map::Lane& lane = lanes[seg.lane];
    const double ls = seg.LaneS(s), chord = config_.curvature_chord_m;
    const Vec2 p0 = lane.PointAt(ls - chord), p1 = lane.PointAt(ls), p2 = lane.PointAt(ls + chord);
    const double area2 = std::abs(Cross(p1 - p0, p2 - p0));
    const double abc = Norm(p1 - p0) * Norm(p2 - p1) * Norm(p2 - p0);
    const double curvature = abc > 1e-6 ? 2.0 * area2 / abc : 0.0;
    bool curve = false;
    if (curvature > config_.curve_min_curvature_per_m) {
      const double v_curve = std::sqrt(config_.lat_accel_max_mps2 / curvature);
      if (v_curve < v_lim) v_lim = v_curve, curve = true;
    }
    if (v_lim >= v) continue;
    const double a = (v_lim * v_lim - v * v) / (2.0 * d);
    if (a < accel) {
      accel = a;
      *reason = curve ? Reason::kCurve : Reason::kFreeRoad;
    }
  }
  return accel;
}

bool Teacher::GapOnLane(int lane, const sim::WorldState& s, bool cooperative) const {
  const double v = s.ego.speed_mps, len = model_.vehicle.length_m;
  for (const Actor& a : s.actors) {
    if (a.lane != lane || a.kind != ActorKind::kVehicle) continue;
    const Vec2 b = s.ego.pose.ToBody(a.pose.Position());
    // an obstacle standing wholly behind us (one just gone round) is no car to cut in front of
    if (a.role == ActorRole::kObstacle && a.speed_mps < config_.moving_mps && b.x + 0.5 * a.length_m < -0.5 * len) {
      continue;
    }
    const double half = 0.5 * (len + a.length_m);
    if (std::abs(b.x) < half + config_.gap_beside_m) return false;  // beside us
    if (b.x < 0.0) {
      const double gap = -b.x - half, closing = a.speed_mps - v;
      if (cooperative) {
        if (gap < std::max(config_.gap_behind_min_m,
                           a.speed_mps * a.speed_mps / (2.0 * config_.merge_follower_decel_mps2))) {
          return false;
        }
      } else if (gap < std::max(config_.gap_behind_min_m, config_.gap_behind_s * a.speed_mps) ||
                 (closing > 0.0 && gap / closing < config_.gap_closing_s)) {
        return false;
      }
    } else {
      const double gap = b.x - half;
      if (gap < std::max(config_.gap_ahead_min_m, config_.gap_ahead_s * v)) return false;
    }
  }
  return true;
}

bool Teacher::FoesComing(size_t i, const sim::WorldState& s) const {
  const auto& foes = foe_lanes_[i];
  if (foes.empty()) return false;
  // the time we need to clear the junction from here, at full acceleration, plus a margin
  const map::JunctionEntry& j = model_.path.junctions()[i];
  const double v = std::max(0.0, s.ego.speed_mps), a_max = config_.accel_max_mps2;
  const double clear_m = j.exit_s_m - (s.route_s_m + 0.5 * model_.vehicle.length_m) + model_.vehicle.length_m;
  const double clear_s = (-v + std::sqrt(v * v + 2.0 * a_max * std::max(clear_m, 0.0))) / a_max;
  const double horizon_s = std::max(config_.yield_horizon_s, clear_s + config_.yield_clear_margin_s);
  const auto& lanes = model_.net->lanes();
  const auto& approaches = foe_approaches_[i];
  for (const Actor& a : s.actors) {
    if (a.kind != ActorKind::kVehicle || a.lane < 0) continue;
    if (!std::binary_search(foes.begin(), foes.end(), a.lane)) {
      // a foe further up its approach, timed to its line
      const auto it = std::lower_bound(approaches.begin(), approaches.end(), std::make_pair(a.lane, -1.0));
      if (it == approaches.end() || it->first != a.lane || a.speed_mps <= config_.foe_timed_mps) continue;
      const map::Lane& up = lanes[a.lane];
      const double to_line = it->second + up.length_m - up.Project(a.pose.Position()) - 0.5 * a.length_m;
      if (to_line / a.speed_mps < horizon_s) return true;
      continue;
    }
    const map::Lane& lane = lanes[a.lane];
    if (model_.net->edges()[lane.edge].function == map::EdgeFunction::kInternal) {
      if (a.speed_mps > config_.moving_mps) return true;  // crossing our link now
      continue;
    }
    const double to_line = lane.length_m - lane.Project(a.pose.Position()) - 0.5 * a.length_m;
    if (a.speed_mps > config_.foe_timed_mps && to_line / a.speed_mps < horizon_s) return true;
    // one pulling away from its own stop line is on its way in
    if (a.speed_mps > config_.moving_mps && to_line < config_.foe_pulling_away_m) return true;
  }
  return false;
}

// ---------------------------------------------------------------- one plan

TeacherOutput Teacher::Plan(const sim::WorldState& s) {
  Frame f = Begin(s);
  PlanDetour(f);                                        // round obstacles, out of an emergency vehicle's way
  ConsiderLimits(f);                                    // speed limits, curves, the route's end
  MarkKerbWaits(f);                                     // crossings whose pedestrians wait at the kerb
  for (const Actor& a : s.actors) ConsiderActor(f, a);  // in our corridor, or forecast to enter it
  ConsiderJunctions(f);                                 // lights, stop signs, yielding
  ConsiderCrossings(f);                                 // pedestrians on the crossings ahead
  UpdateDeadlock(f);                                    // creep out of one
  HoldLaneChange(f);                                    // keep to our lane until the next has a gap

  TeacherOutput out;
  out.reason = f.best.reason;
  out.target_accel_mps2 = std::clamp(f.best.accel, -config_.decel_max_mps2, config_.accel_max_mps2);
  Steer(f, &out);
  PlanTrajectory(f, &out);
  // scenario actors' speeds, for their accelerations next step
  scenario_speeds_.clear();
  for (const Actor& a : s.actors) {
    if (a.role == ActorRole::kScenario) scenario_speeds_.push_back({a.handle, a.speed_mps});
  }
  return out;
}

// [m/s^2] a scenario actor's acceleration since the last step (0 when first seen)
double Teacher::ScenarioAccel(const Actor& a) const {
  for (const auto& [handle, speed] : scenario_speeds_) {
    if (handle == a.handle) return (a.speed_mps - speed) / model_.dt_s;
  }
  return 0.0;
}

Teacher::Frame Teacher::Begin(const sim::WorldState& s) const {
  const map::LanePath& path = model_.path;
  Frame f(s);
  f.v = std::max(0.0, s.ego.speed_mps);
  f.ego_s = s.route_s_m;
  f.front_s = f.ego_s + 0.5 * model_.vehicle.length_m;
  f.v0 = std::max(config_.min_desired_speed_mps,
                  config_.speed_fraction * model_.net->lanes()[path.SegmentAt(f.ego_s).lane].speed_mps);
  // what lies ahead and matters: at least the comfortable stopping distance
  f.horizon =
      std::max(config_.horizon_m, f.v * f.v / (2.0 * config_.decel_comfort_mps2) + config_.horizon_margin_m);
  // deadlock: stopped this long behind something that does not move either
  f.creeping = creep_s_ > 0.0;
  f.ego = s.ego.pose.Position();
  double end_heading;
  f.end = path.PointAt(path.length_m(), &end_heading);
  f.end_dir = Vec2{std::cos(end_heading), std::sin(end_heading)};
  return f;
}

// moves a stop out of a keep-clear zone [start, end] of the path: a stop whose rest position
// (the line less the stop gap) falls inside one the bumper has not reached, by back_m, moves to
// back_m before it (the keep-clear rule: crossings and junction boxes are not stood on)
double Teacher::BeforeZone(double line_s, double front_s, double start, double end, double back_m) const {
  const double rest = line_s - config_.stop_gap_m;
  if (rest > start && rest < end && front_s < start - back_m) line_s = start - back_m + config_.stop_gap_m;
  return line_s;
}

void Teacher::CrossingZone(const map::CrossingOnPath& e, double* start, double* end) const {
  const double half_w = 0.5 * model_.net->lanes()[e.crossing_lane].width_m;
  *start = e.s_m - half_w - config_.crossing_zone_margin_m;
  *end = e.s_m + half_w + config_.crossing_zone_margin_m;
}

double Teacher::KeepClear(const Frame& f, double line_s) const {
  const map::LanePath& path = model_.path;
  for (int pass = 0; pass < 2; ++pass) {
    for (const map::CrossingOnPath& e : path.crossings()) {
      double start, end;
      CrossingZone(e, &start, &end);
      line_s = BeforeZone(line_s, f.front_s, start, end, config_.keep_clear_back_m);
    }
    // junctions too: do not block the box (the whole car must fit past its exit)
    for (const map::JunctionEntry& j : path.junctions()) {
      if (j.exit_s_m - j.s_m > config_.junction_box_min_m) {
        line_s = BeforeZone(line_s, f.front_s, j.s_m, j.exit_s_m + model_.vehicle.length_m,
                            config_.keep_clear_back_m);
      }
    }
  }
  return line_s;
}

void Teacher::StopAt(Frame& f, double line_s, Reason reason) const {
  f.Consider(Idm(f.v, f.v0, KeepClear(f, line_s) - f.front_s, 0.0, config_.stop_gap_m), reason);
}

// where a point lies along our path, and how far across; past the route's end, along its
// straight continuation (a car standing just beyond the end is still ahead of us, not beside)
double Teacher::Project(const Frame& f, Vec2 p, double* lat) const {
  const map::LanePath& path = model_.path;
  double dist;
  const double sp =
      path.ProjectWindow(p, f.ego_s - config_.project_behind_m, f.ego_s + config_.horizon_m, lat, &dist);
  const double beyond = Dot(p - f.end, f.end_dir);
  if (sp < path.length_m() - 1e-6 || beyond <= 0.0) return sp;
  *lat = Cross(f.end_dir, p - f.end);
  return path.length_m() + beyond;
}

// on a bridge above our path where it would meet us, or on the road under our bridge: it never does
bool Teacher::OtherLevel(const Actor& a, double path_s) const {
  return model_.net->has_elevation() &&
         std::abs(a.z_m - model_.path.ZAt(*model_.net, path_s)) > kLevelSeparation_m;
}

// a pedestrian on a sidewalk or walking area (not on a crossing, not on the road)
bool Teacher::Kerbside(const Actor& a) const {
  const auto& lanes = model_.net->lanes();
  return a.kind == ActorKind::kPedestrian && a.lane >= 0 && !lanes[a.lane].allows_car &&
         model_.net->edges()[lanes[a.lane].edge].function != map::EdgeFunction::kCrossing;
}

// one whose forecast meets our path at a crossing whose pedestrians wait: it stops at the kerb
bool Teacher::StopsAtKerb(const Actor& a, double path_s) const {
  if (!Kerbside(a)) return false;
  const map::LanePath& path = model_.path;
  const auto& lanes = model_.net->lanes();
  for (size_t k = 0; k < path.crossings().size(); ++k) {
    const map::CrossingOnPath& c = path.crossings()[k];
    if (kerb_waits_[k] &&
        std::abs(path_s - c.s_m) < 0.5 * lanes[c.crossing_lane].width_m + config_.kerb_stop_m) {
      return true;
    }
  }
  return false;
}

void Teacher::ConsiderLimits(Frame& f) const {
  // speed limits and curves
  Reason limit_reason = Reason::kFreeRoad;
  const double limit_accel = SpeedLimitAhead(f.ego_s, f.v, &limit_reason);
  f.Consider(limit_accel, limit_reason);
  // the route's end: stop just past it, so the route completes
  const map::LanePath& path = model_.path;
  if (path.length_m() - f.ego_s < f.horizon) {
    StopAt(f, path.length_m() + 0.5 * model_.vehicle.length_m + config_.route_end_overrun_m,
           Reason::kRouteEnd);
  }
}

void Teacher::MarkKerbWaits(const Frame& f) {
  // a signalled crossing at red for its pedestrians: those at the kerb wait for their green
  // (SUMO's pedestrians keep to their lights), so only someone already on it counts, unless the
  // light may turn before we are over it (pulling away at pull_away_mps2, kerb_spare_s to spare)
  const map::LanePath& path = model_.path;
  const auto& lanes = model_.net->lanes();
  const vehicle::VehicleParams& car = model_.vehicle;
  const sim::WorldState& s = f.s;
  const double v = f.v, ego_s = f.ego_s, front_s = f.front_s;
  kerb_waits_.assign(path.crossings().size(), 0);
  for (size_t k = 0; k < path.crossings().size(); ++k) {
    const map::CrossingOnPath& c = path.crossings()[k];
    if (c.tl.empty() || c.s_m < ego_s - car.length_m || c.s_m > front_s + config_.kerb_horizon_m) continue;
    if (!MustStop(sim::LinkState(s.lights, c.tl, c.link_index))) continue;
    for (const LightState& l : s.lights) {
      if (l.id != c.tl) continue;
      const double over_m =
          std::max(0.0, c.s_m + 0.5 * lanes[c.crossing_lane].width_m + car.length_m - front_s);
      const double over_s =
          (std::sqrt(v * v + 2.0 * config_.pull_away_mps2 * over_m) - v) / config_.pull_away_mps2;
      kerb_waits_[k] = l.next_switch_s - s.time_s > over_s + config_.kerb_spare_s;
    }
  }
}

void Teacher::ConsiderActor(Frame& f, const Actor& a) const {
  const map::LanePath& path = model_.path;
  const auto& lanes = model_.net->lanes();
  const vehicle::VehicleParams& car = model_.vehicle;
  const sim::WorldState& s = f.s;
  const double v = f.v, ego_s = f.ego_s, front_s = f.front_s;
  const Vec2 d = a.pose.Position() - f.ego;
  if (Dot(d, d) > config_.horizon_m * config_.horizon_m) return;
  if (s.ego.pose.ToBody(a.pose.Position()).x < -config_.behind_m) return;  // behind us
  double lat;
  const double sa = Project(f, a.pose.Position(), &lat);
  if (OtherLevel(a, sa)) return;
  // obstacle parts PlanDetour waits behind or goes round; the corridor follows a detour's line
  if (f.obstacles_planned && a.role == ActorRole::kObstacle && sa >= f.obstacles_back_s && sa <= f.obstacles_front_s) {
    return;
  }
  if (detour_.active) lat -= detour_.OffsetAt(sa);
  double path_heading;
  path.PointAt(sa, &path_heading);
  // the actor's footprint across and along the path, as it is turned
  const double rel = WrapAngle(a.pose.yaw_rad - path_heading);
  const double across = 0.5 * (a.length_m * std::abs(std::sin(rel)) + a.width_m * std::abs(std::cos(rel)));
  const double lengthwise =
      0.5 * (a.length_m * std::abs(std::cos(rel)) + a.width_m * std::abs(std::sin(rel)));
  // in creep mode (a deadlock) only what truly overlaps our swept footprint holds us
  // a pedestrian on the sidewalk is off the road: standing at the kerb by our lane it is passed,
  // not stopped for (were it to step off, the forecast sees it)
  const double margin = a.kind == ActorKind::kPedestrian
                            ? (Kerbside(a) ? config_.kerbside_margin_m : config_.pedestrian_margin_m)
                            : (f.creeping ? config_.creep_margin_m : config_.vehicle_margin_m);
  const double half = 0.5 * car.width_m + across + margin;
  const Reason why = a.kind == ActorKind::kPedestrian ? Reason::kPedestrian : Reason::kLeader;
  const bool standing_vehicle = a.kind == ActorKind::kVehicle && a.speed_mps < config_.standing_mps;
  const double sweep_look =
      std::min(config_.horizon_m, config_.sweep_relax_m + v * v / (2.0 * config_.decel_comfort_mps2) + 0.5 * car.length_m);
  // creeping, a standing vehicle that our footprint, swept along the driven line, clears is passed
  if (sa > ego_s && std::abs(lat) < half && f.creeping && standing_vehicle && SweptHit(f, a, margin, sweep_look) < 0.0) {
    return;
  }
  if (sa > ego_s && std::abs(lat) < half) {
    const double along = a.speed_mps * std::cos(rel);
    const double gap = sa - ego_s - 0.5 * car.length_m - lengthwise;
    // a pedestrian walking across leaves the corridor before we get there: let it; a scenario
    // vehicle driving across (a red-light runner: it will not stop) too
    const double across_speed = a.speed_mps * std::sin(rel);
    const bool crosses = a.kind == ActorKind::kPedestrian
                             ? std::abs(across_speed) > config_.walk_across_mps
                             : a.role == ActorRole::kScenario && std::abs(across_speed) > config_.drive_across_mps;
    if (crosses && gap > config_.walk_across_gap_m) {
      const double to_leave_s = (half + (across_speed > 0 ? -lat : lat)) / std::abs(across_speed);
      if (gap / std::max(v, config_.plan_speed_min_mps) > to_leave_s + config_.walk_across_spare_s) return;
    }
    const double s0 = a.kind == ActorKind::kPedestrian ? config_.pedestrian_gap_m : config_.gap_min_m;
    if (along < config_.standing_mps) {
      StopAt(f, front_s + gap - s0 + config_.stop_gap_m, why);  // standing: a stop line before it
    } else if (const double lead_accel = ScenarioAccel(a); a.role == ActorRole::kScenario &&
                                                            lead_accel > -config_.cut_in_braking_mps2) {
      f.Consider(CutIn(v, f.v0, gap, along, lead_accel, s0), why);  // cut in ahead of us, not braking
    } else {
      f.Consider(Idm(v, f.v0, gap, along, s0), why);
    }
    return;
  }
  // a vehicle standing just outside the corridor can still meet our body where it swings out (a
  // sharp turn's outer front corner, our heading not yet the path's): our footprint swept along
  // the driven line against its footprint
  if (standing_vehicle && sa > ego_s - car.length_m && std::abs(lat) < half + config_.sweep_beside_m) {
    const double hit = SweptHit(f, a, margin, sweep_look);
    if (hit >= 0.0) StopAt(f, front_s + hit - config_.sweep_stop_m + config_.stop_gap_m, why);
  }
  // a scenario actor standing just beside our way (a car about to pull out, someone about to
  // step out: privileged knowledge) is passed at wary_mps, slow enough to stop if it does
  if (a.role == ActorRole::kScenario && a.speed_mps < config_.moving_mps && sa > front_s &&
      std::abs(lat) < half + config_.wary_lat_m) {
    const double to_it = sa - lengthwise - front_s - config_.wary_m;
    if (v > config_.wary_mps) {
      f.Consider(to_it > 0.0 ? (config_.wary_mps * config_.wary_mps - v * v) / (2.0 * to_it)
                             : longitudinal_.TowardSpeed(config_.wary_mps, v),
                 why);
    }
  }
  // crossing movers: where they will be in the next forecast_s, at constant velocity
  if (a.speed_mps < config_.moving_mps) return;
  double heading;
  path.PointAt(std::max(sa, ego_s), &heading);
  const double crossing_angle = std::abs(WrapAngle(a.pose.yaw_rad - heading));
  const map::Lane* own = a.lane >= 0 && a.kind == ActorKind::kVehicle ? &lanes[a.lane] : nullptr;
  // without a lane to follow, a vehicle's straight-line forecast is trusted only when it crosses us
  const double min_angle = config_.forecast_min_angle_rad;
  if (!own && a.kind == ActorKind::kVehicle &&
      (crossing_angle < min_angle || crossing_angle > kPi - min_angle))
    return;
  const double own_s = own ? own->Project(a.pose.Position()) : 0.0;
  // (a scenario actor that will not yield, as a red-light runner, further: privileged knowledge)
  const double forecast_s = a.role == ActorRole::kScenario ? config_.scenario_forecast_s : config_.forecast_s;
  for (double t = config_.forecast_step_s; t <= forecast_s; t += config_.forecast_step_s) {
    Vec2 p = a.pose.Position() + (a.speed_mps * t) * a.pose.Heading();
    if (own) {
      const double ahead_s = own_s + a.speed_mps * t;
      double end_heading;
      p = own->PointAt(ahead_s, &end_heading);
      const double beyond = ahead_s - own->shape_s.back();
      if (beyond > 0.0) p = p + beyond * Vec2{std::cos(end_heading), std::sin(end_heading)};
    }
    double lat_t;
    const double st = Project(f, p, &lat_t);
    if (OtherLevel(a, st)) continue;
    if (detour_.active) lat_t -= detour_.OffsetAt(st);
    if (st > ego_s && std::abs(lat_t) < half) {
      if (StopsAtKerb(a, st)) break;
      // we would meet it if we reach st around then: keep a stop before its path
      if (st - front_s < v * t + config_.forecast_reach_lengths * car.length_m) {
        StopAt(f, st - 0.5 * a.length_m - config_.forecast_stop_gap_m + config_.stop_gap_m, why);
      }
      break;
    }
  }
}

// [m] how far our centre goes along the route before our footprint, swept along the driven line,
// touches `a`'s (grown by margin_m a side); -1 if not within look_m. Our lateral offset from the
// line and our heading error now fade out linearly over sweep_relax_m (pure pursuit's settling).
double Teacher::SweptHit(const Frame& f, const Actor& a, double margin_m, double look_m) const {
  const vehicle::VehicleParams& car = model_.vehicle;
  std::array<Vec2, 4> other = RectCorners(a.pose, a.length_m + 2.0 * margin_m, a.width_m + 2.0 * margin_m);
  // within the margin of it already (beside it): only touching it ahead holds us
  if (RectsOverlap(RectCorners(f.s.ego.pose, car.length_m, car.width_m), other)) {
    other = RectCorners(a.pose, a.length_m, a.width_m);
  }
  double heading0;
  model_.path.PointAt(f.ego_s, &heading0);
  const Vec2 line0 = DrivenPoint(f.ego_s);
  const double lat0 = Cross(Vec2{std::cos(heading0), std::sin(heading0)}, f.ego - line0);
  const double yaw0 = WrapAngle(f.s.ego.pose.yaw_rad - heading0);
  constexpr double kStep_m = 0.5;
  for (double g = 0.0; g <= look_m; g += kStep_m) {
    const double s = std::min(f.ego_s + g, model_.path.length_m());
    double heading;
    model_.path.PointAt(s, &heading);
    const double fade = std::max(0.0, 1.0 - g / config_.sweep_relax_m);
    const Vec2 p = DrivenPoint(s) + (lat0 * fade) * Vec2{-std::sin(heading), std::cos(heading)};
    const Pose2 pose{p.x, p.y, heading + yaw0 * fade};
    if (RectsOverlap(RectCorners(pose, car.length_m, car.width_m), other)) return g > 0.0 ? g : -1.0;
  }
  return -1.0;
}

void Teacher::ConsiderJunctions(Frame& f) {
  const map::LanePath& path = model_.path;
  const sim::WorldState& s = f.s;
  const double v = f.v, front_s = f.front_s, horizon = f.horizon, dt = model_.dt_s;
  const auto stop_at = [&](double line_s, Reason reason) { StopAt(f, line_s, reason); };
  const auto& junctions = path.junctions();
  for (size_t i = 0; i < junctions.size(); ++i) {
    const map::JunctionEntry& j = junctions[i];
    const double to_line = j.s_m - front_s;
    if (to_line < -config_.junction_passed_m || to_line > horizon) {
      if (to_line < -config_.junction_passed_m) waiting_s_[i] = 0.0;
      continue;
    }
    bool must_yield = j.control == Control::kYield;
    if (j.control == Control::kTrafficLight) {
      const Light light = sim::LinkState(s.lights, j.tl, j.link_index);
      if (MustStop(light)) {
        stop_at(j.s_m, Reason::kRedLight);
        continue;
      }
      if (IsAmber(light)) {
        // amber: stop when it can be done comfortably
        const double amber_decel = config_.decel_comfort_mps2 + config_.amber_extra_decel_mps2;
        if (v * v / (2.0 * amber_decel) < to_line) stop_at(j.s_m, Reason::kRedLight);
        continue;
      }
      // the right-turn arrow: a stop, then yield, as at a stop sign
      if (light == Light::kGreenStop && !stop_done_[i]) {
        stop_at(j.s_m, Reason::kStopSign);
        if (to_line < config_.stop_sign_reach_m && v < config_.stopped_mps) stop_done_[i] = 1;
        continue;
      }
      must_yield = MustYield(light);  // permissive green, blinking amber: yield to priority traffic
    }
    if (j.control == Control::kStop || j.control == Control::kAllWayStop) {
      if (!stop_done_[i]) {
        stop_at(j.s_m, Reason::kStopSign);
        if (to_line < config_.stop_sign_reach_m && v < config_.stopped_mps) stop_done_[i] = 1;
        continue;
      }
      must_yield = true;
    }
    if (must_yield && FoesComing(i, s)) {
      waiting_s_[i] += v < config_.standstill_mps ? dt : 0.0;
      if (waiting_s_[i] < config_.deadlock_s) stop_at(j.s_m, Reason::kYield);
    }
  }
}

void Teacher::ConsiderCrossings(Frame& f) const {
  const map::LanePath& path = model_.path;
  for (const map::CrossingOnPath& c : path.crossings()) {
    const double to_crossing = c.s_m - f.front_s;
    if (to_crossing < -config_.crossing_behind_m || to_crossing > config_.crossing_ahead_m) continue;
    const Vec2 meet = path.PointAt(c.s_m);
    const bool kerb_waits = kerb_waits_[&c - path.crossings().data()];
    for (const Actor& a : f.s.actors) {
      if (a.kind != ActorKind::kPedestrian) continue;
      if (Norm(a.pose.Position() - meet) > config_.crossing_watch_m) continue;  // far along the crossing
      ConsiderPedestrian(f, c, meet, kerb_waits, a);
    }
  }
}

void Teacher::ConsiderPedestrian(Frame& f, const map::CrossingOnPath& c, Vec2 meet, bool kerb_waits,
                                 const Actor& a) const {
  const map::LanePath& path = model_.path;
  const map::Lane& crossing = model_.net->lanes()[c.crossing_lane];
  const vehicle::VehicleParams& car = model_.vehicle;
  const double v = f.v, front_s = f.front_s;
  double d;
  const double along = crossing.Project(a.pose.Position(), &d);
  // on it: not one standing at the kerb past either end (waiting for its own green, it would
  // hold us through every cycle of the light); one who steps off the kerb is `stepping_on`
  const double end_margin = config_.crossing_end_margin_m;
  const bool on_crossing = a.lane == c.crossing_lane || (d < 0.5 * crossing.width_m && along > end_margin &&
                                                         along < crossing.shape_s.back() - end_margin);
  // before entering the junction whose exit the crossing guards, look wider: do not enter
  // to stop inside it for someone about to step on
  bool before_junction = false;
  for (const map::JunctionEntry& j : path.junctions()) {
    before_junction |=
        front_s < j.s_m && c.s_m >= j.s_m && c.s_m <= j.exit_s_m + config_.crossing_after_junction_m;
  }
  // (when pulling away, e.g. from a stop line; at speed, a late stop would leave us on the crossing)
  const bool stepping_on =
      d < 0.5 * crossing.width_m + config_.stepping_on_m && a.speed_mps > config_.moving_mps;
  // ... and only for someone walking towards the crossing
  bool approaching = false;
  if (before_junction && v < config_.pulling_away_mps && d < 0.5 * crossing.width_m + config_.approach_m &&
      d > 1e-3) {
    const Vec2 q = crossing.PointAt(crossing.Project(a.pose.Position()));
    approaching =
        Dot(a.speed_mps * a.pose.Heading(), (1.0 / d) * (q - a.pose.Position())) > config_.approach_mps;
  }
  // one still far along the crossing is let be if we are over it well before it reaches us
  const double to_us_s = std::max(0.0, Norm(a.pose.Position() - meet) - config_.pedestrian_reach_m) /
                         std::max(a.speed_mps, config_.moving_mps);
  const double clear_s =
      (c.s_m + 0.5 * crossing.width_m + car.length_m - front_s) / std::max(v, config_.plan_speed_min_mps);
  if (v > config_.pulling_away_mps && clear_s + config_.clear_spare_s < to_us_s) return;
  if (!on_crossing && (kerb_waits || (!stepping_on && !approaching))) return;
  // stop with the bumper before the crossing's near edge, wider where it is oblique
  double heading, crossing_heading;
  path.PointAt(c.s_m, &heading);
  crossing.PointAt(crossing.Project(meet), &crossing_heading);
  const double sine =
      std::max(config_.oblique_min_sine, std::abs(std::sin(WrapAngle(crossing_heading - heading))));
  double line = c.s_m - 0.5 * crossing.width_m / sine - config_.crossing_stop_m;
  // a crossing we are already on is cleared, not blocked
  if (front_s > line + config_.stop_gap_m - config_.crossing_cleared_m) return;
  // never come to rest on an earlier crossing: stop before it instead
  for (const map::CrossingOnPath& e : path.crossings()) {
    if (e.s_m >= c.s_m) continue;
    double start, end;
    CrossingZone(e, &start, &end);
    line = BeforeZone(line, front_s, start, end, config_.earlier_crossing_back_m);
  }
  StopAt(f, line, Reason::kPedestrian);
}

void Teacher::UpdateDeadlock(Frame& f) {
  const double v = f.v, dt = model_.dt_s;
  if (f.creeping)
    f.Consider(longitudinal_.TowardSpeed(config_.creep_speed_mps, v), f.best.reason);  // slowly through
  standstill_s_ = v < config_.standstill_mps && f.best.reason == Reason::kLeader ? standstill_s_ + dt : 0.0;
  if (creep_s_ > 0.0) {
    creep_s_ = std::max(0.0, creep_s_ - dt);
  } else if (standstill_s_ > config_.deadlock_s) {
    creep_s_ = config_.creep_s;
    standstill_s_ = 0.0;
  }
}

void Teacher::HoldLaneChange(Frame& f) {
  const map::LanePath& path = model_.path;
  const auto& lanes = model_.net->lanes();
  const double v = f.v, ego_s = f.ego_s, front_s = f.front_s, dt = model_.dt_s;
  const Vec2 ego = f.ego;
  if (detour_.active) return;  // a detour is its own lane change, with its own gap
  for (const map::LaneChange& lc : path.lane_changes()) {
    if (lc.s_m - config_.lane_change_before_m >= front_s + config_.lane_change_lookahead_m) continue;
    // past the manoeuvre's window but still held on the old lane: the change is not over (the
    // path is already on the new lane, and following it would cut in without a gap)
    const auto still_on_from = [&] {
      double off;
      const map::Lane& from = lanes[lc.from_lane];
      return from.Project(ego, &off) < from.length_m - config_.lane_end_margin_m && off < 0.5 * from.width_m;
    };
    if (lc.s_m + config_.lane_change_after_m > ego_s || still_on_from()) {
      f.change = &lc;
      break;
    }
  }
  if (!f.change) return;
  const map::Lane& from = lanes[f.change->from_lane];
  double d_from;
  f.from_lane_s = from.Project(ego, &d_from);
  const bool committed = d_from > 0.5 * from.width_m;  // mostly over already
  f.hold = !committed && !GapOnLane(f.change->to_lane, f.s) && lane_change_wait_s_ < config_.deadlock_s;
  lane_change_wait_s_ =
      f.hold && v < config_.standstill_mps ? lane_change_wait_s_ + dt : (f.hold ? lane_change_wait_s_ : 0.0);
  if (!f.hold) return;
  // the current lane ends (or leaves the route) where its segment of the path ends
  for (const map::PathSegment& seg : path.segments()) {
    if (seg.lane == f.change->from_lane) {
      StopAt(f, seg.path_s0_m + (from.length_m - seg.lane_s0_m) - config_.lane_end_stop_m, Reason::kYield);
    }
  }
}

void Teacher::Steer(const Frame& f, TeacherOutput* out) {
  // pure pursuit on the route ahead (or on the current lane while holding; a detour's offset on
  // the route), in the ego frame
  const map::LanePath& path = model_.path;
  const vehicle::VehicleParams& car = model_.vehicle;
  const double ego_s = f.ego_s;
  centreline_.clear();
  for (double d = 0.0; d <= config_.pursuit_reach_m; d += config_.pursuit_step_m) {
    Vec2 p = f.hold ? model_.net->lanes()[f.change->from_lane].PointAt(f.from_lane_s + d) : DrivenPoint(ego_s + d);
    // past the route's end: straight on along its last heading
    if (!f.hold && ego_s + d > path.length_m()) p = f.end + (ego_s + d - path.length_m()) * f.end_dir;
    centreline_.push_back(f.s.ego.pose.ToBody(p));
  }
  out->controls = longitudinal_.Accelerate(out->target_accel_mps2, f.v, car);
  out->controls.steer = lateral_.Steer(centreline_, f.v, car);
}

void Teacher::PlanTrajectory(const Frame& f, TeacherOutput* out) const {
  // the planned trajectory: the accel held, speed kept in [0, v0]
  double sp = f.ego_s, vp = f.v;
  const int sub = config_.waypoint_substeps;
  for (int k = 1; k <= config_.waypoints; ++k) {
    for (int q = 0; q < sub; ++q) {
      const double h = config_.waypoint_dt_s / sub;
      vp = std::clamp(vp + out->target_accel_mps2 * h, 0.0, std::max(f.v0, f.v));
      sp += vp * h;
    }
    // where it means to go: on its own lane while a lane change is held (the path is on the next)
    const Vec2 p = f.hold ? model_.net->lanes()[f.change->from_lane].PointAt(f.from_lane_s + (sp - f.ego_s))
                          : DrivenPoint(sp);
    out->waypoints.push_back(f.s.ego.pose.ToBody(p));
  }
}

}  // namespace roadschool::planner
