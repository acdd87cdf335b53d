// Leaderboard-style runs through the real binary: the results file follows the
// CARLA schema, a killed run resumes, shards merge into the one-process run,
// crashing and hanging agents are recorded and the run goes on.

#include "roadschool/eval/runner.h"
#include "roadschool/eval/episode.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <fcntl.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

#include "learn/frames.h"
#include "roadschool/eval/runlog.h"
#include "roadschool/io/video.h"
#include "roadschool/learn/collect.h"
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

// every file in a folder (and below) whose name holds `part`
std::vector<std::string> FilesWith(const fs::path& dir, const std::string& part) {
  std::vector<std::string> found;
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(dir, ec)) {
    if (e.path().filename().string().find(part) != std::string::npos) found.push_back(e.path().string());
  }
  return found;
}

TEST(Eval, CrashingAndHangingAgentsAreRecordedWithWhyAndTheRunGoesOn) {
  const ScratchDir dir("runner_crash");
  const std::string suite = ShortSuite(dir);
  struct Case {
    std::string agent, status, why, timeout;
  };
  const Case cases[] = {
      {"fault:throw@1", "Failed - Agent crashed", "fault agent: thrown on purpose", "0"},
      {"fault:abort@1", "Failed - Simulation crashed", "worker process: killed by SIGABRT (Aborted) after ", "0"},
      {"fault:hang@1", "Failed - Simulation crashed", "worker process: killed at its wall-clock limit of 3 s (ran ",
       "3"},
  };
  for (const Case& c : cases) {
    const std::string out = (dir / (c.agent.substr(6, 4) + ".json")).string();
    ASSERT_EQ(Roadschool({"eval", "--suite", suite, "--agent", c.agent, "--out", out, "--jobs", "2",
                          "--route-timeout", c.timeout}),
              0)
        << c.agent;
    const json j = Load(out);
    ASSERT_EQ(j.at("_checkpoint").at("records").size(), 3u) << c.agent;
    for (const json& r : j.at("_checkpoint").at("records")) {
      EXPECT_EQ(r.at("status"), c.status) << c.agent;
      // why it crashed is kept in the record: the exception's message, or how the worker died
      const std::string why = r.at("roadschool").value("failure_message", "");
      EXPECT_EQ(why.rfind(c.why, 0), 0u) << c.agent << ": " << why;
    }
    EXPECT_EQ(j.at("entry_status"), c.status.find("Simulation") != std::string::npos ? "Crashed" : "Finished");
    // a killed worker's temporary files (the run log's PATH.tmp.PID, its record's) are removed
    EXPECT_EQ(FilesWith(dir, ".tmp."), std::vector<std::string>{}) << c.agent;
    EXPECT_EQ(FilesWith(dir, ".record.json"), std::vector<std::string>{}) << c.agent;
  }
}

// an agent whose setup fails, as a model file that cannot be read would
class SetupFails : public agents::Agent {
 public:
  agents::Track track() const override { return agents::Track::kSensors; }
  agents::SensorSpec sensors() const override { return {}; }
  void Setup(const agents::AgentConfig&) override { throw std::runtime_error("no weights in broken.pt"); }
  vehicle::Controls RunStep(const agents::Observation&, double) override { return {}; }
};

TEST(Eval, RecordsWhyAnAgentCouldNotBeSetUp) {
  agents::RegisterAgentKind("setup-fails", [](const std::string&) { return std::make_unique<SetupFails>(); },
                            "setup-fails:X");
  const io::Suite suite = io::LoadSuite(Smoke());
  RouteRun run;
  run.agent = "setup-fails:x";
  const RouteRecord r = RunRoute(suite, run);
  EXPECT_EQ(r.status, "Failed - Agent couldn't be set up");
  EXPECT_EQ(r.failure_message, "no weights in broken.pt");
  EXPECT_EQ(r.seed, suite.routes[0].seed);
  const RouteRecord back = RecordFromJson(RecordToJson(r), "test");
  EXPECT_EQ(back.failure_message, "no weights in broken.pt");
}

