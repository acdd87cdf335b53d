#pragma once
// The leaderboard: results files ranked by driving score, as a markdown table
// (for terminals and READMEs) and a static HTML page with charts and links
// to route videos; per agent, a 95% bootstrap interval of its mean driving
// score and its success rate per driving ability (Bench2Drive's); at choice points (an obstacle
// passable on either side), the modes each agent took, its collisions there and the
// total-variation distance of its modes to a reference agent's (docs/results.md).

#include <string>
#include <vector>

#include "roadschool/eval/results.h"

namespace roadschool::eval {

struct LeaderboardFiles {
  std::string markdown;  // DIR/leaderboard.md
  std::string html;      // DIR/index.html
};

/// Reads the results files, writes both pages into `out_dir` (atomically) and
/// returns their paths; `table` receives the markdown table. `reference`: the results file whose
/// agent the choice-point modes are compared with (one of `result_files`, else InputError); "":
/// the first file whose agent starts with "teacher", or none.
LeaderboardFiles WriteLeaderboard(const std::vector<std::string>& result_files, const std::string& out_dir,
                                  std::string* table, const std::string& reference = "");

/// How often each way round a choice point was taken, over an agent's records of it.
struct ModeCounts {
  int left = 0, right = 0;
  int through = 0;   // passed it straight on (into it)
  int none = 0;      // never passed it (stopped, crashed, timed out)
  int collided = 0;  // records in which the ego hit the event's actors (any mode)
  int records() const { return left + right + through + none; }
};

/// The total-variation distance between two mode distributions over {left, right, other}
/// (other: through or never passed): 0.5 * sum |p(m) - q(m)|, in [0, 1]; -1 when either has no record.
double ModeDistance(const ModeCounts& p, const ModeCounts& q);

/// Bench2Drive's five driving abilities, in its order: Overtaking, Merging, Emergency_Brake,
/// Give_Way, Traffic_Signs (tools/ability_benchmark.py of Thinklab-SJTU/Bench2Drive v0.0.4).
const std::vector<std::string>& Abilities();

/// The abilities a CARLA Leaderboard 2.0 scenario type (e.g. "ParkedObstacle") tests, by
/// Bench2Drive's table (the same file), in the order of Abilities(); a type may test two
/// (OppositeVehicleRunningRedLight: Emergency_Brake and Traffic_Signs). Empty for a name the
/// table does not have (a route id: the scenario_name of a route without events).
std::vector<std::string> AbilitiesOf(const std::string& scenario_type);

/// Bench2Drive's success of a route (its get_infraction_status): status Completed or Perfect, and
/// no infraction but minimum speed.
bool Bench2DriveSuccess(const RouteRecord& record);

}  // namespace roadschool::eval
