#include "roadschool/planner/teacher.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace roadschool::planner {
namespace {

using map::Control;

constexpr double kInf = std::numeric_limits<double>::infinity();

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
  centreline_.reserve(64);
}

double Teacher::Idm(double v, double v0, double gap, double lead_speed, double s0) const {
  const double a = config_.accel_max_mps2, b = config_.decel_comfort_mps2;
  const double s_star = s0 + std::max(0.0, v * config_.time_headway_s + v * (v - lead_speed) / (2.0 * std::sqrt(a * b)));
  const double free = 1.0 - std::pow(std::max(v, 0.0) / std::max(v0, 0.1), 4);
  const double g = std::max(gap, 0.1);
  return a * (free - (s_star / g) * (s_star / g));
}

double Teacher::SpeedLimitAhead(double ego_s, double v, Reason* reason) const {
  // the accel that meets every lower speed ahead (limits of lanes, curvature) in time
  const map::LanePath& path = model_.path;
  const auto& lanes = model_.net->lanes();
  const double horizon = v * v / (2.0 * config_.decel_comfort_mps2) + 15.0;
  double accel = kInf;
  *reason = Reason::kFreeRoad;
  const double v_here = config_.speed_fraction * lanes[path.SegmentAt(ego_s).lane].speed_mps;
  accel = std::min(accel, longitudinal_.TowardSpeed(v_here, v, config_.accel_max_mps2, config_.decel_comfort_mps2));
  for (double d = 2.0; d <= horizon; d += 2.0) {
    const double s = ego_s + d;
    if (s > path.length_m()) break;
    double v_lim = config_.speed_fraction * lanes[path.SegmentAt(s).lane].speed_mps;
    // curvature of the lane itself (a lane change's blend is no curve), three points 3 m apart
    const map::PathSegment& seg = path.SegmentAt(s);
    const map::Lane& lane = lanes[seg.lane];
    const double ls = seg.LaneS(s);
    const Vec2 p0 = lane.PointAt(ls - 3.0), p1 = lane.PointAt(ls), p2 = lane.PointAt(ls + 3.0);
    const double area2 = std::abs(Cross(p1 - p0, p2 - p0));
    const double abc = Norm(p1 - p0) * Norm(p2 - p1) * Norm(p2 - p0);
    const double curvature = abc > 1e-6 ? 2.0 * area2 / abc : 0.0;
    bool curve = false;
    if (curvature > 1e-3) {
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

bool Teacher::GapOnLane(int lane, const sim::WorldState& s) const {
  const double v = s.ego.speed_mps, len = model_.vehicle.length_m;
  for (const Actor& a : s.actors) {
    if (a.lane != lane || a.kind != ActorKind::kVehicle) continue;
    const Vec2 b = s.ego.pose.ToBody(a.pose.Position());
    const double half = 0.5 * (len + a.length_m);
    if (std::abs(b.x) < half + 2.0) return false;  // beside us
    if (b.x < 0.0) {
      const double gap = -b.x - half, closing = a.speed_mps - v;
      if (gap < std::max(5.0, 0.8 * a.speed_mps) || (closing > 0.0 && gap / closing < 3.0)) return false;
    } else {
      const double gap = b.x - half;
      if (gap < std::max(4.0, 0.5 * v)) return false;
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
  const double horizon_s = std::max(config_.yield_horizon_s, clear_s + 2.0);
  const auto& lanes = model_.net->lanes();
  for (const Actor& a : s.actors) {
    if (a.kind != ActorKind::kVehicle || a.lane < 0) continue;
    if (!std::binary_search(foes.begin(), foes.end(), a.lane)) continue;
    const map::Lane& lane = lanes[a.lane];
    if (model_.net->edges()[lane.edge].function == map::EdgeFunction::kInternal) {
      if (a.speed_mps > 0.3) return true;  // crossing our link now
      continue;
    }
    const double to_line = lane.length_m - lane.Project(a.pose.Position()) - 0.5 * a.length_m;
    if (a.speed_mps > 1.0 && to_line / a.speed_mps < horizon_s) return true;
    // one pulling away from its own stop line is on its way in
    if (a.speed_mps > 0.3 && to_line < 6.0) return true;
  }
  return false;
}

TeacherOutput Teacher::Plan(const sim::WorldState& s) {
  const map::LanePath& path = model_.path;
  const vehicle::VehicleParams& car = model_.vehicle;
  const double v = std::max(0.0, s.ego.speed_mps);
  const double ego_s = s.route_s_m;
  const double front_s = ego_s + 0.5 * car.length_m;
  const double v0 = std::max(1.0, config_.speed_fraction * model_.net->lanes()[path.SegmentAt(ego_s).lane].speed_mps);
  const double dt = model_.dt_s;

  // what lies ahead and matters: at least the comfortable stopping distance
  const double horizon = std::max(config_.horizon_m, v * v / (2.0 * config_.decel_comfort_mps2) + 30.0);

  // deadlock: stopped this long behind something that does not move either
  const bool creeping = creep_s_ > 0.0;
  Constraint best{kInf, Reason::kFreeRoad};
  const auto consider = [&](double accel, Reason reason) {
    if (accel < best.accel) best = {accel, reason};
  };
  // crossings are keep-clear zones: a stop that would leave the bumper on one
  // we have not entered yet moves back to before it
  const auto keep_clear = [&](double line_s) {
    const auto zone = [&](double start, double end) {
      const double rest = line_s - config_.stop_gap_m;
      if (rest > start && rest < end && front_s < start - 0.3) line_s = start - 0.3 + config_.stop_gap_m;
    };
    for (int pass = 0; pass < 2; ++pass) {
      for (const map::CrossingOnPath& e : path.crossings()) {
        const double half_w = 0.5 * model_.net->lanes()[e.crossing_lane].width_m;
        zone(e.s_m - half_w - 0.5, e.s_m + half_w + 0.5);
      }
      // junctions too: do not block the box (the whole car must fit past its exit)
      for (const map::JunctionEntry& j : path.junctions()) {
        if (j.exit_s_m - j.s_m > 3.0) zone(j.s_m, j.exit_s_m + car.length_m);
      }
    }
    return line_s;
  };
  const auto stop_at = [&](double line_s, Reason reason) {
    consider(Idm(v, v0, keep_clear(line_s) - front_s, 0.0, config_.stop_gap_m), reason);
  };

  const auto& lanes = model_.net->lanes();

  // speed limits and curves
  Reason limit_reason = Reason::kFreeRoad;
  const double limit_accel = SpeedLimitAhead(ego_s, v, &limit_reason);
  consider(limit_accel, limit_reason);

  // the route's end: stop just past it, so the route completes
  if (path.length_m() - ego_s < horizon) stop_at(path.length_m() + 0.5 * car.length_m + 1.5, Reason::kRouteEnd);

  // actors in the ego's corridor now, or predicted to enter it
  const Vec2 ego = s.ego.pose.Position();
  // on a bridge above our path where it would meet us, or on the road under our bridge: it never does
  const bool levels = model_.net->has_elevation();
  const auto other_level = [&](const Actor& a, double path_s) {
    return levels && std::abs(a.z_m - path.ZAt(*model_.net, path_s)) > kLevelSeparation_m;
  };
  // a signalled crossing at red for its pedestrians: those at the kerb wait for their green
  // (SUMO's pedestrians keep to their lights), so only someone already on it counts, unless the
  // light may turn before we are over it (pulling away at 1.5 m/s^2, 2 s to spare)
  std::vector<char>& kerb_waits_at = kerb_waits_;
  kerb_waits_at.assign(path.crossings().size(), 0);
  for (size_t k = 0; k < path.crossings().size(); ++k) {
    const map::CrossingOnPath& c = path.crossings()[k];
    if (c.tl.empty() || c.s_m < ego_s - car.length_m || c.s_m > front_s + 60.0) continue;
    if (!MustStop(sim::LinkState(s.lights, c.tl, c.link_index))) continue;
    for (const LightState& l : s.lights) {
      if (l.id != c.tl) continue;
      const double over_m = std::max(0.0, c.s_m + 0.5 * lanes[c.crossing_lane].width_m + car.length_m - front_s);
      const double over_s = (std::sqrt(v * v + 2.0 * 1.5 * over_m) - v) / 1.5;
      kerb_waits_at[k] = l.next_switch_s - s.time_s > over_s + 2.0;
    }
  }
  // a pedestrian on a sidewalk or walking area (not on a crossing, not on the road)
  const auto kerbside = [&](const Actor& a) {
    return a.kind == ActorKind::kPedestrian && a.lane >= 0 && !lanes[a.lane].allows_car &&
           model_.net->edges()[lanes[a.lane].edge].function != map::EdgeFunction::kCrossing;
  };
  // one whose forecast meets our path at one of those crossings: it stops at the kerb
  const auto stops_at_kerb = [&](const Actor& a, double path_s) {
    if (!kerbside(a)) return false;
    for (size_t k = 0; k < path.crossings().size(); ++k) {
      const map::CrossingOnPath& c = path.crossings()[k];
      if (kerb_waits_at[k] && std::abs(path_s - c.s_m) < 0.5 * lanes[c.crossing_lane].width_m + 1.5) return true;
    }
    return false;
  };
  // where a point lies along our path, and how far across; past the route's end, along its
  // straight continuation (a car standing just beyond the end is still ahead of us, not beside)
  double end_heading;
  const Vec2 end = path.PointAt(path.length_m(), &end_heading);
  const Vec2 end_dir{std::cos(end_heading), std::sin(end_heading)};
  const auto project = [&](Vec2 p, double* lat) {
    double dist;
    const double sp = path.ProjectWindow(p, ego_s - 5.0, ego_s + config_.horizon_m, lat, &dist);
    const double beyond = Dot(p - end, end_dir);
    if (sp < path.length_m() - 1e-6 || beyond <= 0.0) return sp;
    *lat = Cross(end_dir, p - end);
    return path.length_m() + beyond;
  };
  for (const Actor& a : s.actors) {
    const Vec2 d = a.pose.Position() - ego;
    if (Dot(d, d) > config_.horizon_m * config_.horizon_m) continue;
    if (s.ego.pose.ToBody(a.pose.Position()).x < -2.0) continue;  // behind us
    double lat;
    const double sa = project(a.pose.Position(), &lat);
    if (other_level(a, sa)) continue;
    double path_heading;
    path.PointAt(sa, &path_heading);
    // the actor's footprint across and along the path, as it is turned
    const double rel = WrapAngle(a.pose.yaw_rad - path_heading);
    const double across = 0.5 * (a.length_m * std::abs(std::sin(rel)) + a.width_m * std::abs(std::cos(rel)));
    const double lengthwise = 0.5 * (a.length_m * std::abs(std::cos(rel)) + a.width_m * std::abs(std::sin(rel)));
    // in creep mode (a deadlock) only what truly overlaps our swept footprint holds us
    // a pedestrian on the sidewalk is off the road: standing at the kerb by our lane it is passed,
    // not stopped for (were it to step off, the forecast sees it)
    const double margin = a.kind == ActorKind::kPedestrian ? (kerbside(a) ? 0.3 : 0.9) : (creeping ? 0.1 : 0.4);
    const double half = 0.5 * car.width_m + across + margin;
    const Reason why = a.kind == ActorKind::kPedestrian ? Reason::kPedestrian : Reason::kLeader;
    if (sa > ego_s && std::abs(lat) < half) {
      const double along = a.speed_mps * std::cos(rel);
      const double gap = sa - ego_s - 0.5 * car.length_m - lengthwise;
      // a pedestrian walking across leaves the corridor before we get there: let it
      const double across_speed = a.speed_mps * std::sin(rel);
      if (a.kind == ActorKind::kPedestrian && std::abs(across_speed) > 0.5 && gap > 3.0) {
        const double to_leave_s = (half + (across_speed > 0 ? -lat : lat)) / std::abs(across_speed);
        if (gap / std::max(v, 0.5) > to_leave_s + 1.5) continue;
      }
      const double s0 = a.kind == ActorKind::kPedestrian ? 2.0 : config_.gap_min_m;
      if (along < 0.5) {
        stop_at(front_s + gap - s0 + config_.stop_gap_m, why);  // standing: a stop line before it
      } else {
        consider(Idm(v, v0, gap, along, s0), why);
      }
      continue;
    }
    // crossing movers: where they will be in the next 3 s, at constant velocity
    if (a.speed_mps < 0.3) continue;
    double heading;
    path.PointAt(std::max(sa, ego_s), &heading);
    const double crossing_angle = std::abs(WrapAngle(a.pose.yaw_rad - heading));
    const map::Lane* own = a.lane >= 0 && a.kind == ActorKind::kVehicle ? &lanes[a.lane] : nullptr;
    // without a lane to follow, a vehicle's straight-line forecast is trusted only when it crosses us
    if (!own && a.kind == ActorKind::kVehicle && (crossing_angle < 0.5 || crossing_angle > kPi - 0.5)) continue;
    const double own_s = own ? own->Project(a.pose.Position()) : 0.0;
    for (double t = 0.5; t <= 3.0; t += 0.5) {
      Vec2 p = a.pose.Position() + (a.speed_mps * t) * a.pose.Heading();
      if (own) {
        const double ahead_s = own_s + a.speed_mps * t;
        double end_heading;
        p = own->PointAt(ahead_s, &end_heading);
        const double beyond = ahead_s - own->shape_s.back();
        if (beyond > 0.0) p = p + beyond * Vec2{std::cos(end_heading), std::sin(end_heading)};
      }
      double lat_t;
      const double st = project(p, &lat_t);
      if (other_level(a, st)) continue;
      if (st > ego_s && std::abs(lat_t) < half) {
        if (stops_at_kerb(a, st)) break;
        // we would meet it if we reach st around then: keep a stop before its path
        if (st - front_s < v * t + 3.0 * car.length_m) {
          stop_at(st - 0.5 * a.length_m - 2.0 + config_.stop_gap_m, why);
        }
        break;
      }
    }
  }

  // junctions ahead: lights, stop signs, yielding
  const auto& junctions = path.junctions();
  for (size_t i = 0; i < junctions.size(); ++i) {
    const map::JunctionEntry& j = junctions[i];
    const double to_line = j.s_m - front_s;
    if (to_line < -0.3 || to_line > horizon) {
      if (to_line < -0.3) waiting_s_[i] = 0.0;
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
        if (v * v / (2.0 * (config_.decel_comfort_mps2 + 1.0)) < to_line) stop_at(j.s_m, Reason::kRedLight);
        continue;
      }
      // the right-turn arrow: a stop, then yield, as at a stop sign
      if (light == Light::kGreenStop && !stop_done_[i]) {
        stop_at(j.s_m, Reason::kStopSign);
        if (to_line < 3.5 && v < 0.05) stop_done_[i] = 1;
        continue;
      }
      must_yield = MustYield(light);  // permissive green, blinking amber: yield to priority traffic
    }
    if (j.control == Control::kStop || j.control == Control::kAllWayStop) {
      if (!stop_done_[i]) {
        stop_at(j.s_m, Reason::kStopSign);
        if (to_line < 3.5 && v < 0.05) stop_done_[i] = 1;
        continue;
      }
      must_yield = true;
    }
    if (must_yield && FoesComing(i, s)) {
      waiting_s_[i] += v < 0.1 ? dt : 0.0;
      if (waiting_s_[i] < config_.deadlock_s) stop_at(j.s_m, Reason::kYield);
    }
  }

  // pedestrians on the crossings ahead
  for (const map::CrossingOnPath& c : path.crossings()) {
    const double to_crossing = c.s_m - front_s;
    if (to_crossing < -1.0 || to_crossing > 40.0) continue;
    const map::Lane& crossing = lanes[c.crossing_lane];
    const Vec2 meet = path.PointAt(c.s_m);
    const bool kerb_waits = kerb_waits_at[&c - path.crossings().data()];
    for (const Actor& a : s.actors) {
      if (a.kind != ActorKind::kPedestrian) continue;
      if (Norm(a.pose.Position() - meet) > 9.0) continue;  // far along the crossing
      double d;
      const double along = crossing.Project(a.pose.Position(), &d);
      // on it: not one standing at the kerb past either end (waiting for its own green, it would
      // hold us through every cycle of the light); one who steps off the kerb is `stepping_on`
      const bool on_crossing = a.lane == c.crossing_lane ||
                               (d < 0.5 * crossing.width_m && along > 0.25 && along < crossing.shape_s.back() - 0.25);
      // before entering the junction whose exit the crossing guards, look wider: do not enter
      // to stop inside it for someone about to step on
      bool before_junction = false;
      for (const map::JunctionEntry& j : path.junctions()) {
        before_junction |= front_s < j.s_m && c.s_m >= j.s_m && c.s_m <= j.exit_s_m + 6.0;
      }
      // (when pulling away, e.g. from a stop line; at speed, a late stop would leave us on the crossing)
      const bool stepping_on = d < 0.5 * crossing.width_m + 1.5 && a.speed_mps > 0.3;
      // ... and only for someone walking towards the crossing
      bool approaching = false;
      if (before_junction && v < 2.0 && d < 0.5 * crossing.width_m + 4.0 && d > 1e-3) {
        const Vec2 q = crossing.PointAt(crossing.Project(a.pose.Position()));
        approaching = Dot(a.speed_mps * a.pose.Heading(), (1.0 / d) * (q - a.pose.Position())) > 0.3;
      }
      // one still far along the crossing is let be if we are over it well before it reaches us
      const double to_us_s = std::max(0.0, Norm(a.pose.Position() - meet) - 2.5) / std::max(a.speed_mps, 0.3);
      const double clear_s = (c.s_m + 0.5 * crossing.width_m + car.length_m - front_s) / std::max(v, 0.5);
      if (v > 2.0 && clear_s + 1.5 < to_us_s) continue;
      if (on_crossing || (!kerb_waits && (stepping_on || approaching))) {
        // stop with the bumper a metre before the crossing's near edge, wider where it is oblique
        double heading, crossing_heading;
        path.PointAt(c.s_m, &heading);
        crossing.PointAt(crossing.Project(meet), &crossing_heading);
        const double sine = std::max(0.5, std::abs(std::sin(WrapAngle(crossing_heading - heading))));
        double line = c.s_m - 0.5 * crossing.width_m / sine - 1.5;
        // a crossing we are already on is cleared, not blocked
        if (front_s > line + config_.stop_gap_m - 0.5) continue;
        // never come to rest on an earlier crossing: stop before it instead
        for (const map::CrossingOnPath& e : path.crossings()) {
          const double start = e.s_m - 0.5 * lanes[e.crossing_lane].width_m - 0.5;
          const double end = e.s_m + 0.5 * lanes[e.crossing_lane].width_m + 0.5;
          const double rest = line - config_.stop_gap_m;
          if (e.s_m < c.s_m && rest > start && rest < end && front_s < start - 0.5) line = start - 0.5 + config_.stop_gap_m;
        }
        stop_at(line, Reason::kPedestrian);
      }
    }
  }

  if (creeping) consider(longitudinal_.TowardSpeed(2.0, v), best.reason);  // slowly through
  standstill_s_ = v < 0.1 && best.reason == Reason::kLeader ? standstill_s_ + dt : 0.0;
  if (creep_s_ > 0.0) {
    creep_s_ = std::max(0.0, creep_s_ - dt);
  } else if (standstill_s_ > config_.deadlock_s) {
    creep_s_ = 4.0;
    standstill_s_ = 0.0;
  }

  TeacherOutput out;
  out.reason = best.reason;
  out.target_accel_mps2 = std::clamp(best.accel, -config_.decel_max_mps2, config_.accel_max_mps2);

  // lane changes: keep to the current lane until the target lane has a gap
  const map::LaneChange* change = nullptr;
  for (const map::LaneChange& lc : path.lane_changes()) {
    if (lc.s_m - 30.0 >= front_s + 15.0) continue;
    // past the manoeuvre's window but still held on the old lane: the change is not over (the
    // path is already on the new lane, and following it would cut in without a gap)
    const auto still_on_from = [&] {
      double off;
      const map::Lane& from = lanes[lc.from_lane];
      return from.Project(ego, &off) < from.length_m - 0.5 && off < 0.5 * from.width_m;
    };
    if (lc.s_m + 15.0 > ego_s || still_on_from()) {
      change = &lc;
      break;
    }
  }
  bool hold = false;
  double from_lane_s = 0.0;
  if (change) {
    const map::Lane& from = lanes[change->from_lane];
    double d_from;
    from_lane_s = from.Project(ego, &d_from);
    const bool committed = d_from > 0.5 * from.width_m;  // mostly over already
    hold = !committed && !GapOnLane(change->to_lane, s) && lane_change_wait_s_ < config_.deadlock_s;
    lane_change_wait_s_ = hold && v < 0.1 ? lane_change_wait_s_ + dt : (hold ? lane_change_wait_s_ : 0.0);
    if (hold) {
      // the current lane ends (or leaves the route) where its segment of the path ends
      for (const map::PathSegment& seg : path.segments()) {
        if (seg.lane == change->from_lane) {
          stop_at(seg.path_s0_m + (from.length_m - seg.lane_s0_m) - 1.0, Reason::kYield);
        }
      }
      out.reason = best.reason;
      out.target_accel_mps2 = std::clamp(best.accel, -config_.decel_max_mps2, config_.accel_max_mps2);
    }
  }

  // lateral: pure pursuit on the route ahead (or on the current lane while holding), in the ego frame
  centreline_.clear();
  for (double d = 0.0; d <= 30.0; d += 1.5) {
    Vec2 p = hold ? lanes[change->from_lane].PointAt(from_lane_s + d) : path.PointAt(ego_s + d);
    if (!hold && ego_s + d > path.length_m()) {
      // past the route's end: straight on along its last heading
      double end_heading;
      p = path.PointAt(path.length_m(), &end_heading) +
          (ego_s + d - path.length_m()) * Vec2{std::cos(end_heading), std::sin(end_heading)};
    }
    centreline_.push_back(s.ego.pose.ToBody(p));
  }
  out.controls = longitudinal_.Accelerate(out.target_accel_mps2, v, car);
  out.controls.steer = lateral_.Steer(centreline_, v, car);

  // the planned trajectory: the accel held, speed kept in [0, v0]
  double sp = ego_s, vp = v;
  const int sub = 5;
  for (int k = 1; k <= config_.waypoints; ++k) {
    for (int q = 0; q < sub; ++q) {
      const double h = config_.waypoint_dt_s / sub;
      vp = std::clamp(vp + out.target_accel_mps2 * h, 0.0, std::max(v0, v));
      sp += vp * h;
    }
    // where it means to go: on its own lane while a lane change is held (the path is on the next)
    const Vec2 p = hold ? lanes[change->from_lane].PointAt(from_lane_s + (sp - ego_s)) : path.PointAt(sp);
    out.waypoints.push_back(s.ego.pose.ToBody(p));
  }
  return out;
}

}  // namespace roadschool::planner
