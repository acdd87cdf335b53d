// Videos with OpenCV's VideoWriter (FFmpeg back end): H.264 in MP4.

#include "roadschool/io/video.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "media.h"
#include "roadschool/core/types.h"

namespace roadschool::io {
namespace fs = std::filesystem;

struct VideoWriter::Impl {
  cv::VideoWriter writer;
  int width = 0, height = 0;
  cv::Mat bgr;
};

VideoWriter::VideoWriter(const std::string& path, double fps)
    : impl_(std::make_unique<Impl>()), path_(path), fps_(fps) {
  const std::string ext = fs::path(path).extension().string();
  if (ext == ".mp4") {
    codec_ = "avc1";  // H.264 (libx264 through FFmpeg): plays in browsers
  } else if (ext == ".avi") {
    codec_ = "MJPG";
  } else {
    throw InputError(path + ": a video file must end in .mp4 (H.264) or .avi (Motion JPEG)");
  }
  const fs::path parent = fs::path(path).parent_path();
  std::error_code ec;
  if (!parent.empty() && !fs::is_directory(parent, ec)) {
    throw InputError(path + ": the folder " + parent.string() + " does not exist; create it first");
  }
  if (fps <= 0) throw InputError(path + ": the frame rate must be > 0");
  temp_ = TempPath(path);
}

VideoWriter::~VideoWriter() {
  if (impl_ && impl_->writer.isOpened()) {
    impl_->writer.release();
    std::error_code ec;
    fs::remove(temp_, ec);
  }
}

void VideoWriter::Write(const render::Image& frame) {
  Impl& m = *impl_;
  if (!m.writer.isOpened()) {
    if (frames_ > 0) throw std::runtime_error(path_ + ": the video is closed");
    if (frame.width % 2 || frame.height % 2) {
      throw std::runtime_error(path_ + ": H.264 (yuv420p) needs an even frame width and height");
    }
    m.width = frame.width;
    m.height = frame.height;
    const int fourcc = cv::VideoWriter::fourcc(codec_[0], codec_[1], codec_[2], codec_[3]);
    if (!m.writer.open(temp_, cv::CAP_FFMPEG, fourcc, fps_, cv::Size(m.width, m.height), true)) {
      throw InputError(path_ + ": cannot open a " + codec_ +
                       " video writer (is the folder writable and OpenCV built with FFmpeg?)");
    }
  }
  if (frame.width != m.width || frame.height != m.height) {
    throw std::runtime_error(path_ + ": every frame must be " + std::to_string(m.width) + "x" +
                             std::to_string(m.height));
  }
  const cv::Mat rgb(frame.height, frame.width, CV_8UC3, const_cast<uint8_t*>(frame.rgb.data()));
  cv::cvtColor(rgb, m.bgr, cv::COLOR_RGB2BGR);
  m.writer.write(m.bgr);
  ++frames_;
}

void VideoWriter::Close() {
  Impl& m = *impl_;
  if (!m.writer.isOpened()) return;
  m.writer.release();
  std::error_code ec;
  fs::rename(temp_, path_, ec);
  if (ec) {
    fs::remove(temp_, ec);
    throw InputError(path_ + ": cannot move the finished video into place");
  }
}

namespace {

// a horizontal bar in [x, x + w]: value in [0, 1] from the left, or [-1, 1] from the centre
void Bar(cv::Mat& img, int x, int y, int w, int h, double value, bool centred, cv::Scalar colour) {
  cv::rectangle(img, cv::Rect(x, y, w, h), cv::Scalar(70, 70, 76), cv::FILLED);
  if (centred) {
    const int mid = x + w / 2;
    const int end =
        mid - static_cast<int>(std::lround(std::clamp(value, -1.0, 1.0) * w / 2));  // left positive
    cv::rectangle(img, cv::Point(std::min(mid, end), y), cv::Point(std::max(mid, end), y + h), colour,
                  cv::FILLED);
    cv::line(img, cv::Point(mid, y - 2), cv::Point(mid, y + h + 2), cv::Scalar(200, 200, 200), 1);
  } else {
    cv::rectangle(img, cv::Rect(x, y, static_cast<int>(std::lround(std::clamp(value, 0.0, 1.0) * w)), h),
                  colour, cv::FILLED);
  }
}

}  // namespace

render::Image ComposeFrame(const render::Image& camera, const render::Image& bev_rgb,
                           const render::HudInfo& hud, const std::vector<std::string>& recent_events) {
  constexpr int kViewH = 288, kPanelH = 104;
  const int cam_w = 2 * ((camera.width * kViewH / std::max(camera.height, 1) + 1) / 2);
  const int bev_w = 2 * ((bev_rgb.width * kViewH / std::max(bev_rgb.height, 1) + 1) / 2);
  render::Image out;
  out.Resize(cam_w + bev_w, kViewH + kPanelH);
  cv::Mat canvas(out.height, out.width, CV_8UC3, out.rgb.data());  // RGB
  canvas.setTo(cv::Scalar(24, 25, 28));
  const cv::Mat cam(camera.height, camera.width, CV_8UC3, const_cast<uint8_t*>(camera.rgb.data()));
  const cv::Mat bev(bev_rgb.height, bev_rgb.width, CV_8UC3, const_cast<uint8_t*>(bev_rgb.rgb.data()));
  cv::Mat cam_cell = canvas(cv::Rect(0, 0, cam_w, kViewH)),
          bev_cell = canvas(cv::Rect(cam_w, 0, bev_w, kViewH));
  cv::resize(cam, cam_cell, cam_cell.size(), 0, 0, cv::INTER_LINEAR);
  cv::resize(bev, bev_cell, bev_cell.size(), 0, 0, cv::INTER_NEAREST);

  const cv::Scalar white(235, 235, 235), grey(170, 170, 175);
  char text[160];
  // row 1: title and time
  // (a long title is cut short of the time, which it overwrote)
  DrawLabel(canvas, FitText(hud.title, 0.5, cam_w - 110), {10, kViewH + 22}, 0.5, white);
  std::snprintf(text, sizeof text, "t %.1f s", hud.time_s);
  DrawLabel(canvas, text, {cam_w - 90, kViewH + 22}, 0.5, grey);
  // row 2: speed and route progress
  if (hud.speed_limit_mps >= 0) {
    std::snprintf(text, sizeof text, "%5.1f km/h (limit %.0f)", hud.speed_mps * 3.6,
                  hud.speed_limit_mps * 3.6);
  } else {
    std::snprintf(text, sizeof text, "%5.1f km/h", hud.speed_mps * 3.6);
  }
  DrawLabel(canvas, text, {10, kViewH + 50}, 0.55, white);
  std::snprintf(text, sizeof text, "route %3.0f%%", 100.0 * std::clamp(hud.progress, 0.0, 1.0));
  DrawLabel(canvas, text, {230, kViewH + 50}, 0.45, grey);
  Bar(canvas, 330, kViewH + 40, 170, 10, hud.progress, false, cv::Scalar(60, 130, 220));
  // row 3: controls
  DrawLabel(canvas, "steer", {10, kViewH + 86}, 0.42, grey);
  Bar(canvas, 60, kViewH + 76, 110, 10, hud.steer, true, cv::Scalar(230, 200, 60));
  DrawLabel(canvas, "throttle", {185, kViewH + 86}, 0.42, grey);
  Bar(canvas, 258, kViewH + 76, 80, 10, hud.throttle, false, cv::Scalar(60, 200, 90));
  DrawLabel(canvas, "brake", {352, kViewH + 86}, 0.42, grey);
  Bar(canvas, 405, kViewH + 76, 80, 10, hud.brake, false, cv::Scalar(230, 60, 50));
  // right column: the caller's text lines
  int y = kViewH + 20;
  for (size_t i = 0; i < hud.lines.size() && i < 4; ++i, y += 22) {
    DrawLabel(canvas, hud.lines[i], {520, y}, 0.42, white);
  }
  // events over the camera, newest last
  y = 22;
  const size_t first = recent_events.size() > 5 ? recent_events.size() - 5 : 0;
  for (size_t i = first; i < recent_events.size(); ++i, y += 22) {
    DrawLabel(canvas, recent_events[i], {8, y}, 0.55, cv::Scalar(255, 90, 60));
  }
  return out;
}

RolloutVideo::RolloutVideo(const std::string& path, double fps, double event_hold_s)
    : writer_(path, fps), hold_frames_(std::max(1, static_cast<int>(std::lround(event_hold_s * fps)))) {}

void RolloutVideo::Add(const render::Image& camera, const render::Image& bev_rgb,
                       const render::HudInfo& hud) {
  for (const auto& e : hud.events) events_.emplace_back(e, hold_frames_);
  std::vector<std::string> shown;
  for (const auto& e : events_) shown.push_back(e.first);
  writer_.Write(ComposeFrame(camera, bev_rgb, hud, shown));
  for (auto& e : events_) --e.second;
  while (!events_.empty() && events_.front().second <= 0) events_.pop_front();
}

VideoInfo ProbeVideo(const std::string& path) {
  cv::VideoCapture cap(path, cv::CAP_FFMPEG);
  if (!cap.isOpened()) throw InputError(path + ": cannot open as a video");
  VideoInfo info;
  info.width = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_WIDTH));
  info.height = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_HEIGHT));
  info.fps = cap.get(cv::CAP_PROP_FPS);
  const int fourcc = static_cast<int>(cap.get(cv::CAP_PROP_FOURCC));
  for (int i = 0; i < 4; ++i) info.fourcc += static_cast<char>((fourcc >> (8 * i)) & 0xff);
  cv::Mat frame;
  while (cap.read(frame)) ++info.frames;
  return info;
}

}  // namespace roadschool::io
