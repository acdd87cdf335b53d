// Students: training (determinism, the loss falls, checkpoints with their
// config), the student and TorchScript agents closed-loop, DAgger.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <fstream>
#include <iterator>
#include <string>

#include <nlohmann/json.hpp>

#include "learn/frames.h"
#include "roadschool/agents/agent.h"
#include "roadschool/learn/dataset.h"
#include "roadschool/learn/student.h"
#include "test_util.h"

namespace roadschool::learn {
namespace {

namespace fs = std::filesystem;
using roadschool::testing::RunCli;
using roadschool::testing::Source;

// the L1 distance of two predictions [m]
double L1(const std::vector<Vec2>& p, const std::vector<Vec2>& q) {
  double d = 0;
  for (size_t i = 0; i < p.size(); ++i) d += std::abs(p[i].x - q[i].x) + std::abs(p[i].y - q[i].y);
  return d;
}

class Students : public ::testing::Test {
 protected:
  // one small dataset for every test: the smoke suite's first 150 steps of each route
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("roadschool_students_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    const auto r = RunCli("collect --suite " + Source("scenarios/smoke.yaml") + " --out " + (dir_ / "data").string() +
                          " --max-steps 150 --jobs 2");
    ASSERT_EQ(r.code, 0) << r.out;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static TrainOptions Small(const std::string& out) {
    TrainOptions o;
    o.data = {(dir_ / "data").string()};
    o.out = (dir_ / out).string();
    o.student.channels = 8;
    o.epochs = 2;
    o.batch = 16;
    o.frame_stride = 3;
    o.threads = 2;
    return o;
  }

  // two students of one epoch, the first with `change` to its config, the second without
  static std::pair<std::unique_ptr<Policy>, std::unique_ptr<Policy>> TrainPair(
      const std::string& name, const std::function<void(StudentConfig&)>& change) {
    TrainOptions with = Small(name + ".pt"), without = Small(name + "_not.pt");
    with.epochs = without.epochs = 1;
    change(with.student);
    Train(with), Train(without);
    return {LoadStudent(with.out), LoadStudent(without.out)};
  }

  // a fixed input: a gradient picture, 4 m/s, a target ahead-left, command LEFT; a tele student's
  // tele picture all `tele_value`
  static std::vector<Vec2> Probe(Policy& p, float speed_mps = 4.0f, float radar_range_m = 60.0f,
                                 uint8_t tele_value = 128) {
    return ProbeOutput(p, speed_mps, radar_range_m, tele_value).waypoints;
  }
  static PolicyOutput ProbeOutput(Policy& p, float speed_mps = 4.0f, float radar_range_m = 60.0f,
                                  uint8_t tele_value = 128) {
    const StudentConfig& c = p.config();
    std::vector<uint8_t> img(static_cast<size_t>(c.width) * c.height * 3);
    for (size_t i = 0; i < img.size(); ++i) img[i] = static_cast<uint8_t>((i * 7) % 256);
    const std::vector<uint8_t> tele(kTeleBytes, tele_value);
    StudentInput in;
    if (c.tele) in.tele = tele.data();
    for (int k = 0; k < c.frames(); ++k) in.frames.push_back(img.data());
    in.speed_mps = speed_mps, in.command = 1, in.target_point[0] = 20.0f, in.target_point[1] = 5.0f;
    for (int k = 0; k < kRadarValues / 2; ++k) {  // every sector the same return (60 m: nothing)
      in.radar[2 * k] = radar_range_m, in.radar[2 * k + 1] = radar_range_m < 60.0f ? speed_mps : 0.0f;
    }
    return p.Predict(in);
  }

