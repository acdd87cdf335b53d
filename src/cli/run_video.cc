#include "run_video.h"

#include <cstdio>

#include "roadschool/agents/builtin.h"

namespace roadschool::cli {

std::vector<std::string> HudLines(const sim::WorldState& state, const agents::Agent& agent,
                                  const agents::AgentDriver& driver) {
  std::vector<std::string> lines;
  lines.push_back(std::string("command ") + agents::CommandName(driver.last_measurements().command));
  if (const auto* teacher = dynamic_cast<const agents::TeacherAgent*>(&agent)) {
    lines.push_back(std::string("teacher: ") + teacher->reason());
  }
  char line[96];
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

}  // namespace roadschool::cli
