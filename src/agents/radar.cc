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
  const Vec2 ego_velocity = {state.ego.speed_mps * std::cos(ego.yaw_rad) - state.ego.lateral_mps * std::sin(ego.yaw_rad),
                             state.ego.speed_mps * std::sin(ego.yaw_rad) + state.ego.lateral_mps * std::cos(ego.yaw_rad)};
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
    const Vec2 velocity = a.speed_mps * a.pose.Heading();
    const Vec2 relative = velocity - ego_velocity;
    const double hl = 0.5 * a.length_m, hw = 0.5 * a.width_m;
    const Vec2 corners[4] = {{hl, hw}, {-hl, hw}, {-hl, -hw}, {hl, -hw}};
    for (int e = 0; e < 4; ++e) {
      const Vec2 p0 = a.pose.ToWorld(corners[e]), p1 = a.pose.ToWorld(corners[(e + 1) % 4]);
      const int n = std::max(1, static_cast<int>(std::ceil(Norm(p1 - p0) / kSpacing_m)));
      for (int i = 0; i < n; ++i) {
        const Vec2 p = sensor.ToBody(p0 + (static_cast<double>(i) / n) * (p1 - p0));
        if (p.x <= 0.0) continue;
        const double range = Norm(p), bearing = std::atan2(p.y, p.x);
        if (range >= kRadarRange_m || std::abs(bearing) >= half_fov) continue;
        const int k = std::clamp(static_cast<int>((bearing + half_fov) / sector), 0, kRadarSectors - 1);
        if (range >= scan[static_cast<size_t>(k)].range_m) continue;
        const Vec2 los = sensor.ToWorld(p) - sensor.Position();
        scan[static_cast<size_t>(k)] = {range, bearing, -Dot(relative, (1.0 / range) * los)};
      }
    }
  }
  return scan;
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
  // the corridor's centre line: from the car's centre through the path, then on in its last
  // direction (straight ahead when the path says none: a car that means to stop) past the range
  std::vector<Vec2> line = {{0.0, 0.0}};
  for (const Vec2& p : path) {
    if (Norm(p - line.back()) > 0.5) line.push_back(p);
  }
  const Vec2 last = line.size() > 1 ? line.back() - line[line.size() - 2] : Vec2{1.0, 0.0};
  line.push_back(line.back() + ((kRadarRange_m + vehicle.length_m) / Norm(last)) * last);
  const double half_width = 0.5 * vehicle.width_m + 0.4;
  for (const RadarReturn& r : scan) {
    if (r.range_m >= kRadarRange_m || r.closing_mps <= 0.5 || r.range_m > ttc_s * r.closing_mps) continue;
    const Vec2 q = {0.5 * vehicle.length_m + r.range_m * std::cos(r.bearing_rad), r.range_m * std::sin(r.bearing_rad)};
    for (size_t i = 0; i + 1 < line.size(); ++i) {
      if (SegmentDistance(q, line[i], line[i + 1]) < half_width) return true;
    }
  }
  return false;
}

}  // namespace roadschool::agents
