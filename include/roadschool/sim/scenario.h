#pragma once
// A route of a suite, as the suite file states it (io/ parses the YAML).

#include <cstdint>
#include <string>
#include <vector>

#include "roadschool/core/types.h"
#include "roadschool/traffic/traffic.h"

namespace roadschool::sim {

/// A place on the network: an edge (with an optional position on it) or a map point.
struct Place {
  std::string edge;      // edge id; empty when given as a point
  double pos_m = -1.0;   // [m] along the edge; < 0: the default for its role
  bool has_xy = false;
  Vec2 xy;               // [m] map point, snapped to the nearest car lane
  int lane = -1;         // the lane index on the edge (0 = rightmost) a route starts on; < 0: the one
                         // needing the fewest lane changes
  std::string source;    // "file:line: key" where it is given, for messages
};

/// The longest simulated time limit a suite may give a route (one day); the
/// suite loader refuses more, and eval's wall-clock limit is bounded by it.
inline constexpr double kMaxTimeLimit_s = 86400.0;

/// How long a route may take.
struct TimeLimit {
  /// "leaderboard": the rule set's route timeout (eval::ApplyRules; without one, or with the
  /// suite's own numbers, int(seconds_per_m * length + initial_s), the CARLA Leaderboard 1.0's:
  /// SECONDS_GIVEN_PER_METERS = 0.8, INITIAL_SECONDS_DELAY = 5.0); "fixed": `fixed_s`.
  std::string policy = "leaderboard";
  double seconds_per_m = 0.8;  // [s/m]
  double initial_s = 5.0;      // [s]
  double fixed_s = 0.0;        // [s] for policy "fixed"
};

/// Background traffic density names and what they mean, per km of car lane.
/// empty 0, regular 5, dense 12 vehicles; pedestrians per km of sidewalk:
/// none 0, low 2, regular 5, high 12.
double VehiclesPerLaneKm(const std::string& density);
double PedestriansPerSidewalkKm(const std::string& density);

/// The visual conditions a route may name (the renderer draws each).
inline constexpr const char* kConditions[] = {"clear_noon", "clear_morning", "cloudy", "sunset",
                                              "wet_sunset", "night", "fog", "rain"};

/// A scenario event a route meets (docs/suites.md lists every type and key). Types are the
/// CARLA Leaderboard 2.0's scenario types, so that tools grouping by them (Bench2Drive's
/// abilities) work on our results. Events trigger on the ego's distance along its route or on
/// simulated time, never on wall-clock time.
struct ScenarioEvent {
  std::string type;              // a CARLA Leaderboard 2.0 scenario type (ScenarioTypes())
  double at_m = -1.0;            // [m] along the route: where it happens (the obstacle, the brake, the junction)
  double trigger_route_m = -1.0; // [m] along the route: the ego's front passing here starts it (< 0: the type's default)
  double trigger_time_s = -1.0;  // [s] simulated time that starts it instead (< 0: not by time)
  std::string side;              // "left" | "right" where the type has a side ("": its default)
  double speed_mps = -1.0;       // [m/s] the event actor's speed (< 0: the type's default)
  double decel_mps2 = -1.0;      // [m/s^2] HardBreakRoute's deceleration (< 0: default)
  double distance_m = -1.0;      // [m] how far from the ego the actor starts (< 0: the type's default)
  double gap_m = -1.0;           // [m] a cut-in's gap ahead of the ego's front (< 0: default)
  double duration_s = -1.0;      // [s] how long the actor stands / the brake holds (< 0: default)
  std::string source;            // "file:line: events[i]" where it is given, for messages
};

/// What every event type is, in one table (sim/events.cc): its name and the keys it takes.
struct ScenarioType {
  const char* name;
  const char* summary;  // what happens, one line
  const char* keys;     // the keys it takes besides type, at and trigger, space-separated
};
const std::vector<ScenarioType>& ScenarioTypes();
const ScenarioType* FindScenarioType(const std::string& name);

struct RouteSpec {
  std::string id;
  std::string map;           // map name (maps/) or a path to a .net.xml
  std::string net_file;      // resolved network file
  Place start, end;
  std::vector<Place> waypoints;  // passed through in order, between start and end
  std::string traffic = "regular";  // empty | regular | dense | custom
  int vehicles = -1;                // explicit vehicle count (custom), else from density
  std::vector<traffic::Flow> flows;
  std::string pedestrians = "low";  // none | low | regular | high | custom
  int pedestrian_count = -1;        // explicit count (custom), else from density
  uint64_t seed = 1;
  std::string condition = "clear_noon";  // visual condition, for the renderer
  TimeLimit time_limit;
  std::vector<ScenarioEvent> events;  // scenario events, in the order given
  /// The teacher's per-episode style (planner/style.h): "" none, "random", or "side=left,gap=0.8,...".
  std::string teacher_style;
  /// Signals whose programs never switch (map/signals.h): "as_is" (warned of at load) or
  /// "default_timing" (SUMO's default program instead).
  std::string signals = "as_is";
  std::string source;  // "file:line" where the route is defined, for messages
};

}  // namespace roadschool::sim
