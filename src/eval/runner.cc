#include "roadschool/eval/runner.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <ostream>
#include <sstream>
#include <thread>

#include "roadschool/core/process.h"
#include "roadschool/core/timer.h"
#include "roadschool/eval/runlog.h"

namespace roadschool::eval {
namespace fs = std::filesystem;

std::string RouteId(int route_index, int repetition) {
  return "RouteScenario_" + std::to_string(route_index) + "_rep" + std::to_string(repetition);
}

RouteRecord RunRoute(const io::Suite& suite, const RouteRun& run, const StepHook& hook) {
  Timer wall;
  const sim::RouteSpec& spec0 = suite.routes.at(run.route_index);
  sim::RouteSpec spec = spec0;
  spec.seed = spec0.seed + static_cast<uint64_t>(run.repetition);
  if (!run.traffic.empty()) {
    spec.traffic = run.traffic;
    spec.vehicles = -1;
  }
  sim::WorldModel model = sim::BuildWorldModel(spec, suite.NetworkOf(spec0));
  const RuleSet& rules = run.rules.empty() ? DefaultRules() : Rules(run.rules);
  ApplyRules(rules, &model);

  RouteRecord r;
  r.index = run.index;
  r.route_id = RouteId(run.route_index, run.repetition);
  r.route_name = spec.id;
  r.repetition = run.repetition;
  r.town = spec.map;
  r.weather = spec.condition;
  r.route_length_m = model.path.length_m();
  r.seed = spec.seed;
  r.run_log = run.run_log;
  r.video = run.video;

  std::unique_ptr<agents::Agent> agent;
  try {
    agent = agents::MakeAgent(run.agent);
    agents::CheckTrack(*agent, run.track, run.agent);
    agent->Setup({run.agent, spec.id, spec.seed});
  } catch (const std::exception& e) {
    RouteRecord failed = FailedRecord(r.index, r.route_id, r.route_name, r.repetition, r.town, r.weather,
                                      r.route_length_m, "Agent couldn't be set up", wall.Seconds());
    failed.crash_message = e.what();
    return failed;
  }

  std::string failure;
  sim::Simulation sim(model);
  agents::AgentDriver driver(agent.get(), model);
  Criteria criteria(model, rules);
  std::unique_ptr<RunLogWriter> log;
  if (!run.run_log.empty()) {
    RunLogHeader h;
    h.suite_file = suite.file;
    h.route = spec.id;
    h.repetition = run.repetition;
    h.seed = spec.seed;
    h.agent = run.agent;
    h.map = spec.map;
    h.condition = spec.condition;
    h.dt_s = model.dt_s;
    h.vehicle_length_m = model.vehicle.length_m;
    h.vehicle_width_m = model.vehicle.width_m;
    h.route_length_m = model.path.length_m();
    log = std::make_unique<RunLogWriter>(run.run_log, h);
  }
  try {
    while (!sim.done()) {
      sim.Step(driver);
      criteria.Update(sim.state());
      if (sim.done()) criteria.Finish(sim.state());
      const auto& ev = criteria.events();
      if (log) log->Write(sim.state(), ev.data() + criteria.new_events_begin(), ev.size() - criteria.new_events_begin());
      if (hook) hook(model, sim.state(), criteria, *agent, driver);
    }
  } catch (const agents::AgentError& e) {
    failure = "Agent crashed";
    r.crash_message = e.what();
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    failure = "Simulation crashed";
    r.crash_message = e.what();
  }
  if (log) log->Close();
  agent->Destroy();

  const sim::WorldState& s = sim.state();
  if (failure.empty() && s.end == sim::EndReason::kEgoLost) {
    // SUMO dropped the ego: the rest of the run would have traffic blind to it
    failure = "Simulation crashed";
    char msg[160];
    std::snprintf(msg, sizeof msg, "SUMO removed the ego vehicle at t=%.2f s, (x=%.3f, y=%.3f)", s.time_s,
                  s.ego.pose.x, s.ego.pose.y);
    r.crash_message = msg;
  }
  // Bench2Drive's metric_info.json beside the run log: NAME.logs/<save_name>/metric_info.json
  if (!run.run_log.empty()) {
    const fs::path dir = fs::path(run.run_log).replace_extension("");
    WriteFileAtomic((dir / "metric_info.json").string(), MetricInfoJson(criteria.motion()));
  }
  r.events = criteria.events();
  r.scores = ScoreRoute(r.events,
                        failure.empty() ? criteria.route_completion() : std::min(99.999, criteria.route_completion()),
                        rules);
  r.duration_game_s = s.time_s;
  r.duration_system_s = wall.Seconds();
  r.distance_m = s.distance_m;
  r.comfort = criteria.comfort();
  r.min_ttc_s = std::isfinite(criteria.min_ttc_s()) ? criteria.min_ttc_s() : -1.0;
  r.end_reason = failure.empty() ? sim::EndReasonName(s.end) : failure;
  r.steps = s.step;
  Finalize(&r, failure);
  return r;
}

std::vector<RouteRun> PlanRuns(int routes, int repetitions, int shard_index, int shard_count) {
  std::vector<RouteRun> runs;
  for (int route = 0; route < routes; ++route) {
    for (int rep = 0; rep < repetitions; ++rep) {
      RouteRun run;
      run.index = route * repetitions + rep;
      run.route_index = route;
      run.repetition = rep;
      if (run.index % shard_count == shard_index) runs.push_back(run);
    }
  }
  return runs;
}

namespace {

std::string Clock(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
  return buf;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Worker {
  pid_t pid = -1;
  RouteRun run;
  std::string record_file;
  Timer started;
  double limit_s = 0.0;
};

}  // namespace

int RunEval(const EvalOptions& o, std::ostream& log) {
  const io::Suite suite = io::LoadSuite(o.suite_file);
  if (o.jobs < 1 || o.jobs > 256) throw InputError("--jobs must be in [1, 256]");
  if (!o.traffic.empty() && o.traffic != "empty" && o.traffic != "regular" && o.traffic != "dense") {
    throw InputError("--traffic: unknown density '" + o.traffic + "' (empty, regular or dense)");
  }
  if (o.repetitions < 1) throw InputError("--repetitions must be >= 1");
  if (o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count) {
    throw InputError("--shard i/N needs 0 <= i < N");
  }
  const RuleSet& rules = o.rules.empty() ? DefaultRules() : Rules(o.rules);
  // refuse the agent before any work (unknown name, privileged on the sensors track)
  std::vector<std::string> sensors;
  {
    auto agent = agents::MakeAgent(o.agent);
    agents::CheckTrack(*agent, o.track, o.agent);
    sensors = SensorIcons(agent->sensors());
  }
  const std::vector<RouteRun> plan = PlanRuns(static_cast<int>(suite.routes.size()), o.repetitions,
                                              o.shard_index, o.shard_count);
  const std::string stem = o.out.size() > 5 && o.out.substr(o.out.size() - 5) == ".json"
                               ? o.out.substr(0, o.out.size() - 5)
                               : o.out;
  const std::string logs_dir = stem + ".logs";

  Results results;
  results.suite = suite.name;
  results.suite_file = suite.file;
  results.agent = o.agent;
  results.track = agents::TrackName(o.track);
  results.rules = rules.name;
  results.sensors = sensors;
  results.total = static_cast<int>(plan.size());
  results.config_json = nlohmann::json{{"suite_file", suite.file},
                                       {"agent", o.agent},
                                       {"track", results.track},
                                       {"rules", results.rules},
                                       {"repetitions", o.repetitions},
                                       {"shard", std::to_string(o.shard_index) + "/" + std::to_string(o.shard_count)},
                                       {"traffic", o.traffic.empty() ? "per route" : o.traffic},
                                       {"dt_s", sim::kDefaultDt_s}}
                            .dump();
  std::error_code ec;
  if (fs::exists(o.out, ec)) {
    if (!o.resume) {
      throw InputError(o.out + ": exists; pass --resume to continue it, or choose another --out");
    }
    const Results previous = ReadResults(o.out);
    if (previous.suite != results.suite || previous.agent != results.agent || previous.total != results.total) {
      throw InputError(o.out + ": was a run of suite '" + previous.suite + "' with agent '" + previous.agent +
                       "'; --resume needs the same suite, agent, repetitions and shard");
    }
    if (previous.rules != results.rules) {
      throw InputError(o.out + ": was scored with rule set '" + previous.rules + "'; --resume needs the same --rules");
    }
    for (const RouteRecord& r : previous.records) {
      if (r.status != "Started") results.records.push_back(r);
    }
  }
  std::vector<RouteRun> todo;
  for (RouteRun run : plan) {
    const bool done = std::any_of(results.records.begin(), results.records.end(),
                                  [&](const RouteRecord& r) { return r.index == run.index; });
    if (done) continue;
    run.agent = o.agent;
    run.track = o.track;
    run.traffic = o.traffic;
    run.rules = rules.name;
    const std::string name = suite.routes[run.route_index].id + "_rep" + std::to_string(run.repetition);
    run.run_log = logs_dir + "/" + name + ".rslog";
    if (!o.videos_dir.empty()) run.video = (fs::path(o.videos_dir) / (name + ".mp4")).string();
    todo.push_back(run);
  }
  WriteResults(o.out, results);
  if (!o.quiet) {
    log << "eval: " << suite.name << " with " << o.agent << ": " << plan.size() << " routes"
        << (results.records.empty() ? "" : ", " + std::to_string(results.records.size()) + " already done")
        << ", " << o.jobs << " worker" << (o.jobs == 1 ? "" : "s") << "\n";
  }

  // workers: one process a route; one thread of BLAS and llvmpipe each
  setenv("OPENBLAS_NUM_THREADS", "1", 1);
  setenv("LP_NUM_THREADS", "0", 1);
  setenv("OMP_NUM_THREADS", "1", 1);
  std::vector<Worker> running;
  size_t next = 0;
  Timer clock;
  int finished_here = 0;
  const auto finish = [&](Worker& w, const std::string& crash, const std::string& why) {
    RouteRecord r;
    const sim::RouteSpec& spec = suite.routes[w.run.route_index];
    if (crash.empty()) {
      r = RecordFromJson(ReadFile(w.record_file), w.record_file);
    } else {
      const sim::WorldModel m = sim::BuildWorldModel(spec, suite.NetworkOf(spec));
      r = FailedRecord(w.run.index, RouteId(w.run.route_index, w.run.repetition), spec.id, w.run.repetition,
                       spec.map, spec.condition, m.path.length_m(), crash, w.started.Seconds());
      r.seed = spec.seed + w.run.repetition;
      r.crash_message = why;
    }
    fs::remove(w.record_file, ec);
    results.records.push_back(r);
    WriteResults(o.out, results);  // after every route, atomically
    ++finished_here;
    if (!o.quiet) {
      const Summary sum = Summarize(results);
      const double per_route = clock.Seconds() / finished_here;
      const size_t left = todo.size() - finished_here;
      char line[512];
      std::snprintf(line, sizeof line, "[%zu/%d] %-28s %-36s DS %6.2f | mean DS %6.2f | ETA %s\n",
                    results.records.size(), results.total, (spec.id + " rep" + std::to_string(w.run.repetition)).c_str(),
                    r.status.c_str(), r.scores.composed,
                    sum.driving_score * results.total / std::max<size_t>(results.records.size(), 1),
                    Clock(per_route * static_cast<double>(left) / o.jobs).c_str());
      log << line << std::flush;
    }
  };

  while (next < todo.size() || !running.empty()) {
    // start workers while there is room
    while (next < todo.size() && static_cast<int>(running.size()) < o.jobs) {
      Worker w;
      w.run = todo[next++];
      const sim::RouteSpec& spec = suite.routes[w.run.route_index];
      sim::WorldModel m = sim::BuildWorldModel(spec, suite.NetworkOf(spec));
      ApplyRules(rules, &m);  // the rule set's timeout may be longer (and grow)
      w.limit_s = o.route_wall_limit_s > 0 ? o.route_wall_limit_s : 60.0 + 2.0 * sim::MaxTimeLimit(m);
      w.record_file = logs_dir + "/" + spec.id + "_rep" + std::to_string(w.run.repetition) + ".record.json";
      fs::create_directories(logs_dir);
      std::vector<std::string> args = {o.exe, "eval-worker", "--suite", suite.file,
                                       "--route-index", std::to_string(w.run.route_index),
                                       "--repetition", std::to_string(w.run.repetition),
                                       "--index", std::to_string(w.run.index),
                                       "--agent", o.agent, "--track", agents::TrackName(o.track),
                                       "--record", w.record_file, "--log", w.run.run_log,
                                       "--rules", w.run.rules};
      if (!w.run.traffic.empty()) {
        args.push_back("--traffic");
        args.push_back(w.run.traffic);
      }
      if (!w.run.video.empty()) {
        args.push_back("--video");
        args.push_back(w.run.video);
      }
      w.pid = SpawnProcess(args);
      if (w.pid < 0) throw InputError(o.exe + ": cannot start a worker process");
      w.started.Reset();
      running.push_back(std::move(w));
    }
    // collect the finished, kill the hung
    for (size_t i = 0; i < running.size();) {
      Worker& w = running[i];
      int status = 0;
      const pid_t got = waitpid(w.pid, &status, WNOHANG);
      std::string crash, why;
      bool ended = false;
      if (got == w.pid) {
        ended = true;
        if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0 && fs::exists(w.record_file, ec))) {
          crash = "Simulation crashed";
          why = WIFSIGNALED(status) ? "the worker process died of signal " + std::to_string(WTERMSIG(status))
                : WIFEXITED(status) && WEXITSTATUS(status) != 0
                    ? "the worker process exited with code " + std::to_string(WEXITSTATUS(status))
                    : "the worker process wrote no record";
        }
      } else if (w.started.Seconds() > w.limit_s) {
        kill(w.pid, SIGKILL);
        waitpid(w.pid, &status, 0);
        ended = true;
        crash = "Simulation crashed";
        char msg[128];
        std::snprintf(msg, sizeof msg, "the worker was killed after the wall-clock limit of %.0f s", w.limit_s);
        why = msg;
      }
      if (ended) {
        finish(w, crash, why);
        running.erase(running.begin() + static_cast<long>(i));
      } else {
        ++i;
      }
    }
    if (!running.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (!o.quiet) {
    const Summary sum = Summarize(results);
    char line[256];
    std::snprintf(line, sizeof line,
                  "eval: %s: DS %.2f  RC %.2f  IP %.3f  success %.0f%%  %.2f infractions/km  (%s)\n",
                  o.out.c_str(), sum.driving_score, sum.route_completion, sum.infraction_penalty,
                  100.0 * sum.success_rate, sum.infractions_per_km, Clock(clock.Seconds()).c_str());
    log << line;
  }
  return 0;
}

Results MergeResults(const std::vector<std::string>& files) {
  if (files.empty()) throw InputError("merge: give the shard results files to join");
  Results merged;
  std::map<int, std::string> seen;
  for (size_t i = 0; i < files.size(); ++i) {
    Results r = ReadResults(files[i]);
    if (i == 0) {
      merged.suite = r.suite;
      merged.suite_file = r.suite_file;
      merged.agent = r.agent;
      merged.track = r.track;
      merged.rules = r.rules;
      merged.sensors = r.sensors;
      auto config = nlohmann::json::parse(r.config_json);
      config.erase("shard");
      merged.config_json = config.dump();
    } else if (r.suite != merged.suite || r.agent != merged.agent || r.track != merged.track ||
               r.rules != merged.rules) {
      throw InputError(files[i] + ": is suite '" + r.suite + "' with agent '" + r.agent + "', not '" +
                       merged.suite + "' with '" + merged.agent + "'");
    }
    merged.total += r.total;
    for (RouteRecord& rec : r.records) {
      if (seen.count(rec.index)) {
        throw InputError(files[i] + ": route " + rec.route_id + " is also in " + seen[rec.index] +
                         " (shards overlap)");
      }
      seen[rec.index] = files[i];
      merged.records.push_back(std::move(rec));
    }
  }
  std::sort(merged.records.begin(), merged.records.end(),
            [](const RouteRecord& a, const RouteRecord& b) { return a.index < b.index; });
  return merged;
}

}  // namespace roadschool::eval
