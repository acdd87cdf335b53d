#pragma once
// Leaderboard-style runs: every route of a suite (x repetitions) with one
// agent, each in a worker process of its own (libsumo holds one simulation
// per process), results written atomically after each route, resumable,
// shardable. A route inside a worker: RunRoute.

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "roadschool/agents/agent.h"
#include "roadschool/agents/observer.h"
#include "roadschool/eval/criteria.h"
#include "roadschool/eval/results.h"
#include "roadschool/io/suite.h"

namespace roadschool::eval {

/// One route of a run: which and how.
struct RouteRun {
  int index = 0;            // route index x repetitions + repetition
  int route_index = 0;      // in the suite
  int repetition = 0;       // the seed is the route's seed + repetition
  std::string agent;
  agents::Track track = agents::Track::kSensors;
  std::string run_log;      // where to write the run log ("" = none)
  std::string video;        // the route's video, written by the caller's io::VideoRecorder ("" = none)
  std::string traffic;      // overrides the route's density (empty | regular | dense; "" = the suite's)
  std::string rules;        // the rule set's name (eval::Rules; "" = the default)
  /// At most this many steps (0: to the route's end); a run cut short is scored where it stopped
  /// (its route completion so far), its end reason "running".
  int64_t max_steps = 0;
};

/// Runs one route in this process and scores it. After every step it calls its run log
/// (RouteRun::run_log) and then `observers` (agents::StepObserver: a video, a dataset), each
/// shown the step's new events by name; OnEnd after the last step, a crash of the agent included.
RouteRecord RunRoute(const io::Suite& suite, const RouteRun& run, const agents::Observers& observers = {});
/// The same with an agent already made (not owned: a caller that keeps what its agent records);
/// RouteRun::agent names it. Checked against the run's track and set up here.
RouteRecord RunRoute(const io::Suite& suite, const RouteRun& run, agents::Agent* agent,
                     const agents::Observers& observers = {});

/// CARLA's route id for a route index and repetition.
std::string RouteId(int route_index, int repetition);

struct EvalOptions {
  std::string suite_file;
  std::string agent;
  std::string out;                 // results JSON; run logs go to OUT without .json + ".logs/"
  agents::Track track = agents::Track::kSensors;
  int jobs = 1;                    // worker processes at once
  bool resume = false;             // continue `out`, skipping finished routes
  bool retry_crashed = false;      // with resume: run again the routes that crashed (simulation or agent)
  int shard_index = 0, shard_count = 1;  // run the routes whose index % count == index
  int repetitions = 1;
  std::string exe;                 // this program (workers run `exe eval-worker ...`)
  double route_wall_limit_s = 0.0; // per route; 0: 60 s + 2 x its simulated time limit
  bool quiet = false;
  std::string videos_dir;          // a video of every route here ("" = none)
  std::string traffic;             // every route at this density ("" = each route's own)
  std::string rules;               // the scoring rule set ("" = eval::DefaultRules())
};

/// The routes of a run in this shard: (index, route index, repetition).
std::vector<RouteRun> PlanRuns(int routes, int repetitions, int shard_index, int shard_count);

/// The wall-clock limit of one route's worker: `option_s` (--route-timeout) if
/// > 0, else 60 s + 2 x the simulated limit, bounded by 60 s + 2 x
/// sim::kMaxTimeLimit_s whatever the limit (NaN and inf included).
double RouteWallLimit_s(double option_s, double time_limit_s);

/// Runs the evaluation; progress lines go to `log`. Returns the exit code. Holds OUT.lock
/// (flock) for the run: a second writer of the same results file is refused.
int RunEval(const EvalOptions& options, std::ostream& log);

/// What decides a route's outcome, as JSON {"hash", "parts": {suite contents hash, agent, model
/// files' hashes, track, traffic, repetitions, shard, dt, program version}}: a resume must match.
std::string Fingerprint(const EvalOptions& options, const std::string& suite_file);
/// The parts of two fingerprints that differ, named for a user ("" when they agree); `skip`
/// leaves a part out (merge compares shards without "shard").
std::string FingerprintDifference(const std::string& before, const std::string& now, const std::string& skip = "");

/// Joins shard results into one file (records by index). The shards must be of one run (same
/// fingerprint but the shard, same N) and must not overlap; the merged results know the whole
/// run (its route count, and which shards are there).
Results MergeResults(const std::vector<std::string>& files);
/// "" when merged results hold the whole run, else "incomplete: K of N routes (shards missing: 1/4)".
std::string Incompleteness(const Results& merged);

}  // namespace roadschool::eval