  static fs::path dir_;
};
fs::path Students::dir_;

TEST_F(Students, SameSeedGivesTheSameModelAnotherSeedAnother) {
  TrainOptions a = Small("a.pt"), b = Small("b.pt"), c = Small("c.pt");
  c.seed = 2;
  Train(a), Train(b), Train(c);
  const std::vector<Vec2> pa = Probe(*LoadStudent(a.out)), pb = Probe(*LoadStudent(b.out)),
                          pc = Probe(*LoadStudent(c.out));
  ASSERT_EQ(pa.size(), static_cast<size_t>(kWaypoints));
  EXPECT_EQ(L1(pa, pb), 0.0);
  EXPECT_GT(L1(pa, pc), 1e-4);
}

TEST_F(Students, TheLossFallsAndTheCheckpointHoldsItsConfig) {
  TrainOptions o = Small("hist.pt");
  o.epochs = 4;
  o.student.history = 2;
  o.student.history_gap = 3;
  const TrainResult r = Train(o);
  ASSERT_EQ(r.epochs.size(), 4u);
  EXPECT_LT(r.epochs.back().train_loss, 0.7 * r.epochs.front().train_loss);
  EXPECT_EQ(r.train_samples, 100);  // two episodes of 150 frames, every third
  EXPECT_EQ(r.val_samples, 50);  // the third episode is held out
  EXPECT_TRUE(std::isfinite(r.epochs.back().val_loss));
  const std::unique_ptr<Policy> p = LoadStudent(o.out);
  EXPECT_EQ(p->config().history, 2);
  EXPECT_EQ(p->config().history_gap, 3);
  EXPECT_EQ(p->config().channels, 8);
  EXPECT_EQ(p->config().info.at("epochs"), "4");
  EXPECT_EQ(p->config().info.at("data"), o.data.front());
  EXPECT_EQ(Probe(*p).size(), static_cast<size_t>(kWaypoints));
}

TEST_F(Students, WithoutSpeedInputThePredictionIgnoresTheSpeed) {
  const auto [b, s] = TrainPair("blind", [](StudentConfig& c) { c.speed_input = false; });
  EXPECT_FALSE(b->config().speed_input);
  EXPECT_TRUE(s->config().speed_input);
  EXPECT_EQ(L1(Probe(*b, 2.0f), Probe(*b, 12.0f)), 0.0);
  EXPECT_GT(L1(Probe(*s, 2.0f), Probe(*s, 12.0f)), 1e-4);
}

TEST_F(Students, TrainVerbWritesLogCurveAndTheStudentDrives) {
  const std::string model = (dir_ / "cli.pt").string();
  const auto r = RunCli("train --data " + (dir_ / "data").string() + " --out " + model +
                        " --epochs 2 --batch 16 --channels 8 --frame-stride 3 --history 1 --history-gap 2");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("ETA"), std::string::npos) << r.out;
  std::ifstream csv(dir_ / "cli.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header, "epoch,train_l1_m,val_l1_m,val_stop_accuracy,images_per_s,elapsed_s");
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 2);
  EXPECT_GT(fs::file_size(dir_ / "cli.loss.png"), 1000u);
  EXPECT_EQ(LoadStudent(model)->config().width, kCameraWidth);  // the default: the camera as it is
  // closed loop on the sensors track, with rendering (history of 1 frame 2 steps back)
  const auto d = RunCli("drive --suite " + Source("scenarios/smoke.yaml") + " --route " +
                        "grid_left --agent student:" + model + " --max-steps 80");
  EXPECT_EQ(d.code, 0) << d.out;
  const auto e = RunCli("eval --suite " + Source("scenarios/smoke.yaml") + " --agent student:" + model +
                        " --out " + (dir_ / "eval.json").string() + " --quiet --jobs 2");
  ASSERT_EQ(e.code, 0) << e.out;
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(dir_ / "eval.json"));
  const auto& records = j["_checkpoint"]["records"];
  ASSERT_EQ(records.size(), 3u);
  for (const auto& rec : records) EXPECT_EQ(rec["status"].get<std::string>().find("crashed"), std::string::npos) << rec["status"];
}

