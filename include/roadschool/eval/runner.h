#pragma once
// Leaderboard-style runs: every route of a suite (x repetitions) with one
// agent, each in a worker process of its own (libsumo holds one simulation
// per process), results written atomically after each route, resumable,
// shardable. A route inside a worker: RunRoute.

#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "roadschool/agents/agent.h"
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
  std::string video;        // the route's video, written by the caller's StepHook ("" = none)
  std::string traffic;      // overrides the route's density (empty | regular | dense; "" = the suite's)
  std::string rules;        // the rule set's name (eval::Rules; "" = the default)
};

/// Called after every step of RunRoute (for videos and live views).
using StepHook = std::function<void(const sim::WorldModel&, const sim::WorldState&, const Criteria&,
                                    const agents::Agent&, const agents::AgentDriver&)>;

/// Runs one route in this process and scores it.
RouteRecord RunRoute(const io::Suite& suite, const RouteRun& run, const StepHook& hook = {});

/// CARLA's route id for a route index and repetition.
std::string RouteId(int route_index, int repetition);

struct EvalOptions {
  std::string suite_file;
  std::string agent;
  std::string out;                 // results JSON; run logs go to OUT without .json + ".logs/"
  agents::Track track = agents::Track::kSensors;
  int jobs = 1;                    // worker processes at once
  bool resume = false;             // continue `out`, skipping finished routes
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

/// Runs the evaluation; progress lines go to `log`. Returns the exit code.
int RunEval(const EvalOptions& options, std::ostream& log);

/// Joins shard results into one file (records by index; the shards must not
/// overlap and must be of the same suite and agent).
Results MergeResults(const std::vector<std::string>& files);

}  // namespace roadschool::eval
