// Leaderboard-style runs through the real binary: the results file follows the
// CARLA schema, a killed run resumes, shards merge into the one-process run,
// crashing and hanging agents are recorded and the run goes on.

#include "roadschool/eval/runner.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "roadschool/eval/runlog.h"
#include "roadschool/io/video.h"
#include "test_util.h"

extern char** environ;

namespace roadschool::eval {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using roadschool::testing::ScratchDir;

std::string Smoke() { return roadschool::testing::Source("scenarios/smoke.yaml"); }

int Roadschool(const std::vector<std::string>& args, bool quiet = true) {
  std::string cmd = ROADSCHOOL_BINARY;
  for (const auto& a : args) cmd += " '" + a + "'";
  if (quiet) cmd += " >/dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WEXITSTATUS(status);
}

json Load(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

// A short suite: the smoke routes with a 20 s time limit (the idle agent
// times out at once, the scripted one drives a little).
std::string ShortSuite(const fs::path& dir) {
  std::ifstream in(Smoke());
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  text.replace(text.find("defaults:"), 9, "defaults:\n  time_limit: {policy: fixed, seconds: 20}");
  const fs::path p = dir / "short.yaml";
  std::ofstream(p) << text;
  return p.string();
}

constexpr const char* kAgent = "scripted:0,0.4,0@4;0,0,1@2";

TEST(Eval, ResultsFollowTheLeaderboardSchema) {
  const ScratchDir dir("runner_schema");
  const std::string suite = ShortSuite(dir);
  ASSERT_EQ(Roadschool({"eval", "--suite", suite, "--agent", kAgent, "--out", (dir / "r.json").string(), "--jobs",
                        "2", "--repetitions", "2"}),
            0);
  const json j = Load(dir / "r.json");
  const json& cp = j.at("_checkpoint");
  ASSERT_EQ(cp.at("progress"), json::array({6, 6}));
  ASSERT_EQ(cp.at("records").size(), 6u);
  EXPECT_EQ(j.at("entry_status"), "Finished");
  EXPECT_EQ(j.at("eligible"), true);
  EXPECT_EQ(j.at("labels").size(), j.at("values").size());
  EXPECT_EQ(j.at("labels").at(0), "Avg. driving score");
  const json& g = cp.at("global_record");
  for (const char* k : {"scores_mean", "scores_std_dev", "infractions", "meta", "status"}) EXPECT_TRUE(g.contains(k)) << k;
  EXPECT_DOUBLE_EQ(std::stod(j.at("values").at(0).get<std::string>()), g.at("scores_mean").at("score_composed").get<double>());
  double mean = 0;
  for (size_t i = 0; i < cp.at("records").size(); ++i) {
    const json& r = cp.at("records")[i];
    EXPECT_EQ(r.at("index"), static_cast<int>(i));
    EXPECT_EQ(r.at("route_id"), "RouteScenario_" + std::to_string(i / 2) + "_rep" + std::to_string(i % 2));
    for (const char* k : {"collisions_layout", "collisions_pedestrian", "collisions_vehicle", "red_light",
                          "stop_infraction", "outside_route_lanes", "min_speed_infractions", "route_dev",
                          "vehicle_blocked", "route_timeout", "yield_emergency_vehicle_infractions",
                          "scenario_timeouts"}) {
      EXPECT_TRUE(r.at("infractions").at(k).is_array()) << k;
    }
    // the scripted agent stops after 6 s: the 20 s limit times it out
    EXPECT_EQ(r.at("status"), "Failed - Agent timed out");
    EXPECT_EQ(r.at("infractions").at("route_timeout").size(), 1u);
    const json& s = r.at("scores");
    EXPECT_NEAR(s.at("score_composed").get<double>(),
                s.at("score_route").get<double>() * s.at("score_penalty").get<double>(), 1e-5);
    mean += s.at("score_composed").get<double>() / 6;
    EXPECT_GT(r.at("meta").at("route_length").get<double>(), 100.0);
    EXPECT_NEAR(r.at("meta").at("duration_game").get<double>(), 20.0, 0.06);
    // ours: typed events and the run log, which reads back
    EXPECT_TRUE(r.at("roadschool").at("events").is_array());
    RunLogReader log(r.at("roadschool").at("run_log").get<std::string>());
    RunLogStep step;
    int steps = 0;
    while (log.Next(&step)) ++steps;
    EXPECT_EQ(steps, 400);
    EXPECT_EQ(log.header().route, r.at("scenario_name"));
  }
  EXPECT_NEAR(g.at("scores_mean").at("score_composed").get<double>(), mean, 1e-5);
  // repetitions use other seeds: same route, other traffic
  EXPECT_NE(cp.at("records")[0].at("roadschool").at("seed"), cp.at("records")[1].at("roadschool").at("seed"));
  // our reader takes it back
  const Results back = ReadResults((dir / "r.json").string());
  EXPECT_EQ(back.records.size(), 6u);
  EXPECT_EQ(back.total, 6);
}

TEST(Eval, AnExistingResultsFileIsNotOverwrittenWithoutResume) {
  const ScratchDir dir("runner_exists");
  const fs::path out = dir / "r.json";
  std::ofstream(out) << "{}";
  EXPECT_EQ(Roadschool({"eval", "--suite", ShortSuite(dir), "--agent", "idle", "--out", out.string()}), 2);
  std::ifstream in(out);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "{}");
}

TEST(Eval, ResumesAKilledRunWithoutRedoingFinishedRoutes) {
  const ScratchDir dir("runner_resume");
  const std::string suite = ShortSuite(dir);
  const std::string out = (dir / "r.json").string();
  // start a run of 6 routes, one at a time, and SIGKILL it after its first route
  std::vector<std::string> args = {ROADSCHOOL_BINARY, "eval", "--suite", suite, "--agent", kAgent, "--out", out,
                                   "--repetitions", "2", "--quiet"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid;
  ASSERT_EQ(posix_spawn(&pid, ROADSCHOOL_BINARY, nullptr, nullptr, argv.data(), environ), 0);
  json first;
  for (int i = 0; i < 600; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    try {
      first = Load(out);
      if (first.at("_checkpoint").at("records").size() >= 1) break;
    } catch (...) {
    }
  }
  kill(pid, SIGKILL);
  int status;
  waitpid(pid, &status, 0);
  const size_t done_before = first.at("_checkpoint").at("records").size();
  ASSERT_GE(done_before, 1u);
  ASSERT_LT(done_before, 6u) << "the run finished before it could be killed";
  // the file left behind is valid, and resuming completes it
  ASSERT_EQ(Roadschool({"eval", "--suite", suite, "--agent", kAgent, "--out", out, "--repetitions", "2", "--resume"}), 0);
  const json after = Load(out);
  ASSERT_EQ(after.at("_checkpoint").at("records").size(), 6u);
  EXPECT_EQ(after.at("_checkpoint").at("progress"), json::array({6, 6}));
  // the routes finished before the kill were kept, not redone (same wall time)
  for (size_t i = 0; i < done_before; ++i) {
    EXPECT_EQ(after.at("_checkpoint").at("records")[i].at("meta").at("duration_system"),
              first.at("_checkpoint").at("records")[i].at("meta").at("duration_system"));
  }
  // resuming a finished run does nothing
  ASSERT_EQ(Roadschool({"eval", "--suite", suite, "--agent", kAgent, "--out", out, "--repetitions", "2", "--resume"}), 0);
  EXPECT_EQ(Load(out).at("_checkpoint").at("records"), after.at("_checkpoint").at("records"));
}

json WithoutWallTimes(json records) {
  for (json& r : records) {
    r["meta"].erase("duration_system");
    r["roadschool"].erase("run_log");
  }
  return records;
}

TEST(Eval, ShardsMergeIntoTheOneProcessRun) {
  const ScratchDir dir("runner_merge");
  const std::string suite = ShortSuite(dir);
  const std::string one = (dir / "one.json").string();
  ASSERT_EQ(Roadschool({"eval", "--suite", suite, "--agent", kAgent, "--out", one}), 0);
  for (int i = 0; i < 2; ++i) {
    ASSERT_EQ(Roadschool({"eval", "--suite", suite, "--agent", kAgent, "--out",
                          (dir / ("s" + std::to_string(i) + ".json")).string(), "--shard", std::to_string(i) + "/2"}),
              0);
  }
  const std::string merged = (dir / "merged.json").string();
  ASSERT_EQ(Roadschool({"merge", (dir / "s1.json").string(), (dir / "s0.json").string(), "--out", merged}), 0);
  const json a = Load(one), b = Load(merged);
  EXPECT_EQ(WithoutWallTimes(a.at("_checkpoint").at("records")), WithoutWallTimes(b.at("_checkpoint").at("records")));
  EXPECT_EQ(a.at("_checkpoint").at("progress"), b.at("_checkpoint").at("progress"));
  EXPECT_EQ(a.at("_checkpoint").at("global_record").at("scores_mean"),
            b.at("_checkpoint").at("global_record").at("scores_mean"));
  EXPECT_EQ(a.at("values"), b.at("values"));
  // overlapping shards are refused
  EXPECT_EQ(Roadschool({"merge", (dir / "s0.json").string(), (dir / "s0.json").string(), "--out",
                        (dir / "bad.json").string()}),
            2);
}

TEST(Eval, CrashingAndHangingAgentsAreRecordedAndTheRunGoesOn) {
  const ScratchDir dir("runner_crash");
  const std::string suite = ShortSuite(dir);
  const std::pair<std::string, std::string> cases[] = {
      {"fault:throw@1", "Failed - Agent crashed"},
      {"fault:abort@1", "Failed - Simulation crashed"},
      {"fault:hang@1", "Failed - Simulation crashed"},
  };
  for (const auto& [agent, status] : cases) {
    const std::string out = (dir / (agent.substr(6, 4) + ".json")).string();
    ASSERT_EQ(Roadschool({"eval", "--suite", suite, "--agent", agent, "--out", out, "--jobs", "2",
                          "--route-timeout", "2"}),
              0)
        << agent;
    const json j = Load(out);
    ASSERT_EQ(j.at("_checkpoint").at("records").size(), 3u) << agent;
    for (const json& r : j.at("_checkpoint").at("records")) EXPECT_EQ(r.at("status"), status) << agent;
    EXPECT_EQ(j.at("entry_status"), status.find("Simulation") != std::string::npos ? "Crashed" : "Finished");
  }
}

TEST(Eval, WritesAVideoOfEveryRouteAndRendersRunLogsAgain) {
  const ScratchDir dir("runner_videos");
  // three routes of 2 s each: 40 frames a video
  std::ifstream in(Smoke());
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  text.replace(text.find("defaults:"), 9, "defaults:\n  time_limit: {policy: fixed, seconds: 2}");
  const std::string suite = (dir / "tiny.yaml").string();
  std::ofstream(suite) << text;
  const std::string out = (dir / "r.json").string();
  ASSERT_EQ(Roadschool({"eval", "--suite", suite, "--agent", "teacher", "--track", "privileged", "--out", out,
                        "--jobs", "2", "--videos", (dir / "videos").string()}),
            0);
  const json j = Load(out);
  for (const json& r : j.at("_checkpoint").at("records")) {
    const std::string video = r.at("roadschool").at("video").get<std::string>();
    ASSERT_TRUE(fs::exists(video)) << video;
    const io::VideoInfo info = io::ProbeVideo(video);
    EXPECT_EQ(info.frames, 40);
    EXPECT_TRUE(info.fourcc == "avc1" || info.fourcc == "h264") << info.fourcc;
    // the run log re-renders into the same number of frames, without the agent
    const std::string again = (dir / (r.at("save_name").get<std::string>() + "_replay.mp4")).string();
    ASSERT_EQ(Roadschool({"render", r.at("roadschool").at("run_log").get<std::string>(), "--out", again}), 0);
    const io::VideoInfo replay = io::ProbeVideo(again);
    EXPECT_EQ(replay.frames, 40);
    EXPECT_EQ(replay.width, info.width);
    EXPECT_EQ(replay.height, info.height);
  }
  // a run log that is not one is refused
  std::ofstream(dir / "bad.rslog") << "hello";
  EXPECT_EQ(Roadschool({"render", (dir / "bad.rslog").string(), "--out", (dir / "x.mp4").string()}), 2);
  EXPECT_FALSE(fs::exists(dir / "x.mp4"));
}

TEST(Eval, RefusesPrivilegedAgentsOnTheSensorsTrack) {
  const ScratchDir dir("runner_track");
  EXPECT_EQ(Roadschool({"eval", "--suite", ShortSuite(dir), "--agent", "teacher", "--out", (dir / "t.json").string()}),
            2);
  EXPECT_FALSE(fs::exists(dir / "t.json"));
}

TEST(Eval, RefusesBadInputWithExitTwo) {
  const ScratchDir dir("runner_bad");
  const std::string suite = ShortSuite(dir);
  EXPECT_EQ(Roadschool({"eval", "--suite", suite, "--agent", "wizard", "--out", (dir / "a.json").string()}), 2);
  EXPECT_EQ(Roadschool({"eval", "--suite", suite, "--agent", "idle", "--out", (dir / "b.json").string(), "--shard",
                        "3/2"}),
            2);
  EXPECT_EQ(Roadschool({"eval", "--suite", suite, "--agent", "idle", "--out", (dir / "c.json").string(), "--track",
                        "godmode"}),
            2);
  EXPECT_FALSE(fs::exists(dir / "a.json"));
  EXPECT_EQ(Roadschool({"eval", "--suite", suite, "--agent", "idle", "--out", (dir / "d.json").string(), "--traffic",
                        "jammed"}),
            2);
}

TEST(Eval, RunsEveryRouteAtAChosenDensity) {
  const ScratchDir dir("runner_density");
  const std::string out = (dir / "e.json").string();
  ASSERT_EQ(Roadschool({"eval", "--suite", ShortSuite(dir), "--agent", kAgent, "--out", out, "--traffic", "empty"}), 0);
  const json j = Load(out);
  EXPECT_EQ(j.at("roadschool").at("config").at("traffic"), "empty");
  // with no traffic there is nobody to compare speeds with: no minimum-speed events
  for (const json& r : j.at("_checkpoint").at("records")) {
    EXPECT_TRUE(r.at("infractions").at("min_speed_infractions").empty());
  }
}

// issue 27: with seconds: 1e308 (or NaN) a hanging agent's worker was never killed
TEST(Eval, TheRouteWallLimitIsBoundedWhateverTheSuiteSays) {
  const double bound = 60.0 + 2.0 * sim::kMaxTimeLimit_s;
  EXPECT_DOUBLE_EQ(RouteWallLimit_s(0.0, 20.0), 100.0);
  EXPECT_DOUBLE_EQ(RouteWallLimit_s(0.0, 1e308), bound);
  EXPECT_DOUBLE_EQ(RouteWallLimit_s(0.0, std::numeric_limits<double>::infinity()), bound);
  EXPECT_DOUBLE_EQ(RouteWallLimit_s(0.0, std::nan("")), bound);
  EXPECT_DOUBLE_EQ(RouteWallLimit_s(5.0, 1e308), 5.0);  // --route-timeout wins
}

}  // namespace
}  // namespace roadschool::eval
