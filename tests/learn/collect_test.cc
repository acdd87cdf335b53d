// collect as a user runs it: never replacing data, resuming after a kill, failed workers, videos.

#include "roadschool/learn/collect.h"

#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>

#include "roadschool/io/video.h"
#include "roadschool/learn/dataset.h"
#include "test_util.h"

namespace roadschool::learn {
namespace {

namespace fs = std::filesystem;
using roadschool::testing::RunCli;
using roadschool::testing::ScratchDir;
using roadschool::testing::Source;

std::string Bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::string Collect(const fs::path& out) {
  return "collect --suite " + Source("scenarios/smoke.yaml") + " --max-steps 60 --jobs 1 --out " + out.string();
}

bool Holds(const fs::path& dir, const std::string& part) {
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().filename().string().find(part) != std::string::npos) return true;
  }
  return false;
}

TEST(Collect, NeverReplacesFilesInAFolderItDidNotMake) {
  const ScratchDir scratch("collect_mine");
  // a user's own episode, named as collect would name one, in a folder with no manifest
  const fs::path mine = scratch / "mine";
  fs::create_directories(mine);
  std::ofstream(mine / "grid_left_rep0.h5") << "a user's 38.5 MB episode";
  const auto r = RunCli(Collect(mine));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(r.out.find('\n'), r.out.size() - 1) << "one line: " << r.out;
  EXPECT_NE(r.out.find(mine.string()), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("grid_left_rep0.h5"), std::string::npos) << r.out;
  EXPECT_EQ(Bytes(mine / "grid_left_rep0.h5"), "a user's 38.5 MB episode");
  EXPECT_EQ(std::distance(fs::directory_iterator(mine), fs::directory_iterator{}), 1) << "nothing added";
  // nor with --resume: it is not a collect's folder
  const auto resumed = RunCli(Collect(mine) + " --resume");
  EXPECT_EQ(resumed.code, 2) << resumed.out;
  EXPECT_EQ(Bytes(mine / "grid_left_rep0.h5"), "a user's 38.5 MB episode");
}

TEST(EpisodeWriter, NeverReplacesAnExistingEpisode) {
  const ScratchDir scratch("episode_keep");
  EpisodeMeta m;
  m.camera_width = 4, m.camera_height = 2, m.bev_channels = 1, m.bev_height = 2, m.bev_width = 2;
  const std::vector<uint8_t> cam(4 * 2 * 3, 7), bev(4, 1);
  const std::vector<float> wp(16, 0.5f);
  const fs::path file = scratch / "a.h5";
  std::ofstream(file) << "complete";
  {
    EpisodeWriter w(file.string(), m);
    Sample s;
    s.camera = cam.data(), s.bev = bev.data(), s.waypoints = wp.data();
    w.Append(s);
    EXPECT_THROW(w.Close(), InputError);
  }
  EXPECT_EQ(Bytes(file), "complete");
  EXPECT_FALSE(Holds(scratch, ".tmp.")) << "the refused episode's temporary is gone";
}

