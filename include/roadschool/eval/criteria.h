#pragma once
// Detection apart from scoring: criteria watch each step and emit typed
// events (time, place, actor); one table per rule set (criteria.cc: kRuleSets)
// turns events into the infraction penalty, as the CARLA Leaderboard's
// statistics manager does.

#include <array>
#include <string>
#include <vector>

#include "roadschool/sim/world.h"

namespace roadschool::eval {

/// Event types, one per CARLA Leaderboard infraction list.
enum class EventType {
  kCollisionPedestrian,  // collisions_pedestrian
  kCollisionVehicle,     // collisions_vehicle
  kCollisionStatic,      // collisions_layout
  kRedLight,             // red_light
  kStopSign,             // stop_infraction
  kOutsideRouteLanes,    // outside_route_lanes (a percentage)
  kMinSpeed,             // min_speed_infractions (a percentage)
  kRouteDeviation,       // route_dev (fails the route)
  kVehicleBlocked,       // vehicle_blocked (fails the route)
  kRouteTimeout,         // route_timeout (fails the route)
  kYieldEmergency,       // yield_emergency_vehicle_infractions (YieldToEmergencyVehicle's test)
  kScenarioTimeout,      // scenario_timeouts (an event the ego did not get past in time)
  kCount
};

/// How an event type weighs on the infraction penalty.
enum class PenaltyKind {
  kFactor,            // the penalty is multiplied by `factor` per event
  kPercentIncreases,  // multiplied by 1 - (1 - factor) * value / 100 (value: % of the route)
  kPercentDecreases,  // multiplied by 1 - (1 - factor) * (1 - value / 100) (value: %, ideally 100)
  kUnused,            // recorded (or not measured), not scored
  kFailure,           // no penalty: the route fails with `failure` as its status
};

struct PenaltyRule {
  EventType type;
  const char* name;     // the infraction list's key in CARLA's results JSON
  PenaltyKind kind;
  double factor;        // see PenaltyKind
  const char* failure;  // for kFailure: the status suffix, e.g. "Agent got blocked"
};

using PenaltyTableT = std::array<PenaltyRule, static_cast<size_t>(EventType::kCount)>;

/// A scoring rule set, named after its source: the penalties, the minimum-speed criterion, the
/// route timeout and the blocked limit. The constants of every set are in one table,
/// criteria.cc's kRuleSets, each with its source (repository, branch, file); docs/results.md
/// lists them.
struct RuleSet {
  const char* name;              // "leaderboard-1.0" | "leaderboard-2.0" | "bench2drive"
  const char* source;            // where the constants come from
  PenaltyTableT penalties;       // per event type
  bool min_speed_measured;       // false: no minimum-speed criterion (Leaderboard 1.0)
  int min_speed_checkpoints;     // MinimumSpeedRouteTest's checkpoints: the route in this many parts
  bool min_speed_every_checkpoint;  // an event at every checkpoint (Bench2Drive), or only below 100%
  double timeout_s_per_m;        // [s/m] route timeout int(s_per_m x route length + initial_s) ...
  double timeout_initial_s;      // [s] ... or, with timeout_speed_fraction > 0, its start value
  double timeout_speed_fraction; // > 0: + d / (fraction x speed limit) per metre d advanced (RouteTimeoutBehavior)
  double blocked_s;              // [s] below 0.1 m/s this long fails the route
};

/// The rule set of this name; throws InputError naming the known ones.
const RuleSet& Rules(const std::string& name);
/// The default, "leaderboard-1.0" (docs/results.md says why).
const RuleSet& DefaultRules();
/// The names of every rule set, in the table's order.
std::vector<std::string> RuleSetNames();
/// Puts the rule set's route timeout and blocked limit into `model`. A suite's own time limit
/// (policy fixed, or its own seconds_per_m / initial_s) is kept.
void ApplyRules(const RuleSet& rules, sim::WorldModel* model);

/// The default rule set's table row of an event type (names and failures are the same in
/// every set).
const PenaltyRule& Rule(EventType type);
const PenaltyTableT& PenaltyTable();

struct Event {
  EventType type = EventType::kCollisionVehicle;
  double time_s = 0.0;     // [s] simulation time
  Vec2 position;           // [m] ego centre
  ActorHandle actor = -1;  // the other party, for collisions
  double value = 0.0;      // percentage for the percentage events, metres outside for outside lanes
  std::string message;     // as CARLA words it (tools parse some of them)
};

struct Scores {
  double route = 0.0;     // route completion, 0-100
  double penalty = 1.0;   // infraction penalty, 0-1
  double composed = 0.0;  // driving score = route x penalty
};

/// Scores of a route from its events and completion (percent), under a rule set.
Scores ScoreRoute(const std::vector<Event>& events, double route_completion,
                  const RuleSet& rules = DefaultRules());

/// Comfort, in the spirit of Bench2Drive's smoothness: 1 s windows of the
/// smoothed signals, a window is comfortable when all stay within bounds
/// (longitudinal accel [-4.05, 2.40] m/s^2, |lateral accel| <= 4.89 m/s^2,
/// |jerk| <= 8.37 m/s^3, |yaw rate| <= 0.95 rad/s).
struct Comfort {
  double comfortable_fraction = 1.0;  // share of windows within all bounds
  double max_lon_accel_mps2 = 0.0;
  double min_lon_accel_mps2 = 0.0;
  double max_abs_lat_accel_mps2 = 0.0;
  double max_abs_jerk_mps3 = 0.0;
  double max_abs_yaw_rate_radps = 0.0;
};

struct CriteriaConfig {
  double stop_zone_m = 4.0;            // [m] before a stop line where the ego must stop
  double stop_speed_mps = 0.1;         // [m/s] what counts as stopped
  double ttc_range_m = 60.0;           // [m] actors this far ahead count for time to collision
};

/// One step of the ego's motion as the criteria saw it (for Bench2Drive's metric_info.json).
struct MotionSample {
  int64_t step = 0;
  float x_m = 0, y_m = 0, z_m = 0, yaw_rad = 0;  // footprint centre, map frame (x east, y north)
  float lon_accel_mps2 = 0, lat_accel_mps2 = 0;  // [m/s^2] along the heading, to the left
  float yaw_rate_radps = 0;                      // [rad/s] counter-clockwise
};

/// Watches one episode.
class Criteria {
 public:
  explicit Criteria(const sim::WorldModel& model, const RuleSet& rules = DefaultRules(), CriteriaConfig config = {});
  /// The criteria keep a reference to the model: a temporary one would dangle.
  explicit Criteria(const sim::WorldModel&& model, const RuleSet& rules = DefaultRules(), CriteriaConfig config = {}) = delete;
  /// After each step.
  void Update(const sim::WorldState& state);
  /// After the last step: the end-of-route events (failures, percentages).
  void Finish(const sim::WorldState& state);

