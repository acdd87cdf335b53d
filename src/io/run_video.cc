// A run's video (front camera, BEV, HUD) and the video as a step observer.

#include <algorithm>
#include <cstdio>
#include <string_view>

#include "roadschool/agents/builtin.h"
#include "roadschool/io/video.h"

namespace roadschool::io {

std::vector<std::string> HudLines(const sim::WorldState& state, const agents::Agent& agent,
                                  const agents::Measurements& measurements) {
  std::vector<std::string> lines;
  lines.push_back(std::string("command ") + agents::CommandName(measurements.command));
  if (const auto* teacher = dynamic_cast<const agents::TeacherAgent*>(&agent)) {
    lines.push_back(std::string("teacher: ") + teacher->reason());
  }
  char line[96];
  if (agent.sensors().radar) {  // the nearest return of the front radar
    const agents::RadarScan& scan = measurements.radar;
    const agents::RadarReturn& r =
        *std::min_element(scan.begin(), scan.end(), [](const auto& a, const auto& b) { return a.range_m < b.range_m; });
    if (r.range_m < agents::kRadarRange_m) {
      std::snprintf(line, sizeof line, "radar %.1f m, %+.0f deg, closing %.1f m/s", r.range_m,
                    r.bearing_rad * 180.0 / kPi, r.closing_mps);
    } else {
      std::snprintf(line, sizeof line, "radar clear");
    }
    lines.push_back(line);
  }
  std::snprintf(line, sizeof line, "drove %.0f m, %d collision%s", state.distance_m, state.collisions,
                state.collisions == 1 ? "" : "s");
  lines.push_back(line);
  return lines;
}

RunVideo::RunVideo(const sim::WorldModel& model, const std::string& path, std::string title, size_t camera)
    : model_(model), renderer_(model), video_(path, 1.0 / model.dt_s), title_(std::move(title)), camera_(camera) {}

const std::string& RunVideo::condition() const { return renderer_.condition().name; }

void RunVideo::Add(const sim::WorldState& state, std::vector<std::string> lines, std::vector<std::string> events) {
  renderer_.RenderCamera(state, camera_, &image_);
  renderer_.RenderBev(state, &bev_);
  render::BevToRgb(bev_, &bev_rgb_);
  render::HudInfo hud = render::HudFromState(model_, state);
  hud.title = title_ + "  " + renderer_.condition().name;
  for (auto& l : lines) hud.lines.push_back(std::move(l));
  for (auto& e : events) hud.events.push_back(std::move(e));
  video_.Add(image_, bev_rgb_, hud);
}

void VideoRecorder::OnStart(const sim::WorldModel& model) {
  video_ = std::make_unique<RunVideo>(model, path_, model.route.id + "  " + agent_);
}

void VideoRecorder::OnStep(const agents::StepContext& step) {
  // the infractions of this step; the HUD counts collisions itself
  std::vector<std::string> events;
  for (const std::string& e : step.events) {
    if (std::string_view(e).substr(0, 11) != "collisions_") events.push_back(e);
  }
  video_->Add(step.state, HudLines(step.state, step.agent, step.measurements), std::move(events));
}

void VideoRecorder::OnEnd(const agents::EpisodeEnd&) { video_->Close(); }

}  // namespace roadschool::io
