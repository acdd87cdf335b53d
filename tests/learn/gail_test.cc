// GAIL: an iteration on a toy problem moves the policy toward the expert (D above chance first);
// the infractions' cost against the Leaderboard's table; rollout files and the CSV read back; a
// closed-loop run on the smoke suite killed mid-way resumes to the uninterrupted run's log, and its
// student drives as student:; bad input is one line, exit 2.

#include "roadschool/learn/gail.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>

#include "learn/gail_learner.h"
#include "roadschool/core/process.h"
#include "roadschool/learn/student.h"
#include "test_util.h"

namespace roadschool::learn {
namespace {

namespace fs = std::filesystem;
using roadschool::testing::RunCli;
using roadschool::testing::Source;

TEST(Gail, AStepsInfractionsCostWhatTheLeaderboardsTableTakes) {
  EXPECT_DOUBLE_EQ(EnvPenalty({}), 0.0);
  EXPECT_DOUBLE_EQ(EnvPenalty({"collisions_pedestrian"}), 0.5);
  EXPECT_DOUBLE_EQ(EnvPenalty({"collisions_vehicle", "red_light"}), 0.4 + 0.3);
  EXPECT_DOUBLE_EQ(EnvPenalty({"stop_infraction"}), 0.2);
  EXPECT_DOUBLE_EQ(EnvPenalty({"route_dev"}), 1.0);                                     // fails the route
  EXPECT_DOUBLE_EQ(EnvPenalty({"outside_route_lanes", "min_speed_infractions"}), 0.0);  // percentages
}

TEST(Gail, RolloutFilesAndTheLogReadBack) {
  Rollout r;
  r.feature_size = 3, r.measurement_size = 2;
  for (int t = 0; t < 4; ++t) {
    for (int k = 0; k < 3; ++k) r.features.push_back(0.5f * t + k);
    r.measurements.insert(r.measurements.end(), {1.0f * t, -2.0f});
    for (int k = 0; k < kGailAction; ++k) r.actions.push_back(0.25f * k - t);
    r.log_probs.push_back(-1.5f * t), r.values.push_back(0.1f * t),
        r.penalties.push_back(t == 2 ? 0.4f : 0.0f);
  }
  r.truncated = true, r.driving_score = 12.5, r.route_completion = 40.0, r.route = "grid_left",
  r.status = "Failed";
  const fs::path file = fs::temp_directory_path() / ("roadschool_rollout_" + std::to_string(::getpid()));
  WriteRollout(file.string(), r);
  const Rollout back = ReadRollout(file.string());
  EXPECT_EQ(back.steps(), 4);
  EXPECT_EQ(back.features, r.features);
  EXPECT_EQ(back.measurements, r.measurements);
  EXPECT_EQ(back.actions, r.actions);
  EXPECT_EQ(back.log_probs, r.log_probs);
  EXPECT_EQ(back.penalties, r.penalties);
  EXPECT_TRUE(back.truncated);
  EXPECT_EQ(back.route, "grid_left");
  EXPECT_DOUBLE_EQ(back.driving_score, 12.5);
  // a cut file is refused, naming it
  fs::resize_file(file, fs::file_size(file) - 5);
  try {
    ReadRollout(file.string());
    ADD_FAILURE() << "a cut rollout file was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(file.string() + ": not a whole rollout file"), std::string::npos)
        << e.what();
  }
  fs::remove(file);

  GailIterationLog a, b;
  a.iteration = 1, a.env_steps = 400, a.steps = 400, a.episodes = 2, a.mean_ds = 12.25, a.d_acc_expert = 0.75;
  b = a;
  b.iteration = 2, b.env_steps = 810, b.policy_loss = -0.0125, b.entropy = 3.5;
  const std::vector<GailIterationLog> logs = ParseGailCsv(GailCsv({a, b}), "test");
  ASSERT_EQ(logs.size(), 2u);
  EXPECT_EQ(logs[1].iteration, 2);
  EXPECT_EQ(logs[1].env_steps, 810);
  EXPECT_DOUBLE_EQ(logs[0].mean_ds, 12.25);
  EXPECT_DOUBLE_EQ(logs[1].policy_loss, -0.0125);
  EXPECT_EQ(GailCsv(logs), GailCsv({a, b}));
}

// A toy: one scene (fixed features and measurements), the expert's action one trajectory (the
// untrained policy's mean + 1 m a coordinate) with a little noise, each episode one step (a
// bandit). One iteration of the defaults: PPO's clip lets the mean move a few centimetres (a
// ratio of 1.2 is ~0.05 m at the initial 0.25 m of standard deviation).
TEST(Gail, AnIterationOnAToyMovesThePolicyTowardTheExpert) {
  const fs::path dir = fs::temp_directory_path() / ("roadschool_gail_toy_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  StudentConfig c;
  c.channels = 4, c.width = kHalfWidth, c.height = kHalfHeight;
  GailOptions o;
  o.init = (dir / "init.pt").string();
  WriteUntrainedStudent(c, 3, o.init);
  const std::unique_ptr<GailLearner> learner = MakeGailLearner(o, "");
  const int f = learner->feature_size(), m = learner->measurement_size();
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> feature(0.0f, 1.0f);
  std::normal_distribution<float> noise(0.0f, 0.05f);
  std::vector<float> scene(static_cast<size_t>(f));
  for (float& v : scene) v = feature(rng);
  // n states, all the same scene: 5 m/s, the target 20 m ahead, LANEFOLLOW
  const auto states = [&](int n) {
    Rollout r;
    r.feature_size = f, r.measurement_size = m;
    for (int t = 0; t < n; ++t) {
      r.features.insert(r.features.end(), scene.begin(), scene.end());
      std::vector<float> row(static_cast<size_t>(m), 0.0f);
      row[0] = 5.0f, row[1] = 20.0f, row[3] = 1.0f;
      r.measurements.insert(r.measurements.end(), row.begin(), row.end());
    }
    return r;
  };
  // the expert drives a metre off the untrained policy's mean, every coordinate
  const Rollout probe = states(64);
  const std::vector<float> start = learner->Mean(probe);
  const auto expert_action = [&](int k) { return start[static_cast<size_t>(k)] + 1.0f; };
  Rollout expert = states(1024);
  for (int t = 0; t < 1024; ++t) {
    for (int k = 0; k < kGailAction; ++k) expert.actions.push_back(expert_action(k) + noise(rng));
  }
  learner->SetExpert(expert);
  // episodes of one step (a contextual bandit: the action changes nothing after it)
  std::vector<Rollout> rollouts;
  for (int e = 0; e < 1024; ++e) {
    rollouts.push_back(states(1));
    learner->Act(&rollouts.back(), 100 + e);
  }
  // the policy's mean distance [m] to the expert's trajectory
  const auto distance = [&] {
    const std::vector<float> mean = learner->Mean(probe);
    double d = 0;
    for (size_t i = 0; i < mean.size(); ++i)
      d += std::abs(mean[i] - expert_action(static_cast<int>(i % kGailAction)));
    return d / static_cast<double>(mean.size());
  };
  const double before = distance();
  GailIterationLog log;
  learner->Update(rollouts, 7, &log);
  const double after = distance();
  // D tells them apart better than chance, and the policy's mean comes nearer the expert's
  EXPECT_GT(log.d_acc_expert, 0.6) << log.d_acc_policy;
  EXPECT_GT(log.d_acc_policy, 0.6) << log.d_acc_expert;
  EXPECT_LT(after, 0.97 * before) << "before " << before << " m, after " << after << " m; " << GailCsv({log});
  EXPECT_TRUE(std::isfinite(log.policy_loss) && std::isfinite(log.value_loss));
  EXPECT_GT(log.mean_reward, 0.0);
  fs::remove_all(dir);
}

// a closed-loop run on the smoke suite: demonstrations (60 steps of each route) and an untrained
// small student as --init
class GailRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("roadschool_gail_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    const auto r = RunCli("collect --suite " + Source("scenarios/smoke.yaml") + " --out " +
                          (dir_ / "data").string() + " --max-steps 60 --jobs 2");
    ASSERT_EQ(r.code, 0) << r.out;
    StudentConfig c;
    c.channels = 8, c.width = kHalfWidth, c.height = kHalfHeight;
    WriteUntrainedStudent(c, 1, (dir_ / "bc.pt").string());
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static std::string Args(const std::string& out, const std::string& more = "") {
    return "gail --suite " + Source("scenarios/smoke.yaml") + " --data " + (dir_ / "data").string() +
           " --init " + (dir_ / "bc.pt").string() + " --out " + (dir_ / out).string() +
           " --episodes 2 --max-steps 40 --jobs 2 --expert-stride 3 " + more;
  }
  // the CSV's rows without the wall-clock columns (rollout_s, update_s, elapsed_s: the last three)
  static std::vector<std::string> Rows(const fs::path& csv) {
    std::ifstream f(csv);
    std::vector<std::string> rows;
    std::string line;
    while (std::getline(f, line)) {
      for (int k = 0; k < 3; ++k) line = line.substr(0, line.rfind(','));
      rows.push_back(line);
    }
    return rows;
  }
  static fs::path dir_;
};
fs::path GailRun::dir_;

TEST_F(GailRun, AKilledRunResumesToTheUninterruptedRunAndItsStudentDrives) {
  auto r = RunCli(Args("a.pt", "--iterations 3"));
  ASSERT_EQ(r.code, 0) << r.out;
  const std::vector<std::string> a = Rows(dir_ / "a.csv");
  ASSERT_EQ(a.size(), 4u) << r.out;  // the header and three iterations
  EXPECT_TRUE(fs::exists(dir_ / "a.curve.png"));
  EXPECT_NE(r.out.find("gail: iteration 3:"), std::string::npos) << r.out;

  // the same run, killed (SIGKILL: no clean-up) once its first iteration is saved, then resumed
  std::vector<std::string> args = {ROADSCHOOL_BINARY};
  std::istringstream words(Args("b.pt", "--iterations 3"));
  for (std::string w; words >> w;) args.push_back(w);
  const pid_t pid = SpawnProcess(args);
  ASSERT_GT(pid, 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(dir_ / "b.csv") && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_TRUE(fs::exists(dir_ / "b.csv"));
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  ASSERT_LT(Rows(dir_ / "b.csv").size(), 4u) << "the run ended before it was killed";
  r = RunCli(Args("b.pt", "--iterations 3"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("gail: resuming"), std::string::npos) << r.out;
  EXPECT_EQ(Rows(dir_ / "b.csv"), a);

  // done: run again, it says so; with other options, it is refused
  r = RunCli(Args("a.pt", "--iterations 3"));
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("is complete"), std::string::npos) << r.out;
  r = RunCli(Args("a.pt", "--iterations 3 --clip 0.1"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("holds a run of other options (clip 0.2 there, 0.1 here)"), std::string::npos)
      << r.out;

  // the result is a student checkpoint: student: drives it
  r = RunCli("drive --suite " + Source("scenarios/smoke.yaml") +
             " --route grid_left --max-steps 20 --agent student:" + (dir_ / "a.pt").string());
  EXPECT_EQ(r.code, 0) << r.out;
  const std::unique_ptr<Policy> p = LoadStudent((dir_ / "a.pt").string());
  EXPECT_EQ(p->config().method, "gail");
  EXPECT_EQ(p->config().info.at("gail_iterations"), "3");
}

TEST_F(GailRun, BadInputIsOneLineExitTwo) {
  const auto one_line = [](const std::string& args, const std::string& expected) {
    const auto r = RunCli(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.out;
    EXPECT_NE(r.out.find(expected), std::string::npos) << args << "\n" << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  };
  const std::string suite = Source("scenarios/smoke.yaml"), bc = (dir_ / "bc.pt").string();
  one_line("gail --suite " + suite + " --init " + bc + " --out " + (dir_ / "x.pt").string(),
           "gail: no expert data: give --data FOLDER");
  one_line("gail --suite " + suite + " --data " + (dir_ / "none").string() + " --init " + bc + " --out " +
               (dir_ / "x.pt").string(),
           "none: no such dataset folder");
  one_line(Args("x.pt", "--clip 1.5"), "gail: --clip must be in (0, 1) (it is 1.5)");
  one_line(Args("x.pt", "--ppo-epochs 0"), "gail: --ppo-epochs must be in [1, 1000] (it is 0)");
  one_line(Args("x.pt", "--work " + (dir_ / "empty").string() + " --resume"), "holds no run to resume");
  // a privileged checkpoint, another head, a file that is no student: named, with what it is
  StudentConfig bev;
  bev.method = bev.head = "bev-teacher";
  bev.bev_layout = "13x192x192/max2", bev.aux = false, bev.channels = 4;
  WriteUntrainedStudent(bev, 1, (dir_ / "bev.pt").string());
  StudentConfig gmm;
  gmm.method = gmm.head = "gmm";
  gmm.modes = 2, gmm.channels = 4;
  WriteUntrainedStudent(gmm, 1, (dir_ / "gmm.pt").string());
  std::ofstream(dir_ / "junk.pt") << "not a model";
  for (const auto& [init, expected] : std::vector<std::pair<std::string, std::string>>{
           {"bev.pt", "bev.pt: --init is a bev-teacher checkpoint (privileged"},
           {"gmm.pt", "gmm.pt: --init is a gmm student (head gmm, 2 modes)"},
           {"junk.pt", "junk.pt: not a roadschool student checkpoint"},
           {"missing.pt", "missing.pt: no such student checkpoint"}}) {
    one_line("gail --suite " + suite + " --data " + (dir_ / "data").string() + " --init " +
                 (dir_ / init).string() + " --out " + (dir_ / "x.pt").string(),
             expected);
  }
  EXPECT_FALSE(fs::exists(dir_ / "x.pt"));
}

}  // namespace
}  // namespace roadschool::learn
