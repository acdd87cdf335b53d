// Results as the CARLA tools read them: the fields the Leaderboard's merge
// (scripts/merge_statistics.py, StatisticsManager.validate_and_write_statistics)
// and resume (RouteIndexer.validate_and_resume) read, the rule set's name, the
// crash reasons, and Bench2Drive's metric_info.json beside every run log.

#include "roadschool/eval/results.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "roadschool/eval/runlog.h"
#include "test_util.h"

namespace roadschool::eval {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using roadschool::testing::ScratchDir;

json Load(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

int Roadschool(const std::string& args) {
  const std::string cmd = std::string(ROADSCHOOL_BINARY) + " " + args + " >/dev/null 2>&1";
  return WEXITSTATUS(std::system(cmd.c_str()));
}

// the smoke routes with a 20 s limit (400 steps each)
std::string ShortSuite(const fs::path& dir) {
  std::ifstream in(roadschool::testing::Source("scenarios/smoke.yaml"));
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  text.replace(text.find("defaults:"), 9, "defaults:\n  time_limit: {policy: fixed, seconds: 20}");
  const fs::path p = dir / "short.yaml";
  std::ofstream(p) << text;
  return p.string();
}

// What the Leaderboard's merge and resume check, as its code reads them (master):
// sensors non-empty ("Missing 'sensors' data" makes the entry Invalid), entry_status one of
// ENTRY_STATUS_VALUES with eligible from ELIGIBLE_VALUES, progress [n, n] with n records,
// no record 'Started', route ids RouteScenario_<int>_rep<int>, values and global_record there.
void ExpectTheLeaderboardAccepts(const json& j) {
  ASSERT_TRUE(j.at("sensors").is_array());
  EXPECT_FALSE(j.at("sensors").empty());
  for (const json& s : j.at("sensors")) EXPECT_TRUE(s.is_string());
  const std::map<std::string, bool> eligible = {
      {"Started", false}, {"Finished", true}, {"Rejected", false}, {"Crashed", false}, {"Invalid", false}};
  ASSERT_TRUE(eligible.count(j.at("entry_status").get<std::string>()));
  EXPECT_EQ(j.at("eligible").get<bool>(), eligible.at(j.at("entry_status").get<std::string>()));
  EXPECT_EQ(j.at("entry_status"), "Finished");
  const json& cp = j.at("_checkpoint");
  ASSERT_EQ(cp.at("progress").size(), 2u);
  EXPECT_EQ(cp.at("progress")[0], cp.at("progress")[1]);
  EXPECT_EQ(cp.at("progress")[0].get<size_t>(), cp.at("records").size());
  EXPECT_FALSE(cp.at("global_record").empty());
  EXPECT_FALSE(j.at("values").empty());
  for (const json& r : cp.at("records")) {
    EXPECT_NE(r.at("status"), "Started");
    const std::string id = r.at("route_id");
    const size_t rep = id.rfind("_rep");
    ASSERT_NE(rep, std::string::npos) << id;
    EXPECT_EQ(id.rfind("RouteScenario_", 0), 0u) << id;
    EXPECT_NO_THROW((void)std::stoi(id.substr(14, rep - 14))) << id;
    EXPECT_NO_THROW((void)std::stoi(id.substr(rep + 4))) << id;
  }
}

TEST(Results, SensorsAreTheLeaderboardsIcons) {
  agents::SensorSpec s;
  EXPECT_EQ(SensorIcons(s), (std::vector<std::string>{"carla_gnss", "carla_imu", "carla_speedometer"}));
  s.cameras = 2;
  s.tele = true;
  s.radar = true;
  EXPECT_EQ(SensorIcons(s), (std::vector<std::string>{"carla_camera", "carla_camera", "carla_camera", "carla_radar",
                                                       "carla_gnss", "carla_imu", "carla_speedometer"}));
  agents::SensorSpec privileged;
  privileged.privileged = true;
  EXPECT_EQ(SensorIcons(privileged), std::vector<std::string>{"privileged"});
}

// An eval under Bench2Drive's rules and its merge: both stay Finished and eligible for the
// Leaderboard's tools, name their rule set, and every route has its metric_info.json
TEST(Results, AnEvalAndItsMergeAreAcceptedByTheLeaderboardsTools) {
  const ScratchDir dir("results_carla");
  const std::string suite = ShortSuite(dir);
  const std::string agent = "'scripted:0,0.4,0@4;0,0,1@2'";
  const std::string one = (dir / "one.json").string();
  ASSERT_EQ(Roadschool("eval --suite " + suite + " --agent " + agent + " --rules bench2drive --out " + one), 0);
  const json j = Load(one);
  ExpectTheLeaderboardAccepts(j);
  EXPECT_EQ(j.at("sensors"), json({"carla_gnss", "carla_imu", "carla_speedometer"}));  // the scripted agent's
  EXPECT_EQ(j.at("roadschool").at("rules"), "bench2drive");
  EXPECT_EQ(j.at("roadschool").at("config").at("rules"), "bench2drive");
  for (int i = 0; i < 2; ++i) {
    ASSERT_EQ(Roadschool("eval --suite " + suite + " --agent " + agent + " --rules bench2drive --out " +
                         (dir / ("s" + std::to_string(i) + ".json")).string() + " --shard " + std::to_string(i) + "/2"),
              0);
  }
  const std::string merged = (dir / "merged.json").string();
  ASSERT_EQ(Roadschool("merge " + (dir / "s0.json").string() + " " + (dir / "s1.json").string() + " --out " + merged), 0);
  const json m = Load(merged);
  ExpectTheLeaderboardAccepts(m);
  EXPECT_EQ(m.at("sensors"), j.at("sensors"));
  EXPECT_EQ(m.at("roadschool").at("rules"), "bench2drive");
  // resume keeps the rule set: another one is refused
  EXPECT_EQ(Roadschool("eval --suite " + suite + " --agent " + agent + " --rules leaderboard-2.0 --resume --out " + one), 2);
  EXPECT_EQ(Roadschool("eval --suite " + suite + " --agent " + agent + " --rules leaderboard-3.0 --out " +
                       (dir / "x.json").string()),
            2);

  // metric_info.json: METRIC_DIR/<save_name>/metric_info.json, a frame a step, CARLA's frame
  for (const json& r : j.at("_checkpoint").at("records")) {
    const fs::path log = r.at("roadschool").at("run_log").get<std::string>();
    const fs::path info = log.parent_path() / r.at("save_name").get<std::string>() / "metric_info.json";
    ASSERT_TRUE(fs::exists(info)) << info;
    std::ifstream in(info);
    const nlohmann::ordered_json frames = nlohmann::ordered_json::parse(in);  // in the file's order
    ASSERT_EQ(frames.size(), 400u);
    RunLogReader reader(log.string());
    RunLogStep step;
    int n = 0;
    std::string previous;
    for (const auto& [key, f] : frames.items()) {
      ASSERT_TRUE(reader.Next(&step));
      EXPECT_EQ(key, std::to_string(step.step)) << "frames in step order";
      for (const char* k : {"acceleration", "angular_velocity", "forward_vector", "right_vector", "location", "rotation"}) {
        ASSERT_EQ(f.at(k).size(), 3u) << k;
      }
      // CARLA's left-handed frame: y mirrored, yaw clockwise in degrees
      EXPECT_NEAR(f["location"][0].get<double>(), step.ego.x, 1e-3);
      EXPECT_NEAR(f["location"][1].get<double>(), -step.ego.y, 1e-3);
      EXPECT_NEAR(f["rotation"][2].get<double>(), -step.ego.yaw_rad * 180.0 / M_PI, 1e-3);
      const double fx = f["forward_vector"][0], fy = f["forward_vector"][1];
      const double rx = f["right_vector"][0], ry = f["right_vector"][1];
      EXPECT_NEAR(fx, std::cos(step.ego.yaw_rad), 1e-5);
      EXPECT_NEAR(fy, -std::sin(step.ego.yaw_rad), 1e-5);
      EXPECT_NEAR(fx * rx + fy * ry, 0.0, 1e-5);
      EXPECT_NEAR(fx * ry - fy * rx, 1.0, 1e-5);  // right is clockwise of forward, seen from above (y mirrored)
      ++n;
    }
    EXPECT_EQ(n, 400);
  }
}


}  // namespace
}  // namespace roadschool::eval
