#pragma once
// The other road users as every module past traffic/ sees them.

#include <cstdint>
#include <string>

#include "roadschool/core/types.h"

namespace roadschool {

/// What the ego can hit: background vehicles, pedestrians, or static layout.
enum class ActorKind : int { kVehicle = 0, kPedestrian = 1, kStatic = 2 };
inline const char* ActorKindName(ActorKind k) {
  switch (k) {
    case ActorKind::kPedestrian: return "pedestrian";
    case ActorKind::kStatic: return "static";
    default: return "vehicle";
  }
}

/// A stable small-integer id for an actor, given in order of first appearance.
using ActorHandle = int64_t;

/// One background actor at one step. Poses are of the footprint's centre.
struct Actor {
  ActorHandle handle = -1;
  ActorKind kind = ActorKind::kVehicle;
  Pose2 pose;               // footprint centre, yaw [rad]
  double speed_mps = 0.0;   // [m/s] along its heading
  double length_m = 0.0;    // [m] footprint, along the heading
  double width_m = 0.0;     // [m] footprint, across
  int lane = -1;            // index into the map's lanes (as SUMO places it), -1 off any lane
  double z_m = 0.0;         // [m] elevation (on a bridge), as SUMO places it
};

/// Things farther apart in height than this do not meet (a bridge and the road under it). [m]
inline constexpr double kLevelSeparation_m = 3.0;

/// One traffic light (a SUMO traffic-light logic) at one step.
struct LightState {
  std::string id;
  std::string state;           // one of rRyYgGuoOs per link index, as SUMO
  double next_switch_s = 0.0;  // [s] simulation time of its next phase change
};

}  // namespace roadschool
