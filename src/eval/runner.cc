#include "roadschool/eval/runner.h"

#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <ostream>
#include <sstream>

#include "roadschool/core/process.h"
#include "roadschool/core/timer.h"
#include "roadschool/core/types.h"
#include "roadschool/eval/episode.h"
#include "roadschool/eval/runlog.h"

namespace roadschool::eval {
namespace fs = std::filesystem;

std::string RouteId(int route_index, int repetition) {
  return "RouteScenario_" + std::to_string(route_index) + "_rep" + std::to_string(repetition);
}

RouteRecord RunRoute(const io::Suite& suite, const RouteRun& run, const agents::Observers& observers) {
  std::unique_ptr<agents::Agent> agent;
  try {
    agent = agents::MakeAgent(run.agent);
  } catch (const std::exception& e) {
    return RouteEpisode(suite, run).SetupFailed(e.what());
  }
  return RunRoute(suite, run, agent.get(), observers);
}

RouteRecord RunRoute(const io::Suite& suite, const RouteRun& run, agents::Agent* agent,
                     const agents::Observers& observers) {
  // the loop of an agent run by the runner, a step at a time (eval/episode.h)
  RouteEpisode episode(suite, run);
  try {
    agents::CheckTrack(*agent, run.track, run.agent);
    agent->Setup({run.agent, episode.spec().id, episode.spec().seed});
  } catch (const std::exception& e) {
    return episode.SetupFailed(e.what());
  }
  episode.Start(agent, observers);
  std::string failure, failure_message;
  try {
    for (int64_t step = 0; !episode.done() && (run.max_steps <= 0 || step < run.max_steps); ++step) {
      const agents::Observation& obs = episode.Observe();
      vehicle::Controls controls;
      try {
        controls = agent->RunStep(obs, obs.time_s);
      } catch (const std::exception& e) {
        throw agents::AgentError(e.what());
      }
      episode.Act(controls);
    }
  } catch (const agents::AgentError& e) {
    failure = "Agent crashed";
    failure_message = e.what();
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    failure = "Simulation crashed";
    failure_message = e.what();
  }
  return episode.Finish(failure, failure_message);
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

double RouteWallLimit_s(double option_s, double time_limit_s) {
  if (option_s > 0) return option_s;
  // fmin: a NaN limit gives the bound too
  return std::fmin(60.0 + 2.0 * time_limit_s, 60.0 + 2.0 * sim::kMaxTimeLimit_s);
}

namespace {

std::string Clock(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
  return buf;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string Hex(uint64_t v) {
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

// a fingerprint of `parts`: {"hash", "parts"} as JSON text
std::string FingerprintOf(const nlohmann::json& parts) {
  Hasher h;
  h.Add(std::string_view(parts.dump()));
  return nlohmann::json{{"hash", Hex(h.value())}, {"parts", parts}}.dump();
}

std::string HashFile(const std::string& path) {
  Hasher h;
  h.Add(std::string_view(ReadFile(path)));
  return Hex(h.value());
}

// what one RunEval shares between its steps
struct EvalRun {
  const EvalOptions& o;
  io::Suite suite;
  std::string logs_dir;
  Results results;
  std::vector<RouteRun> todo;
  Timer clock;
  int finished_here = 0;
};

const RuleSet& RulesOf(const std::string& name) { return name.empty() ? DefaultRules() : Rules(name); }

// step 1: the options, before any work; the agent's sensors, as the Leaderboard's icons
std::vector<std::string> CheckOptions(const EvalOptions& o) {
  if (o.jobs < 1 || o.jobs > 256) throw InputError("--jobs must be in [1, 256]");
  if (!o.traffic.empty() && o.traffic != "empty" && o.traffic != "regular" && o.traffic != "dense") {
    throw InputError("--traffic: unknown density '" + o.traffic + "' (empty, regular or dense)");
  }
  if (o.repetitions < 1) throw InputError("--repetitions must be >= 1");
  if (o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count) {
    throw InputError("--shard i/N needs 0 <= i < N");
  }
  if (o.retry_crashed && !o.resume) throw InputError("--retry-crashed goes with --resume");
  // refuse the agent before any work (unknown name, privileged on the sensors track)
  RulesOf(o.rules);  // an unknown rule set is refused here
  auto agent = agents::MakeAgent(o.agent);
  agents::CheckTrack(*agent, o.track, o.agent);
  return SensorIcons(agent->sensors());
}

// the results file's path: a file name in a folder that is (or can be made) a writable folder
void CheckOut(const std::string& out) {
  if (out.empty()) throw InputError("--out: give a results file, e.g. --out results/run.json");
  std::error_code ec;
  if (fs::is_directory(out, ec)) throw InputError("--out " + out + ": is a folder; give a file, e.g. " + out + "/run.json");
  const fs::path parent = fs::path(out).parent_path();
  if (parent.empty()) return;
  for (fs::path p = parent; !p.empty(); p = p.parent_path()) {
    if (fs::exists(p, ec) && !fs::is_directory(p, ec)) {
      throw InputError("--out " + out + ": " + p.string() + " is a file, not a folder");
    }
    if (p == p.parent_path()) break;
  }
  fs::create_directories(parent, ec);
  if (ec) throw InputError("--out " + out + ": cannot make the folder " + parent.string() + " (" + ec.message() + ")");
  if (access(parent.c_str(), W_OK) != 0) {
    throw InputError("--out " + out + ": cannot write in " + parent.string() + " (" + std::strerror(errno) + ")");
  }
}

// temporary files a killed run left (this run holds the lock: nobody else writes them)
void RemoveStaleTemps(const std::string& out, const std::string& logs_dir) {
  std::error_code ec;
  const fs::path p(out);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  const std::string prefix = p.filename().string() + ".tmp.";
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().filename().string().rfind(prefix, 0) == 0) fs::remove(e.path(), ec);
  }
  for (const auto& e : fs::directory_iterator(logs_dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.find(".tmp.") != std::string::npos || name.ends_with(".record.json")) fs::remove(e.path(), ec);
  }
}

// step 2: the run's results, empty
Results NewResults(const EvalOptions& o, const io::Suite& suite, const std::vector<RouteRun>& plan,
                   const std::vector<std::string>& sensors) {
  Results results;
  results.suite = suite.name;
  results.suite_file = suite.file;
  results.agent = o.agent;
  results.track = agents::TrackName(o.track);
  results.rules = RulesOf(o.rules).name;
  results.sensors = sensors;
  results.total = static_cast<int>(plan.size());
  results.shard_count = o.shard_count;
  results.shards = {o.shard_index};
  results.run_total = static_cast<int>(suite.routes.size()) * o.repetitions;
  results.fingerprint_json = Fingerprint(o, suite.file);
  results.config_json = nlohmann::json{{"suite_file", suite.file},
                                       {"agent", o.agent},
                                       {"track", results.track},
                                       {"rules", results.rules},
                                       {"repetitions", o.repetitions},
                                       {"shard", std::to_string(o.shard_index) + "/" + std::to_string(o.shard_count)},
                                       {"traffic", o.traffic.empty() ? "per route" : o.traffic},
                                       {"dt_s", sim::kDefaultDt_s}}
                            .dump();
  return results;
}

bool Crashed(const RouteRecord& r) {
  return r.status == "Failed - Simulation crashed" || r.status == "Failed - Agent crashed";
}

// step 3: an existing results file: refused, or continued when it is the same run
void Resume(EvalRun* run, std::ostream& log) {
  const EvalOptions& o = run->o;
  std::error_code ec;
  if (!fs::exists(o.out, ec)) return;
  if (!o.resume) throw InputError(o.out + ": exists; pass --resume to continue it, or choose another --out");
  const Results previous = ReadResults(o.out);
  if (previous.fingerprint_json.empty()) {
    throw InputError(o.out + ": has no run fingerprint (an older roadschool wrote it); --resume cannot check it is "
                     "the same run: choose another --out");
  }
  const std::string changed = FingerprintDifference(previous.fingerprint_json, run->results.fingerprint_json);
  if (!changed.empty()) {
    throw InputError(o.out + ": was run with another configuration (" + changed +
                     "); --resume needs the same one, or choose another --out");
  }
  if (previous.total != run->results.total) {
    throw InputError(o.out + ": holds a run of " + std::to_string(previous.total) + " routes, this one has " +
                     std::to_string(run->results.total) + "; choose another --out");
  }
  int retried = 0;
  for (const RouteRecord& r : previous.records) {
    if (r.status == "Started") continue;
    if (o.retry_crashed && Crashed(r)) {
      ++retried;
      continue;
    }
    run->results.records.push_back(r);
  }
  if (retried > 0 && !o.quiet) {
    log << "eval: " << retried << " crashed route" << (retried == 1 ? "" : "s") << " to run again\n";
  }
}

// step 4: the routes still to run, with their run log and video paths
std::vector<RouteRun> Todo(const EvalRun& run, const std::vector<RouteRun>& plan) {
  std::vector<RouteRun> todo;
  for (RouteRun r : plan) {
    const auto& records = run.results.records;
    if (std::any_of(records.begin(), records.end(), [&](const RouteRecord& x) { return x.index == r.index; })) {
      continue;
    }
    r.agent = run.o.agent;
    r.track = run.o.track;
    r.traffic = run.o.traffic;
    r.rules = RulesOf(run.o.rules).name;
    const std::string name = run.suite.routes[r.route_index].id + "_rep" + std::to_string(r.repetition);
    r.run_log = run.logs_dir + "/" + name + ".rslog";
    if (!run.o.videos_dir.empty()) r.video = (fs::path(run.o.videos_dir) / (name + ".mp4")).string();
    todo.push_back(r);
  }
  return todo;
}

std::string RecordFileOf(const EvalRun& run, const RouteRun& r) {
  return run.logs_dir + "/" + run.suite.routes[r.route_index].id + "_rep" + std::to_string(r.repetition) +
         ".record.json";
}

// a worker process for one route: one thread of BLAS and llvmpipe each
Task WorkerTask(const EvalRun& run, int todo_index) {
  const RouteRun& r = run.todo[todo_index];
  const EvalOptions& o = run.o;
  const sim::RouteSpec& spec = run.suite.routes[r.route_index];
  sim::WorldModel m = sim::BuildWorldModel(spec, run.suite.NetworkOf(spec));
  ApplyRules(RulesOf(r.rules), &m);  // the rule set's timeout may be longer (and grow)
  Task t;
  t.id = todo_index;
  const std::string record = RecordFileOf(run, r);
  t.argv = {o.exe, "eval-worker", "--suite", run.suite.file,
            "--route-index", std::to_string(r.route_index), "--repetition", std::to_string(r.repetition),
            "--index", std::to_string(r.index), "--agent", o.agent, "--track", agents::TrackName(o.track),
            "--record", record, "--log", r.run_log, "--rules", r.rules};
  if (!r.traffic.empty()) t.argv.insert(t.argv.end(), {"--traffic", r.traffic});
  if (!r.video.empty()) t.argv.insert(t.argv.end(), {"--video", r.video});
  t.env = {"OPENBLAS_NUM_THREADS=1", "LP_NUM_THREADS=0", "OMP_NUM_THREADS=1"};
  t.wall_limit_s = RouteWallLimit_s(o.route_wall_limit_s, sim::MaxTimeLimit(m));
  t.outputs = {record, r.run_log};
  if (!r.video.empty()) {
    // the video's temporary, as io names it (src/io/media.h TempPath): FOLDER/.STEM.tmpPID.EXT
    const fs::path v(r.video);
    t.outputs.push_back((v.parent_path() / ("." + v.stem().string() + ".tmp{pid}" + v.extension().string())).string());
  }
  return t;
}

// the record of a route whose worker ended: its own, or a crash record saying why
RouteRecord RecordOfEnd(const EvalRun& run, const RouteRun& r, const TaskEnd& end) {
  const std::string file = RecordFileOf(run, r);
  std::error_code ec;
  if (end.ok() && fs::exists(file, ec)) {
    RouteRecord rec = RecordFromJson(ReadFile(file), file);
    fs::remove(file, ec);
    return rec;
  }
  fs::remove(file, ec);
  const sim::RouteSpec& spec = run.suite.routes[r.route_index];
  const sim::WorldModel m = sim::BuildWorldModel(spec, run.suite.NetworkOf(spec));
  RouteRecord rec = FailedRecord(r.index, RouteId(r.route_index, r.repetition), spec.id, r.repetition, spec.map,
                                 spec.condition, m.path.length_m(), "Simulation crashed", end.wall_s);
  rec.seed = spec.seed + static_cast<uint64_t>(r.repetition);
  rec.scenarios = ScenarioRecords(m, {});
  rec.failure_message = end.ok() ? "the worker process ended without writing its record"
                                 : "worker process: " + end.Describe();
  return rec;
}

void PrintProgress(const EvalRun& run, const RouteRun& r, const RouteRecord& rec, std::ostream& log) {
  const Summary sum = Summarize(run.results);
  const double per_route = run.clock.Seconds() / run.finished_here;
  const size_t left = run.todo.size() - static_cast<size_t>(run.finished_here);
  const std::string name = run.suite.routes[r.route_index].id + " rep" + std::to_string(r.repetition);
  char line[512];
  std::snprintf(line, sizeof line, "[%zu/%d] %-28s %-36s DS %6.2f | mean DS %6.2f | ETA %s\n",
                run.results.records.size(), run.results.total, name.c_str(), rec.status.c_str(), rec.scores.composed,
                sum.driving_score * run.results.total / std::max<size_t>(run.results.records.size(), 1),
                Clock(per_route * static_cast<double>(left) / run.o.jobs).c_str());
  log << line;
  if (!rec.failure_message.empty()) log << "        why: " << rec.failure_message << "\n";
  log << std::flush;
}

// step 5: every route in a worker of the pool; the results file rewritten after each
void RunWorkers(EvalRun* run, std::ostream& log) {
  WorkerPool pool({.max_jobs = run->o.jobs});
  int next = 0;
  const int count = static_cast<int>(run->todo.size());
  while (next < count || !pool.Done()) {
    // queue what can start now (a task's world model is built when it is queued)
    while (next < count && pool.running() + pool.queued() < run->o.jobs) pool.Add(WorkerTask(*run, next++));
    for (const TaskEnd& end : pool.Wait()) {
      if (end.start_failed) throw InputError(run->o.exe + ": cannot start a worker process (" + end.stderr_tail + ")");
      const RouteRun& r = run->todo[end.id];
      const RouteRecord rec = RecordOfEnd(*run, r, end);
      run->results.records.push_back(rec);
      WriteResults(run->o.out, run->results);  // after every route, atomically
      ++run->finished_here;
      if (!run->o.quiet) PrintProgress(*run, r, rec, log);
    }
  }
}

// step 6: the run's figures
void PrintSummary(const EvalRun& run, std::ostream& log) {
  const Summary sum = Summarize(run.results);
  char line[256];
  std::snprintf(line, sizeof line, "eval: %s: DS %.2f  RC %.2f  IP %.3f  success %.0f%%  %.2f infractions/km  (%s)\n",
                run.o.out.c_str(), sum.driving_score, sum.route_completion, sum.infraction_penalty,
                100.0 * sum.success_rate, sum.infractions_per_km, Clock(run.clock.Seconds()).c_str());
  log << line;
}

std::string LogsDirOf(const std::string& out) {
  const std::string stem = out.size() > 5 && out.ends_with(".json") ? out.substr(0, out.size() - 5) : out;
  return stem + ".logs";
}

}  // namespace

std::string Fingerprint(const EvalOptions& o, const std::string& suite_file) {
  nlohmann::json models = nlohmann::json::object();
  // the files an agent reads (student:a.pt,b.pt[;settings], torchscript:x.pt): their contents decide its driving
  const size_t colon = o.agent.find(':');
  if (colon != std::string::npos) {
    const std::string_view files = std::string_view(o.agent).substr(colon + 1);
    for (const std::string& piece : SplitCommas(files.substr(0, files.find(';')))) {
      std::error_code ec;
      if (!piece.empty() && fs::is_regular_file(piece, ec)) models[piece] = HashFile(piece);
    }
  }
  nlohmann::json parts = {{"suite_contents", HashFile(suite_file)},
                          {"agent", o.agent},
                          {"model_files", models},
                          {"track", agents::TrackName(o.track)},
                          {"traffic", o.traffic.empty() ? "per route" : o.traffic},
                          {"repetitions", o.repetitions},
                          {"shard", std::to_string(o.shard_index) + "/" + std::to_string(o.shard_count)},
                          {"dt_s", sim::kDefaultDt_s},
                          {"rules", RulesOf(o.rules).name},
                          {"version", ROADSCHOOL_VERSION}};
  return FingerprintOf(parts);
}

std::string FingerprintDifference(const std::string& before, const std::string& now, const std::string& skip) {
  const nlohmann::json a = nlohmann::json::parse(before).value("parts", nlohmann::json::object());
  const nlohmann::json b = nlohmann::json::parse(now).value("parts", nlohmann::json::object());
  std::string out;
  const auto differ = [&](const std::string& key) {
    if (key == skip) return;
    const nlohmann::json x = a.value(key, nlohmann::json(nullptr)), y = b.value(key, nlohmann::json(nullptr));
    if (x == y) return;
    std::string what = key == "suite_contents" ? "the suite file's contents changed"
                       : key == "model_files"  ? "the model files changed (" + x.dump() + " -> " + y.dump() + ")"
                                               : key + " " + x.dump() + " -> " + y.dump();
    out += (out.empty() ? "" : ", ") + what;
  };
  for (const auto& [key, value] : a.items()) differ(key);
  for (const auto& [key, value] : b.items()) {
    if (!a.contains(key)) differ(key);
  }
  return out;
}

int RunEval(const EvalOptions& o, std::ostream& log) {
  EvalRun run{o, io::LoadSuite(o.suite_file), LogsDirOf(o.out), {}, {}, {}, 0};
  io::PrintWarnings(run.suite);
  const std::vector<std::string> sensors = CheckOptions(o);
  CheckOut(o.out);
  const FileLock lock(o.out + ".lock");
  if (!lock.held()) {
    throw InputError(o.out + ": another roadschool eval is writing it (" + lock.why_not() +
                     "); wait for it to end, or choose another --out");
  }
  RemoveStaleTemps(o.out, run.logs_dir);
  const std::vector<RouteRun> plan = PlanRuns(static_cast<int>(run.suite.routes.size()), o.repetitions,
                                              o.shard_index, o.shard_count);
  run.results = NewResults(o, run.suite, plan, sensors);
  Resume(&run, log);
  run.todo = Todo(run, plan);
  WriteResults(o.out, run.results);
  if (!o.quiet) {
    const size_t kept = run.results.records.size();
    log << "eval: " << run.suite.name << " with " << o.agent << ": " << plan.size() << " routes"
        << (kept == 0 ? "" : ", " + std::to_string(kept) + " already done") << ", " << o.jobs << " worker"
        << (o.jobs == 1 ? "" : "s") << "\n";
  }
  std::error_code ec;
  if (!run.todo.empty()) fs::create_directories(run.logs_dir, ec);
  if (ec) throw InputError(run.logs_dir + ": cannot make the run logs' folder (" + ec.message() + ")");
  run.clock.Reset();
  RunWorkers(&run, log);
  if (!o.quiet) PrintSummary(run, log);
  return 0;
}

Results MergeResults(const std::vector<std::string>& files) {
  if (files.empty()) throw InputError("merge: give the shard results files to join");
  Results merged;
  std::map<int, std::string> seen, shard_of;
  for (size_t i = 0; i < files.size(); ++i) {
    Results r = ReadResults(files[i]);
    if (i == 0) {
      merged.suite = r.suite;
      merged.suite_file = r.suite_file;
      merged.agent = r.agent;
      merged.track = r.track;
      merged.rules = r.rules;
      merged.sensors = r.sensors;
      merged.shard_count = r.shard_count;
      merged.run_total = r.run_total;
      auto config = nlohmann::json::parse(r.config_json);
      config.erase("shard");
      merged.config_json = config.dump();
      if (!r.fingerprint_json.empty()) {
        nlohmann::json parts = nlohmann::json::parse(r.fingerprint_json).at("parts");
        parts.erase("shard");
        merged.fingerprint_json = FingerprintOf(parts);
      }
    } else if (r.suite != merged.suite || r.agent != merged.agent || r.track != merged.track ||
               r.rules != merged.rules) {
      throw InputError(files[i] + ": is suite '" + r.suite + "' with agent '" + r.agent + "', not '" +
                       merged.suite + "' with '" + merged.agent + "'");
    } else if (r.shard_count != merged.shard_count || r.run_total != merged.run_total) {
      throw InputError(files[i] + ": is a shard of " + std::to_string(r.shard_count) + " of a run of " +
                       std::to_string(r.run_total) + " routes, " + files[0] + " of " +
                       std::to_string(merged.shard_count) + " of " + std::to_string(merged.run_total));
    } else if (!merged.fingerprint_json.empty() && !r.fingerprint_json.empty()) {
      const std::string changed = FingerprintDifference(merged.fingerprint_json, r.fingerprint_json, "shard");
      if (!changed.empty()) throw InputError(files[i] + ": is not of the same run as " + files[0] + " (" + changed + ")");
    }
    for (int s : r.shards) {
      if (shard_of.count(s)) {
        throw InputError(files[i] + ": holds shard " + std::to_string(s) + "/" + std::to_string(r.shard_count) +
                         ", as " + shard_of[s] + " does (shards overlap)");
      }
      shard_of[s] = files[i];
    }
    for (RouteRecord& rec : r.records) {
      if (seen.count(rec.index)) {
        throw InputError(files[i] + ": route " + rec.route_id + " is also in " + seen[rec.index] +
                         " (shards overlap)");
      }
      if (std::find(r.shards.begin(), r.shards.end(), rec.index % std::max(r.shard_count, 1)) == r.shards.end()) {
        throw InputError(files[i] + ": route " + rec.route_id + " is not of its shards (was the file edited?)");
      }
      seen[rec.index] = files[i];
      merged.records.push_back(std::move(rec));
    }
  }
  merged.shards.clear();
  for (const auto& [s, file] : shard_of) merged.shards.push_back(s);
  merged.total = merged.run_total;
  std::sort(merged.records.begin(), merged.records.end(),
            [](const RouteRecord& a, const RouteRecord& b) { return a.index < b.index; });
  return merged;
}

std::string Incompleteness(const Results& merged) {
  const int n = merged.run_total > 0 ? merged.run_total : merged.total;
  const int k = static_cast<int>(merged.records.size());
  std::string missing;
  for (int s = 0; s < merged.shard_count; ++s) {
    if (std::find(merged.shards.begin(), merged.shards.end(), s) == merged.shards.end()) {
      missing += (missing.empty() ? "" : ", ") + std::to_string(s) + "/" + std::to_string(merged.shard_count);
    }
  }
  if (k >= n && missing.empty()) return "";
  return "incomplete: " + std::to_string(k) + " of " + std::to_string(n) + " routes" +
         (missing.empty() ? "" : " (shards missing: " + missing + ")");
}

}  // namespace roadschool::eval
