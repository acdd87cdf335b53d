// The learned privileged teacher (bev-teacher) and the students that learn from it (lbc, latent,
// perception), on a tiny generated dataset whose BEV and camera both show where the road goes: the
// teacher's loss falls and it drives on the privileged track; each student's distillation term
// falls; latent matching draws the student's features to the teacher's; the perception head's IoU
// rises; the BEV's bit packing against values worked by hand; bad input is one line, exit 2.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <random>
#include <string>

#include "learn/frames.h"
#include "roadschool/learn/dataset.h"
#include "roadschool/learn/student.h"
#include "test_util.h"

namespace roadschool::learn {
namespace {

namespace fs = std::filesystem;
using roadschool::testing::RunCli;
using roadschool::testing::Source;

TEST(BevLayout, PacksEveryChannelAsABitOfItsPooledCell) {
  // 3 channels of 4 x 4, pooled 2 x 2: channel 0 set at (0, 0), channel 2 at (3, 2) and (2, 3)
  std::vector<uint8_t> bev(3 * 16, 0);
  bev[0] = 255, bev[2 * 16 + 3 * 4 + 2] = 255, bev[2 * 16 + 2 * 4 + 3] = 1;
  const BevLayout l{3, 4, 4, 2};
  std::vector<uint16_t> cells(l.cells(), 0xffff);
  PackBev(bev.data(), l, cells.data());
  EXPECT_EQ(cells, (std::vector<uint16_t>{1, 0, 0, 4}));
  EXPECT_EQ(l.Text(), "3x4x4/max2");
  BevLayout back;
  ASSERT_TRUE(ParseBevLayout("13x192x192/max2", &back));
  EXPECT_EQ(back.rows(), 96);
  EXPECT_FALSE(ParseBevLayout("13x192x192/max3", &back));
  EXPECT_FALSE(ParseBevLayout("13x192x190/max4", &back));
  EXPECT_FALSE(ParseBevLayout("13x192x192/max2x", &back));
}

// two episodes of frames in which the road (a band) lies left or right by a random shift s; the
// BEV shows it (road, route), the camera a bright band where it is, and the planner's waypoints
// go toward it; every third frame a car stands ahead (BEV vehicle channel, a red box) and the
// waypoints are short
class BevTeacher : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("roadschool_bev_teacher_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    Write(dir_ / "data", 13, 192, 2, kFrames);
    Write(dir_ / "other_layout", 1, 2, 1, 8);
    // the teacher, and each student of it, trained once for the tests below
    TrainOptions t = Toy("bev-teacher", "teacher.pt");
    t.epochs = 8;
    results_["bev-teacher"] = Train(t);
    for (const std::string method : {"lbc", "latent", "perception"}) {
      TrainOptions o = Toy(method, method + ".pt");
      o.teacher = Model("bev-teacher");
      if (method == "perception") o.epochs = 15, o.lr = 3e-3;  // a decoder of 13 x 96 x 96 learns slower
      results_[method] = Train(o);
    }
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static std::string Model(const std::string& method) {
    return (dir_ / (method == "bev-teacher" ? "teacher.pt" : method + ".pt")).string();
  }

  static void Write(const fs::path& folder, int channels, int size, int episodes, int frames) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> shift(-1.0f, 1.0f);
    std::uniform_int_distribution<int> noise(-20, 20);
    EpisodeMeta meta;
    meta.camera_width = kCameraWidth, meta.camera_height = kCameraHeight;
    meta.bev_channels = channels, meta.bev_height = size, meta.bev_width = size;
    std::vector<uint8_t> cam(static_cast<size_t>(kCameraWidth) * kCameraHeight * 3);
    std::vector<uint8_t> bev(static_cast<size_t>(channels) * size * size);
    for (int e = 0; e < episodes; ++e) {
      EpisodeWriter w((folder / ("toy_" + std::to_string(e) + ".h5")).string(), meta);
      for (int i = 0; i < frames; ++i) {
        const float s = shift(rng);
        const bool car = i % 3 == 0;
        std::fill(bev.begin(), bev.end(), 0);
        const auto set = [&](int ch, int r0, int r1, int c0, int c1) {
          if (ch >= channels) return;
          for (int r = std::max(0, r0); r < std::min(size, r1); ++r) {
            for (int c = std::max(0, c0); c < std::min(size, c1); ++c)
              bev[(static_cast<size_t>(ch) * size + r) * size + c] = 255;
          }
        };
        const int band = 96 + static_cast<int>(40 * s);
        set(0, 0, 192, band - 30, band + 30);  // road
        set(6, 0, 144, band - 5, band + 5);    // route
        if (car) set(10, 40, 60, band - 8, band + 8);
        set(12, 136, 152, 92, 100);  // the ego
        const int cam_band = 128 + static_cast<int>(60 * s);
        for (int r = 0; r < kCameraHeight; ++r) {
          for (int c = 0; c < kCameraWidth; ++c) {
            const bool road = r >= 72 && std::abs(c - cam_band) < 40,
                       box = car && r >= 60 && r < 80 && std::abs(c - cam_band) < 15;
            uint8_t* p = &cam[(static_cast<size_t>(r) * kCameraWidth + c) * 3];
            for (int k = 0; k < 3; ++k) {
              const int v = box ? (k == 0 ? 220 : 30) : road ? 200 : 80;
              p[k] = static_cast<uint8_t>(std::clamp(v + noise(rng), 0, 255));
            }
          }
        }
        std::vector<float> wp;
        for (int j = 1; j <= kWaypoints; ++j)
          wp.insert(wp.end(), {(car ? 0.5f : 2.0f) * j, -8.0f * s * j / 8.0f});
        Sample x;
        x.camera = cam.data(), x.bev = bev.data(), x.waypoints = wp.data();
        x.speed_mps = 5.0f, x.target_point[0] = 20.0f, x.target_point[1] = -8.0f * s;
        x.command = static_cast<int8_t>(i % 3);
        w.Append(x);
      }
      w.Close();
    }
  }

