#pragma once
// Detection apart from scoring: criteria watch each step and emit typed
// events (time, place, actor); one table (penalties.cc) turns events into the
// infraction penalty, as the CARLA Leaderboard's statistics manager does.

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
  kCount
};

/// How an event type weighs on the infraction penalty.
enum class PenaltyKind {
  kFactor,            // the penalty is multiplied by `factor` per event
  kPercentIncreases,  // multiplied by 1 - (1 - factor) * value / 100 (value: % of the route)
  kUnused,            // recorded, not scored (the Leaderboard's current rule for min speed)
  kFailure,           // no penalty: the route fails with `failure` as its status
};

struct PenaltyRule {
  EventType type;
  const char* name;     // the infraction list's key in CARLA's results JSON
  PenaltyKind kind;
  double factor;        // see PenaltyKind
  const char* failure;  // for kFailure: the status suffix, e.g. "Agent got blocked"
};

/// The penalty table. Source: CARLA Leaderboard 2.0,
/// leaderboard/utils/statistics_manager.py (PENALTY_VALUE_DICT, PENALTY_PERC_DICT,
/// PENALTY_NAME_DICT); route_timeout as its timeout node.
const PenaltyRule& Rule(EventType type);
const std::array<PenaltyRule, static_cast<size_t>(EventType::kCount)>& PenaltyTable();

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

/// Scores of a route from its events and completion (percent).
Scores ScoreRoute(const std::vector<Event>& events, double route_completion);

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
  int min_speed_checkpoints = 10;      // route split into this many parts for min speed
  double min_speed_radius_m = 50.0;    // [m] traffic this close counts for min speed
  double ttc_range_m = 60.0;           // [m] actors this far ahead count for time to collision
};

/// Watches one episode.
class Criteria {
 public:
  explicit Criteria(const sim::WorldModel& model, CriteriaConfig config = {});
  /// The criteria keep a reference to the model: a temporary one would dangle.
  explicit Criteria(const sim::WorldModel&& model, CriteriaConfig config = {}) = delete;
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

 private:
  void Emit(EventType type, const sim::WorldState& s, ActorHandle actor, double value, std::string message);
  bool OnRouteLanes(Vec2 p) const;
  char LightAt(const map::JunctionEntry& j, const sim::WorldState& s) const;

  const sim::WorldModel& model_;
  CriteriaConfig config_;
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
  // min speed checkpoints
  int checkpoint_ = 0;
  double ego_speed_sum_ = 0.0, traffic_speed_sum_ = 0.0;
  int ego_samples_ = 0, traffic_samples_ = 0;
  // comfort signals, per step
  std::vector<float> lon_accel_, lat_accel_, yaw_rate_;
  double min_ttc_s_;
};

/// The CARLA-style one-line message for an event type.
std::string EventName(EventType type);

}  // namespace roadschool::eval