// kill a collect mid-run (its parent: the workers die with it), then --resume: the dataset
// an uninterrupted collect writes, byte for byte, the finished episode kept as it was
TEST(Collect, ResumeAfterAKillGivesTheUninterruptedDataset) {
  const ScratchDir scratch("collect_resume");
  const fs::path clean = scratch / "clean", killed = scratch / "killed";
  ASSERT_EQ(RunCli(Collect(clean)).code, 0);
  const fs::path pid_file = scratch / "pid";
  const std::string start = std::string(ROADSCHOOL_BINARY) + " " + Collect(killed) + " >" +
                            (scratch / "log").string() + " 2>&1 & echo $! >" + pid_file.string();
  ASSERT_EQ(std::system(start.c_str()), 0);
  pid_t pid = 0;
  std::ifstream(pid_file) >> pid;
  ASSERT_GT(pid, 0);
  // once the first episode is done and the second half written
  const fs::path first = killed / "grid_left_rep0.h5";
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(90);
  while (!(fs::exists(first) && Holds(killed, "suburb_left_priority_rep0.h5.tmp.")) &&
         std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  ASSERT_TRUE(Holds(killed, "suburb_left_priority_rep0.h5.tmp.")) << Bytes(scratch / "log");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the worker dies with its parent
  ASSERT_FALSE(fs::exists(killed / "manifest.json"));
  // the stopped collect is refused without --resume
  const auto again = RunCli(Collect(killed));
  EXPECT_EQ(again.code, 2) << again.out;
  EXPECT_NE(again.out.find("--resume"), std::string::npos) << again.out;
  ASSERT_TRUE(fs::exists(first));
  const auto first_time = fs::last_write_time(first);
  const auto resumed = RunCli(Collect(killed) + " --resume");
  ASSERT_EQ(resumed.code, 0) << resumed.out;
  EXPECT_NE(resumed.out.find("done already"), std::string::npos) << resumed.out;
  EXPECT_EQ(fs::last_write_time(first), first_time) << "a finished episode is not redone";
  // the same files, the same bytes
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(clean)) names.push_back(e.path().filename().string());
  EXPECT_EQ(names.size(), 4u);  // 3 episodes and the manifest
  for (const std::string& n : names) {
    ASSERT_TRUE(fs::exists(killed / n)) << n;
    if (n != "manifest.json") {
      EXPECT_TRUE(Bytes(killed / n) == Bytes(clean / n)) << n << " differs";
    }
  }
  EXPECT_EQ(std::distance(fs::directory_iterator(killed), fs::directory_iterator{}), 4) << "no temporary left";
  // the manifests say the same
  std::string a = Bytes(clean / "manifest.json"), b = Bytes(killed / "manifest.json");
  EXPECT_EQ(a, b);
  // a complete dataset: --resume has nothing to do, and changes nothing
  const auto done = RunCli(Collect(killed) + " --resume");
  EXPECT_EQ(done.code, 0) << done.out;
  EXPECT_EQ(Bytes(killed / "manifest.json"), b);
  const auto other_dataset = RunCli(Collect(killed) + " --resume --noise 0.5");
  EXPECT_EQ(other_dataset.code, 2) << other_dataset.out;
  EXPECT_NE(other_dataset.out.find("other options"), std::string::npos) << other_dataset.out;
  // other options than the stopped collect's are refused
  fs::remove(killed / "manifest.json");
  std::ofstream(killed / "collecting.json") << "{\"noise\": 0.5}\n";
  const auto other = RunCli(Collect(killed) + " --resume");
  EXPECT_EQ(other.code, 2) << other.out;
  EXPECT_NE(other.out.find("other options"), std::string::npos) << other.out;
}

// a worker that dies is a failed episode, reported, not a user error; the others run to their end
TEST(Collect, AFailedWorkerIsAFailedEpisodeAndTheOthersFinish) {
  const ScratchDir scratch("collect_fail");
  const fs::path out = scratch / "data";
  const auto r = RunCli("collect --suite " + Source("scenarios/smoke.yaml") + " --max-steps 40 --jobs 2 --out " +
                        out.string() + " --driver fault:abort@1 --beta 0");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("3 of 3 episodes failed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("SIGABRT"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--resume"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out / "manifest.json"));
  EXPECT_FALSE(Holds(out, ".tmp")) << "a failed worker's temporaries are removed";
  EXPECT_FALSE(Holds(out, ".h5"));
}

// a worker whose collect is gone (here: a parent that is not its own) publishes nothing
TEST(Collect, AnOrphanedWorkerWritesNothingIntoTheDataset) {
  const ScratchDir scratch("collect_orphan");
  const fs::path out = scratch / "data";
  fs::create_directories(out);
  const auto r = RunCli("collect --suite " + Source("scenarios/smoke.yaml") + " --max-steps 10 --out " + out.string() +
                        " --route grid_left --repetition 0 --parent 1");
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("nothing written"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::is_empty(out)) << "no episode, no note, no temporary";
}

// collect makes videos with the observer eval and drive use: a frame a step
TEST(Collect, VideosOfEveryEpisode) {
  const ScratchDir scratch("collect_videos");
  const auto r = RunCli("collect --suite " + Source("scenarios/smoke.yaml") + " --max-steps 20 --jobs 2 --out " +
                        (scratch / "data").string() + " --videos " + (scratch / "videos").string());
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* route : {"grid_left", "suburb_left_priority", "highway_merge"}) {
    const fs::path v = scratch / "videos" / (std::string(route) + "_rep0.mp4");
    ASSERT_TRUE(fs::exists(v)) << v;
    EXPECT_EQ(io::ProbeVideo(v.string()).frames, 20) << v;
  }
  EXPECT_FALSE(Holds(scratch / "data", ".mp4")) << "videos stay out of the dataset";
}

}  // namespace
}  // namespace roadschool::learn