  static TrainOptions Toy(const std::string& method, const std::string& out) {
    TrainOptions o;
    o.data = {(dir_ / "data").string()};
    o.out = (dir_ / out).string();
    o.student.method = method;
    o.student.head = method == "lbc" ? "branched" : method;
    o.student.aux = method != "bev-teacher";
    o.student.width = kHalfWidth, o.student.height = kHalfHeight;
    o.student.channels = 8;
    o.epochs = 6;
    o.batch = 8;
    o.frame_stride = 1;
    o.val_fraction = 0.5;  // the second episode
    o.threads = 1;
    return o;
  }

  static constexpr int kFrames = 48;
  static fs::path dir_;
  static std::map<std::string, TrainResult> results_;
};
fs::path BevTeacher::dir_;
std::map<std::string, TrainResult> BevTeacher::results_;

TEST_F(BevTeacher, ItsLossFallsAndItDrivesOnThePrivilegedTrack) {
  const TrainResult& r = results_.at("bev-teacher");
  ASSERT_EQ(r.epochs.size(), 8u);
  EXPECT_LT(r.epochs.back().train_loss, 0.5 * r.epochs.front().train_loss)
      << r.epochs.front().train_loss << " -> " << r.epochs.back().train_loss;
  const std::unique_ptr<BevPolicy> p = LoadBevTeacher(Model("bev-teacher"));
  EXPECT_EQ(p->config().method, "bev-teacher");
  EXPECT_EQ(p->config().bev_layout, "13x192x192/max2");
  // a frame of the data (shift 0, no car): every command's branch, the first command's drives
  std::vector<uint8_t> bev(13 * 192 * 192, 0);
  for (int r = 0; r < 192; ++r) {
    for (int c = 66; c < 126; ++c) bev[static_cast<size_t>(r) * 192 + c] = 255;
  }
  std::vector<uint16_t> cells(96 * 96);
  PackBev(bev.data(), BevLayout{}, cells.data());
  BevTeacherInput in;
  in.cells = cells.data(), in.speed_mps = 5.0f, in.target_point[0] = 20.0f;
  const PolicyOutput out = p->Predict(in);
  ASSERT_EQ(out.waypoints.size(), static_cast<size_t>(kWaypoints));
  ASSERT_EQ(out.modes.size(), static_cast<size_t>(kCommands));
  EXPECT_EQ(out.waypoints.back().x, out.modes[0].back().x);
  for (const Vec2& v : out.waypoints) EXPECT_TRUE(std::isfinite(v.x) && std::isfinite(v.y));
  const auto d = RunCli("drive --suite " + Source("scenarios/smoke.yaml") +
                        " --route grid_left --agent bev-teacher:" + Model("bev-teacher") + " --max-steps 40");
  EXPECT_EQ(d.code, 0) << d.out;
  EXPECT_NE(d.out.find("grid_left:"), std::string::npos) << d.out;
}

TEST_F(BevTeacher, EachStudentsDistillationTermFalls) {
  for (const std::string method : {"lbc", "latent", "perception"}) {
    const TrainResult& r = results_.at(method);
    EXPECT_TRUE(std::isfinite(r.epochs.front().train_match)) << method;
    EXPECT_LT(r.epochs.back().train_match, 0.7 * r.epochs.front().train_match)
        << method << ": " << r.epochs.front().train_match << " -> " << r.epochs.back().train_match;
    const std::unique_ptr<Policy> p = LoadStudent(Model(method));
    EXPECT_EQ(p->config().method, method);
    EXPECT_EQ(p->config().bev_layout, "13x192x192/max2");
    EXPECT_EQ(p->config().info.at("teacher"), Model("bev-teacher"));
    std::vector<uint8_t> img(static_cast<size_t>(kHalfWidth) * kHalfHeight * 3, 100);
    StudentInput in;
    in.frames = {img.data()};
    in.speed_mps = 5.0f, in.command = 1, in.target_point[0] = 20.0f;
    const PolicyOutput out = p->Predict(in);
    ASSERT_EQ(out.waypoints.size(), static_cast<size_t>(kWaypoints)) << method;
    for (const Vec2& v : out.waypoints) EXPECT_TRUE(std::isfinite(v.x) && std::isfinite(v.y)) << method;
  }
  // a camera student drives on the sensors track
  const auto d = RunCli("drive --suite " + Source("scenarios/smoke.yaml") +
                        " --route grid_left --agent student:" + Model("perception") + " --max-steps 30");
  EXPECT_EQ(d.code, 0) << d.out;
}

// on held-out frames: the student's predicted latent features come nearer the teacher's
TEST_F(BevTeacher, LatentMatchingDrawsTheStudentsFeaturesToTheTeachers) {
  const TrainResult& r = results_.at("latent");
  ASSERT_GT(r.val_samples, 0);
  EXPECT_LT(r.epochs.back().val_match, 0.5 * r.before.val_match)
      << r.before.val_match << " -> " << r.epochs.back().val_match;
}

// on held-out frames: the predicted BEV's IoU (road, route, vehicle, ego) rises
TEST_F(BevTeacher, ThePerceptionHeadsIouRises) {
  const TrainResult& r = results_.at("perception");
  ASSERT_EQ(r.before.val_iou.size(), 13u);
  ASSERT_EQ(r.epochs.back().val_iou.size(), 13u);
  double before = 0, after = 0;
  for (const int c : {0, 6, 10, 12})
    before += r.before.val_iou[c] / 4, after += r.epochs.back().val_iou[c] / 4;
  EXPECT_GT(after, before + 0.1) << before << " -> " << after << "; road " << r.epochs.back().val_iou[0]
                                 << ", route " << r.epochs.back().val_iou[6] << ", vehicle "
                                 << r.epochs.back().val_iou[10] << ", ego " << r.epochs.back().val_iou[12];
  EXPECT_GT(r.epochs.back().val_iou[0], 0.5);  // the road
}

// DAgger: lbc's rounds driven by the camera student and labelled by the BEV teacher on the frames'
// BEV; the BEV teacher's own, driven by it on the privileged track and labelled by the planner
TEST_F(BevTeacher, DaggerRunsForTheTeacherAndForLbc) {
  const std::string common = " --suite " + Source("scenarios/smoke.yaml") + " --data " +
                             (dir_ / "data").string() +
                             " --rounds 1 --beta 0.5 --epochs 1 --batch 8 --channels 8 --resolution half"
                             " --frame-stride 4 --max-steps 40 --jobs 1 --threads 1";
  for (const std::string method : {"lbc", "bev-teacher"}) {
    const std::string model = (dir_ / (method + "_dagger.pt")).string();
    const auto r =
        RunCli("dagger --method " + method + (method == "lbc" ? " --teacher " + Model("bev-teacher") : "") +
               common + " --out " + model);
    ASSERT_EQ(r.code, 0) << r.out;
    StudentConfig c;
    if (method == "lbc") {
      c = LoadStudent(model)->config();
    } else {
      c = LoadBevTeacher(model)->config();
    }
    EXPECT_EQ(c.method, method + "-dagger");
    EXPECT_EQ(c.info.at("dagger_round"), "1");
    EXPECT_EQ(c.info.at("frames"), std::to_string(2 * kFrames + 3 * 40))
        << method;  // the toy data + smoke's 3 routes
  }
}

// bad input: one line, exit 2, naming the file and the mismatch; nothing written
TEST_F(BevTeacher, MismatchedTeachersAndTracksAreOneLineErrors) {
  const std::string data = " --data " + (dir_ / "data").string(), out = (dir_ / "bad.pt").string();
  const std::string small =
      " --epochs 1 --batch 8 --channels 8 --resolution half --threads 1 --frame-stride 4";
  const auto expect = [&](const std::string& args, const std::string& text) {
    const auto r = RunCli(args);
    EXPECT_EQ(r.code, 2) << args << ": " << r.out;
    EXPECT_NE(r.out.find(text), std::string::npos) << args << ": " << r.out;
    size_t lines = 0;
    for (size_t at = r.out.find("roadschool: "); at != std::string::npos;
         at = r.out.find("roadschool: ", at + 1))
      ++lines;
    EXPECT_EQ(lines, 1u) << r.out;
    EXPECT_FALSE(fs::exists(out)) << args;
  };
  const std::string teacher = Model("bev-teacher"), lbc = Model("lbc");
  expect("train --method lbc" + small + data + " --out " + out,
         "--method lbc learns from a BEV teacher: give --teacher");
  expect("train --method bc --teacher " + teacher + small + data + " --out " + out,
         "--teacher does not apply to --method bc");
  expect("train --method latent --teacher " + lbc + small + data + " --out " + out,
         "lbc.pt: --teacher is a lbc checkpoint, not a bev-teacher");
  // the data's BEV is not the teacher's layout
  expect("train --method perception --teacher " + teacher + small + " --data " +
             (dir_ / "other_layout").string() + " --out " + out,
         "its bev is 1x2x2; the BEV teacher's layout is 13x192x192/max2");
  // a student of one teacher's layout continued with a teacher of another
  const std::string coarse = (dir_ / "teacher4.pt").string();
  const auto t = RunCli("train --method bev-teacher --bev-pool 4" + small + data + " --out " + coarse);
  ASSERT_EQ(t.code, 0) << t.out;
  expect("train --method latent --teacher " + coarse + " --init " + Model("latent") + small + data +
             " --out " + out,
         "latent.pt: --init checkpoint reads the BEV as 13x192x192/max2, the teacher " + coarse +
             " as 13x192x192/max4");
  // the privileged teacher on the sensors track, as a camera student, and a student as the teacher
  const std::string smoke = " --suite " + Source("scenarios/smoke.yaml");
  expect("eval" + smoke + " --agent bev-teacher:" + teacher + " --out " + out,
         "agent 'bev-teacher:" + teacher + "' asks for privileged world state");
  expect("drive" + smoke + " --route grid_left --agent student:" + teacher + " --max-steps 5",
         "teacher.pt: a bev-teacher checkpoint (privileged");
  expect("drive" + smoke + " --route grid_left --agent bev-teacher:" + lbc + " --max-steps 5",
         "lbc.pt: a lbc checkpoint, not a bev-teacher");
}

}  // namespace
}  // namespace roadschool::learn
