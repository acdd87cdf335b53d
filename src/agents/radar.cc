// The front radar (agents/agent.h): the nearest footprint edge of any actor in each sector.

#include <algorithm>
#include <cmath>

#include "roadschool/agents/agent.h"

namespace roadschool::agents {

RadarScan ReadRadar(const sim::WorldModel& model, const sim::WorldState& state) {
  RadarScan scan;
  const Pose2& ego = state.ego.pose;
  // the sensor sits at the front bumper's centre, looking along the heading
  const Vec2 front = ego.ToWorld({0.5 * model.vehicle.length_m, 0.0});
  const Pose2 sensor{front.x, front.y, ego.yaw_rad};
  const double half_fov = 0.5 * kRadarFov_deg * kPi / 180.0;
  const double sector = 2.0 * half_fov / kRadarSectors;
  constexpr double kSpacing_m = 0.25;  // points along a footprint's edges
  for (const Actor& a : state.actors) {
    if (std::abs(a.z_m - state.ego_z_m) > kLevelSeparation_m) continue;  // a bridge above or a road below
    const Vec2 centre = sensor.ToBody(a.pose.Position());
    if (centre.x < -0.5 * std::hypot(a.length_m, a.width_m) ||
        Norm(centre) - 0.5 * std::hypot(a.length_m, a.width_m) > kRadarRange_m) {
      continue;
    }
    // in the sensor's frame: the actor's velocity relative to the ego's, and its footprint's corners
    const double rel_yaw = a.pose.yaw_rad - ego.yaw_rad;
    const Vec2 relative = {a.speed_mps * std::cos(rel_yaw) - state.ego.speed_mps,
                           a.speed_mps * std::sin(rel_yaw) - state.ego.lateral_mps};
    const double hl = 0.5 * a.length_m, hw = 0.5 * a.width_m;
    Vec2 corners[4] = {{hl, hw}, {-hl, hw}, {-hl, -hw}, {hl, -hw}};
    for (Vec2& c : corners) c = sensor.ToBody(a.pose.ToWorld(c));
    for (int e = 0; e < 4; ++e) {
      const Vec2 p0 = corners[e], p1 = corners[(e + 1) % 4];
      // points a spacing apart at most, counted from the footprint's size (not from the transformed
      // corners, whose rounding would flip an edge of 2.00 m between 8 and 9 points)
      const double edge_m = e % 2 == 0 ? a.length_m : a.width_m;
      const int n = std::max(1, static_cast<int>(std::ceil(edge_m / kSpacing_m - 1e-9)));
      for (int i = 0; i < n; ++i) {
        const Vec2 p = p0 + (static_cast<double>(i) / n) * (p1 - p0);
        if (p.x <= 0.0) continue;
        const double range = Norm(p), bearing = std::atan2(p.y, p.x);
        if (range >= kRadarRange_m || std::abs(bearing) >= half_fov) continue;
        const int k = std::clamp(static_cast<int>((bearing + half_fov) / sector), 0, kRadarSectors - 1);
        if (range >= scan[static_cast<size_t>(k)].range_m) continue;
        scan[static_cast<size_t>(k)] = {range, bearing, -Dot(relative, (1.0 / range) * p)};
      }
    }
  }
  return scan;
}

void RadarValues(const RadarScan& scan, float* out) {
  for (size_t k = 0; k < scan.size(); ++k) {
    out[2 * k] = static_cast<float>(scan[k].range_m);
    out[2 * k + 1] = static_cast<float>(scan[k].closing_mps);
  }
}

namespace {

double SegmentDistance(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double len2 = Dot(ab, ab);
  const double t = len2 > 0.0 ? std::clamp(Dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
  return Norm(p - (a + t * ab));
}

}  // namespace

bool RadarEmergency(const RadarScan& scan, const std::vector<Vec2>& path, const vehicle::VehicleParams& vehicle,
                    double ttc_s) {
  // the corridor's centre line: from the car's centre through the path (points 0.5 m apart or
  // more), then on in its last direction (straight ahead when the path says none: a car that
  // means to stop) past the range
  const double half_width = 0.5 * vehicle.width_m + 0.4;
  const auto in_corridor = [&](Vec2 q) {
    Vec2 from = {0.0, 0.0}, direction = {1.0, 0.0};
    for (const Vec2& p : path) {
      if (Norm(p - from) <= 0.5) continue;
      if (SegmentDistance(q, from, p) < half_width) return true;
      direction = p - from, from = p;
    }
    const Vec2 beyond = from + ((kRadarRange_m + vehicle.length_m) / Norm(direction)) * direction;
    return SegmentDistance(q, from, beyond) < half_width;
  };
  for (const RadarReturn& r : scan) {
    if (r.range_m >= kRadarRange_m || r.closing_mps <= 0.5 || r.range_m > ttc_s * r.closing_mps) continue;
    if (in_corridor({0.5 * vehicle.length_m + r.range_m * std::cos(r.bearing_rad),
                     r.range_m * std::sin(r.bearing_rad)})) {
      return true;
    }
  }
  return false;
}

}  // namespace roadschool::agents
