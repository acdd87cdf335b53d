// Rendering throughput: the BEV and the front camera at their default sizes,
// alone and as a pair, and their cost per step as traffic grows.

#include "render_bench.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ostream>

#include "roadschool/agents/builtin.h"
#include "roadschool/core/timer.h"
#include "roadschool/render/renderer.h"

namespace roadschool::bench {

namespace {

struct RenderFigures {
  int vehicles = 0;  // in the network, mean over the timed steps
  double bev_fps = 0, camera_fps = 0, pair_fps = 0;
  double step_us = 0;         // [us] the co-simulation step alone
  double render_us = 0;       // [us] BEV + front camera per step
  double first_frame_ms = 0;  // [ms] the first pair (shader compilation)
};

// steps the co-simulation and renders every step, timing each part; the best of three runs
RenderFigures Measure(const io::Suite& suite, const sim::RouteSpec& route, int vehicles, int steps) {
  sim::RouteSpec spec = route;
  if (vehicles >= 0) spec.vehicles = vehicles;
  sim::WorldModel model = sim::BuildWorldModel(spec, suite.NetworkOf(route));
  model.time_limit_s = 1e9;
  model.blocked_limit_s = 1e9;
  sim::Simulation sim(model);
  agents::IdleAgent idle_agent;
  agents::AgentDriver idle(&idle_agent, model);
  for (int i = 0; i < 200; ++i) sim.Step(idle);
  RenderFigures f;
  render::Renderer renderer(model);
  render::BevImage bev;
  render::Image cam;
  {
    Timer first;
    renderer.RenderBev(sim.state(), &bev);
    renderer.RenderCamera(sim.state(), 0, &cam);
    f.first_frame_ms = 1e3 * first.Seconds();
  }
  double vehicle_sum = 0;
  for (int rep = 0; rep < 3; ++rep) {
    double t_step = 0, t_bev = 0, t_cam = 0;
    for (int i = 0; i < steps; ++i) {
      Timer t;
      sim.Step(idle);
      t_step += t.Seconds();
      t.Reset();
      renderer.RenderBev(sim.state(), &bev);
      t_bev += t.Seconds();
      t.Reset();
      renderer.RenderCamera(sim.state(), 0, &cam);
      t_cam += t.Seconds();
      if (rep == 0) vehicle_sum += static_cast<double>(sim.state().actors.size());
    }
    f.bev_fps = std::max(f.bev_fps, steps / t_bev);
    f.camera_fps = std::max(f.camera_fps, steps / t_cam);
    f.pair_fps = std::max(f.pair_fps, steps / (t_bev + t_cam));
    f.step_us = rep == 0 ? 1e6 * t_step / steps : std::min(f.step_us, 1e6 * t_step / steps);
    f.render_us =
        rep == 0 ? 1e6 * (t_bev + t_cam) / steps : std::min(f.render_us, 1e6 * (t_bev + t_cam) / steps);
  }
  f.vehicles = static_cast<int>(vehicle_sum / steps + 0.5);
  return f;
}

}  // namespace

nlohmann::json MeasureRender(const io::Suite& suite, const sim::RouteSpec& route, std::ostream& log) {
  nlohmann::json out;
  const render::RenderConfig defaults;
  const char* threads = std::getenv("LP_NUM_THREADS");
  const RenderFigures f = Measure(suite, route, -1, 500);
  char line[256];
  std::snprintf(line, sizeof line,
                "render (%s, %d vehicles): BEV %dx%d %6.0f fps  camera %dx%d %6.0f fps  pair %6.0f fps  "
                "(first pair %.0f ms)\n",
                route.map.c_str(), f.vehicles, defaults.bev.width_px, defaults.bev.height_px, f.bev_fps,
                defaults.cameras[0].width_px, defaults.cameras[0].height_px, f.camera_fps, f.pair_fps,
                f.first_frame_ms);
  log << line << std::flush;
  out["map"] = route.map;
  out["vehicles"] = f.vehicles;
  out["bev_size"] = std::to_string(defaults.bev.width_px) + "x" + std::to_string(defaults.bev.height_px);
  out["camera_size"] =
      std::to_string(defaults.cameras[0].width_px) + "x" + std::to_string(defaults.cameras[0].height_px);
  out["lp_num_threads"] = threads ? threads : "0";
  out["bev_fps"] = f.bev_fps;
  out["camera_fps"] = f.camera_fps;
  out["pair_fps"] = f.pair_fps;
  out["first_frame_ms"] = f.first_frame_ms;
  out["scaling"] = nlohmann::json::array();
  for (int vehicles : {60, 300}) {
    const RenderFigures g = Measure(suite, route, vehicles, 300);
    std::snprintf(
        line, sizeof line,
        "render, %4d vehicles requested (%d): step %6.0f us + BEV and camera %6.0f us  (pair %5.0f fps)\n",
        vehicles, g.vehicles, g.step_us, g.render_us, g.pair_fps);
    log << line << std::flush;
    out["scaling"].push_back({{"requested", vehicles},
                              {"vehicles", g.vehicles},
                              {"step_us", g.step_us},
                              {"render_us", g.render_us},
                              {"pair_fps", g.pair_fps}});
  }
  return out;
}

}  // namespace roadschool::bench
