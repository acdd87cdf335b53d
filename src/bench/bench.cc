#include "roadschool/bench/bench.h"

#include <sys/resource.h>
#include <sys/wait.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <ostream>

#include "agent_bench.h"
#include "roadschool/agents/builtin.h"
#include "learn_bench.h"
#include "render_bench.h"
#ifdef ROADSCHOOL_PYTHON_BENCH
#include "python_bench.h"
#endif
#include "roadschool/core/process.h"
#include "roadschool/core/timer.h"


namespace roadschool::bench {

CosimFigures MeasureCosim(const io::Suite& suite, const sim::RouteSpec& route, int vehicles,
                          int warmup_steps, int steps) {
  sim::RouteSpec spec = route;
  if (vehicles >= 0) spec.vehicles = vehicles;
  sim::WorldModel model = sim::BuildWorldModel(spec, suite.NetworkOf(route));
  model.time_limit_s = 1e9;  // the bench decides when to stop
  model.blocked_limit_s = 1e9;
  CosimFigures f;
  f.map = route.map;

  // each figure is the best of three runs: the machine's noise only slows runs down
  constexpr int kRepeats = 3;
  for (int rep = 0; rep < kRepeats; ++rep) {
    // bare SUMO: the same network, demand and dt, no ego
    {
      traffic::TrafficSim traffic(model.traffic, *model.net);
      for (int i = 0; i < warmup_steps; ++i) traffic.Step();
      Timer timer;
      for (int i = 0; i < steps; ++i) traffic.Step();
      f.sumo_steps_per_s = std::max(f.sumo_steps_per_s, steps / timer.Seconds());
    }
    // the co-simulation with an idle ego
    sim::Simulation sim(model);
    agents::IdleAgent idle_agent;
    agents::AgentDriver idle(&idle_agent, model);
    for (int i = 0; i < warmup_steps; ++i) sim.Step(idle);
    const auto phases_before = sim.state().phase_s;
    double vehicle_sum = 0.0;
    Timer timer;
    for (int i = 0; i < steps; ++i) {
      sim.Step(idle);
      vehicle_sum += static_cast<double>(sim.state().actors.size());
    }
    const double rate = steps / timer.Seconds();
    if (rate > f.steps_per_s) {
      f.steps_per_s = rate;
      f.vehicles = static_cast<int>(vehicle_sum / steps + 0.5);
      for (int p = 0; p < sim::kPhaseCount; ++p) {
        f.phase_us[p] = 1e6 * (sim.state().phase_s[p] - phases_before[p]) / steps;
      }
    }
  }
  f.ratio = f.steps_per_s / f.sumo_steps_per_s;
  return f;
}

double MeasureDrivePeakRssMb(const std::string& exe, const std::string& suite_file,
                             const std::string& route_id, int max_steps) {
  const std::string steps = std::to_string(max_steps);
  std::vector<std::string> args = {exe,     "drive", "--suite", suite_file, "--route", route_id,
                                   "--agent", "idle", "--max-steps", steps, "--quiet"};
  const pid_t pid = SpawnProcess(args);
  if (pid < 0) return -1.0;
  int status = 0;
  struct rusage usage {};
  if (wait4(pid, &status, 0, &usage) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) return -1.0;
  return usage.ru_maxrss / 1024.0;  // ru_maxrss is in KB on Linux
}

std::string RunBench(const BenchOptions& options, std::ostream& log) {
  const io::Suite suite = io::LoadSuite(options.suite_file);
  const sim::RouteSpec* grid = suite.FindRoute("grid_regular");
  if (!grid) throw InputError(options.suite_file + ": the bench suite needs a route 'grid_regular'");
  nlohmann::json out;
  const auto phases = [](const CosimFigures& f) {
    nlohmann::json j;
    for (int p = 0; p < sim::kPhaseCount; ++p) j[sim::PhaseName(p)] = f.phase_us[p];
    return j;
  };
  const auto print = [&](const char* what, const CosimFigures& f) {
    char line[256];
    std::snprintf(line, sizeof line,
                  "%-22s %5d vehicles  bare SUMO %8.0f steps/s  co-simulation %8.0f steps/s  ratio %.2f\n",
                  what, f.vehicles, f.sumo_steps_per_s, f.steps_per_s, f.ratio);
    log << line << std::flush;
  };

  const CosimFigures regular = MeasureCosim(suite, *grid, -1, options.warmup_steps, options.steps);
  print("grid, regular density", regular);
  out["cosim"]["map"] = regular.map;
  out["cosim"]["dt_s"] = sim::kDefaultDt_s;
  out["cosim"]["vehicles"] = regular.vehicles;
  out["cosim"]["sumo_steps_per_s"] = regular.sumo_steps_per_s;
  out["cosim"]["steps_per_s"] = regular.steps_per_s;
  out["cosim"]["ratio"] = regular.ratio;
  out["cosim"]["phase_us"] = phases(regular);

  out["cosim"]["scaling"] = nlohmann::json::array();
  for (int vehicles : {60, 300, 1000}) {
    const CosimFigures f = MeasureCosim(suite, *grid, vehicles, options.warmup_steps, options.steps);
    print(("grid, " + std::to_string(vehicles) + " requested").c_str(), f);
    out["cosim"]["scaling"].push_back({{"requested", vehicles},
                                       {"vehicles", f.vehicles},
                                       {"sumo_steps_per_s", f.sumo_steps_per_s},
                                       {"steps_per_s", f.steps_per_s},
                                       {"ratio", f.ratio},
                                       {"phase_us", phases(f)}});
  }

  // peak memory of one drive process on the largest town (most car-lane length)
  const sim::RouteSpec* largest = nullptr;
  for (const auto& r : suite.routes) {
    if (!largest || suite.NetworkOf(r)->CarLaneLength_m() > suite.NetworkOf(*largest)->CarLaneLength_m()) {
      largest = &r;
    }
  }
  const double rss = MeasureDrivePeakRssMb(options.exe, options.suite_file, largest->id, 2000);
  char line[200];
  std::snprintf(line, sizeof line, "peak RSS of one drive process on '%s' (%s, 2000 steps): %.1f MB\n",
                largest->map.c_str(), largest->id.c_str(), rss);
  log << line;
  out["cosim"]["peak_rss_mb"] = rss;
  out["cosim"]["peak_rss_map"] = largest->map;
  out["teacher"] = MeasureTeacher(suite, log);   // teacher.* (src/cli/agent_bench.cc)
  out["eval"] = MeasureEval(options.exe, log);   // eval.*
  out["render"] = MeasureRender(suite, *grid, log);  // render.* (src/cli/render_bench.cc)
  out["learn"] = MeasureLearn(suite, log);            // learn.* (src/cli/learn_bench.cc)
  out["learn"]["gail"] = MeasureGail(suite, options.exe, log);  // learn.gail.*
#ifdef ROADSCHOOL_PYTHON_BENCH
  out["python"] = MeasurePython(options.suite_file, log);  // python.* (src/bench/python_bench.cc)
#endif
  return out.dump(2);
}

}  // namespace roadschool::bench
