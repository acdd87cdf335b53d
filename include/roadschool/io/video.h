#pragma once
// Rollout videos: H.264 MP4 through OpenCV's FFmpeg back end (browser-playable),
// the front camera and the BEV side by side over a head-up display.

#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "roadschool/agents/observer.h"
#include "roadschool/render/bev.h"
#include "roadschool/render/hud.h"
#include "roadschool/render/image.h"
#include "roadschool/render/renderer.h"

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

/// The HUD's text lines for an agent's step: the navigation command, the distance driven,
/// collisions, the nearest radar return when the agent has the radar, and the teacher's reason
/// where it is the teacher.
std::vector<std::string> HudLines(const sim::WorldState& state, const agents::Agent& agent,
                                  const agents::Measurements& measurements);

/// A video of a run (front camera, BEV and a HUD): drive --video, eval --videos, collect --videos
/// (through VideoRecorder) and render (a run log re-rendered).
class RunVideo {
 public:
  /// Opens the renderer and the file (InputError for a bad path or extension).
  RunVideo(const sim::WorldModel& model, const std::string& path, std::string title, size_t camera = 0);
  RunVideo(sim::WorldModel&&, const std::string&, std::string, size_t = 0) = delete;  // it keeps the model
  /// One frame of the state, with extra HUD lines and the events of this step.
  void Add(const sim::WorldState& state, std::vector<std::string> lines, std::vector<std::string> events);
  void Close() { video_.Close(); }
  int frames() const { return video_.frames(); }
  const std::string& condition() const;

 private:
  const sim::WorldModel& model_;
  render::Renderer renderer_;
  RolloutVideo video_;
  std::string title_;
  size_t camera_;
  render::BevImage bev_;
  render::Image bev_rgb_, image_;
};

/// The video as a step observer: a frame after every step, titled "ROUTE  AGENT", with the
/// step's infractions on the HUD (collisions it counts itself); the file appears on OnEnd.
class VideoRecorder : public agents::StepObserver {
 public:
  /// `path`: .mp4 (H.264) or .avi (Motion JPEG), checked in OnStart.
  VideoRecorder(std::string path, std::string agent_name) : path_(std::move(path)), agent_(std::move(agent_name)) {}
  void OnStart(const sim::WorldModel& model) override;
  void OnStep(const agents::StepContext& step) override;
  void OnEnd(const agents::EpisodeEnd& end) override;
  int frames() const { return video_ ? video_->frames() : 0; }

 private:
  std::string path_, agent_;
  std::unique_ptr<RunVideo> video_;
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
