// roadschool render LOG --out video.mp4: re-renders a recorded run (an eval
// run log) without re-running the agent.

#include <cstdio>
#include <memory>

#include "roadschool/eval/runlog.h"
#include "roadschool/io/suite.h"
#include "roadschool/io/video.h"
#include "verbs.h"

namespace roadschool::cli {

Verb AddRender(CLI::App& app) {
  struct Args {
    std::string log, out, condition;
    size_t camera = 0;
  };
  auto a = std::make_shared<Args>();
  Verb v;
  v.command = app.add_subcommand("render", "re-render a run log (from eval) into a video");
  v.command->add_option("log", a->log, "a run log, e.g. results/x.logs/ROUTE_rep0.rslog")->required();
  v.command->add_option("--out", a->out, "video file (.mp4: H.264, .avi: Motion JPEG)")->required();
  v.command->add_option("--camera", a->camera, "camera of the rig to show (0: front)")->capture_default_str();
  v.command->add_option("--condition", a->condition, "another visual condition than the route's");
  v.run = [a] {
    eval::RunLogReader log(a->log);
    const eval::RunLogHeader& h = log.header();
    // the world of the run: its suite's route, at the run's seed (what the renderer draws is fixed by it)
    const io::Suite suite = io::LoadSuite(DataFile(h.suite_file));
    const sim::RouteSpec* route = suite.FindRoute(h.route);
    if (!route) throw InputError(a->log + ": route '" + h.route + "' is no longer in " + h.suite_file);
    sim::RouteSpec spec = *route;
    spec.seed = h.seed;
    if (!a->condition.empty()) spec.condition = a->condition;
    const sim::WorldModel model = sim::BuildWorldModel(spec, suite.NetworkOf(*route));
    io::RunVideo video(model, a->out, h.route + "  " + h.agent + "  (replay)", a->camera);
    sim::WorldState state;
    eval::RunLogStep step;
    state.lights.resize(h.light_ids.size());
    for (size_t i = 0; i < h.light_ids.size(); ++i) state.lights[i].id = h.light_ids[i];
    while (log.Next(&step)) {
      state.step = step.step;
      state.time_s = step.time_s;
      state.ego.pose = step.ego;
      state.ego.speed_mps = step.speed_mps;
      state.ego.steer_rad = step.steer_rad;
      state.controls = step.controls;
      state.route_s_m = step.route_s_m;
      state.progress_m = step.progress_m;
      state.actors = step.actors;
      for (size_t i = 0; i < step.lights.size() && i < state.lights.size(); ++i) state.lights[i].state = step.lights[i];
      std::vector<std::string> events;
      for (const eval::Event& e : step.events) events.push_back(eval::EventName(e.type));
      video.Add(state, {}, std::move(events));
    }
    video.Close();
    std::printf("render: %s (%d frames, %s)\n", a->out.c_str(), video.frames(), video.condition().c_str());
    return 0;
  };
  return v;
}

}  // namespace roadschool::cli