// An episode stepped from outside (eval::RouteEpisode: the Python Env's loop) with an agent's
// controls gives the record RunRoute gives that agent (but the wall clock).
TEST(Eval, ARouteEpisodeSteppedFromOutsideGivesRunRoutesRecord) {
  ScratchDir dir("episode");
  const io::Suite suite = io::LoadSuite(ShortSuite(dir));
  RouteRun run;
  run.route_index = 1;
  run.repetition = 1;
  run.agent = kAgent;
  const RouteRecord expected = RunRoute(suite, run);
  RouteEpisode episode(suite, run);
  auto agent = agents::MakeAgent(kAgent);
  agent->Setup({run.agent, episode.spec().id, episode.spec().seed});
  episode.Start(agent.get());
  int steps = 0;
  while (!episode.done()) {
    const agents::Observation& obs = episode.Observe();
    episode.Act(agent->RunStep(obs, obs.time_s));
    ++steps;
  }
  RouteRecord got = episode.Finish();
  EXPECT_EQ(steps, expected.steps);
  EXPECT_GT(steps, 100);
  got.duration_system_s = expected.duration_system_s;
  EXPECT_EQ(RecordToJson(got), RecordToJson(expected));
}

// the pids of the processes whose parent is `parent` and whose command line holds `word`
std::vector<pid_t> ChildrenRunning(pid_t parent, const std::string& word) {
  std::vector<pid_t> found;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(e.path() / "stat");
    std::string line;
    std::getline(stat, line);
    const size_t paren = line.rfind(')');
    if (paren == std::string::npos) continue;
    char state = 0;
    int ppid = 0;
    if (std::sscanf(line.c_str() + paren + 1, " %c %d", &state, &ppid) != 2 || ppid != parent || state == 'Z') continue;
    std::ifstream cmd(e.path() / "cmdline");
    std::string args((std::istreambuf_iterator<char>(cmd)), std::istreambuf_iterator<char>());
    if (args.find(word) != std::string::npos) found.push_back(std::stoi(name));
  }
  return found;
}

bool Alive(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return false;
  const size_t paren = line.rfind(')');
  return paren != std::string::npos && line.substr(paren + 2, 1) != "Z";
}

pid_t Start(std::vector<std::string> args) {
  args.insert(args.begin(), ROADSCHOOL_BINARY);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t quiet;
  posix_spawn_file_actions_init(&quiet);
  posix_spawn_file_actions_addopen(&quiet, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, ROADSCHOOL_BINARY, &quiet, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&quiet);
  return rc == 0 ? pid : -1;
}

