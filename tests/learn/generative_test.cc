// The generative students (gmm, cvae, diffusion): the samplers' schedules and ACT's temporal
// ensemble against values computed by hand, and each method trained for a few steps on a tiny
// generated dataset (its loss falls, its samples are finite and of the right shape, a mixture finds
// both modes of a two-mode set), open-loop metrics, closed loop, and bad input.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>

#include "learn/frames.h"
#include "learn/generative.h"
#include "roadschool/learn/dataset.h"
#include "roadschool/learn/student.h"
#include "roadschool/vehicle/physics.h"
#include "test_util.h"

namespace roadschool::learn {
namespace {

namespace fs = std::filesystem;
using roadschool::testing::RunCli;
using roadschool::testing::Source;

// values of the squared-cosine schedule for T = 100, computed by hand (Python's math module, the
// closed form: alpha-bar(u) = cos((u + 0.008) / 1.008 * pi / 2)^2, beta_t = 1 - alpha-bar((t + 1) / T)
// / alpha-bar(t / T), capped at 0.999)
TEST(DiffusionSchedule, SquaredCosineMatchesTheClosedForm) {
  const NoiseSchedule s = SquaredCosineSchedule(100);
  ASSERT_EQ(s.steps(), 100);
  EXPECT_NEAR(s.betas[0], 0.0006312815983416931, 1e-15);
  EXPECT_NEAR(s.betas[50], 0.03154633936072582, 1e-14);
  EXPECT_DOUBLE_EQ(s.betas[99], 0.999);  // the cap
  EXPECT_NEAR(s.alphas_cumprod[0], 0.9993687184016583, 1e-15);
  EXPECT_NEAR(s.alphas_cumprod[49], 0.49384359044063775, 1e-13);
  EXPECT_NEAR(s.alphas_cumprod[99], 2.4285722793500615e-07, 1e-15);
  for (int t = 1; t < 100; ++t) EXPECT_LT(s.alphas_cumprod[t], s.alphas_cumprod[t - 1]);
}

TEST(DiffusionSchedule, DdimAndDdpmStepsAsDiffusers) {
  EXPECT_EQ(DdimTimesteps(100, 10), (std::vector<int>{90, 80, 70, 60, 50, 40, 30, 20, 10, 0}));
  EXPECT_EQ(DdimTimesteps(100, 3), (std::vector<int>{66, 33, 0}));  // T // S = 33, leading spacing
  EXPECT_EQ(DdimTimesteps(100, 1), (std::vector<int>{0}));
  const NoiseSchedule s = SquaredCosineSchedule(100);
  const DdimStep c = DdimCoefficients(s, 90, 80);
  EXPECT_DOUBLE_EQ(c.sqrt_a * c.sqrt_a, s.alphas_cumprod[90]);
  EXPECT_DOUBLE_EQ(c.sqrt_a_prev * c.sqrt_a_prev, s.alphas_cumprod[80]);
  // the last step goes to alpha-bar = 1 (set_alpha_to_one): x_prev is the predicted x0
  const DdimStep last = DdimCoefficients(s, 0, -1);
  EXPECT_EQ(last.sqrt_a_prev, 1.0);
  EXPECT_EQ(last.sqrt_one_minus_a_prev, 0.0);
  // with the true noise, a DDIM step from any level lands on the same x0's noising at prev
  const double x0 = 0.3, eps = -1.2;
  const double xt = c.sqrt_a * x0 + c.sqrt_one_minus_a * eps;
  const double x0_hat = (xt - c.sqrt_one_minus_a * eps) / c.sqrt_a;
  EXPECT_NEAR(x0_hat, x0, 1e-12);
  EXPECT_NEAR(c.sqrt_a_prev * x0_hat + c.sqrt_one_minus_a_prev * eps,
              std::sqrt(s.alphas_cumprod[80]) * x0 + std::sqrt(1 - s.alphas_cumprod[80]) * eps, 1e-12);
  // DDPM at t = 1, by hand: c0 = sqrt(a0) b1 / (1 - a1), ct = sqrt(1 - b1) (1 - a0) / (1 - a1),
  // sigma^2 = (1 - a0) / (1 - a1) b1
  const double a0 = 0.9993687184016583, b1 = 1 - s.alphas_cumprod[1] / a0, a1 = s.alphas_cumprod[1];
  const DdpmStep d = DdpmCoefficients(s, 1);
  EXPECT_NEAR(d.c0, std::sqrt(a0) * b1 / (1 - a1), 1e-12);
  EXPECT_NEAR(d.ct, std::sqrt(1 - b1) * (1 - a0) / (1 - a1), 1e-12);
  EXPECT_NEAR(d.sigma * d.sigma, (1 - a0) / (1 - a1) * b1, 1e-15);
  EXPECT_EQ(DdpmCoefficients(s, 0).sigma, 0.0);  // no noise on the last step
  EXPECT_NEAR(DdpmCoefficients(s, 0).c0, 1.0, 1e-12);  // it returns x0
}

// ACT's temporal ensemble, by hand: chunk A (made at 0 s) drives 2 m/s straight on, chunk B (made at
// 0.5 s) 6 m/s; at 0.5 s waypoint j (0.5 j s ahead) is A's 1 + j m and B's 3 j m, weighted 1 (A, the
// oldest) and exp(-m) (B); A's last point in time is 4 s after it was made, so waypoint 8 is B's alone
TEST(ChunkEnsemble, WeightsTheOldestChunkMostAsActsCode) {
  const double m = 0.5, w = std::exp(-m);
  ChunkEnsemble e(m, 80, 0.5);
  std::vector<Vec2> a, b;
  for (int j = 1; j <= 8; ++j) a.push_back({1.0 * j, 0.0}), b.push_back({3.0 * j, 0.0});
  e.Add(0.0, {}, a);
  e.Add(0.5, {}, b);
  const std::vector<Vec2> now = e.Current(0.5, {});
  ASSERT_EQ(now.size(), 8u);
  for (int j = 1; j <= 7; ++j) {
    EXPECT_NEAR(now[j - 1].x, ((1.0 + j) + w * 3.0 * j) / (1.0 + w), 1e-12) << j;
    EXPECT_NEAR(now[j - 1].y, 0.0, 1e-12);
  }
  EXPECT_NEAR(now[7].x, 24.0, 1e-12);
  // between waypoints, linear in time: 0.25 s after A was made, A alone (a receding horizon)
  ChunkEnsemble one(m, 1, 0.5);
  one.Add(0.0, {}, a);
  one.Add(0.5, {}, a);  // the newest replaces it
  EXPECT_EQ(one.size(), 1u);
  const std::vector<Vec2> later = one.Current(0.75, {});
  ASSERT_EQ(later.size(), 7u);  // 3.5 s of the chunk's 4 are still ahead: 7 waypoints
  EXPECT_NEAR(later[0].x, 1.5, 1e-12);  // 0.75 s after it was made (the car standing): 2 m/s x 0.75 s
  EXPECT_NEAR(later[6].x, 2.0 * (0.25 + 3.5), 1e-12);
}

// a plan made at one pose, read at another: carried into the car's frame now
TEST(ChunkEnsemble, CarriesAPlanIntoTheCarsFrameNow) {
  ChunkEnsemble e(0.01, 80, 0.5);
  std::vector<Vec2> a;
  for (int j = 1; j <= 8; ++j) a.push_back({1.0 * j, 0.0});
  e.Add(0.0, {}, a);
  // 1 m further on, same time: the plan's points are 1 m nearer
  std::vector<Vec2> now = e.Current(0.0, {1.0, 0.0, 0.0});
  ASSERT_EQ(now.size(), 8u);
  EXPECT_NEAR(now[2].x, 2.0, 1e-12);
  // turned 90 degrees left on the spot: the plan is to the car's right
  now = e.Current(0.0, {0.0, 0.0, kPi / 2});
  EXPECT_NEAR(now[2].x, 0.0, 1e-12);
  EXPECT_NEAR(now[2].y, -3.0, 1e-12);
}

// dead reckoning at full lock, against the circle of radius L / tan(max steer)
TEST(Odometry, FollowsTheCircleOfTheSteer) {
  const vehicle::VehicleParams car;
  Odometry o;
  for (int k = 0; k < 40; ++k) o.Step(0.0, 1.0, 0.05, car);  // the wheels turn to full lock, standing
  EXPECT_NEAR(o.pose().x, 0.0, 1e-12);
  for (int k = 0; k < 40; ++k) o.Step(5.0, 1.0, 0.05, car);  // 2 s at 5 m/s
  const double r = car.wheelbase_m / std::tan(car.max_steer_rad), yaw = 5.0 * 2.0 / r;
  EXPECT_NEAR(o.pose().yaw_rad, yaw, 1e-9);
  EXPECT_NEAR(o.pose().x, r * std::sin(yaw), 1e-9);
  EXPECT_NEAR(o.pose().y, r * (1 - std::cos(yaw)), 1e-9);
}

TEST(SamplerSettings, ParsedAndCheckedAgainstTheMethod) {
  std::string paths;
  SamplerSettings s = ParseStudentSpec("a.pt,b.pt;steps=5;execute=20", &paths);
  EXPECT_EQ(paths, "a.pt,b.pt");
  EXPECT_EQ(s.steps, 5);
  EXPECT_EQ(s.execute, 20);
  EXPECT_EQ(ParseStudentSpec("a.pt", &paths).steps, 4);  // the default: DDIM, 4 steps
  StudentConfig diffusion, gmm, bc;
  diffusion.head = "diffusion", gmm.head = "gmm";
  EXPECT_NO_THROW(CheckSamplerSettings(s, diffusion, "d.pt"));
  const auto message = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([&] { CheckSamplerSettings(s, gmm, "g.pt"); }).find("g.pt is a gmm student; 'execute' is a "
                                                                       "setting of diffusion students"),
            std::string::npos);
  EXPECT_NE(message([&] { CheckSamplerSettings(ParseStudentSpec("x;sample=1", &paths), bc, "b.pt"); })
                .find("b.pt is a bc student; 'sample'"),
            std::string::npos);
  EXPECT_NE(message([&] { CheckSamplerSettings(ParseStudentSpec("x;steps=101", &paths), diffusion, "d.pt"); })
                .find("steps=101 is more than its 100 noise levels"),
            std::string::npos);
  EXPECT_NE(message([&] { CheckSamplerSettings(ParseStudentSpec("x;execute=41", &paths), diffusion, "d.pt"); })
                .find("(1..40)"),
            std::string::npos);
  EXPECT_NE(message([&] { ParseStudentSpec("x;steps=0", &paths); }).find("steps must be a whole number >= 1"),
            std::string::npos);
  EXPECT_NE(message([&] { ParseStudentSpec("x;m=-1", &paths); }).find("m must be in [0, 10]"), std::string::npos);
  EXPECT_NE(message([&] { ParseStudentSpec("x;temperature=2", &paths); }).find("unknown setting 'temperature'"),
            std::string::npos);
  EXPECT_NE(message([&] { ParseStudentSpec("x;sampler=euler", &paths); }).find("ddim or ddpm"), std::string::npos);
}

// a tiny generated dataset: noise pictures that say nothing of the mode, 5 m/s, and the teacher's
// waypoints going 2 m a waypoint ahead and 0.5 m a waypoint left (even frames) or right (odd frames)
class Generative : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("roadschool_generative_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> pixel(0, 255);
    EpisodeMeta meta;
    meta.camera_width = kCameraWidth, meta.camera_height = kCameraHeight;
    meta.bev_channels = 1, meta.bev_height = 2, meta.bev_width = 2;
    std::vector<uint8_t> cam(static_cast<size_t>(kCameraWidth) * kCameraHeight * 3), bev(4, 0);
    for (int e = 0; e < 2; ++e) {
      EpisodeWriter w((dir_ / "data" / ("toy_" + std::to_string(e) + ".h5")).string(), meta);
      for (int i = 0; i < kFrames; ++i) {
        for (uint8_t& p : cam) p = static_cast<uint8_t>(pixel(rng));
        std::vector<float> wp;
        for (int j = 1; j <= kWaypoints; ++j) wp.insert(wp.end(), {2.0f * j, (i % 2 ? -0.5f : 0.5f) * j});
        Sample s;
        s.camera = cam.data(), s.bev = bev.data(), s.waypoints = wp.data();
        s.speed_mps = 5.0f, s.target_point[0] = 20.0f;
        w.Append(s);
      }
      w.Close();
    }
    // each method trained once for the tests below: 6 epochs of 96 frames
    for (const std::string method : {"gmm", "cvae", "diffusion"}) {
      TrainOptions o = Toy(method, method + ".pt");
      o.student.modes = method == "gmm" ? 3 : 1;
      results_[method] = Train(o);
    }
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static std::string Model(const std::string& method) { return (dir_ / (method + ".pt")).string(); }

  static TrainOptions Toy(const std::string& method, const std::string& out) {
    TrainOptions o;
    o.data = {(dir_ / "data").string()};
    o.out = (dir_ / out).string();
    o.student.method = method;
    o.student.head = method == "bc" ? "regression" : method;
    o.student.width = kHalfWidth, o.student.height = kHalfHeight;
    o.student.channels = 8;
    o.epochs = 6;
    o.batch = 16;
    o.frame_stride = 1;
    o.val_fraction = 0;
    o.threads = 1;
    return o;
  }

  // a noise picture, 5 m/s, the target 20 m ahead
  static PolicyOutput Probe(Policy& p) {
    std::vector<uint8_t> img(static_cast<size_t>(p.config().width) * p.config().height * 3);
    for (size_t i = 0; i < img.size(); ++i) img[i] = static_cast<uint8_t>((i * 7919) % 251);
    StudentInput in;
    in.frames.assign(static_cast<size_t>(p.config().frames()), img.data());
    in.speed_mps = 5.0f, in.target_point[0] = 20.0f;
    return p.Predict(in);
  }

  static constexpr int kFrames = 48;
  static fs::path dir_;
  static std::map<std::string, TrainResult> results_;
};
fs::path Generative::dir_;
std::map<std::string, TrainResult> Generative::results_;

TEST_F(Generative, EachMethodsLossFallsAndItsSamplesAreFiniteAndOfTheRightShape) {
  for (const std::string method : {"gmm", "cvae", "diffusion"}) {
    const TrainResult& r = results_.at(method);
    ASSERT_EQ(r.epochs.size(), 6u);
    EXPECT_LT(r.epochs.back().train_loss, 0.8 * r.epochs.front().train_loss)
        << method << ": " << r.epochs.front().train_loss << " -> " << r.epochs.back().train_loss;
    const std::unique_ptr<Policy> p = LoadStudent(Model(method));
    EXPECT_EQ(p->config().method, method);
    EXPECT_EQ(p->config().head, method);
    const PolicyOutput out = Probe(*p);
    ASSERT_EQ(out.waypoints.size(), static_cast<size_t>(kWaypoints)) << method;
    for (const Vec2& v : out.waypoints) EXPECT_TRUE(std::isfinite(v.x) && std::isfinite(v.y)) << method;
    EXPECT_EQ(out.light.size(), static_cast<size_t>(kLights));
    // the open-loop metrics over k = 1, 6 samples: finite, and more samples never farther
    OpenLoopOptions ol;
    ol.data = {(dir_ / "data").string()};
    ol.model = Model(method);
    ol.frame_stride = 4;
    const OpenLoopResult m = EvaluateOpenLoop(ol);
    EXPECT_EQ(m.frames, 2 * kFrames / 4);
    ASSERT_EQ(m.min_ade_m.size(), 2u);
    EXPECT_TRUE(std::isfinite(m.min_ade_m[0]) && std::isfinite(m.min_fde_m[0])) << method;
    EXPECT_LE(m.min_ade_m[1], m.min_ade_m[0] + 1e-9) << method;
    EXPECT_EQ(std::isfinite(m.nll), method == "gmm") << method;
  }
}

// the two modes (left, right) are equally likely and the picture does not tell them apart: a
// mixture puts a likely component on each, where a regression would average them to straight on
TEST_F(Generative, AMixtureOnATwoModeSetPutsComponentsOnBothModes) {
  TrainOptions o = Toy("gmm", "two.pt");
  o.student.modes = 3;
  o.epochs = 30;
  o.lr = 2e-3;
  Train(o);
  const std::unique_ptr<Policy> p = LoadStudent(o.out);
  const PolicyOutput out = Probe(*p);
  ASSERT_EQ(out.modes.size(), 3u);
  ASSERT_EQ(out.probabilities.size(), 3u);
  double left = 0, right = 0;  // the probability of the components within 1 m of each mode
  for (size_t k = 0; k < 3; ++k) {
    double to_left = 0, to_right = 0;
    for (int j = 1; j <= kWaypoints; ++j) {
      const Vec2 w = out.modes[k][static_cast<size_t>(j - 1)];
      to_left = std::max(to_left, Norm(w - Vec2{2.0 * j, 0.5 * j}));
      to_right = std::max(to_right, Norm(w - Vec2{2.0 * j, -0.5 * j}));
    }
    if (to_left < 1.0) left += out.probabilities[k];
    if (to_right < 1.0) right += out.probabilities[k];
  }
  EXPECT_GT(left, 0.25) << "left " << left << ", right " << right;
  EXPECT_GT(right, 0.25) << "left " << left << ", right " << right;
  // open loop: 6 of its samples find the teacher's mode (minADE_6 small) where the likeliest alone
  // is right half the time
  OpenLoopOptions ol;
  ol.data = o.data;
  ol.model = o.out + ";sample=1";
  const OpenLoopResult m = EvaluateOpenLoop(ol);
  EXPECT_LT(m.min_ade_m[1], 0.6 * m.min_ade_m[0]) << m.min_ade_m[0] << " " << m.min_ade_m[1];
}

// a diffusion student's draws: the same seed gives the same plan, another seed another; DDPM and
// DDIM with any step count give finite plans
TEST_F(Generative, DiffusionSamplesAreSeededAndEverySamplerWorks) {
  const auto plan = [&](const std::string& spec, uint64_t seed) {
    std::string path;
    const std::unique_ptr<Policy> p = LoadStudent(Model("diffusion"), ParseStudentSpec(Model("diffusion") + spec, &path));
    p->Reseed(seed);
    return Probe(*p).waypoints;
  };
  const std::vector<Vec2> a = plan("", 3), b = plan("", 3), c = plan("", 4);
  ASSERT_EQ(a.size(), static_cast<size_t>(kWaypoints));
  double same = 0, other = 0;
  for (size_t j = 0; j < a.size(); ++j) same += Norm(a[j] - b[j]), other += Norm(a[j] - c[j]);
  EXPECT_EQ(same, 0.0);
  EXPECT_GT(other, 1e-4);
  for (const std::string spec : {";sampler=ddpm", ";steps=1", ";steps=100"}) {
    for (const Vec2& v : plan(spec, 1)) EXPECT_TRUE(std::isfinite(v.x) && std::isfinite(v.y)) << spec;
  }
}

TEST_F(Generative, EachMethodDrivesInClosedLoopAndEvaluatesOpenLoop) {
  const std::string data = (dir_ / "data").string();
  // the verb, with gmm's default of 6 components
  const std::string cli = (dir_ / "cli_gmm.pt").string();
  const auto t = RunCli("train --method gmm --data " + data + " --out " + cli +
                        " --epochs 1 --batch 16 --channels 8 --frame-stride 2 --resolution half --threads 1");
  ASSERT_EQ(t.code, 0) << t.out;
  EXPECT_EQ(LoadStudent(cli)->config().modes, 6);
  for (const std::string method : {"gmm", "cvae", "diffusion"}) {
    const std::string model = Model(method);
    const auto d = RunCli("drive --suite " + Source("scenarios/smoke.yaml") + " --route grid_left --agent 'student:" +
                          model + (method == "diffusion" ? ";steps=4;execute=5" : "") + "' --max-steps 40");
    EXPECT_EQ(d.code, 0) << method << ": " << d.out;
    const auto e = RunCli("eval-open-loop --model " + model + " --data " + data + " --frame-stride 8 --json " +
                          (dir_ / (method + ".json")).string());
    ASSERT_EQ(e.code, 0) << e.out;
    EXPECT_NE(e.out.find("minADE_6"), std::string::npos) << e.out;
    EXPECT_EQ(e.out.find("NLL") != std::string::npos, method == "gmm") << e.out;
    std::ifstream json(dir_ / (method + ".json"));
    const std::string text((std::istreambuf_iterator<char>(json)), {});
    EXPECT_NE(text.find("\"minFDE_1\""), std::string::npos) << text;
  }
}

// frames kept compressed in memory (the episode files' deflated chunks) inflate to the raw frames
// exactly, at both resolutions, take a tenth of the memory or less, and train the same model to the bit
TEST_F(Generative, CompressedFramesAreTheRawFramesAndTrainTheSameModel) {
  const std::vector<std::string> data = {(dir_ / "data").string()};
  for (const int w : {kCameraWidth, kHalfWidth}) {
    const int h = w == kCameraWidth ? kCameraHeight : kHalfHeight;
    const FrameSet raw = LoadFrames(data, 0, w, h), packed = LoadFrames(data, 0, w, h, false, false, false, true);
    ASSERT_EQ(packed.size(), raw.size());
    EXPECT_TRUE(packed.images.empty());
    ASSERT_EQ(packed.packed_at.size(), static_cast<size_t>(raw.size()) + 1);
    std::vector<uint8_t> frame(static_cast<size_t>(w) * h * 3), scratch;
    for (int64_t i = 0; i < raw.size(); ++i) {
      packed.Image(i, frame.data(), &scratch);
      ASSERT_EQ(std::memcmp(frame.data(), raw.image(i), frame.size()), 0) << "frame " << i << " at " << w;
    }
    EXPECT_EQ(packed.waypoints, raw.waypoints);
  }
  TrainOptions a = Toy("bc", "raw.pt"), b = Toy("bc", "compressed.pt");
  a.epochs = b.epochs = 1;
  b.compressed_frames = true;
  const TrainResult ra = Train(a), rb = Train(b);
  EXPECT_EQ(ra.epochs.back().train_loss, rb.epochs.back().train_loss);
  const std::vector<Vec2> pa = Probe(*LoadStudent(a.out)).waypoints, pb = Probe(*LoadStudent(b.out)).waypoints;
  for (size_t j = 0; j < pa.size(); ++j) EXPECT_EQ(Norm(pa[j] - pb[j]), 0.0);
}

// bad input: one line, exit 2, naming the option or file; nothing written
TEST_F(Generative, BadOptionsCheckpointsAndSettingsAreOneLineErrors) {
  const std::string data = " --data " + (dir_ / "data").string(), out = (dir_ / "bad.pt").string();
  const auto expect = [&](const std::string& args, const std::string& text) {
    const auto r = RunCli(args);
    EXPECT_EQ(r.code, 2) << args << ": " << r.out;
    EXPECT_NE(r.out.find(text), std::string::npos) << args << ": " << r.out;
    size_t lines = 0;  // the error's (a training's progress lines may come before it)
    for (size_t at = r.out.find("roadschool: "); at != std::string::npos; at = r.out.find("roadschool: ", at + 1)) ++lines;
    EXPECT_EQ(lines, 1u) << r.out;
    EXPECT_EQ(r.out.find('\n', r.out.find("roadschool: ")), r.out.size() - 1) << r.out;
    EXPECT_FALSE(fs::exists(out)) << args;
  };
  expect("train --method diffusion --modes 4" + data + " --out " + out,
         "train: --modes does not apply to --method diffusion (it is an option of bc, gmm)");
  expect("train --method gmm --kl-weight 1" + data + " --out " + out, "--kl-weight does not apply to --method gmm");
  expect("train --method bc --diffusion-steps 50" + data + " --out " + out, "--diffusion-steps does not apply");
  expect("train --method cvae --latent 0" + data + " --out " + out, "--latent must be in 1..1024");
  expect("train --method diffusion --diffusion-steps 1" + data + " --out " + out, "--diffusion-steps in 2..1000");
  // a checkpoint of one method where another is expected
  TrainOptions bc_options = Toy("bc", "bc_init.pt");
  bc_options.epochs = 1;
  Train(bc_options);
  const std::string bc = bc_options.out;
  expect("train --method gmm --epochs 1 --channels 8 --resolution half --init " + bc + data + " --out " + out,
         "bc_init.pt: --init checkpoint is a bc student; this training needs a gmm one");
  expect("drive --suite " + Source("scenarios/smoke.yaml") + " --route grid_left --agent 'student:" + bc +
             ";steps=5'",
         "is a bc student; 'steps' is a setting of diffusion students");
  expect("eval-open-loop --model '" + bc + ";m=0.1'" + data, "is a bc student; 'm' is a setting of cvae students");
  // sampler settings out of range
  TrainOptions d_options = Toy("diffusion", "d_range.pt");
  d_options.epochs = 1;
  d_options.student.diffusion_steps = 20;
  Train(d_options);
  const std::string diffusion = d_options.out;
  expect("eval-open-loop --model '" + diffusion + ";steps=50'" + data, "steps=50 is more than its 20 noise levels");
  expect("drive --suite " + Source("scenarios/smoke.yaml") + " --route grid_left --agent 'student:" + diffusion +
             ";execute=0'",
         "execute must be a whole number >= 1");
  expect("eval-open-loop --model " + diffusion + " --k 0" + data, "--k values must be in 1..64");
  // a dataset without the teacher's waypoints (every method learns them)
  const fs::path old = dir_ / "without_waypoints";
  fs::create_directories(old);
  const std::string py = "/usr/bin/python3 -c \"import h5py, shutil, sys; shutil.copy(sys.argv[1], sys.argv[2]); "
                         "del h5py.File(sys.argv[2], 'r+')['teacher/waypoints']\" " +
                         (dir_ / "data" / "toy_0.h5").string() + " " + (old / "old.h5").string();
  ASSERT_EQ(std::system(py.c_str()), 0);
  expect("train --method diffusion --data " + old.string() + " --out " + out, "old.h5: no dataset 'teacher/waypoints'");
}

// a run whose loss goes to NaN or infinity stops with a message and keeps the last good model
TEST_F(Generative, ADivergingRunStopsAndKeepsTheLastGoodCheckpoint) {
  const std::string data = " --data " + (dir_ / "data").string(), out = (dir_ / "nan.pt").string();
  const std::string args = " --method gmm --modes 2 --channels 8 --resolution half --batch 16";
  TrainOptions good = Toy("gmm", "nan.pt");
  good.student.modes = 2, good.epochs = 1;
  Train(good);
  const auto before = fs::last_write_time(out);
  const std::string bytes = [&] {
    std::ifstream f(out, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(f)), {});
  }();
  const auto r = RunCli("train --epochs 3 --lr 1e30" + args + data + " --out " + out);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("the loss is not finite at epoch"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("lower --lr"), std::string::npos) << r.out;
  std::ifstream f(out, std::ios::binary);
  const std::string now((std::istreambuf_iterator<char>(f)), {});
  // either the old file, untouched (it diverged in epoch 1), or a good epoch's model that loads
  if (r.out.find("was not written") != std::string::npos) {
    EXPECT_EQ(now, bytes);
    EXPECT_EQ(fs::last_write_time(out), before);
  }
  const PolicyOutput p = Probe(*LoadStudent(out));
  for (const Vec2& v : p.waypoints) EXPECT_TRUE(std::isfinite(v.x) && std::isfinite(v.y));
}

}  // namespace
}  // namespace roadschool::learn