// student-aeb: the same student, braking in full when the radar sees something in its path within
// 1.5 s; student: the waypoints alone
// an agent's observation: a flat grey front camera, the default car, standing, the route 30 m ahead
struct FlatObservation {
  FlatObservation() : cameras(1) {
    cameras[0].width = kCameraWidth, cameras[0].height = kCameraHeight;
    cameras[0].rgb.assign(static_cast<size_t>(kCameraWidth) * kCameraHeight * 3, 90);
    obs.cameras = &cameras;
    obs.vehicle = &car;
    obs.measurements.target_point = {30.0, 0.0};
  }
  FlatObservation(const FlatObservation&) = delete;
  std::vector<render::Image> cameras;
  const vehicle::VehicleParams car;
  agents::Observation obs;
};

TEST_F(Students, TheEmergencyBrakeOverridesTheWaypointsForWhatTheRadarSees) {
  TrainOptions o = Small("aeb.pt");
  o.epochs = 1;
  Train(o);
  RegisterStudentAgents();
  const std::unique_ptr<agents::Agent> plain = agents::MakeAgent("student:" + o.out),
                                       aeb = agents::MakeAgent("student-aeb:" + o.out),
                                       twice = agents::MakeAgent("student:" + o.out + "," + o.out);
  FlatObservation flat;
  agents::Observation& obs = flat.obs;
  obs.measurements.speed_mps = 8.0;
  for (agents::Agent* a : {plain.get(), aeb.get(), twice.get()}) a->Setup({});
  // a clear road: the two drive alike
  const vehicle::Controls p0 = plain->RunStep(obs, 0.0), a0 = aeb->RunStep(obs, 0.0), t0 = twice->RunStep(obs, 0.0);
  EXPECT_EQ(p0.throttle, a0.throttle);
  EXPECT_EQ(p0.brake, a0.brake);
  EXPECT_LT(a0.brake, 1.0);
  // something 6 m dead ahead, closing at 8 m/s (0.75 s): full brake, and only with the radar's
  obs.time_s = 0.05;
  obs.measurements.radar[agents::kRadarSectors / 2] = {6.0, 0.0, 8.0};
  const vehicle::Controls p1 = plain->RunStep(obs, 0.05), a1 = aeb->RunStep(obs, 0.05),
                          t1 = twice->RunStep(obs, 0.05);
  EXPECT_EQ(a1.brake, 1.0);
  EXPECT_EQ(a1.throttle, 0.0);
  EXPECT_EQ(p1.brake, p0.brake);  // the untrained-ish net's waypoints do not see the radar
  // a model joined with itself (student:A,A, an ensemble of two) drives as it does alone
  EXPECT_EQ(t0.steer, p0.steer);
  EXPECT_EQ(t0.throttle, p0.throttle);
  EXPECT_EQ(t1.steer, p1.steer);
  EXPECT_EQ(t1.brake, p1.brake);
  EXPECT_THROW(agents::MakeAgent("student:" + o.out + ","), InputError);
}

// A policy whose waypoints are always k * step (k = 1 .. kWaypoints; {0, 0}: it stands), its light
// head `light` (none, red, amber, green; empty: none)
class ConstantPolicy : public Policy {
 public:
  ConstantPolicy(Vec2 step, std::vector<double> light, int width = kCameraWidth)
      : step_(step), light_(std::move(light)) {
    config_.width = width;
  }
  const StudentConfig& config() const override { return config_; }
  PolicyOutput Predict(const StudentInput&) override {
    PolicyOutput out;
    for (int k = 1; k <= kWaypoints; ++k) out.waypoints.push_back(static_cast<double>(k) * step_);
    out.light = light_;
    return out;
  }

 private:
  StudentConfig config_;
  Vec2 step_;
  std::vector<double> light_;
};

