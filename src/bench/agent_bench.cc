#include "agent_bench.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "roadschool/agents/builtin.h"
#include "roadschool/core/timer.h"
#include "roadschool/eval/runner.h"
#include "roadschool/planner/teacher.h"

namespace roadschool::bench {

nlohmann::json MeasureTeacher(const io::Suite& suite, std::ostream& log) {
  nlohmann::json out;
  const sim::RouteSpec* grid = suite.FindRoute("grid_regular");
  for (const char* density : {"regular", "dense"}) {
    sim::RouteSpec r = *grid;
    r.traffic = density;
    r.vehicles = -1;
    r.pedestrians = "regular";
    const sim::WorldModel model = sim::BuildWorldModel(r, suite.NetworkOf(*grid));
    sim::Simulation sim(model);
    planner::Teacher teacher(model);
    // the teacher drives; only its Plan call is timed
    struct Timed : sim::Driver {
      planner::Teacher* teacher;
      std::vector<double> ms;
      vehicle::Controls Act(const sim::WorldModel&, const sim::WorldState& s) override {
        Timer t;
        const auto out = teacher->Plan(s);
        ms.push_back(1e3 * t.Seconds());
        return out.controls;
      }
    } timed;
    timed.teacher = &teacher;
    timed.ms.reserve(20000);
    sim.Run(timed, 6000);
    std::vector<double> ms = timed.ms;
    std::sort(ms.begin(), ms.end());
    const double median = ms[ms.size() / 2], p99 = ms[std::min(ms.size() - 1, ms.size() * 99 / 100)];
    char line[200];
    std::snprintf(line, sizeof line, "teacher plan, grid %-8s %5zu steps, %3zu actors  median %.3f ms  p99 %.3f ms\n",
                  density, ms.size(), sim.state().actors.size(), median, p99);
    log << line << std::flush;
    out[density] = {{"plan_ms_median", median}, {"plan_ms_p99", p99}, {"steps", ms.size()}};
    if (std::string(density) == "regular") {
      out["plan_ms_median"] = median;
      out["plan_ms_p99"] = p99;
    }
  }
  return out;
}

namespace {

// one timed eval into `dir`: its records and wall time
struct TimedEval {
  eval::Results results;
  double wall_s = 0.0;
};
TimedEval RunTimed(const std::string& suite_file, const std::string& agent, agents::Track track, int jobs,
                   const std::string& exe, const std::filesystem::path& dir) {
  std::filesystem::remove_all(dir);
  eval::EvalOptions o;
  o.suite_file = suite_file;
  o.agent = agent;
  o.track = track;
  o.out = (dir / "r.json").string();
  o.jobs = jobs;
  o.exe = exe;
  o.quiet = true;
  std::ostringstream quiet;
  Timer t;
  eval::RunEval(o, quiet);
  const double wall = t.Seconds();
  return {eval::ReadResults(o.out), wall};
}

}  // namespace

nlohmann::json MeasureEval(const std::string& exe, std::ostream& log) {
  nlohmann::json out;
  const auto dir = std::filesystem::temp_directory_path() / ("roadschool_bench_eval_" + std::to_string(::getpid()));
  for (const char* suite : {"smoke", "test"}) {
    const std::string file = std::string(ROADSCHOOL_SOURCE_DIR) + "/scenarios/" + suite + ".yaml";
    for (int jobs : {1, 2}) {
      const TimedEval e = RunTimed(file, "teacher", agents::Track::kPrivileged, jobs, exe, dir);
      const double wall = e.wall_s;
      double sim_s = 0;
      for (const auto& rec : e.results.records) sim_s += rec.duration_game_s;
      const double routes_per_min = 60.0 * e.results.records.size() / wall;
      char line[200];
      std::snprintf(line, sizeof line, "eval %-5s --jobs %d: %zu routes in %5.1f s  %5.1f routes/min  %6.1f sim s per wall s\n",
                    suite, jobs, e.results.records.size(), wall, routes_per_min, sim_s / wall);
      log << line << std::flush;
      out[suite]["jobs" + std::to_string(jobs)] = {
          {"routes", e.results.records.size()}, {"wall_s", wall}, {"routes_per_min", routes_per_min},
          {"sim_s_per_wall_s", sim_s / wall}};
    }
    out[suite]["scaling"] = out[suite]["jobs2"]["routes_per_min"].get<double>() /
                            out[suite]["jobs1"]["routes_per_min"].get<double>();
  }
  // the held-out test as a user runs it: the shipped student on both cores (issue 23's bar: < 10 min)
  const std::string student = std::string(ROADSCHOOL_SOURCE_DIR) + "/models/student.pt";
  if (std::filesystem::exists(student)) {
    const TimedEval e = RunTimed(std::string(ROADSCHOOL_SOURCE_DIR) + "/scenarios/heldout.yaml", "student:" + student,
                                 agents::Track::kSensors, 2, exe, dir);
    char line[200];
    std::snprintf(line, sizeof line, "eval heldout, shipped student, --jobs 2: %zu routes in %5.1f s (%.1f min)\n",
                  e.results.records.size(), e.wall_s, e.wall_s / 60.0);
    log << line << std::flush;
    out["heldout_student"]["jobs2"] = {{"routes", e.results.records.size()}, {"wall_s", e.wall_s},
                                       {"routes_per_min", 60.0 * e.results.records.size() / e.wall_s}};
  }
  std::filesystem::remove_all(dir);
  return out;
}

}  // namespace roadschool::bench
