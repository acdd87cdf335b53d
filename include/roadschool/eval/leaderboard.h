#pragma once
// The leaderboard: results files ranked by driving score, as a markdown table
// (for terminals and READMEs) and a static HTML page with charts and links
// to route videos.

#include <string>
#include <vector>

namespace roadschool::eval {

struct LeaderboardFiles {
  std::string markdown;  // DIR/leaderboard.md
  std::string html;      // DIR/index.html
};

/// Reads the results files, writes both pages into `out_dir` (atomically) and
/// returns their paths; `table` receives the markdown table.
LeaderboardFiles WriteLeaderboard(const std::vector<std::string>& result_files, const std::string& out_dir,
                                  std::string* table);

}  // namespace roadschool::eval