// when a student stopped for good moves off again: after 30 s (its creep), after 60 s if its own
// light head sees a red or amber
TEST(StudentAgent, CreepsOutOfAWaitUnlessItSeesARed) {
  const auto moves_off_s = [](std::vector<double> light) {
    const std::unique_ptr<agents::Agent> a =
        MakeStudentAgent(std::make_unique<ConstantPolicy>(Vec2{0.0, 0.0}, light), false);
    FlatObservation flat;
    agents::Observation& obs = flat.obs;
    a->Setup({});
    for (int k = 0; k < 20 * 200; ++k) {
      obs.time_s = 0.05 * k;
      if (a->RunStep(obs, obs.time_s).throttle > 0.0) return obs.time_s;
    }
    return -1.0;
  };
  EXPECT_NEAR(moves_off_s({}), 30.0, 0.1);                    // no light head (TorchScript)
  EXPECT_NEAR(moves_off_s({0.1, 0.0, 0.0, 0.9}), 30.0, 0.1);  // green
  EXPECT_NEAR(moves_off_s({0.1, 0.8, 0.0, 0.1}), 60.0, 0.1);  // red
  EXPECT_NEAR(moves_off_s({0.2, 0.2, 0.4, 0.2}), 60.0, 0.1);  // red or amber, more likely than not
}

// an ensemble drives by its members' mean; members that see different inputs are refused
TEST(Ensemble, PredictsTheMeanOfItsMembers) {
  const auto ensemble = [](std::vector<double> light_b, int width_b) {
    std::vector<std::unique_ptr<Policy>> m;
    m.push_back(std::make_unique<ConstantPolicy>(Vec2{1.0, 0.0}, std::vector<double>{0.0, 1.0, 0.0, 0.0}));
    m.push_back(std::make_unique<ConstantPolicy>(Vec2{3.0, 2.0}, light_b, width_b));
    return MakeEnsemble(std::move(m), {"a.pt", "b.pt"});
  };
  const PolicyOutput out = ensemble({0.0, 0.0, 0.0, 1.0}, kCameraWidth)->Predict({});
  ASSERT_EQ(out.waypoints.size(), static_cast<size_t>(kWaypoints));
  for (size_t k = 0; k < out.waypoints.size(); ++k) {
    EXPECT_DOUBLE_EQ(out.waypoints[k].x, 2.0 * static_cast<double>(k + 1));
    EXPECT_DOUBLE_EQ(out.waypoints[k].y, 1.0 * static_cast<double>(k + 1));
  }
  EXPECT_EQ(out.light, (std::vector<double>{0.0, 0.5, 0.0, 0.5}));
  EXPECT_TRUE(ensemble({}, kCameraWidth)->Predict({}).light.empty());  // a member without a light head
  try {
    ensemble({}, kHalfWidth);
    ADD_FAILURE() << "members of different camera sizes were accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("b.pt: its input"), std::string::npos) << e.what();
  }
}

// the camera as it is by default (256 x 144, a deeper encoder); --resolution half averages it 2 x 2
// (128 x 72), in training and driving alike
TEST_F(Students, TheResolutionOptionSetsTheInputSize) {
  const std::string model = (dir_ / "half.pt").string();
  const auto r = RunCli("train --data " + (dir_ / "data").string() + " --out " + model +
                        " --epochs 1 --batch 16 --channels 8 --frame-stride 3 --resolution half");
  ASSERT_EQ(r.code, 0) << r.out;
  const std::unique_ptr<Policy> p = LoadStudent(model);
  EXPECT_EQ(p->config().width, kCameraWidth / 2);
  EXPECT_EQ(p->config().height, kCameraHeight / 2);
  const std::vector<Vec2> w = Probe(*p);
  ASSERT_EQ(w.size(), static_cast<size_t>(kWaypoints));
  for (const Vec2& v : w) EXPECT_TRUE(std::isfinite(v.x) && std::isfinite(v.y));
  const auto d = RunCli("drive --suite " + Source("scenarios/smoke.yaml") + " --route grid_left --agent student:" +
                        model + " --max-steps 40");
  EXPECT_EQ(d.code, 0) << d.out;
  // a full-resolution student cannot start from the half-resolution one (it crashed in torch before)
  const auto init = RunCli("train --data " + (dir_ / "data").string() + " --out " + (dir_ / "f.pt").string() +
                           " --epochs 1 --batch 16 --channels 8 --frame-stride 3 --init " + model);
  EXPECT_EQ(init.code, 2) << init.out;
  EXPECT_NE(init.out.find("--init checkpoint has another architecture (resolution"), std::string::npos) << init.out;
  const auto bad = RunCli("train --data " + (dir_ / "data").string() + " --out " + (dir_ / "q.pt").string() +
                          " --resolution quarter");
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.out.find("--resolution"), std::string::npos) << bad.out;
}

