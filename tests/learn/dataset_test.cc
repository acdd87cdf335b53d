// Datasets as users open them: h5py (Debian's python3-h5py), no roadschool code.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "roadschool/learn/dataset.h"
#include "test_util.h"

namespace roadschool::learn {
namespace {

namespace fs = std::filesystem;
using roadschool::testing::RunCli;
using roadschool::testing::Source;

TEST(Collect, WritesEpisodesThatH5pyReads) {
  const fs::path dir = fs::temp_directory_path() / ("roadschool_collect_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const auto r = RunCli("collect --suite " + Source("scenarios/smoke.yaml") + " --out " + dir.string() +
                        " --max-steps 60 --jobs 2");
  ASSERT_EQ(r.code, 0) << r.out;
  // the same data, bit for bit, from one worker
  const fs::path one = dir.string() + "_one";
  fs::remove_all(one);
  const auto r1 = RunCli("collect --suite " + Source("scenarios/smoke.yaml") + " --out " + one.string() +
                         " --max-steps 60 --jobs 1");
  ASSERT_EQ(r1.code, 0) << r1.out;
  ASSERT_TRUE(fs::exists(dir / "manifest.json"));
  // a Python user's view of the data
  const fs::path script = dir / "check.py";
  std::ofstream(script) << R"(import json, sys, h5py, numpy as np
d = sys.argv[1]
m = json.load(open(d + '/manifest.json'))
assert m['episodes_count'] == 3 and m['frames'] == 180, m
for e in m['episodes']:
    f = h5py.File(d + '/' + e['file'], 'r')
    T = e['frames']
    assert f['camera/front'].shape == (T, 144, 256, 3) and f['camera/front'].dtype == np.uint8
    assert f['bev'].shape[0] == T and f['bev'].shape[1] == 13 and f['bev'].dtype == np.uint8
    assert f['teacher/waypoints'].shape == (T, 8, 2)
    c = f['teacher/controls'][:]
    assert c.shape == (T, 3) and (c[:, 0] >= -1).all() and (c[:, 0] <= 1).all() and (c[:, 1:] >= 0).all()
    assert (f['measurements/speed'][:] >= -0.1).all()
    assert f['camera/front'][T - 1].std() > 5, 'a blank picture'
    assert f.attrs['route'].decode() == e['route']
    assert f['measurements/command'].dtype == np.int8
    g = h5py.File(sys.argv[2] + '/' + e['file'], 'r')
    for k in ['camera/front', 'bev', 'teacher/controls', 'teacher/waypoints', 'measurements/target_point']:
        assert np.array_equal(f[k][:], g[k][:]), k + ' differs between 2 workers and 1'
print('ok')
)";
  const std::string cmd = "/usr/bin/python3 " + script.string() + " " + dir.string() + " " + one.string() + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  char buf[512];
  std::string out;
  while (fgets(buf, sizeof buf, pipe)) out += buf;
  EXPECT_EQ(pclose(pipe), 0) << out;
  EXPECT_EQ(out, "ok\n");
  // an existing dataset is never overwritten
  const auto again = RunCli("collect --suite " + Source("scenarios/smoke.yaml") + " --out " + dir.string());
  EXPECT_EQ(again.code, 2) << again.out;
}

TEST(EpisodeWriter, LeavesNothingWhenNotClosed) {
  const fs::path dir = fs::temp_directory_path() / ("roadschool_episode_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  EpisodeMeta m;
  m.camera_width = 4, m.camera_height = 2, m.bev_channels = 1, m.bev_height = 2, m.bev_width = 2;
  const std::vector<uint8_t> cam(4 * 2 * 3, 7), bev(4, 1);
  const std::vector<float> wp(16, 0.5f);
  {
    EpisodeWriter w((dir / "a.h5").string(), m);
    Sample s;
    s.camera = cam.data(), s.bev = bev.data(), s.waypoints = wp.data();
    w.Append(s);
    EXPECT_EQ(w.steps(), 1);
  }
  EXPECT_FALSE(fs::exists(dir / "a.h5"));
  EXPECT_TRUE(fs::is_empty(dir));
  EXPECT_THROW(EpisodeWriter("/proc/no/such/dir/x.h5", m), std::exception);
}

}  // namespace
}  // namespace roadschool::learn