  const std::vector<Event>& events() const { return events_; }
  /// Events emitted by the last Update (or Finish).
  size_t new_events_begin() const { return new_begin_; }
  double route_completion() const;  // percent
  Comfort comfort() const;
  double min_ttc_s() const { return min_ttc_s_; }  // infinity if never closing
  double outside_m() const { return outside_m_; }
  /// Every step's motion, in order.
  const std::vector<MotionSample>& motion() const { return motion_; }

 private:
  void Emit(EventType type, const sim::WorldState& s, ActorHandle actor, double value, std::string message);
  /// The scenario events' own tests: an emergency vehicle not let by, an event not got past.
  void ScenarioOutcomes(const sim::WorldState& s);
  void MinSpeedCheckpoint(const sim::WorldState& s);
  bool OnRouteLanes(Vec2 p, double route_s) const;
  Light LightAt(const map::JunctionEntry& j, const sim::WorldState& s) const;

  const sim::WorldModel& model_;
  const RuleSet& rules_;
  CriteriaConfig config_;
  std::vector<char> reported_;  // per scenario event: its outcome is an event already
  std::vector<Event> events_;
  size_t new_begin_ = 0;
  std::vector<int> route_lanes_;    // car lanes of the route's edges and junctions
  std::vector<int> light_index_;    // per junction entry: index into WorldState::lights, or -1
  std::vector<double> stop_min_speed_;  // per junction entry: lowest speed in its stop zone
  std::vector<char> entered_;       // per junction entry: the ego's front has passed it
  double prev_front_s_ = 0.0;
  Vec2 prev_pos_;
  bool first_ = true;
  double outside_m_ = 0.0, driven_m_ = 0.0;
  bool completed_ = false;
  double progress_m_ = 0.0;
  // min speed checkpoints (MinimumSpeedRouteTest)
  double checkpoint_s_ = 0.0;       // [m] route progress at the last checkpoint
  double ego_speed_sum_ = 0.0, traffic_speed_sum_ = 0.0;
  int speed_samples_ = 0;           // steps with background vehicles
  // comfort signals, per step
  std::vector<float> lon_accel_, lat_accel_, yaw_rate_;
  std::vector<MotionSample> motion_;
  double min_ttc_s_;
};

/// The CARLA-style one-line message for an event type.
std::string EventName(EventType type);

}  // namespace roadschool::eval