// the BEV decoder's targets are the teacher's map around the car: in every frame the cell under
// the ego is road, and the route is there or a cell ahead; `--bev-aux 1` trains the decoder and
// the checkpoint records it
TEST_F(Students, TheBevDecoderLearnsTheMapAroundTheCar) {
  const FrameSet d = LoadFrames({(dir_ / "data").string()}, 0, kCameraWidth, kCameraHeight, true);
  const size_t cells = static_cast<size_t>(kBevSize) * kBevSize;
  ASSERT_EQ(d.bev.size(), static_cast<size_t>(d.size()) * kBevTargets * cells);
  // the ego's centre: column 96, row 144 of the 192 x 192 BEV (docs/rendering.md), pooled 4 x 4
  const size_t ego = static_cast<size_t>(144 / kBevPool) * kBevSize + 96 / kBevPool;
  int64_t vehicles = 0;
  for (int64_t i = 0; i < d.size(); ++i) {
    const uint8_t* b = d.bev_target(i);
    EXPECT_EQ(b[0 * cells + ego], 1) << "frame " << i << ": no road under the ego";
    // at an episode's start the route's band begins a cell ahead of the ego's centre
    EXPECT_EQ(b[2 * cells + ego] | b[2 * cells + ego - kBevSize], 1) << "frame " << i << ": no route at the ego";
    for (size_t k = 0; k < cells; ++k) vehicles += b[5 * cells + k];
    for (size_t k = 0; k < kBevTargets * cells; ++k) ASSERT_LE(b[k], 1);
  }
  EXPECT_GT(vehicles, 0);  // the smoke routes have traffic

  const std::string with = (dir_ / "bev.pt").string(), without = (dir_ / "nobev.pt").string();
  const std::string args = " --epochs 1 --batch 16 --channels 8 --frame-stride 3";
  const std::string data = " --data " + (dir_ / "data").string();
  ASSERT_EQ(RunCli("train" + data + " --out " + with + args + " --bev-aux 1").code, 0);
  ASSERT_EQ(RunCli("train" + data + " --out " + without + args).code, 0);
  const std::unique_ptr<Policy> a = LoadStudent(with), b = LoadStudent(without);
  EXPECT_TRUE(a->config().bev_aux);
  EXPECT_FALSE(b->config().bev_aux);
  EXPECT_GT(fs::file_size(with), fs::file_size(without) + 100000);  // the decoder's parameters
  for (const Vec2& v : Probe(*a)) EXPECT_TRUE(std::isfinite(v.x) && std::isfinite(v.y));
}

