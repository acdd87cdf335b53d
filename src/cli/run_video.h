#pragma once
// A video of a run (front camera, BEV and a HUD), shared by drive --video,
// eval --videos and render (a run log re-rendered).

#include <memory>
#include <string>
#include <vector>

#include "roadschool/agents/agent.h"
#include "roadschool/io/video.h"
#include "roadschool/render/bev.h"
#include "roadschool/render/renderer.h"
#include "roadschool/sim/world.h"

namespace roadschool::cli {

/// The HUD's text lines for an agent's step: the navigation command, the
/// distance driven, collisions, and the teacher's reason where it is the teacher.
std::vector<std::string> HudLines(const sim::WorldState& state, const agents::Agent& agent,
                                  const agents::AgentDriver& driver);

class RunVideo {
 public:
  /// Opens the renderer and the file (InputError for a bad path or extension).
  RunVideo(const sim::WorldModel& model, const std::string& path, std::string title, size_t camera = 0);
  /// One frame of the state, with extra HUD lines and the events of this step.
  void Add(const sim::WorldState& state, std::vector<std::string> lines, std::vector<std::string> events);
  void Close() { video_.Close(); }
  int frames() const { return video_.frames(); }
  const std::string& condition() const;

 private:
  const sim::WorldModel& model_;
  render::Renderer renderer_;
  io::RolloutVideo video_;
  std::string title_;
  size_t camera_;
  render::BevImage bev_;
  render::Image bev_rgb_, image_;
};

}  // namespace roadschool::cli
