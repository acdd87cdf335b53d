// The teacher's detours (docs/teacher.md, "Scenario events"): a lateral offset of the driven line
// over a stretch of the route — blended in, held, blended back — to go round obstacles (actors of
// role kObstacle standing in its corridor) and to make room for an emergency vehicle (role
// kEmergency) coming up behind. Pure pursuit, the corridor's checks and the planned waypoints all
// follow the offset line (DrivenPoint, Detour::OffsetAt), so that students see the swerve.

#include <algorithm>
#include <cmath>

#include "roadschool/planner/teacher.h"
#include "teacher_frame.h"

namespace roadschool::planner {
namespace {

// the cosine blend from 0 to 1 over u in [0, 1]: its curvature peaks at (pi^2 / 2) offset / length^2
double Blend(double u) { return 0.5 * (1.0 - std::cos(kPi * std::clamp(u, 0.0, 1.0))); }

// [s] to cover d from speed v on a free road, accelerating as the IDM does (a (1 - (v / v0)^4))
double TimeToCover(double d, double v, double a, double v0) {
  constexpr double kStep_s = 0.1, kMax_s = 60.0;
  v0 = std::max({v0, v, 0.1});
  double t = 0.0, s = 0.0;
  while (s < d && t < kMax_s) {
    const double v_next = v + a * (1.0 - std::pow(v / v0, 4)) * kStep_s;
    const double ds = 0.5 * (v + v_next) * kStep_s;
    if (s + ds >= d) return t + kStep_s * (d - s) / std::max(ds, 1e-9);
    s += ds, v = v_next, t += kStep_s;
  }
  return t;
}


// [m] the shortest blend of `offset_m` whose tightest radius is `radius_m` (the cosine blend's
// peak curvature is (pi^2 / 2) offset / length^2)
double BlendMin(double offset_m, double radius_m) { return kPi * std::sqrt(0.5 * std::abs(offset_m) * radius_m); }

const Actor* FindActor(const sim::WorldState& s, ActorHandle h) {
  for (const Actor& a : s.actors) {
    if (a.handle == h) return &a;
  }
  return nullptr;
}

}  // namespace

double Teacher::Detour::OffsetAt(double s) const {
  if (!active || s <= in_s0_m) return 0.0;
  if (returning && s >= out_s0_m) {
    return s >= out_s1_m ? 0.0 : offset_m * (1.0 - Blend((s - out_s0_m) / (out_s1_m - out_s0_m)));
  }
  if (s < in_s1_m) return offset_m * Blend((s - in_s0_m) / (in_s1_m - in_s0_m));
  return offset_m;
}

Vec2 Teacher::DrivenPoint(double s) const {
  if (!detour_.active) return model_.path.PointAt(s);
  double heading;
  const Vec2 p = model_.path.PointAt(s, &heading);
  return p + detour_.OffsetAt(s) * Vec2{-std::sin(heading), std::cos(heading)};
}

// how far left of the route's line `lane`'s centre runs at route s (signed, left +)
double Teacher::LateralOf(int lane, double s) const {
  double heading;
  const Vec2 p = model_.path.PointAt(s, &heading);
  const map::Lane& l = model_.net->lanes()[lane];
  return Cross(Vec2{std::cos(heading), std::sin(heading)}, l.PointAt(l.Project(p)) - p);
}

// [m] a blend of `offset_m` at speed v within `lat_accel_mps2` (the cosine blend's peak lateral
// acceleration is (pi^2 / 2) offset v^2 / length^2), and never tighter than `radius_m`
double Teacher::BlendLength(double v, double offset_m, double lat_accel_mps2, double radius_m) const {
  return std::max(BlendMin(offset_m, radius_m), kPi * v * std::sqrt(std::abs(offset_m) / (2.0 * lat_accel_mps2)));
}

// [m/s^2] the lateral acceleration a blend is designed for: on the oncoming lane, more (to be
// there for less time)
double Teacher::LatAccel(bool oncoming) const {
  return oncoming ? config_.oncoming_lat_accel_mps2 : config_.detour_lat_accel_mps2;
}

void Teacher::PlanDetour(Frame& f) {
  if (detour_.active) UpdateDetour(f);
  if (detour_.active) {
    if (detour_.slow_mps >= 0.0) f.Consider(longitudinal_.TowardSpeed(detour_.slow_mps, f.v), Reason::kYield);
    return;
  }
  if (MakeRoom(f)) return;
  GoRound(f);
}

// a detour under way: over once back, released when past the obstacle or once the emergency
// vehicle has gone by, and back as soon as the route's lane has a gap
void Teacher::UpdateDetour(Frame& f) {
  Detour& d = detour_;
  const vehicle::VehicleParams& car = model_.vehicle;
  if (d.returning) {
    if (f.ego_s >= d.out_s1_m) d = Detour{};
    return;
  }
  if (d.emergency) {
    const Actor* ev = FindActor(f.s, d.actor);
    const bool passed =
        !ev || f.s.ego.pose.ToBody(ev->pose.Position()).x - 0.5 * (ev->length_m + car.length_m) >
                   config_.emergency_passed_m;
    if (passed) d.release_s_m = std::min(d.release_s_m, f.ego_s);
  }
  if (f.ego_s < d.release_s_m) return;
  if (d.lane != d.back_lane && !GapOnLane(d.back_lane, f.s)) return;  // held beside until there is room
  // not back across a junction (one no other traffic enters, where lanes are only added, is
  // none): back before it, more sharply if need be (the lane beside may turn another way there);
  // on a lane our way with no room for the sharpest blend before it, after it
  const double half_len = 0.5 * car.length_m, out_s0 = std::max(f.ego_s, d.in_s1_m);
  double blend = BlendLength(f.v, d.offset_m, LatAccel(d.oncoming), config_.detour_radius_min_m);
  const auto& junctions = model_.path.junctions();
  for (size_t i = 0; i < junctions.size(); ++i) {
    const map::JunctionEntry& j = junctions[i];
    if (j.exit_s_m + half_len <= out_s0 || j.s_m - half_len >= out_s0 + blend || foe_lanes_[i].empty()) continue;
    const double room = j.s_m - half_len - out_s0;
    if (!d.oncoming && room < BlendMin(d.offset_m, config_.detour_radius_min_m)) {
      d.release_s_m = j.exit_s_m + half_len;
      return;
    }
    blend = std::max(BlendMin(d.offset_m, config_.detour_radius_min_m), room);
    break;
  }
  d.returning = true;
  d.slow_mps = -1.0;
  d.out_s0_m = out_s0;
  d.out_s1_m = out_s0 + blend;
}

// an emergency vehicle coming up behind on our lane: to the lane on our right if it has a gap
// (the vehicle goes on in ours); with no lane on our right, keep right in ours and slow down
// until it has passed (by the lane on our left)
bool Teacher::MakeRoom(Frame& f) {
  const map::LanePath& path = model_.path;
  const map::RoadNetwork& net = *model_.net;
  const vehicle::VehicleParams& car = model_.vehicle;
  const int lane = path.SegmentAt(f.ego_s).lane;
  if (net.edges()[net.lanes()[lane].edge].function != map::EdgeFunction::kNormal) return false;
  const Actor* ev = nullptr;
  for (const Actor& a : f.s.actors) {
    if (a.role != ActorRole::kEmergency || a.kind != ActorKind::kVehicle) continue;
    const double x = f.s.ego.pose.ToBody(a.pose.Position()).x;
    if (x > 0.0 || x < -config_.emergency_near_m - car.length_m) continue;
    double lat, dist;
    path.ProjectWindow(a.pose.Position(), f.ego_s - config_.emergency_near_m - car.length_m, f.ego_s, &lat, &dist);
    if (std::abs(lat) < 0.5 * net.lanes()[lane].width_m) ev = &a;
  }
  if (!ev) return false;
  const int right = net.CarLaneBeside(lane, false);
  Detour d;
  d.active = d.emergency = true;
  d.actor = ev->handle;
  d.back_lane = lane;
  if (right >= 0) {
    if (!GapOnLane(right, f.s)) return false;  // not yet: try again next step
    d.lane = right;
    d.offset_m = LateralOf(right, f.ego_s);
  } else {
    // keeping right in ours, slow, so that it gets by even where traffic on its way round holds
    // it to our speed
    d.lane = lane;
    d.offset_m = -config_.emergency_keep_right_m;
    d.slow_mps = config_.emergency_slow_mps;
  }
  d.in_s0_m = f.ego_s;
  d.in_s1_m = f.ego_s + BlendLength(f.v, d.offset_m, config_.detour_lat_accel_mps2, config_.detour_radius_min_m);
  detour_ = d;
  return true;
}

// obstacle parts ahead in our corridor, the nearest and those that follow it closely
bool Teacher::FindObstacleGroup(const Frame& f, ObstacleGroup* g) {
  const map::LanePath& path = model_.path;
  const vehicle::VehicleParams& car = model_.vehicle;
  obstacles_.clear();
  for (const Actor& a : f.s.actors) {
    if (a.role != ActorRole::kObstacle || a.kind != ActorKind::kVehicle || a.speed_mps >= config_.moving_mps) {
      continue;
    }
    const Vec2 d = a.pose.Position() - f.ego;
    if (Dot(d, d) > config_.horizon_m * config_.horizon_m) continue;
    double lat;
    const double sa = Project(f, a.pose.Position(), &lat);
    if (sa <= f.ego_s || OtherLevel(a, sa)) continue;
    double heading;
    path.PointAt(sa, &heading);
    const double rel = WrapAngle(a.pose.yaw_rad - heading);
    const double across = 0.5 * (a.length_m * std::abs(std::sin(rel)) + a.width_m * std::abs(std::cos(rel)));
    const double lengthwise = 0.5 * (a.length_m * std::abs(std::cos(rel)) + a.width_m * std::abs(std::sin(rel)));
    if (std::abs(lat) >= 0.5 * car.width_m + across + config_.vehicle_margin_m) continue;  // not in our way
    obstacles_.push_back({sa - lengthwise, sa + lengthwise, lat + across, lat - across});
  }
  if (obstacles_.empty()) return false;
  std::sort(obstacles_.begin(), obstacles_.end(),
            [](const ObstacleGroup& a, const ObstacleGroup& b) { return a.back_s_m < b.back_s_m; });
  *g = obstacles_.front();
  for (const ObstacleGroup& o : obstacles_) {
    if (o.back_s_m - g->front_s_m > config_.obstacle_group_m) break;
    g->front_s_m = std::max(g->front_s_m, o.front_s_m);
    g->left_m = std::max(g->left_m, o.left_m);
    g->right_m = std::min(g->right_m, o.right_m);
  }
  return true;
}

// the ways round, in the order they are tried: a lane our way beside (the side the config
// prefers where there are two; kEither: both), else the oncoming lane; 0 if there is none
int Teacher::WaysRound(const ObstacleGroup& g, Way ways[2]) const {
  const map::RoadNetwork& net = *model_.net;
  const vehicle::VehicleParams& car = model_.vehicle;
  const int lane = model_.path.SegmentAt(g.back_s_m).lane;
  if (net.edges()[net.lanes()[lane].edge].function != map::EdgeFunction::kNormal) return 0;
  const double half_w = 0.5 * car.width_m;
  int n = 0;
  // a lane beside, if we pass clear of the obstacle on its centre
  const auto add_beside = [&](int l) {
    if (l < 0) return;
    const double off = LateralOf(l, g.back_s_m);
    const double clear = off > 0.0 ? off - half_w - g.left_m : g.right_m - (off + half_w);
    if (clear > config_.vehicle_margin_m) ways[n++] = {l, false, off};
  };
  const int left = net.CarLaneBeside(lane, true), right = net.CarLaneBeside(lane, false);
  switch (config_.pass_side) {
    case PassSide::kLeft: add_beside(left >= 0 ? left : right); break;
    case PassSide::kRight: add_beside(right >= 0 ? right : left); break;
    case PassSide::kEither:
      add_beside(left);
      add_beside(right);
      break;
  }
  if (n > 0) return n;
  // the oncoming lane: as far over as clears the obstacle by pass_clearance_m, within that lane
  const int oncoming = net.OncomingCarLane(lane);
  if (oncoming < 0) return 0;
  const double off =
      g.left_m + half_w + std::max(config_.pass_clearance_m, config_.vehicle_margin_m + config_.creep_margin_m);
  const double lane_lat = LateralOf(oncoming, g.back_s_m);
  if (off > lane_lat + 0.5 * net.lanes()[oncoming].width_m - half_w) return 0;  // it does not fit
  ways[n++] = {oncoming, true, off};
  return n;
}

// whether we may take the way round now: a gap on its lane, as for a lane change; on the oncoming
// lane, no vehicle in the stretch we use while we are in it
bool Teacher::WayFree(const Frame& f, const Way& w, double in_s0, double in_s1, double out_s1) const {
  return w.oncoming ? OncomingFree(f, w, in_s0, in_s1, out_s1)
                    : GapOnLane(w.lane, f.s, detour_wait_s_ > config_.deadlock_s);
}

bool Teacher::OncomingFree(const Frame& f, const Way& w, double in_s0, double in_s1, double out_s1) const {
  const map::LanePath& path = model_.path;
  const vehicle::VehicleParams& car = model_.vehicle;
  const double half_len = 0.5 * car.length_m, margin = config_.oncoming_margin_s;
  // we begin moving out at in_s0 and are back in our lane at out_s1
  const double t_in = TimeToCover(in_s0 - f.ego_s, f.v, config_.accel_max_mps2, f.v0);
  const double t_out = TimeToCover(out_s1 - f.ego_s, f.v, config_.accel_max_mps2, f.v0);
  const double lane_lat = LateralOf(w.lane, in_s1), lane_w = model_.net->lanes()[w.lane].width_m;
  for (const Actor& a : f.s.actors) {
    if (a.kind != ActorKind::kVehicle || a.role == ActorRole::kObstacle) continue;
    double lat, dist;
    const double sa = path.ProjectWindow(a.pose.Position(), f.ego_s - config_.emergency_near_m,
                                         f.ego_s + config_.oncoming_look_m, &lat, &dist);
    if (std::abs(lat - lane_lat) > 0.5 * (lane_w + a.width_m) || OtherLevel(a, sa)) continue;  // not on it
    double heading;
    path.PointAt(sa, &heading);
    const double along = a.speed_mps * std::cos(WrapAngle(a.pose.yaw_rad - heading));
    const double near = sa - 0.5 * a.length_m, far = sa + 0.5 * a.length_m;
    if (along < -config_.moving_mps) {
      // coming towards us: it reaches the stretch's end oncoming_margin_s after we are back, or
      // has gone by us (past our rear where we begin to move out) oncoming_gone_s before
      const double t_reach = (near - (out_s1 + half_len)) / -along;
      const double t_gone = (far - (in_s0 - half_len)) / -along;
      if (t_reach < t_out + margin && t_gone > t_in - config_.oncoming_gone_s) return false;
    } else if (std::abs(along) < config_.moving_mps && far < in_s0 - half_len + 0.25 * (in_s1 - in_s0)) {
      continue;  // standing where our back is past it before we are out by a seventh of the offset
    } else if (far < f.ego_s - half_len) {
      // going our way behind us (overtaking us by the oncoming lane): not if it closes in
      if (along > f.v && (f.ego_s - half_len - far) / (along - f.v) < t_out + margin) return false;
    } else if (near < out_s1 + half_len + config_.gap_min_m) {
      return false;  // standing, or going our way, in the stretch we would use
    }
  }
  return true;
}

// where a blend that ends at *hold_s may begin without crossing a junction box (one other
// traffic enters; not a node where lanes are only added): past a box it would overlap, if a blend
// fits between the box and *hold_s; else *hold_s moves to before the box (out by the whole offset
// on entering it). Returns the first place the blend may begin (-inf: anywhere).
double Teacher::BlendClearOfJunctions(double design, double offset_m, double* hold_s) const {
  const double half_len = 0.5 * model_.vehicle.length_m;
  const auto& junctions = model_.path.junctions();
  for (size_t i = junctions.size(); i-- > 0;) {
    const double lo = junctions[i].s_m - half_len, hi = junctions[i].exit_s_m + half_len;
    if (foe_lanes_[i].empty() || hi <= *hold_s - design || lo >= *hold_s) continue;
    if (*hold_s - hi >= BlendMin(offset_m, config_.detour_radius_min_m)) return hi;
    *hold_s = lo;
  }
  return -kInf;
}

// whether the lane beside ours on the way's side, at the junction entry at route s entry_s, has a
// link to the edge our route takes there (a way round that crosses the junction on it keeps our
// movement); true where no junction entry is there
bool Teacher::KeepsMovement(const Way& w, double entry_s) const {
  const map::RoadNetwork& net = *model_.net;
  for (const map::JunctionEntry& j : model_.path.junctions()) {
    if (std::abs(j.s_m - entry_s) > 1e-6) continue;
    const map::Connection& planned = net.connections()[j.connection];
    const int beside = net.CarLaneBeside(planned.from_lane, w.offset_m > 0.0);
    if (beside < 0) return false;
    const int to_edge = net.lanes()[planned.to_lane].edge;
    for (int c : net.lanes()[beside].outgoing) {
      if (net.lanes()[net.connections()[c].to_lane].edge == to_edge) return true;
    }
    return false;
  }
  return true;
}

// [m] where the lane of a way round begins, looking back from hold_s to from_s along the route
// (a lane added on the way: the blend cannot begin before it): the last place the route's lane
// has none beside it on that side (junctions' lanes are let be), -inf if it is there throughout
double Teacher::WayBeginsAt(const Way& w, double from_s, double hold_s) const {
  constexpr double kStep_m = 2.0;
  const map::RoadNetwork& net = *model_.net;
  for (double s = hold_s; s >= std::max(from_s, 0.0); s -= kStep_m) {
    const int lane = model_.path.SegmentAt(s).lane;
    if (net.edges()[net.lanes()[lane].edge].function != map::EdgeFunction::kNormal) continue;
    const int beside = w.oncoming ? net.OncomingCarLane(lane) : net.CarLaneBeside(lane, w.offset_m > 0.0);
    if (beside < 0) return s;
  }
  return -kInf;
}

// an obstacle ahead in our corridor: round it when the way is free, else wait behind it
void Teacher::GoRound(Frame& f) {
  const vehicle::VehicleParams& car = model_.vehicle;
  const double half_len = 0.5 * car.length_m;
  ObstacleGroup g;
  if (!FindObstacleGroup(f, &g)) {
    detour_wait_s_ = 0.0;
    return;
  }
  Way ways[2];
  const int n = WaysRound(g, ways);
  if (n == 0) return;  // no way round: ConsiderActor stops behind it as behind any standing car
  f.obstacles_planned = true;
  f.obstacles_back_s = g.back_s_m;
  f.obstacles_front_s = g.front_s_m;
  // along the route, of our centre: out by the whole offset with the bumper obstacle_before_m
  // before the obstacle (or before a junction box in front of it), held until the rear is
  // obstacle_after_m past it
  const double release_s = g.front_s_m + half_len + config_.obstacle_after_m;
  double wait_hold_s = kInf, wait_room = 0.0;
  for (int k = 0; k < n; ++k) {
    const Way& w = ways[k];
    const double lat_accel = LatAccel(w.oncoming);
    const double design = BlendLength(f.v, w.offset_m, lat_accel, config_.detour_radius_min_m);
    const double fit = BlendLength(f.v, w.offset_m, config_.detour_lat_accel_max_mps2, config_.detour_radius_tight_m);
    double hold_s = g.back_s_m - half_len - config_.obstacle_before_m;
    const double after_junction_s = BlendClearOfJunctions(design, w.offset_m, &hold_s);  // may move hold_s
    double start_s = std::max({hold_s - design, after_junction_s, WayBeginsAt(w, hold_s - design, hold_s)});
    if (k == 0) wait_hold_s = hold_s, wait_room = BlendMin(w.offset_m, config_.detour_radius_min_m) + config_.obstacle_wait_slack_m;
    // the hold moved before a junction box, to cross it out on the way round: not where that
    // lane turns another way there (its light is another link's), nor to an oncoming lane that
    // begins only past the box. Instead through the box on our own lane, out over its last metres
    const double own_hold = g.back_s_m - half_len - config_.obstacle_before_m;
    const bool keeps = !w.oncoming && (hold_s >= own_hold || KeepsMovement(w, hold_s + half_len));
    if (!keeps && (!w.oncoming || hold_s - start_s < BlendMin(w.offset_m, config_.detour_radius_tight_m))) {
      double own_start = std::max(own_hold - design, WayBeginsAt(w, own_hold - design, own_hold));
      if (!w.oncoming) own_start = std::max(own_start, hold_s + half_len);  // straight on the line: our link
      if (own_hold - own_start >= BlendMin(w.offset_m, config_.detour_radius_tight_m)) {
        hold_s = own_hold, start_s = own_start;
      } else if (!w.oncoming) {
        continue;
      }
    }
    if (hold_s - start_s < BlendMin(w.offset_m, config_.detour_radius_tight_m)) continue;  // no room for it
    const double out_s1 = release_s + BlendLength(std::max(f.v, f.v0), w.offset_m, lat_accel, config_.detour_radius_min_m);
    if (!WayFree(f, w, std::max(f.ego_s, start_s), hold_s, out_s1)) continue;
    if (f.ego_s < start_s) {
      // free so far: on to where the blend begins, without stopping, slow enough for it there
      const double v_blend = (hold_s - start_s) / (kPi * std::sqrt(std::abs(w.offset_m) / (2.0 * lat_accel)));
      if (v_blend < f.v) f.Consider((v_blend * v_blend - f.v * f.v) / (2.0 * std::max(start_s - f.ego_s, 0.1)), Reason::kYield);
      return;
    }
    if (hold_s - f.ego_s < fit) {  // too near for this speed: slow down behind it first
      wait_hold_s = hold_s, wait_room = BlendMin(w.offset_m, config_.detour_radius_min_m) + config_.obstacle_wait_slack_m;
      break;
    }
    Detour d;
    d.active = true;
    d.oncoming = w.oncoming;
    d.lane = w.lane;
    d.back_lane = model_.path.SegmentAt(g.back_s_m).lane;
    d.offset_m = w.offset_m;
    d.in_s0_m = f.ego_s;
    d.in_s1_m = hold_s;
    d.release_s_m = release_s;
    detour_ = d;
    detour_wait_s_ = 0.0;
    return;
  }
  // no way round yet: wait with room for the tightest blend before the bumper, and some to spare
  if (f.v < config_.standstill_mps) detour_wait_s_ += model_.dt_s;
  const double wait_front_s = wait_hold_s + half_len - wait_room;
  StopAt(f, wait_front_s + config_.stop_gap_m, Reason::kYield);
}

}  // namespace roadschool::planner
