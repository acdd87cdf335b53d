// roadschool drive: one route, one agent, a one-line summary; optionally a
// video of the run (front camera, BEV and HUD).

#include <algorithm>
#include <cstdio>
#include <memory>

#include "roadschool/agents/builtin.h"
#include "roadschool/agents/observer.h"
#include "roadschool/core/timer.h"
#include "roadschool/io/suite.h"
#include "roadschool/io/video.h"
#include "roadschool/sim/world.h"
#include "verbs.h"

namespace roadschool::cli {

namespace {

struct DriveOptions {
  std::string suite_file, route_id, agent = "idle";
  int64_t max_steps = 0;
  bool quiet = false;
  std::string video;  // an .mp4 (H.264) or .avi path; empty: no video
};

int Drive(const DriveOptions& o) {
  const io::Suite suite = io::LoadSuite(DataFile(o.suite_file));
  io::PrintWarnings(suite);
  const sim::RouteSpec* route = &suite.Route(o.route_id);
  auto agent = agents::MakeAgent(o.agent);
  const sim::WorldModel model = sim::BuildWorldModel(*route, suite.NetworkOf(*route));
  agents::AgentDriver driver(agent.get(), model);
  // the recorders: a video, if asked for
  std::unique_ptr<io::VideoRecorder> video;
  agents::Observers observers;
  if (!o.video.empty()) {
    video = std::make_unique<io::VideoRecorder>(o.video, o.agent);
    observers.push_back(video.get());
  }
  sim::Simulation sim(model);
  Timer timer;
  agents::RunObserved(sim, driver, observers, *agent, driver.last_measurements(), o.max_steps);
  const double wall_s = timer.Seconds();
  const sim::WorldState& s = sim.state();
  if (o.quiet) return 0;
  const char* why = sim.done() ? sim::EndReasonName(s.end) : "step limit";
  std::printf("%s: %s - drove %.1f m in %.1f s, %d collision%s, route %.1f m (%.1f%% done); "
              "%lld steps in %.2f s (%.0f steps/s)\n",
              route->id.c_str(), why, s.distance_m, s.time_s, s.collisions, s.collisions == 1 ? "" : "s",
              model.path.length_m(), 100.0 * std::min(1.0, s.progress_m / model.path.length_m()),
              static_cast<long long>(s.step), wall_s, s.step / std::max(wall_s, 1e-9));
  if (video) {
    std::printf("video: %s (%d frames at %.0f fps)\n", o.video.c_str(), video->frames(), 1.0 / model.dt_s);
  }
  return 0;
}

}  // namespace

Verb AddDrive(CLI::App& app) {
  auto o = std::make_shared<DriveOptions>();
  Verb v;
  v.command = app.add_subcommand("drive", "run one route with one agent and print a summary");
  v.command->add_option("--suite", o->suite_file, "suite file, e.g. scenarios/smoke.yaml")->required();
  v.command->add_option("--route", o->route_id, "route id in the suite")->required();
  v.command->add_option("--agent", o->agent, "idle | scripted:STEER,THROTTLE,BRAKE@SECONDS;...")
      ->capture_default_str();
  v.command->add_option("--max-steps", o->max_steps, "stop after this many steps (0: run to the end)");
  v.command->add_flag("--quiet", o->quiet, "print nothing");
  v.command->add_option(
      "--video", o->video,
      "write a video of the run: front camera, BEV and HUD (.mp4: H.264, .avi: Motion JPEG)");
  v.run = [o] { return Drive(*o); };
  return v;
}

}  // namespace roadschool::cli
