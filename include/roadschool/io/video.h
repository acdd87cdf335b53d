#pragma once
// Rollout videos: H.264 MP4 through OpenCV's FFmpeg back end (browser-playable),
// the front camera and the BEV side by side over a head-up display.

#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "roadschool/render/hud.h"
#include "roadschool/render/image.h"

namespace roadschool::io {

/// Writes frames into a video file: ".mp4" is H.264 ('avc1'), ".avi" is
/// Motion JPEG. The file appears (renamed from a temporary) only on Close();
/// a writer destroyed before Close() leaves nothing behind. Throws InputError
/// for another extension or a path that cannot be written.
class VideoWriter {
 public:
  VideoWriter(const std::string& path, double fps);
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  /// Appends a frame; every frame must have the first one's size (even width and height).
  void Write(const render::Image& frame);
  /// Finishes the file and moves it into place.
  void Close();
  int frames() const { return frames_; }
  const std::string& codec() const { return codec_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_, temp_, codec_;
  double fps_;
  int frames_ = 0;
};

/// One video frame: the camera (left) and the BEV (right) scaled to 288 px
/// high, over a HUD panel with speed, controls, progress, the HUD's text lines
/// and its recent events.
render::Image ComposeFrame(const render::Image& camera, const render::Image& bev_rgb,
                           const render::HudInfo& hud, const std::vector<std::string>& recent_events);

/// A rollout video: frames composed as ComposeFrame, events kept on screen for
/// `event_hold_s` after they happen.
class RolloutVideo {
 public:
  RolloutVideo(const std::string& path, double fps, double event_hold_s = 3.0);
  void Add(const render::Image& camera, const render::Image& bev_rgb, const render::HudInfo& hud);
  void Close() { writer_.Close(); }
  int frames() const { return writer_.frames(); }

 private:
  VideoWriter writer_;
  int hold_frames_;
  std::deque<std::pair<std::string, int>> events_;  // text, frames left
};

/// What a video file holds, read back with OpenCV (for tests and checks).
struct VideoInfo {
  int frames = 0;             // counted by decoding
  int width = 0, height = 0;  // [px]
  double fps = 0.0;
  std::string fourcc;
};
/// Throws InputError if the file cannot be opened as a video.
VideoInfo ProbeVideo(const std::string& path);

}  // namespace roadschool::io
