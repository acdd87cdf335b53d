#pragma once
// Controllers that turn a plan (waypoints in the ego frame and a target
// speed) into steer, throttle and brake for the Box2D car. The teacher uses
// them; students reuse them to turn predicted waypoints into controls.

#include <limits>
#include <vector>

#include "roadschool/core/types.h"
#include "roadschool/vehicle/physics.h"

namespace roadschool::planner {

/// Pure pursuit on a polyline of waypoints in the ego frame (x forward, y left).
struct LateralController {
  double lookahead_min_m = 4.0;     // [m]
  double lookahead_per_mps = 0.9;   // [s] lookahead grows with speed
  double lookahead_max_m = 18.0;    // [m]
  /// Steer in [-1, 1] for the car `vehicle` at `speed_mps`.
  double Steer(const std::vector<Vec2>& waypoints, double speed_mps, const vehicle::VehicleParams& vehicle) const;
};

/// Tracks a target acceleration with feedforward from the vehicle model and
/// a proportional speed term.
struct LongitudinalController {
  double speed_gain = 0.6;  // [1/s] acceleration per m/s of speed error
  /// Controls (throttle, brake) that give `accel_mps2` at `speed_mps`.
  vehicle::Controls Accelerate(double accel_mps2, double speed_mps, const vehicle::VehicleParams& vehicle) const;
  /// Acceleration toward `target_mps`, bounded to [-decel_max, accel_max].
  double TowardSpeed(double target_mps, double speed_mps, double accel_max = 2.0, double decel_max = 4.0) const;
};

/// Predicted waypoints (ego frame, `dt_s` apart, the first at dt_s) to
/// controls, as students drive: the acceleration is the constant one that
/// covers the path to the second waypoint in its time from the present speed
/// (as the teacher plans; never toward more than `max_mps`, when it is > 0:
/// agents::Measurements::speed_limit_mps as it comes); a stop, held,
/// when the mean speed to the second waypoint is below stop_mps; pure pursuit
/// on the waypoints steers (straight when they lie within stop_m of the car).
struct WaypointFollower {
  LateralController lateral;
  LongitudinalController longitudinal;
  double stop_mps = 0.4;  // [m/s] mean speeds to the second waypoint below this mean "stop"
  double stop_m = 1.0;    // [m] waypoints all this near: no steering information
  double accel_max_mps2 = 2.0, decel_max_mps2 = 7.5;  // [m/s^2] the teacher's bounds (TeacherConfig)
  vehicle::Controls Follow(const std::vector<Vec2>& waypoints, double dt_s, double speed_mps,
                           const vehicle::VehicleParams& vehicle,
                           double max_mps = std::numeric_limits<double>::infinity()) const;
};

}  // namespace roadschool::planner
