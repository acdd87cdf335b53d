// collect as a user runs it: never replacing data, resuming after a kill, failed workers, videos.

#include "roadschool/learn/collect.h"

#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>

#include "roadschool/core/process.h"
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

std::vector<std::string> Names(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// issue 28: collect --shard i/N, the shards writing into one folder at once (as an array job's),
// then --merge: the dataset one collect writes, byte for byte; a wrong N, a shard that another
// process is collecting, a merge with a shard missing: one line naming the shard, exit 2
TEST(Collect, ShardsIntoOneFolderMergeIntoTheOneProcessDataset) {
  const ScratchDir scratch("collect_shards");
  const fs::path clean = scratch / "clean", data = scratch / "data";
  const auto collect = [](const fs::path& out) {
    return "collect --suite " + Source("scenarios/smoke.yaml") + " --max-steps 20 --out " + out.string();
  };
  ASSERT_EQ(RunCli(collect(clean)).code, 0);
  // shards 0 and 2 at once, started together into a folder that does not exist yet
  const std::string both = "(" + std::string(ROADSCHOOL_BINARY) + " " + collect(data) + " --shard 0/3 & " +
                           ROADSCHOOL_BINARY + " " + collect(data) + " --shard 2/3; wait) >" +
                           (scratch / "log").string() + " 2>&1";
  ASSERT_EQ(std::system(both.c_str()), 0) << Bytes(scratch / "log");
  ASSERT_TRUE(fs::exists(data / "grid_left_rep0.h5")) << Bytes(scratch / "log");
  ASSERT_TRUE(fs::exists(data / "highway_merge_rep0.h5")) << Bytes(scratch / "log");
  EXPECT_FALSE(fs::exists(data / "manifest.json")) << "the manifest waits for the merge";
  const std::vector<std::string> before = Names(data);
  // the merge refuses while a shard is missing, and writes nothing
  const auto early = RunCli(collect(data) + " --merge");
  EXPECT_EQ(early.code, 2) << early.out;
  EXPECT_EQ(early.out.find('\n'), early.out.size() - 1) << "one line: " << early.out;
  EXPECT_NE(early.out.find("shard 1/3 not finished"), std::string::npos) << early.out;
  EXPECT_EQ(Names(data), before);
  // another N than the shards under way, an index out of range: refused, nothing touched
  const auto other_n = RunCli(collect(data) + " --shard 1/4");
  EXPECT_EQ(other_n.code, 2) << other_n.out;
  EXPECT_NE(other_n.out.find("collect --shard 1/4: "), std::string::npos) << other_n.out;
  EXPECT_NE(other_n.out.find("split into 3 shards"), std::string::npos) << other_n.out;
  const auto out_of_range = RunCli(collect(data) + " --shard 3/3");
  EXPECT_EQ(out_of_range.code, 2) << out_of_range.out;
  EXPECT_NE(out_of_range.out.find("'3/3'"), std::string::npos) << out_of_range.out;
  // a shard that another process is collecting (it holds the shard's lock): refused
  {
    const FileLock other((data / "collecting.shard-1-of-3.lock").string());
    ASSERT_TRUE(other.held());
    const auto twice = RunCli(collect(data) + " --shard 1/3");
    EXPECT_EQ(twice.code, 2) << twice.out;
    EXPECT_EQ(twice.out.find('\n'), twice.out.size() - 1) << "one line: " << twice.out;
    EXPECT_NE(twice.out.find("collect --shard 1/3: "), std::string::npos) << twice.out;
    EXPECT_NE(twice.out.find("another process"), std::string::npos) << twice.out;
    const auto merging = RunCli(collect(data) + " --merge");
    EXPECT_EQ(merging.code, 2) << merging.out;
    EXPECT_NE(merging.out.find("shard 1/3 is still being collected"), std::string::npos) << merging.out;
  }
  EXPECT_EQ(Names(data), before);
  // a finished shard again, without --resume: refused; with it, nothing to do
  const auto again = RunCli(collect(data) + " --shard 0/3");
  EXPECT_EQ(again.code, 2) << again.out;
  EXPECT_NE(again.out.find("--resume"), std::string::npos) << again.out;
  EXPECT_EQ(RunCli(collect(data) + " --shard 0/3 --resume").code, 0);
  // the last shard, then the merge: the one-process dataset, and nothing else left in the folder
  ASSERT_EQ(RunCli(collect(data) + " --shard 1/3").code, 0);
  const auto other_options = RunCli(collect(data) + " --merge --noise 0.5");
  EXPECT_EQ(other_options.code, 2) << other_options.out;
  EXPECT_NE(other_options.out.find("other options"), std::string::npos) << other_options.out;
  const auto merged = RunCli(collect(data) + " --merge");
  ASSERT_EQ(merged.code, 0) << merged.out;
  ASSERT_EQ(Names(data), Names(clean));
  for (const std::string& n : Names(clean))
    EXPECT_TRUE(Bytes(data / n) == Bytes(clean / n)) << n << " differs";
  // a merge run again (a requeued merge job) changes nothing
  const auto twice = RunCli(collect(data) + " --merge");
  EXPECT_EQ(twice.code, 0) << twice.out;
  EXPECT_NE(twice.out.find("complete already"), std::string::npos) << twice.out;
  EXPECT_EQ(Bytes(data / "manifest.json"), Bytes(clean / "manifest.json"));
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