TEST_F(Students, BadModelsAndDataAreOneLineErrors) {
  auto r = RunCli("train --data " + (dir_ / "nothing").string() + " --out " + (dir_ / "x.pt").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("no such dataset folder"), std::string::npos) << r.out;
  r = RunCli("train --modes 0 --data " + (dir_ / "data").string() + " --out " + (dir_ / "x.pt").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("--modes in 1..16"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir_ / "x.pt"));
  r = RunCli("drive --suite " + Source("scenarios/smoke.yaml") + " --route grid_left --agent student:" +
             (dir_ / "missing.pt").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("no such student checkpoint"), std::string::npos) << r.out;
  const fs::path junk = dir_ / "junk.pt";
  std::ofstream(junk) << "not a model";
  r = RunCli("drive --suite " + Source("scenarios/smoke.yaml") + " --route grid_left --agent torchscript:" +
             junk.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("not a TorchScript module"), std::string::npos) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  // DAgger's driver must be a sensors-track agent with a model that loads, refused before any work
  r = RunCli("collect --suite " + Source("scenarios/smoke.yaml") + " --out " + (dir_ / "d1").string() +
             " --driver teacher --beta 0.5");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("privileged"), std::string::npos) << r.out;
  r = RunCli("collect --suite " + Source("scenarios/smoke.yaml") + " --out " + (dir_ / "d2").string() +
             " --driver student:" + (dir_ / "missing.pt").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("no such student checkpoint"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir_ / "d2" / "manifest.json"));
}

// runs `args` with Debian's python3 (python3-torch); whether it exited 0, and what it printed
std::pair<bool, std::string> Python(const std::string& args) {
  FILE* pipe = popen(("/usr/bin/python3 " + args + " 2>&1").c_str(), "r");
  char buf[512];
  std::string out;
  while (fgets(buf, sizeof buf, pipe)) out += buf;
  return {pclose(pipe) == 0, out};
}

// `train OPTION` on an episode of dir/data without its dataset `key` (as collected before that
// column was): a one-line error naming the file and the key, and no model
void ExpectTrainRefusesDataWithout(const fs::path& dir, const std::string& key, const std::string& option) {
  const fs::path old = dir / ("without_" + fs::path(key).filename().string());
  fs::create_directories(old);
  fs::path episode;
  for (const fs::directory_entry& e : fs::directory_iterator(dir / "data")) {
    if (e.path().extension() == ".h5") episode = e.path();
  }
  const auto [ok, out] = Python("-c \"import h5py, shutil, sys; shutil.copy(sys.argv[1], sys.argv[2]); "
                                "del h5py.File(sys.argv[2], 'r+')[sys.argv[3]]\" " +
                                episode.string() + " " + (old / "old.h5").string() + " " + key);
  ASSERT_TRUE(ok) << out;
  const fs::path model = old / "m.pt";
  const auto r = RunCli("train " + option + " --epochs 1 --data " + old.string() + " --out " + model.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("old.h5: no " + key), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(model));
}

TEST_F(Students, TheRadarStudentReadsTheRadarAndDataWithoutItIsRefused) {
  const auto [a, b] = TrainPair("radar", [](StudentConfig& c) { c.radar = true; });
  EXPECT_TRUE(a->config().radar);
  EXPECT_FALSE(b->config().radar);
  EXPECT_GT(L1(Probe(*a, 4.0f, 60.0f), Probe(*a, 4.0f, 5.0f)), 1e-4);  // a return 5 m ahead changes its plan
  EXPECT_EQ(L1(Probe(*b, 4.0f, 60.0f), Probe(*b, 4.0f, 5.0f)), 0.0);   // and no other student's
  ExpectTrainRefusesDataWithout(dir_, "measurements/radar", "--radar 1");
}

