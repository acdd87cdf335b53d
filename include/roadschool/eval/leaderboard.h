#pragma once
// The leaderboard: results files ranked by driving score, as a markdown table
// (for terminals and READMEs) and a static HTML page with charts and links
// to route videos; per agent, a 95% bootstrap interval of its mean driving
// score and its success rate per driving ability (Bench2Drive's).

#include <string>
#include <vector>

#include "roadschool/eval/results.h"

namespace roadschool::eval {

struct LeaderboardFiles {
  std::string markdown;  // DIR/leaderboard.md
  std::string html;      // DIR/index.html
};

/// Reads the results files, writes both pages into `out_dir` (atomically) and
/// returns their paths; `table` receives the markdown table.
LeaderboardFiles WriteLeaderboard(const std::vector<std::string>& result_files, const std::string& out_dir,
                                  std::string* table);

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
