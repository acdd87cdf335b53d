#include "roadschool/planner/control.h"

#include <algorithm>
#include <cmath>

namespace roadschool::planner {

double LateralController::Steer(const std::vector<Vec2>& wp, double speed_mps,
                                const vehicle::VehicleParams& vehicle) const {
  if (wp.empty()) return 0.0;
  const double ld = std::clamp(lookahead_per_mps * std::abs(speed_mps), lookahead_min_m, lookahead_max_m);
  // the point of the polyline at distance ld from the rear axle (pure pursuit's origin)
  const Vec2 rear{-0.5 * vehicle.wheelbase_m, 0.0};
  Vec2 target = wp.back();
  Vec2 prev = Vec2{0.0, 0.0};
  for (const Vec2& p : wp) {
    if (Norm(p - rear) >= ld) {
      // interpolate between prev and p to the lookahead circle
      const Vec2 d = p - prev;
      const Vec2 f = prev - rear;
      const double a = Dot(d, d), b = 2 * Dot(f, d), c = Dot(f, f) - ld * ld;
      const double disc = b * b - 4 * a * c;
      const double t = a > 1e-9 && disc >= 0 ? std::clamp((-b + std::sqrt(disc)) / (2 * a), 0.0, 1.0) : 1.0;
      target = prev + t * d;
      break;
    }
    prev = p;
  }
  const Vec2 r = target - rear;
  const double dist2 = std::max(Dot(r, r), 1e-6);
  const double curvature = 2.0 * r.y / dist2;
  const double steer_angle = std::atan(curvature * vehicle.wheelbase_m);
  return std::clamp(steer_angle / vehicle.max_steer_rad, -1.0, 1.0);
}

vehicle::Controls LongitudinalController::Accelerate(double accel, double speed,
                                                     const vehicle::VehicleParams& v) const {
  // feedforward: the force for this acceleration plus drag and rolling resistance
  const double drag = 0.5 * 1.225 * v.drag_coefficient * v.frontal_area_m2 * speed * speed;
  const double rolling = speed > 0.05 ? v.rolling_resistance * v.mass_kg * 9.81 : 0.0;
  const double force = v.mass_kg * accel + drag + rolling;
  vehicle::Controls c;
  if (accel > -0.05 && force > 0.0) {
    const double max_force = std::min(v.max_drive_force_n, v.max_power_w / std::max(speed, 1.0));
    c.throttle = std::clamp(force / max_force, 0.0, 1.0);
  } else {
    const double brake_force = std::max(0.0, -force);
    c.brake = std::clamp(brake_force / (v.mass_kg * v.max_brake_decel_mps2), 0.0, 1.0);
    if (speed < 0.3 && accel < 0.0) c.brake = std::max(c.brake, 0.4);  // hold the car when stopping
  }
  return c;
}

double LongitudinalController::TowardSpeed(double target, double speed, double accel_max, double decel_max) const {
  return std::clamp(speed_gain * (target - speed), -decel_max, accel_max);
}

vehicle::Controls WaypointFollower::Follow(const std::vector<Vec2>& wp, double dt_s, double speed,
                                           const vehicle::VehicleParams& v, double max_mps) const {
  if (wp.size() < 2) return {0.0, 0.0, 1.0};
  vehicle::Controls c;
  const double horizon = 2.0 * dt_s;  // [s] to the second waypoint
  if (Norm(wp[1]) / horizon < stop_mps) {
    c = longitudinal.Accelerate(speed > 0.3 ? -4.0 : -1.0, speed, v);
    c.brake = std::max(c.brake, speed > 0.3 ? 0.3 : 0.5);
  } else {
    // the constant acceleration that covers the path to the second waypoint in `horizon` from
    // this speed: s = v T + a T^2 / 2. It is the teacher's own plan (an acceleration held,
    // planner/teacher.cc), so its waypoints are driven as it meant them
    // (and toward the limit in T when that is less)
    const double s = Norm(wp[0]) + Norm(wp[1] - wp[0]);
    double accel = 2.0 * (s - speed * horizon) / (horizon * horizon);
    if (max_mps > 0.0) accel = std::min(accel, (max_mps - speed) / horizon);
    c = longitudinal.Accelerate(std::clamp(accel, -decel_max_mps2, accel_max_mps2), speed, v);
  }
  if (Norm(wp.back()) > stop_m) c.steer = lateral.Steer(wp, speed, v);
  return c;
}

}  // namespace roadschool::planner