// --tele 1: the network also sees the tele camera (an encoder of its own), in training and driving
TEST_F(Students, TheTeleStudentSeesTheTeleCameraAndDataWithoutItIsRefused) {
  const FrameSet d = LoadFrames({(dir_ / "data").string()}, 0, kCameraWidth, kCameraHeight, false, false, true);
  ASSERT_EQ(d.tele.size(), static_cast<size_t>(d.size()) * kTeleBytes);
  const auto [a, b] = TrainPair("tele", [](StudentConfig& c) { c.tele = true; });
  EXPECT_TRUE(a->config().tele);
  EXPECT_FALSE(b->config().tele);
  EXPECT_GT(L1(Probe(*a, 4.0f, 60.0f, 20), Probe(*a, 4.0f, 60.0f, 230)), 1e-4);  // its picture changes the plan
  EXPECT_EQ(L1(Probe(*b, 4.0f, 60.0f, 20), Probe(*b, 4.0f, 60.0f, 230)), 0.0);   // and no other student's
  // closed loop: the driver renders the tele beside the front camera for it
  const auto drive = RunCli("drive --suite " + Source("scenarios/smoke.yaml") + " --route grid_left --agent student:" +
                            (dir_ / "tele.pt").string() + " --max-steps 40");
  EXPECT_EQ(drive.code, 0) << drive.out;
  ExpectTrainRefusesDataWithout(dir_, "camera/tele", "--tele 1");
}

// the light head's probabilities come out beside the waypoints (the creep reads them); a student
// without the auxiliary heads has none
TEST_F(Students, TheLightHeadsProbabilitiesComeOutAndAStudentWithoutItHasNone) {
  const auto [without, with] = TrainPair("no_aux", [](StudentConfig& c) { c.aux = false; });
  EXPECT_TRUE(ProbeOutput(*without).light.empty());
  EXPECT_EQ(ProbeOutput(*without).waypoints.size(), static_cast<size_t>(kWaypoints));
  const std::vector<double> light = ProbeOutput(*with).light;
  ASSERT_EQ(light.size(), static_cast<size_t>(kLights));
  double sum = 0.0;
  for (double q : light) {
    EXPECT_GE(q, 0.0);
    sum += q;
  }
  EXPECT_NEAR(sum, 1.0, 1e-6);
}

// --modes M: M proposals with probabilities; the most probable one drives, and they stay apart
TEST_F(Students, TheMultimodalStudentProposesTrajectoriesWithProbabilities) {
  TrainOptions o = Small("modes.pt");
  o.epochs = 3;
  o.student.modes = 3;
  const TrainResult r = Train(o);
  EXPECT_LT(r.epochs.back().train_loss, r.epochs.front().train_loss);
  const std::unique_ptr<Policy> p = LoadStudent(o.out);
  ASSERT_EQ(p->config().modes, 3);
  std::vector<uint8_t> img(static_cast<size_t>(kCameraWidth) * kCameraHeight * 3, 90);
  StudentInput in;
  in.frames = {img.data()};
  in.speed_mps = 5.0f, in.target_point[0] = 30.0f;
  const PolicyOutput out = p->Predict(in);
  ASSERT_EQ(out.modes.size(), 3u);
  ASSERT_EQ(out.probabilities.size(), 3u);
  double sum = 0;
  size_t best = 0;
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_GE(out.probabilities[k], 0.0);
    sum += out.probabilities[k];
    if (out.probabilities[k] > out.probabilities[best]) best = k;
    ASSERT_EQ(out.modes[k].size(), static_cast<size_t>(kWaypoints));
  }
  EXPECT_NEAR(sum, 1.0, 1e-6);
  EXPECT_NEAR(L1(out.waypoints, out.modes[best]), 0.0, 1e-5);
  EXPECT_GT(L1(out.modes[0], out.modes[1]), 0.1);  // winner-takes-all keeps them apart
  EXPECT_GT(L1(out.modes[1], out.modes[2]), 0.1);
  // a one-mode student has no proposals
  StudentConfig single;
  single.channels = 8;
  WriteUntrainedStudent(single, 1, (dir_ / "single.pt").string());
  EXPECT_TRUE(LoadStudent((dir_ / "single.pt").string())->Predict(in).modes.empty());
  const auto drive = RunCli("drive --suite " + Source("scenarios/smoke.yaml") + " --route grid_left --agent student:" +
                            o.out + " --max-steps 40");
  EXPECT_EQ(drive.code, 0) << drive.out;
}