// issue 27, 4: an eval parent killed (SIGKILL) or told to end (SIGTERM) leaves no worker behind
void NoWorkerOutlivesItsParent(int sig) {
  const ScratchDir dir("runner_orphans_" + std::to_string(sig));
  const std::string out = (dir / "r.json").string();
  const pid_t parent = Start({"eval", "--suite", ShortSuite(dir), "--agent", "fault:hang@0.5", "--out", out,
                              "--jobs", "2", "--route-timeout", "120", "--quiet"});
  ASSERT_GT(parent, 0);
  std::vector<pid_t> workers;
  for (int i = 0; i < 1500 && workers.size() < 2; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    workers = ChildrenRunning(parent, "eval-worker");
  }
  ASSERT_EQ(workers.size(), 2u) << "the eval started no two workers";
  // until the workers write their run logs (PATH.tmp.PID until a route ends)
  for (int i = 0; i < 500 && FilesWith(dir, ".rslog.tmp.").size() < 2; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_EQ(FilesWith(dir, ".rslog.tmp.").size(), 2u);
  kill(parent, sig);
  int status = 0;
  waitpid(parent, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig);
  for (pid_t w : workers) {
    bool alive = true;
    for (int i = 0; i < 200 && alive; ++i) {
      alive = Alive(w);
      if (alive) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    EXPECT_FALSE(alive) << "worker " << w << " still runs 2 s after its parent died";
  }
  // what was written stays valid
  EXPECT_NO_THROW(ReadResults(out));
  if (sig == SIGTERM) {
    // told to end, the parent removed its workers' temporaries and its lock
    EXPECT_EQ(FilesWith(dir, ".tmp."), std::vector<std::string>{});
    EXPECT_FALSE(fs::exists(out + ".lock"));
  }
}

TEST(Eval, NoWorkerOutlivesAKilledParent) { NoWorkerOutlivesItsParent(SIGKILL); }
TEST(Eval, NoWorkerOutlivesATerminatedParent) { NoWorkerOutlivesItsParent(SIGTERM); }

// issue 27, 9: two writers of one results file at once: the second is refused
TEST(Eval, ASecondWriterOfAResultsFileIsRefused) {
  const ScratchDir dir("runner_lock");
  const std::string suite = ShortSuite(dir);
  const std::string out = (dir / "r.json").string();
  const pid_t first = Start({"eval", "--suite", suite, "--agent", "fault:hang@0.5", "--out", out, "--route-timeout",
                             "120", "--quiet"});
  ASSERT_GT(first, 0);
  for (int i = 0; i < 1500 && ChildrenRunning(first, "eval-worker").empty(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_TRUE(fs::exists(out));
  const roadschool::testing::CliResult second = roadschool::testing::RunCli(
      "eval --suite " + suite + " --agent fault:hang@0.5 --out " + out + " --resume --route-timeout 120");
  kill(first, SIGTERM);
  int status = 0;
  waitpid(first, &status, 0);
  EXPECT_EQ(second.code, 2) << second.out;
  EXPECT_EQ(second.out.find('\n'), second.out.size() - 1) << "one line: " << second.out;
  EXPECT_NE(second.out.find("another roadschool eval is writing it (process " + std::to_string(first)),
            std::string::npos)
      << second.out;
  EXPECT_NO_THROW(ReadResults(out));
}

// issue 27, 8: --resume --retry-crashed runs the crashed routes again; --resume alone keeps them
TEST(Eval, RetryCrashedRunsTheCrashedRoutesAgain) {
  const ScratchDir dir("runner_retry");
  const std::string suite = ShortSuite(dir);
  const std::string out = (dir / "r.json").string();
  // a wall-clock limit no worker can meet: every route is killed, "Simulation crashed"
  ASSERT_EQ(Roadschool({"eval", "--suite", suite, "--agent", "idle", "--traffic", "empty", "--out", out, "--jobs",
                        "2", "--route-timeout", "0.05"}),
            0);
  for (const json& r : Load(out).at("_checkpoint").at("records")) EXPECT_EQ(r.at("status"), "Failed - Simulation crashed");
  ASSERT_EQ(Roadschool({"eval", "--suite", suite, "--agent", "idle", "--traffic", "empty", "--out", out, "--resume"}),
            0);
  for (const json& r : Load(out).at("_checkpoint").at("records")) EXPECT_EQ(r.at("status"), "Failed - Simulation crashed");
  ASSERT_EQ(Roadschool({"eval", "--suite", suite, "--agent", "idle", "--traffic", "empty", "--out", out, "--resume",
                        "--retry-crashed"}),
            0);
  const json j = Load(out);
  ASSERT_EQ(j.at("_checkpoint").at("records").size(), 3u);
  for (const json& r : j.at("_checkpoint").at("records")) {
    EXPECT_NE(r.at("status"), "Failed - Simulation crashed");
    EXPECT_NEAR(r.at("meta").at("duration_game").get<double>(), 20.0, 0.06) << "ran to the 20 s limit";
  }
  EXPECT_EQ(j.at("entry_status"), "Finished");
  // --retry-crashed alone is refused
  EXPECT_EQ(Roadschool({"eval", "--suite", suite, "--agent", "idle", "--out", (dir / "x.json").string(),
                        "--retry-crashed"}),
            2);
}

// issue 27, 7: a resume with another configuration is refused, naming what changed
TEST(Eval, ResumeRefusesAnotherConfiguration) {
  const ScratchDir dir("runner_fingerprint");
  const std::string suite = ShortSuite(dir);
  const std::string out = (dir / "r.json").string();
  // shard 7/8 of 3 routes holds none: the file, with no route run
  const std::vector<std::string> base = {"eval", "--suite", suite, "--agent", "idle", "--out", out, "--shard", "7/8"};
  ASSERT_EQ(Roadschool(base), 0);
  const json parts = Load(out).at("roadschool").at("fingerprint").at("parts");
  for (const char* k : {"suite_contents", "agent", "model_files", "track", "traffic", "repetitions", "shard", "version"}) {
    EXPECT_TRUE(parts.contains(k)) << k;
  }
  std::vector<std::string> same = base;
  same.push_back("--resume");
  ASSERT_EQ(Roadschool(same), 0);
  const auto refused = [&](std::vector<std::string> extra, const std::string& named) {
    std::string cmd;
    for (const auto& a : same) cmd += " '" + a + "'";
    for (const auto& a : extra) cmd += " '" + a + "'";
    const roadschool::testing::CliResult r = roadschool::testing::RunCli(cmd);
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("another configuration (" + named), std::string::npos) << r.out;
  };
  refused({"--traffic", "empty"}, "traffic \"per route\" -> \"empty\"");
  refused({"--repetitions", "2"}, "repetitions 1 -> 2");
  refused({"--track", "privileged"}, "track \"sensors\" -> \"privileged\"");
  // the suite edited (its contents, any byte of them)
  {
    std::ifstream in(suite);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(suite) << text << "# edited\n";
  }
  refused({}, "the suite file's contents changed");
}

TEST(Eval, TheFingerprintHoldsTheModelFilesContents) {
  const ScratchDir dir("runner_models");
  const std::string suite = ShortSuite(dir);
  const std::string a = (dir / "a.pt").string(), b = (dir / "b.pt").string();
  std::ofstream(a) << "weights a";
  std::ofstream(b) << "weights b";
  EvalOptions o;
  o.agent = "student:" + a + "," + b;
  const std::string before = Fingerprint(o, suite);
  EXPECT_EQ(FingerprintDifference(before, Fingerprint(o, suite)), "");
  std::ofstream(b) << "weights b, trained longer";
  const std::string changed = FingerprintDifference(before, Fingerprint(o, suite));
  EXPECT_EQ(changed.rfind("the model files changed", 0), 0u) << changed;
  EXPECT_NE(changed.find(b), std::string::npos) << changed;
  EXPECT_NE(nlohmann::json::parse(before).at("hash"), nlohmann::json::parse(Fingerprint(o, suite)).at("hash"));
}

// issue 27, 6: a merge knows the whole run: a missing shard is "incomplete", Started, exit 3
TEST(Eval, AMergeOfSomeShardsSaysItIsIncomplete) {
  const ScratchDir dir("runner_partial");
  const std::string suite = ShortSuite(dir);
  const std::vector<std::string> run = {"eval", "--suite", suite, "--agent", "idle", "--traffic", "empty"};
  const auto shard = [&](const std::string& name, const std::string& which) {
    std::vector<std::string> args = run;
    args.insert(args.end(), {"--out", (dir / name).string(), "--shard", which});
    return Roadschool(args);
  };
  ASSERT_EQ(shard("s0.json", "0/2"), 0);
  const json s0 = Load(dir / "s0.json");
  EXPECT_EQ(s0.at("roadschool").at("shards"), json::parse(R"({"count": 2, "present": [0], "run_total": 3})"));
  const std::string merged = (dir / "m.json").string();
  const roadschool::testing::CliResult r =
      roadschool::testing::RunCli("merge " + (dir / "s0.json").string() + " --out " + merged);
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("incomplete: 2 of 3 routes (shards missing: 1/2)"), std::string::npos) << r.out;
  const json m = Load(merged);
  EXPECT_EQ(m.at("entry_status"), "Started");
  EXPECT_EQ(m.at("eligible"), false);
  EXPECT_EQ(m.at("_checkpoint").at("progress"), json::array({2, 3}));
  EXPECT_EQ(m.at("roadschool").at("shards"), json::parse(R"({"count": 2, "present": [0], "run_total": 3})"));
  // the rest: complete, and the merged file says so
  ASSERT_EQ(shard("s1.json", "1/2"), 0);
  ASSERT_EQ(Roadschool({"merge", merged, (dir / "s1.json").string(), "--out", (dir / "all.json").string()}), 0);
  const json all = Load(dir / "all.json");
  EXPECT_EQ(all.at("entry_status"), "Finished");
  EXPECT_EQ(all.at("_checkpoint").at("progress"), json::array({3, 3}));
  EXPECT_EQ(all.at("roadschool").at("shards"), json::parse(R"({"count": 2, "present": [0, 1], "run_total": 3})"));
  // a shard of another split, or of another configuration, is refused
  ASSERT_EQ(shard("t1.json", "1/3"), 0);
  EXPECT_EQ(Roadschool({"merge", (dir / "s0.json").string(), (dir / "t1.json").string(), "--out",
                        (dir / "bad.json").string()}),
            2);
  std::vector<std::string> dense = {"eval", "--suite", suite, "--agent", "idle", "--traffic", "dense", "--out",
                                    (dir / "d1.json").string(), "--shard", "1/2"};
  ASSERT_EQ(Roadschool(dense), 0);
  const roadschool::testing::CliResult other = roadschool::testing::RunCli(
      "merge " + (dir / "s0.json").string() + " " + (dir / "d1.json").string() + " --out " + (dir / "bad.json").string());
  EXPECT_EQ(other.code, 2) << other.out;
  EXPECT_NE(other.out.find("not of the same run"), std::string::npos) << other.out;
  EXPECT_FALSE(fs::exists(dir / "bad.json"));
}

// issue 27, 10: a full disk (here a file-size limit) leaves the old file and no temporary
TEST(Eval, AFailedWriteLeavesTheOldFileAndNoTemporary) {
  const ScratchDir dir("runner_full");
  const std::string path = (dir / "r.json").string();
  Results results;
  results.suite = "s";
  results.agent = "idle";
  results.track = "sensors";
  WriteResults(path, results);
  const std::string before = Load(path).dump();
  for (int i = 0; i < 200; ++i) {
    RouteRecord r = FailedRecord(i, RouteId(i, 0), "route", 0, "grid", "clear_noon", 100.0, "Simulation crashed", 1.0);
    results.records.push_back(r);
  }
  struct rlimit old {};
  getrlimit(RLIMIT_FSIZE, &old);
  struct rlimit small = old;
  small.rlim_cur = 4096;
  signal(SIGXFSZ, SIG_IGN);
  setrlimit(RLIMIT_FSIZE, &small);
  std::string error;
  try {
    WriteResults(path, results);
  } catch (const InputError& e) {
    error = e.what();
  }
  setrlimit(RLIMIT_FSIZE, &old);
  signal(SIGXFSZ, SIG_DFL);
  EXPECT_EQ(error.rfind(path + ": writing failed (File too large)", 0), 0u) << error;
  EXPECT_EQ(Load(path).dump(), before);
  EXPECT_EQ(FilesWith(dir, ".tmp."), std::vector<std::string>{});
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

// counts what the runner calls, in order
class CountingObserver : public agents::StepObserver {
 public:
  void OnStart(const sim::WorldModel&) override { calls += "S"; }
  void BeforeAct(const sim::WorldModel&, const sim::WorldState& s) override {
    ++acts;
    if (s.step != steps) calls += "!";  // BeforeAct sees the state before the step's act
  }
  void OnStep(const agents::StepContext& step) override {
    ++steps;
    if (step.state.step != steps || acts != steps) calls += "?";
    for (const std::string& e : step.events) events.push_back(e);
  }
  void OnEnd(const agents::EpisodeEnd& end) override {
    calls += "E";
    failure = end.failure;
  }
  std::string calls, failure;
  int64_t acts = 0, steps = 0;
  std::vector<std::string> events;
};

// eval records a dataset and a video with no wiring of its own: observers attached to RunRoute
TEST(RunRoute, CallsTheObserversAfterEveryStepDatasetAndVideoIncluded) {
  const ScratchDir dir("runner_observers");
  const io::Suite suite = io::LoadSuite(ShortSuite(dir));
  RouteRun run;
  run.agent = "fault:throw@2";  // idles, then crashes: the observers still end
  run.run_log = (dir / "run.rslog").string();
  learn::EpisodeMeta meta;
  meta.suite = suite.name, meta.agent = "teacher";
  learn::DatasetRecorder dataset((dir / "data" / "episode.h5").string(), meta, learn::DatasetRecorder::Views(""), 1);
  io::VideoRecorder video((dir / "run.mp4").string(), run.agent);
  CountingObserver count;
  const RouteRecord r = RunRoute(suite, run, {&count, &dataset, &video});
  EXPECT_EQ(r.end_reason, "Agent crashed");
  ASSERT_GT(r.steps, 30);
  EXPECT_EQ(count.calls, "SE");
  EXPECT_EQ(count.steps, r.steps);
  EXPECT_EQ(count.failure, "Agent crashed");
  // a frame and a labelled sample a step, the agent marked as the driver
  EXPECT_EQ(dataset.frames(), r.steps);
  EXPECT_EQ(dataset.student_frames(), r.steps);
  const learn::FrameSet f = learn::LoadFrames({(dir / "data").string()}, 0, 256, 144);
  ASSERT_EQ(f.size(), r.steps);
  EXPECT_EQ(f.episode_files.size(), 1u);
  EXPECT_EQ(io::ProbeVideo((dir / "run.mp4").string()).frames, r.steps);
  // the run log, an observer too, has every step
  RunLogReader log(run.run_log);
  RunLogStep step;
  int64_t logged = 0;
  while (log.Next(&step)) ++logged;
  EXPECT_EQ(logged, r.steps);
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
