// Images and videos with OpenCV (src/io/image.cc, src/io/video.cc), and the
// command line that makes them: drive --video, snapshot.

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "roadschool/core/types.h"
#include "roadschool/io/image.h"
#include "roadschool/io/video.h"

#include "test_util.h"

namespace roadschool::io {
namespace {
namespace fs = std::filesystem;

using roadschool::testing::RunCli;
using Result = roadschool::testing::CliResult;
using roadschool::testing::ScratchDir;

std::string Smoke() { return std::string(ROADSCHOOL_SOURCE_DIR) + "/scenarios/smoke.yaml"; }

render::Image Gradient(int w, int h, int shift) {
  render::Image im;
  im.Resize(w, h);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      uint8_t* p = im.At(r, c);
      p[0] = static_cast<uint8_t>((c * 4 + shift) % 256);
      p[1] = static_cast<uint8_t>(r * 2);
      p[2] = 128;
    }
  }
  return im;
}

TEST(Image, PngRoundTripsExactly) {
  const ScratchDir dir("render_png");
  const render::Image im = Gradient(64, 40, 0);
  WritePng((dir / "a.png").string(), im);
  const render::Image back = ReadImage((dir / "a.png").string());
  EXPECT_EQ(back.width, 64);
  EXPECT_EQ(back.height, 40);
  EXPECT_EQ(back.rgb, im.rgb);
  // nothing but the file is left behind
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 1);
  EXPECT_THROW(WritePng((dir / "a.jpg").string(), im), InputError);
  EXPECT_THROW(WritePng((dir / "no/such/dir/a.png").string(), im), InputError);
  EXPECT_THROW(ReadImage((dir / "missing.png").string()), InputError);
}

TEST(Video, H264Mp4ReadsBackWithItsFramesAndSize) {
  const ScratchDir dir("render_video");
  const std::string path = (dir / "v.mp4").string();
  {
    VideoWriter w(path, 20.0);
    for (int i = 0; i < 25; ++i) w.Write(Gradient(160, 90, i * 5));
    EXPECT_FALSE(fs::exists(path));  // only once closed
    w.Close();
  }
  const VideoInfo info = ProbeVideo(path);
  EXPECT_EQ(info.frames, 25);
  EXPECT_EQ(info.width, 160);
  EXPECT_EQ(info.height, 90);
  EXPECT_NEAR(info.fps, 20.0, 0.01);
  EXPECT_TRUE(info.fourcc == "avc1" || info.fourcc == "h264") << info.fourcc;
  // a writer dropped before Close leaves nothing
  {
    VideoWriter w((dir / "dropped.mp4").string(), 20.0);
    w.Write(Gradient(160, 90, 0));
  }
  EXPECT_FALSE(fs::exists(dir / "dropped.mp4"));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 1);
  EXPECT_THROW(VideoWriter((dir / "v.mkv").string(), 20.0), InputError);
  EXPECT_THROW(VideoWriter((dir / "none/v.mp4").string(), 20.0), InputError);
}

TEST(Video, FramesComposeCameraBevAndHud) {
  render::HudInfo hud;
  hud.title = "route";
  hud.speed_mps = 10.0;
  hud.lines = {"command LEFT"};
  const render::Image frame = ComposeFrame(Gradient(256, 144, 0), Gradient(192, 192, 0), hud, {"collision"});
  EXPECT_EQ(frame.width, 512 + 288);
  EXPECT_EQ(frame.height, 288 + 104);
  EXPECT_EQ(frame.width % 2, 0);
}

TEST(Cli, DriveWritesAVideoWithAFramePerStep) {
  const ScratchDir dir("render_drive");
  const std::string video = (dir / "run.mp4").string();
  const Result r =
      RunCli("drive --suite " + Smoke() +
             " --route grid_left --agent \"scripted:0,0.5,0@1\" --max-steps 30 --video " + video);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("grid_left:"), std::string::npos) << r.out;  // the summary stays
  EXPECT_NE(r.out.find("video: "), std::string::npos) << r.out;
  const VideoInfo info = ProbeVideo(video);
  EXPECT_EQ(info.frames, 30);
  EXPECT_EQ(info.width, 800);
  EXPECT_EQ(info.height, 392);
  // a bad video path is bad input: one line, exit 2, before anything runs
  for (const std::string& bad : {(dir / "run.mkv").string(), (dir / "missing/run.mp4").string()}) {
    const Result b = RunCli("drive --suite " + Smoke() + " --route grid_left --video " + bad);
    EXPECT_EQ(b.code, 2) << b.out;
    EXPECT_EQ(b.out.find('\n'), b.out.size() - 1) << b.out;
  }
}

TEST(Cli, SnapshotWritesTheViewsAtTheSteps) {
  const ScratchDir dir("render_snapshot");
  const Result r = RunCli("snapshot --suite " + Smoke() +
                          " --route grid_left --steps 0,5 --views bev,camera,bev_tensor "
                          "--cameras front,left --out " +
                          dir.string());
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* f : {"grid_left_00000_bev.png", "grid_left_00005_bev.png", "grid_left_00005_front.png",
                        "grid_left_00005_left.png", "grid_left_00005_bev.npy"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f << "\n" << r.out;
  }
  EXPECT_EQ(ReadImage((dir / "grid_left_00005_front.png").string()).width, 256);
  // the tensor: a NumPy header naming its shape, then C x H x W bytes
  std::ifstream npy(dir / "grid_left_00005_bev.npy", std::ios::binary);
  std::string header(128, '\0');
  npy.read(header.data(), 128);
  EXPECT_EQ(header.substr(1, 5), "NUMPY");
  EXPECT_NE(header.find("'shape': (13, 192, 192)"), std::string::npos) << header;
  EXPECT_EQ(fs::file_size(dir / "grid_left_00005_bev.npy"), 128u + 13u * 192u * 192u);
  const Result bad =
      RunCli("snapshot --suite " + Smoke() + " --route grid_left --views radar --out " + dir.string());
  EXPECT_EQ(bad.code, 2) << bad.out;
}

}  // namespace
}  // namespace roadschool::io
