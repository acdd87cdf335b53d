#pragma once
// The ego's dynamics and the Box2D world: the ego as a dynamic body driven by
// a single-track (bicycle) vehicle model, every SUMO actor mirrored as a
// kinematic body with its true footprint, and the contacts between them.
// Constants and their sources: docs/vehicle.md.

#include <memory>
#include <vector>

#include "roadschool/core/actor.h"
#include "roadschool/core/types.h"

namespace roadschool::vehicle {

/// The ego vehicle model: a mid-size sedan. Each field's source is in docs/vehicle.md.
struct VehicleParams {
  double mass_kg = 1500.0;             // [kg] kerb mass plus driver
  double length_m = 4.8;               // [m] bumper to bumper
  double width_m = 1.85;               // [m]
  double wheelbase_m = 2.8;            // [m] axle to axle
  double cg_to_front_axle_m = 1.3;     // [m] centre of mass ahead of the rear axle by wheelbase - this
  double max_steer_rad = 0.55;         // [rad] road-wheel angle at full lock
  double max_steer_rate_radps = 0.9;   // [rad/s] road-wheel angle rate
  double max_drive_force_n = 5000.0;   // [N] at the wheels (~3.3 m/s^2 at this mass)
  double max_power_w = 120000.0;       // [W] at the wheels
  double max_brake_decel_mps2 = 8.0;   // [m/s^2] full brake on dry asphalt
  double tyre_friction = 0.9;          // [-] peak friction coefficient, dry asphalt
  double cornering_stiffness_npr = 90000.0;  // [N/rad] per axle (linear tyre range)
  double drag_coefficient = 0.30;      // [-] Cd
  double frontal_area_m2 = 2.2;        // [m^2]
  double rolling_resistance = 0.012;   // [-] Crr
  double max_speed_mps = 50.0;         // [m/s] governor
  int substeps = 2;                    // physics substeps per simulation step
};

/// What an agent commands each step.
struct Controls {
  double steer = 0.0;     // [-1, 1], positive steers left
  double throttle = 0.0;  // [0, 1]
  double brake = 0.0;     // [0, 1]
};

/// The ego's state after a step.
struct EgoState {
  Pose2 pose;                    // centre of the footprint
  double speed_mps = 0.0;        // [m/s] forward speed (body x)
  double lateral_mps = 0.0;      // [m/s] body-y velocity
  double yaw_rate_radps = 0.0;   // [rad/s]
  double steer_rad = 0.0;        // [rad] road-wheel angle now
  double accel_mps2 = 0.0;       // [m/s^2] longitudinal acceleration over the last step
};

/// The start of a contact episode between the ego and one actor.
struct Contact {
  ActorHandle actor = -1;
  ActorKind kind = ActorKind::kVehicle;
  Vec2 point;                 // [m] ego centre at the time (map frame)
  double ego_speed_mps = 0.0; // [m/s]
  double other_speed_mps = 0.0;
};

class PhysicsWorld {
 public:
  PhysicsWorld(const VehicleParams& params, const Pose2& start, double start_speed_mps);
  ~PhysicsWorld();
  PhysicsWorld(const PhysicsWorld&) = delete;
  PhysicsWorld& operator=(const PhysicsWorld&) = delete;

  /// Mirrors the actors: creates bodies for new ones, moves the known ones to
  /// their poses, destroys those gone. `actors` is sorted by handle or not; any order.
  void MirrorActors(const std::vector<Actor>& actors);
  /// The ego's elevation [m]: contacts with actors farther above or below it than
  /// kLevelSeparation_m (a bridge) are not contacts.
  void SetEgoElevation(double z_m);

  /// Adds a static obstacle (a closed polygon, map frame), for layout collisions.
  void AddStaticObstacle(const std::vector<Vec2>& polygon);

  /// Integrates the ego over dt_s under the controls and collects contacts.
  void Step(const Controls& controls, double dt_s);

  const EgoState& ego() const { return ego_; }
  /// Contact episodes that began during the last Step (one per actor per episode).
  const std::vector<Contact>& new_contacts() const { return new_contacts_; }
  /// Number of mirrored actor bodies.
  int actor_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  EgoState ego_;
  std::vector<Contact> new_contacts_;
};

}  // namespace roadschool::vehicle