TEST_F(Students, TorchScriptFromPythonGivesPythonsOutputAndDrives) {
  const std::string model = (dir_ / "ts.pt").string(), check = (dir_ / "ts.json").string();
  const auto [ok, out] = Python(Source("examples/export_torchscript.py") + " --out " + model + " --check " + check);
  ASSERT_TRUE(ok) << out;
  const std::unique_ptr<Policy> p = LoadTorchScript(model);
  // Python's input: image[c, h, w] = linspace(0, 1) -- rebuilt here in HWC, exactly as floats
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(check));
  const int w = p->config().width, h = p->config().height;
  ASSERT_EQ(w, 256);
  ASSERT_EQ(h, 144);
  // uint8 frames cannot hold a linspace: compare through a frame of the same picture rounded to 1/255
  std::vector<uint8_t> img(static_cast<size_t>(w) * h * 3);
  const double n = 3.0 * w * h - 1;
  for (int c = 0; c < 3; ++c)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        img[(static_cast<size_t>(y) * w + x) * 3 + c] =
            static_cast<uint8_t>(std::lround(255.0 * ((c * h + y) * w + x) / n));
  StudentInput in;
  in.frames = {img.data()};
  in.speed_mps = 4.0f, in.command = 1, in.target_point[0] = 20.0f, in.target_point[1] = 5.0f;
  const std::vector<Vec2> wp = p->Predict(in).waypoints;
  ASSERT_EQ(wp.size(), j["waypoints"].size());
  for (size_t i = 0; i < wp.size(); ++i) {
    // the straight-line part is exact; the CNN's correction sees the rounded picture (|error| < 0.05 m)
    EXPECT_NEAR(wp[i].x, j["waypoints"][i][0].get<double>(), 0.05);
    EXPECT_NEAR(wp[i].y, j["waypoints"][i][1].get<double>(), 0.05);
  }
  EXPECT_GT(wp.back().x, 10.0);  // it goes forward toward the target
  const auto d = RunCli("drive --suite " + Source("scenarios/smoke.yaml") + " --route grid_left --agent torchscript:" +
                        model + " --max-steps 60");
  EXPECT_EQ(d.code, 0) << d.out;
}

TEST_F(Students, DaggerDrivesLabelsAggregatesAndRetrains) {
  const std::string model = (dir_ / "dagger.pt").string();
  const auto r = RunCli("dagger --suite " + Source("scenarios/smoke.yaml") + " --data " + (dir_ / "data").string() +
                        " --out " + model + " --rounds 1 --beta 0.5 --epochs 1 --batch 16 --channels 8"
                        " --frame-stride 3 --max-steps 100 --jobs 2");
  ASSERT_EQ(r.code, 0) << r.out;
  const std::unique_ptr<Policy> p = LoadStudent(model);
  EXPECT_EQ(p->config().method, "dagger");
  EXPECT_EQ(p->config().info.at("dagger_round"), "1");
  // round 1's data: the student drove part of it, the teacher labelled all of it
  const fs::path round = dir_ / "dagger_rounds" / "round1";
  const auto [ok, out] = Python(
      "-c \"import h5py, glob, sys; fs = sorted(glob.glob('" + round.string() +
      "/*.h5')); d = [h5py.File(f)['driver'][:] for f in fs]; import numpy as np; d = np.concatenate(d);"
      " print(len(fs), len(d), int((d == 0).sum()), int((d == 1).sum()))\"");
  ASSERT_TRUE(ok) << out;
  int files = 0, steps = 0, teacher = 0, student = 0;
  ASSERT_EQ(std::sscanf(out.c_str(), "%d %d %d %d", &files, &steps, &teacher, &student), 4) << out;
  EXPECT_EQ(files, 3);
  EXPECT_EQ(steps, 300);
  EXPECT_GT(teacher, 0);
  EXPECT_GT(student, 0);
  EXPECT_EQ(p->config().info.at("frames"), std::to_string(450 + 300));
}

}  // namespace
}  // namespace roadschool::learn
