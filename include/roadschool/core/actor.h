#pragma once
// The other road users as every module past traffic/ sees them.

#include <cstdint>
#include <string>
#include <vector>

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

/// What an actor is there for (privileged knowledge: the teacher reads it, students never do).
enum class ActorRole : uint8_t {
  kTraffic = 0,    // background traffic and pedestrians, driven by SUMO
  kObstacle = 1,   // stands for the whole run: a parked car, an accident, roadworks (may be driven round)
  kScenario = 2,   // a scenario event's actor that misbehaves (cuts in, brakes hard, runs a red, steps out)
  kEmergency = 3,  // an emergency vehicle with its siren on: make room for it
};
inline const char* ActorRoleName(ActorRole r) {
  switch (r) {
    case ActorRole::kObstacle: return "obstacle";
    case ActorRole::kScenario: return "scenario";
    case ActorRole::kEmergency: return "emergency";
    default: return "traffic";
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
  ActorRole role = ActorRole::kTraffic;
};

/// Things farther apart in height than this do not meet (a bridge and the road under it). [m]
inline constexpr double kLevelSeparation_m = 3.0;

/// What a traffic light shows one link (a lane's movement through the junction). Decoded once,
/// at the traffic border, from SUMO's signal letters (traffic::DecodeSignalLetter); every
/// module past traffic/ reads this. Meanings: SUMO's "Signal state definitions" (docs/sumo.md).
enum class Light : uint8_t {
  kRed,            // 'r' red: stop
  kRedAmber,       // 'u' red+amber: green comes next, but stop (vehicles may not drive yet)
  kAmber,          // 'y' amber: stop unless too close to stop ("has to brake anyway")
  kAmberPriority,  // 'Y' amber of a priority stream: as kAmber for roadschool
  kGreenMinor,     // 'g' green without priority: go, yielding to priority foes
  kGreenPriority,  // 'G' green with priority: go
  kGreenStop,      // 's' green right-turn arrow: stop at the line, then go yielding
  kOffBlinking,    // 'o' off, amber blinking: go, yielding (as a yield sign)
  kOff,            // 'O' off, no signal: go with right of way; also a link with no light
};

/// The lamp a signal head lights for a link.
enum class LightColour : uint8_t { kDark, kRed, kAmber, kGreen };

/// Red, red+amber: the stop line may not be passed (a red-light infraction).
inline bool MustStop(Light l) { return l == Light::kRed || l == Light::kRedAmber; }
/// Amber of either stream: stop when it can be done comfortably.
inline bool IsAmber(Light l) { return l == Light::kAmber || l == Light::kAmberPriority; }
/// Go, but give way to priority foes (green minor, the right-turn arrow after its stop, blinking).
inline bool MustYield(Light l) {
  return l == Light::kGreenMinor || l == Light::kGreenStop || l == Light::kOffBlinking;
}
/// The colour the head shows: red+amber as red (it means stop), the right-turn arrow as green,
/// blinking amber as amber, off as dark.
inline LightColour ShowsColour(Light l) {
  switch (l) {
    case Light::kRed:
    case Light::kRedAmber: return LightColour::kRed;
    case Light::kAmber:
    case Light::kAmberPriority:
    case Light::kOffBlinking: return LightColour::kAmber;
    case Light::kGreenMinor:
    case Light::kGreenPriority:
    case Light::kGreenStop: return LightColour::kGreen;
    case Light::kOff: return LightColour::kDark;
  }
  return LightColour::kDark;
}

/// One traffic light (a SUMO traffic-light logic) at one step.
struct LightState {
  std::string id;
  std::vector<Light> state;    // per link index
  double next_switch_s = 0.0;  // [s] simulation time of its next phase change
};

}  // namespace roadschool
