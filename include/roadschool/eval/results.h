#pragma once
// Results in the CARLA Leaderboard's checkpoint schema (_checkpoint.records,
// _checkpoint.global_record, _checkpoint.progress, entry_status, eligible,
// sensors, labels, values), plus our own keys under "roadschool" (per record:
// success, comfort, time to collision, typed events, end reason, seed, run
// log; per file: suite, agent, track, the resolved config, versions).
// Schema: docs/results.md.

#include <cstdint>
#include <string>
#include <vector>

#include "roadschool/agents/agent.h"
#include "roadschool/eval/criteria.h"

namespace roadschool::eval {

/// What became of one scenario event of a route (sim::EventStatus, with its place).
struct ScenarioRecord {
  std::string type;            // the CARLA Leaderboard 2.0 scenario type
  double at_m = 0.0;           // [m] along the route
  double trigger_m = 0.0;      // [m] along the route (or < 0 when triggered on time)
  bool triggered = false;
  double triggered_s = -1.0;   // [s] simulated
  bool placed = false;         // its actors were in the simulation
  std::string outcome;         // the event's own verdict ("made room", "failed to yield", ...)
  std::string mode;            // at a choice point, the way the ego took ("left" | "right"), or ""
  bool collided = false;       // the ego hit one of the event's actors
  bool choice = false;         // a choice point: an obstacle that may be passed on either side (side: either)
};

/// The records' scenario events from a model and what the run made of them (`status` may be
/// empty: a route that never ran).
std::vector<ScenarioRecord> ScenarioRecords(const sim::WorldModel& model, const std::vector<sim::EventStatus>& status);

struct RouteRecord {
  int index = -1;               // position in the run: route index x repetitions + repetition
  std::string route_id;         // CARLA's form: "RouteScenario_<route index>_rep<repetition>"
  std::string route_name;       // the suite's route id
  int repetition = 0;
  std::string town;             // map name
  std::string weather;          // visual condition
  std::string status = "Started";  // Perfect | Completed | Failed[ - reason]
  std::vector<Event> events;
  Scores scores;
  double route_length_m = 0.0;
  double duration_game_s = 0.0;    // simulated
  double duration_system_s = 0.0;  // wall clock
  // ours
  bool success = false;            // completed with no infraction but min speed (Bench2Drive's rule)
  double distance_m = 0.0;         // driven
  double infractions_per_km = 0.0; // penalised infractions per km driven along the route
  Comfort comfort;
  double min_ttc_s = -1.0;         // < 0: no closing situation seen
  std::string end_reason;
  uint64_t seed = 0;
  std::string run_log;             // path of the route's run log
  std::string video;               // path of its video, if recorded
  int64_t steps = 0;
  std::string failure_message;     // why a route crashed or could not start (the exception, the signal), or ""
  std::vector<ScenarioRecord> scenarios;  // the route's events
  std::string teacher_style;       // the teacher's style this episode (planner::StyleName), "" for none
  std::string scenario_name;       // as read from a file; written: the first event's type, else this, else the route id
};

/// Fills status, success and infractions per km from events and scores.
void Finalize(RouteRecord* r, const std::string& failure_message = "");

/// A record of a route that never ran to its end (crash, hang).
RouteRecord FailedRecord(int index, const std::string& route_id, const std::string& route_name, int repetition,
                         const std::string& town, const std::string& weather, double route_length_m,
                         const std::string& failure_message, double duration_system_s);

struct Results {
  std::string suite;        // suite name
  std::string suite_file;
  std::string agent;
  std::string track;        // sensors | privileged
  std::string rules;        // the rule set's name (eval::Rules)
  std::vector<std::string> sensors;  // the agent's sensors, as the Leaderboard's icons (SensorIcons)
  int total = 0;            // routes x repetitions this file is for (its shard's, or the whole run's once merged)
  std::vector<RouteRecord> records;  // sorted by index
  std::string config_json;  // the resolved run config, as JSON text
  // the whole run this file is part of
  int shard_count = 1;              // N of --shard i/N
  std::vector<int> shards = {0};    // the shards whose routes this file holds (all 0..N-1 once merged)
  int run_total = 0;                // routes x repetitions of the whole run, all shards (0: = total)
  std::string fingerprint_json;     // what decides a route's outcome: {"hash", "parts"} ("": unknown)
  std::string entry_status; // as read from a file (Finished | Started | Crashed); ToJson derives its own
};

/// An agent's sensors as the Leaderboard writes them (leaderboard_evaluator.py's sensors_to_icons):
/// "carla_camera" per camera, "carla_radar", and "carla_gnss", "carla_imu", "carla_speedometer"
/// for the measurements every agent gets (route target in its own frame, speed); a privileged
/// agent's list is ["privileged"] (it reads the world state, which no CARLA sensor gives), and a
/// bird's-eye view adds "roadschool_bev".
std::vector<std::string> SensorIcons(const agents::SensorSpec& sensors);

/// Bench2Drive's metric_info.json of a route (tools/efficiency_smoothness_benchmark.py reads it from
/// METRIC_DIR/<save_name>/metric_info.json): per step, keyed by step, the ego's acceleration,
/// angular velocity, forward and right vectors, location and rotation as CARLA's actor API gives
/// them (CARLA's left-handed frame: y = -our y; degrees, deg/s).
std::string MetricInfoJson(const std::vector<MotionSample>& motion);

/// The Leaderboard's JSON of these results (records sorted, global record computed).
std::string ToJson(const Results& results);
/// Reads a results file written by ToJson; throws InputError naming the file
/// (and the record and key for a value that is not finite or out of range).
Results ReadResults(const std::string& path);
/// Writes atomically: a temporary file, then rename (the temporary is removed if that fails).
void WriteResults(const std::string& path, const Results& results);

/// Record <-> JSON text, for worker processes.
std::string RecordToJson(const RouteRecord& r);
RouteRecord RecordFromJson(const std::string& text, const std::string& source);

/// The global record's figures, as the Leaderboard computes them.
struct Summary {
  double driving_score = 0.0, route_completion = 0.0, infraction_penalty = 0.0;
  double success_rate = 0.0;        // share of records with success
  double infractions_per_km = 0.0;  // penalised infractions per km driven along routes
  double km_driven = 0.0;
  int records = 0;
  std::string status;               // Perfect | Completed | Failed
};
Summary Summarize(const Results& results);

/// Writes `text` to `path` atomically (PATH.tmp.PID in the same folder, then rename; SIGTERM and
/// SIGINT wait until it is done). Any failure removes the temporary and throws InputError naming
/// `path`.
void WriteFileAtomic(const std::string& path, const std::string& text);

}  // namespace roadschool::eval
