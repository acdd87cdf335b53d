// roadschool gail: the run (iterations of rollouts in worker processes, then the update), its
// state and resume, the rollout worker, the rollout files, the CSV (docs/students.md, "GAIL").
// The networks and the update are the torch plugin's (gail_torch.cc).

#include "roadschool/learn/gail.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "frames.h"
#include "gail_learner.h"
#include "roadschool/core/process.h"
#include "roadschool/core/timer.h"
#include "roadschool/eval/criteria.h"
#include "roadschool/eval/runner.h"

namespace roadschool::learn {
namespace fs = std::filesystem;

// ---- rollouts: their steps, their files, their infractions ----

void Rollout::Trim(int64_t n) {
  const size_t t = static_cast<size_t>(std::clamp<int64_t>(n, 0, steps()));
  features.resize(t * static_cast<size_t>(feature_size)),
      measurements.resize(t * static_cast<size_t>(measurement_size));
  actions.resize(t * kGailAction), log_probs.resize(t), values.resize(t), penalties.resize(t);
}

namespace {

constexpr char kRolloutFormat[] = "roadschool rollout 1\n";

template <typename T>
void Put(std::ostream& f, const T& v) {
  f.write(reinterpret_cast<const char*>(&v), sizeof v);
}
void PutFloats(std::ostream& f, const std::vector<float>& v) {
  Put(f, static_cast<int64_t>(v.size()));
  f.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(float)));
}
void PutText(std::ostream& f, const std::string& s) {
  Put(f, static_cast<int64_t>(s.size()));
  f.write(s.data(), static_cast<std::streamsize>(s.size()));
}

// reads what Put wrote; a short or malformed file is an InputError naming it
struct Reader {
  std::ifstream f;
  std::string path;
  template <typename T>
  T Get() {
    T v{};
    if (!f.read(reinterpret_cast<char*>(&v), sizeof v)) Bad();
    return v;
  }
  int64_t Count(int64_t limit) {
    const int64_t n = Get<int64_t>();
    if (n < 0 || n > limit) Bad();
    return n;
  }
  std::vector<float> Floats(int64_t expected) {
    const int64_t n = Count(int64_t{1} << 32);
    if (n != expected) Bad();
    std::vector<float> v(static_cast<size_t>(n));
    if (!f.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(float)))) Bad();
    return v;
  }
  std::string Text() {
    std::string s(static_cast<size_t>(Count(1 << 20)), '\0');
    if (!f.read(s.data(), static_cast<std::streamsize>(s.size()))) Bad();
    return s;
  }
  [[noreturn]] void Bad() const {
    throw InputError(path + ": not a whole rollout file (roadschool gail-worker writes them)");
  }
};

}  // namespace

void WriteRollout(const std::string& path, const Rollout& r) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());  // the worker pool's temporary name
  {
    std::ofstream f(tmp, std::ios::binary);
    f.write(kRolloutFormat, sizeof kRolloutFormat - 1);
    Put(f, r.steps()), Put(f, static_cast<int64_t>(r.feature_size)),
        Put(f, static_cast<int64_t>(r.measurement_size));
    Put(f, static_cast<int64_t>(r.truncated)), Put(f, r.driving_score), Put(f, r.route_completion);
    PutText(f, r.route), PutText(f, r.status);
    for (const std::vector<float>* v :
         {&r.features, &r.measurements, &r.actions, &r.log_probs, &r.values, &r.penalties}) {
      PutFloats(f, *v);
    }
    if (!f) throw InputError(path + ": cannot write the rollout");
  }
  fs::rename(tmp, path);
}

Rollout ReadRollout(const std::string& path) {
  Reader in{std::ifstream(path, std::ios::binary), path};
  if (!in.f) throw InputError(path + ": no such rollout file");
  std::string format(sizeof kRolloutFormat - 1, '\0');
  if (!in.f.read(format.data(), static_cast<std::streamsize>(format.size())) || format != kRolloutFormat)
    in.Bad();
  Rollout r;
  const int64_t t = in.Count(int64_t{1} << 28);
  r.feature_size = static_cast<int>(in.Count(1 << 16));
  r.measurement_size = static_cast<int>(in.Count(1 << 16));
  r.truncated = in.Get<int64_t>() != 0;
  r.driving_score = in.Get<double>(), r.route_completion = in.Get<double>();
  r.route = in.Text(), r.status = in.Text();
  r.features = in.Floats(t * r.feature_size);
  r.measurements = in.Floats(t * r.measurement_size);
  r.actions = in.Floats(t * kGailAction);
  r.log_probs = in.Floats(t), r.values = in.Floats(t), r.penalties = in.Floats(t);
  return r;
}

double EnvPenalty(const std::vector<std::string>& events) {
  double cost = 0.0;
  for (const std::string& name : events) {
    for (const eval::PenaltyRule& rule : eval::PenaltyTable()) {
      if (name != rule.name) continue;
      if (rule.kind == eval::PenaltyKind::kFactor) cost += 1.0 - rule.factor;
      if (rule.kind == eval::PenaltyKind::kFailure) cost += 1.0;
    }
  }
  return cost;
}

// ---- the CSV ----

namespace {

// the CSV's columns after iteration, env_steps, steps and episodes (integers), in order
struct Column {
  const char* name;
  double GailIterationLog::*value;
};
constexpr Column kColumns[] = {
    {"mean_ds", &GailIterationLog::mean_ds},
    {"mean_rc", &GailIterationLog::mean_rc},
    {"d_acc_expert", &GailIterationLog::d_acc_expert},
    {"d_acc_policy", &GailIterationLog::d_acc_policy},
    {"d_loss", &GailIterationLog::d_loss},
    {"policy_loss", &GailIterationLog::policy_loss},
    {"value_loss", &GailIterationLog::value_loss},
    {"entropy", &GailIterationLog::entropy},
    {"mean_reward", &GailIterationLog::mean_reward},
    {"std_m", &GailIterationLog::std_m},
    {"approx_kl", &GailIterationLog::approx_kl},
    {"clip_fraction", &GailIterationLog::clip_fraction},
    {"rollout_s", &GailIterationLog::rollout_s},
    {"update_s", &GailIterationLog::update_s},
    {"elapsed_s", &GailIterationLog::elapsed_s},
};

}  // namespace

std::string GailCsv(const std::vector<GailIterationLog>& logs) {
  std::string out = "iteration,env_steps,steps,episodes";
  for (const Column& c : kColumns) out += std::string(",") + c.name;
  out += '\n';
  char buf[64];
  for (const GailIterationLog& l : logs) {
    out += std::to_string(l.iteration) + ',' + std::to_string(l.env_steps) + ',' + std::to_string(l.steps) +
           ',' + std::to_string(l.episodes);
    for (const Column& c : kColumns) {
      std::snprintf(buf, sizeof buf, ",%.9g", l.*c.value);
      out += buf;
    }
    out += '\n';
  }
  return out;
}

std::vector<GailIterationLog> ParseGailCsv(const std::string& text, const std::string& source) {
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);  // the header
  std::vector<GailIterationLog> logs;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const std::vector<std::string> f = SplitCommas(line);
    if (f.size() != 4 + std::size(kColumns))
      throw InputError(source + ": a GAIL log row of another shape: " + line);
    GailIterationLog l;
    l.iteration = std::stoi(f[0]), l.env_steps = std::stoll(f[1]), l.steps = std::stoll(f[2]);
    l.episodes = std::stoi(f[3]);
    for (size_t k = 0; k < std::size(kColumns); ++k)
      l.*kColumns[k].value = std::strtod(f[4 + k].c_str(), nullptr);
    logs.push_back(l);
  }
  return logs;
}

// ---- the rollout worker ----

namespace {

// each step's infractions into the rollout (the record phase, after the policy acted)
class PenaltyRecorder : public agents::StepObserver {
 public:
  explicit PenaltyRecorder(Rollout* r) : r_(r) {}
  void OnStep(const agents::StepContext& step) override {
    r_->penalties.push_back(static_cast<float>(EnvPenalty(step.events)));
  }

 private:
  Rollout* r_;
};

}  // namespace

int RunGailWorker(const GailWorkerOptions& o) {
  const io::Suite suite = io::LoadSuite(o.suite_file);
  if (o.route_index < 0 || o.route_index >= static_cast<int>(suite.routes.size())) {
    throw InputError(o.suite_file + ": no route index " + std::to_string(o.route_index));
  }
  Rollout record;
  // the student agent (its controller, speed cap and way out of a wait) driving the sampled waypoints
  const std::unique_ptr<agents::Agent> agent =
      MakeStudentAgent(LoadGailRolloutPolicy(o.state, o.noise_seed, &record), false);
  eval::RouteRun run;
  run.index = o.index, run.route_index = o.route_index, run.repetition = o.repetition;
  run.agent = "gail:" + o.state;
  run.max_steps = o.max_steps;
  PenaltyRecorder penalties(&record);
  const eval::RouteRecord r = eval::RunRoute(suite, run, agent.get(), {&penalties});
  record.Trim(std::min<int64_t>(record.steps(), static_cast<int64_t>(record.penalties.size())));
  record.truncated = r.end_reason == sim::EndReasonName(sim::EndReason::kRunning);
  record.driving_score = r.scores.composed, record.route_completion = r.scores.route;
  record.route = r.route_name, record.status = r.status;
  if (!r.failure_message.empty())
    std::fprintf(stderr, "gail-worker: %s: %s\n", r.status.c_str(), r.failure_message.c_str());
  WriteRollout(o.out, record);
  return 0;
}

// ---- the run ----

namespace {

// an episode of an iteration: which route, which repetition (its seed), its index in the run
struct EpisodePlan {
  int route_index = 0, repetition = 0, index = 0;
  uint64_t noise_seed = 0;
};

// what the rollouts of an iteration need
struct RolloutJob {
  const io::Suite* suite;
  std::string exe, state, dir;
  int jobs = 1;
  int64_t max_steps = 0;
  std::vector<double> wall_limit_s;  // a route's
};

// the route's worker limit: eval's for its time limit (60 s + 2 x the simulated limit)
std::vector<double> WallLimits(const io::Suite& suite) {
  std::vector<double> out;
  for (const sim::RouteSpec& spec : suite.routes) {
    sim::WorldModel m = sim::BuildWorldModel(spec, suite.NetworkOf(spec));
    eval::ApplyRules(eval::DefaultRules(), &m);
    out.push_back(eval::RouteWallLimit_s(0.0, sim::MaxTimeLimit(m)));
  }
  return out;
}

uint64_t Seed(const char* what, uint64_t seed, int64_t k) {
  Hasher h;
  h.Add(std::string_view(what));
  h.Add(static_cast<int64_t>(seed));
  h.Add(k);
  return h.value();
}

// the episodes in `jobs` worker processes (the one worker pool); a worker that fails is reported
// and its episode left out. `on_end(k, rollout or null, end)` after each.
using EpisodeEnd = std::function<void(size_t k, const Rollout* r, const TaskEnd& end)>;
std::vector<std::optional<Rollout>> RunRollouts(const RolloutJob& job, const std::vector<EpisodePlan>& plan,
                                                const EpisodeEnd& on_end) {
  WorkerPool pool({.max_jobs = job.jobs});
  std::vector<std::string> files;
  for (size_t k = 0; k < plan.size(); ++k) {
    const EpisodePlan& e = plan[k];
    files.push_back((fs::path(job.dir) / ("episode" + std::to_string(k) + ".rollout")).string());
    pool.Add({.id = static_cast<int>(k),
              .argv = {job.exe, "gail-worker", "--suite", job.suite->file, "--state", job.state, "--out",
                       files.back(), "--route-index", std::to_string(e.route_index), "--repetition",
                       std::to_string(e.repetition), "--index", std::to_string(e.index), "--max-steps",
                       std::to_string(job.max_steps), "--seed", std::to_string(e.noise_seed)},
              .env = {"OPENBLAS_NUM_THREADS=1", "LP_NUM_THREADS=0", "OMP_NUM_THREADS=1"},
              .wall_limit_s = job.wall_limit_s.at(static_cast<size_t>(e.route_index)),
              .outputs = {files.back()}});
  }
  std::vector<std::optional<Rollout>> out(plan.size());
  while (!pool.Done()) {
    for (const TaskEnd& end : pool.Wait()) {
      const size_t k = static_cast<size_t>(end.id);
      if (end.ok() && fs::exists(files[k])) out[k] = ReadRollout(files[k]);
      on_end(k, out[k] ? &*out[k] : nullptr, end);
    }
  }
  return out;
}

// the options that decide a run's result, as the state keeps them ("option.NAME" -> value)
std::map<std::string, std::string> Fingerprint(const GailOptions& o) {
  const auto path = [](const std::string& p) { return fs::weakly_canonical(p).string(); };
  std::string data;
  for (const std::string& d : o.data) data += (data.empty() ? "" : ",") + path(d);
  const auto num = NumberText;
  return {{"option.suite", path(o.suite_file)},
          {"option.data", data},
          {"option.init", path(o.init)},
          {"option.episodes", std::to_string(o.episodes)},
          {"option.max-steps", std::to_string(o.max_steps)},
          {"option.env-reward", num(o.env_reward)},
          {"option.init-std", num(o.init_std_m)},
          {"option.gamma", num(o.gamma)},
          {"option.gae-lambda", num(o.gae_lambda)},
          {"option.clip", num(o.clip)},
          {"option.lr", num(o.lr)},
          {"option.head-lr", num(o.head_lr)},
          {"option.ppo-epochs", std::to_string(o.ppo_epochs)},
          {"option.minibatch", std::to_string(o.minibatch)},
          {"option.value-coef", num(o.value_coef)},
          {"option.entropy-coef", num(o.entropy_coef)},
          {"option.max-grad-norm", num(o.max_grad_norm)},
          {"option.target-kl", num(o.target_kl)},
          {"option.d-lr", num(o.d_lr)},
          {"option.d-epochs", std::to_string(o.d_epochs)},
          {"option.d-warmup-steps", std::to_string(o.d_warmup_steps)},
          {"option.d-warmup-epochs", std::to_string(o.d_warmup_epochs)},
          {"option.d-batch", std::to_string(o.d_batch)},
          {"option.grad-penalty", num(o.grad_penalty)},
          {"option.expert-stride", std::to_string(o.expert_stride)},
          {"option.max-expert-frames", std::to_string(o.max_expert_frames)},
          {"option.seed", std::to_string(o.seed)}};
}

// the options' ranges: InputError naming the first out of range, and its range
void CheckOptions(const GailOptions& o) {
  if (o.data.empty()) {
    throw InputError(
        "gail: no expert data: give --data FOLDER (the teacher's demonstrations: roadschool collect)");
  }
  if (o.init.empty())
    throw InputError(
        "gail: --init is required: the BC student the policy starts from (roadschool train --method bc)");
  if (o.out.empty()) throw InputError("gail: --out is required (e.g. models/gail.pt)");
  struct Range {
    const char* option;
    double value, low, high;
    bool open_low, open_high;
  };
  const double kBig = 1e15;
  const Range ranges[] = {
      {"--env-steps", static_cast<double>(o.env_steps), 1, kBig, false, false},
      {"--iterations", static_cast<double>(o.iterations), 0, 1e6, false, false},
      {"--episodes", static_cast<double>(o.episodes), 1, 10000, false, false},
      {"--max-steps", static_cast<double>(o.max_steps), 0, kBig, false, false},
      {"--jobs", static_cast<double>(o.jobs), 1, 256, false, false},
      {"--env-reward", o.env_reward, 0, 1e6, false, false},
      {"--init-std", o.init_std_m, 0, 10, true, false},
      {"--gamma", o.gamma, 0, 1, true, false},
      {"--gae-lambda", o.gae_lambda, 0, 1, false, false},
      {"--clip", o.clip, 0, 1, true, true},
      {"--lr", o.lr, 0, 1, true, false},
      {"--head-lr", o.head_lr, 0, 1, true, false},
      {"--ppo-epochs", static_cast<double>(o.ppo_epochs), 1, 1000, false, false},
      {"--minibatch", static_cast<double>(o.minibatch), 2, 1e6, false, false},
      {"--value-coef", o.value_coef, 0, 1e3, false, false},
      {"--entropy-coef", o.entropy_coef, 0, 1e3, false, false},
      {"--max-grad-norm", o.max_grad_norm, 0, 1e6, true, false},
      {"--target-kl", o.target_kl, 0, 1e3, false, false},
      {"--d-lr", o.d_lr, 0, 1, true, false},
      {"--d-epochs", static_cast<double>(o.d_epochs), 1, 1000, false, false},
      {"--d-warmup-steps", static_cast<double>(o.d_warmup_steps), 0, kBig, false, false},
      {"--d-warmup-epochs", static_cast<double>(o.d_warmup_epochs), 1, 10000, false, false},
      {"--d-batch", static_cast<double>(o.d_batch), 2, 1e6, false, false},
      {"--grad-penalty", o.grad_penalty, 0, 1e6, false, false},
      {"--expert-stride", static_cast<double>(o.expert_stride), 1, 1e6, false, false},
      {"--max-expert-frames", static_cast<double>(o.max_expert_frames), 0, kBig, false, false},
      {"--threads", static_cast<double>(o.threads), 1, 256, false, false},
  };
  for (const Range& r : ranges) {
    const bool low = r.open_low ? r.value > r.low : r.value >= r.low;
    const bool high = r.open_high ? r.value < r.high : r.value <= r.high;
    if (low && high) continue;
    char buf[160];
    std::snprintf(buf, sizeof buf, "gail: %s must be in %c%g, %g%c (it is %g)", r.option,
                  r.open_low ? '(' : '[', r.low, r.high, r.open_high ? ')' : ']', r.value);
    throw InputError(buf);
  }
  if (o.exe.empty()) throw InputError("gail: no program to run the workers with");
}

// what the steps of one run share
struct Run {
  explicit Run(const GailOptions& options) : o(options), suite(io::LoadSuite(options.suite_file)) {}
  const GailOptions& o;
  io::Suite suite;
  std::string work, state;
  RolloutJob job;
  std::unique_ptr<GailLearner> learner;
  std::vector<GailIterationLog> logs;  // every iteration so far
  int iteration = 0;                   // the last saved
  int64_t env_steps = 0, episodes = 0;
  Timer clock;  // this process's
  int start_iteration = 0;
  int64_t start_env_steps = 0;
  double elapsed_before_s = 0;  // [s] the earlier processes' of a resumed run
};

bool Finished(const Run& run) {
  return run.env_steps >= run.o.env_steps || (run.o.iterations > 0 && run.iteration >= run.o.iterations);
}

// the time left, from this process's rate over the share of the run done (by env steps, or by
// iterations, whichever is nearer the end); `episodes_done` and `pending_steps`: of the iteration
// under way
std::string EtaText(const Run& run, double episodes_done, int64_t pending_steps) {
  const double t = run.clock.Seconds();
  const GailOptions& o = run.o;
  const double steps = static_cast<double>(run.env_steps + pending_steps - run.start_env_steps) /
                       std::max(1.0, static_cast<double>(o.env_steps - run.start_env_steps));
  double frac = steps;
  if (o.iterations > 0) {
    frac = std::max(frac, (run.iteration - run.start_iteration + episodes_done / o.episodes) /
                              std::max(1, o.iterations - run.start_iteration));
  }
  frac = std::clamp(frac, 0.0, 1.0);
  return frac > 0 ? DurationText(t * (1 - frac) / frac) : "?";
}

// the work folder's run, resumed (its options must be these), or the fresh one from --init
void Open(Run* run, std::unique_ptr<GailLearner> fresh) {
  const GailOptions& o = run->o;
  const std::map<std::string, std::string> now = Fingerprint(o);
  if (fs::exists(run->state)) {
    run->learner = MakeGailLearner(o, run->state);
    const std::map<std::string, std::string>& meta = run->learner->meta();
    std::string differ;
    for (const auto& [key, value] : now) {
      const auto it = meta.find(key);
      const std::string there = it == meta.end() ? "(none)" : it->second;
      if (there != value)
        differ += (differ.empty() ? "" : "; ") + key.substr(7) + " " + there + " there, " + value + " here";
    }
    if (!differ.empty()) {
      throw InputError("gail: " + run->work + " holds a run of other options (" + differ +
                       "): give its options to resume it, or another --work");
    }
    run->iteration = std::stoi(meta.at("iteration"));
    run->env_steps = std::stoll(meta.at("env_steps"));
    run->episodes = std::stoll(meta.at("episodes"));
    run->logs = ParseGailCsv(meta.at("history"), run->state);
    if (!run->logs.empty()) run->elapsed_before_s = run->logs.back().elapsed_s;
    std::fprintf(stderr, "gail: resuming %s after iteration %d (%lld env steps)\n", run->work.c_str(),
                 run->iteration, static_cast<long long>(run->env_steps));
  } else {
    run->learner = fresh ? std::move(fresh) : MakeGailLearner(o, "");
  }
  run->learner->LoadExpert(o, (fs::path(run->work) / "expert.pt").string());
  std::fprintf(stderr, "gail: %lld expert pairs; the policy: %s (features %d + measurements %d)\n",
               static_cast<long long>(run->learner->expert_size()), o.init.c_str(),
               run->learner->feature_size(), run->learner->measurement_size());
  run->start_iteration = run->iteration, run->start_env_steps = run->env_steps;
}

// the state (the commit of an iteration) and OUT, neither cut in the middle by a signal
void Commit(Run* run) {
  std::map<std::string, std::string> meta = Fingerprint(run->o);
  meta["iteration"] = std::to_string(run->iteration);
  meta["env_steps"] = std::to_string(run->env_steps);
  meta["episodes"] = std::to_string(run->episodes);
  meta["history"] = GailCsv(run->logs);
  std::string data;
  for (const std::string& d : run->o.data) data += (data.empty() ? "" : ",") + d;
  const std::map<std::string, std::string> info = {
      {"init", run->o.init},
      {"data", data},
      {"suite", run->o.suite_file},
      {"gail_iterations", std::to_string(run->iteration)},
      {"gail_env_steps", std::to_string(run->env_steps)},
      {"gail_std_m", run->logs.empty() ? "" : std::to_string(run->logs.back().std_m)},
      {"gail_mean_ds", run->logs.empty() ? "" : std::to_string(run->logs.back().mean_ds)},
      {"gail_work", run->work}};
  const DeferTermination defer;
  if (run->iteration > 0) run->learner->SaveStudent(run->o.out, info);
  run->learner->Save(run->state, meta);
}

// one iteration: the episodes in the workers, then the update; its row
GailIterationLog Iterate(Run* run) {
  const GailOptions& o = run->o;
  const int it = run->iteration + 1;
  run->job.dir = (fs::path(run->work) / ("iteration" + std::to_string(it))).string();
  fs::remove_all(run->job.dir);  // what a killed process left of it
  fs::create_directories(run->job.dir);
  std::vector<EpisodePlan> plan;
  const int routes = static_cast<int>(run->suite.routes.size());
  for (int k = 0; k < o.episodes; ++k) {
    const int64_t e = run->episodes + k;
    plan.push_back({static_cast<int>(e % routes), static_cast<int>(e / routes), static_cast<int>(e),
                    Seed("gail noise", o.seed, e)});
  }
  GailIterationLog log;
  log.iteration = it;
  Timer rollouts;
  int done = 0;
  int64_t steps = 0;
  const auto on_end = [&](size_t k, const Rollout* r, const TaskEnd& end) {
    ++done;
    const std::string name = run->suite.routes[static_cast<size_t>(plan[k].route_index)].id + " rep" +
                             std::to_string(plan[k].repetition);
    if (!r) {
      std::fprintf(stderr, "gail: iteration %d, episode %d/%d %s FAILED: %s\n", it, done, o.episodes,
                   name.c_str(), (end.ok() ? std::string("no rollout written") : end.Describe()).c_str());
      return;
    }
    steps += r->steps();
    std::fprintf(stderr,
                 "gail: iteration %d, episode %d/%d %-28s %5lld steps, DS %6.2f (%s) | %lld/%lld env steps, "
                 "%s elapsed, ETA %s\n",
                 it, done, o.episodes, name.c_str(), static_cast<long long>(r->steps()), r->driving_score,
                 r->status.c_str(), static_cast<long long>(run->env_steps + steps),
                 static_cast<long long>(o.env_steps), DurationText(run->clock.Seconds()).c_str(),
                 EtaText(*run, done, steps).c_str());
  };
  std::vector<Rollout> ran;
  for (std::optional<Rollout>& r : RunRollouts(run->job, plan, on_end)) {
    if (r) ran.push_back(std::move(*r));
  }
  log.rollout_s = rollouts.Seconds();
  if (ran.empty())
    throw std::runtime_error("gail: every episode of iteration " + std::to_string(it) + " failed");
  for (const Rollout& r : ran) {
    log.mean_ds += r.driving_score / static_cast<double>(ran.size());
    log.mean_rc += r.route_completion / static_cast<double>(ran.size());
  }
  log.steps = steps;
  log.env_steps = run->env_steps + steps;
  log.episodes = static_cast<int>(ran.size());
  Timer update;
  run->learner->Update(ran, Seed("gail update", o.seed, it), &log);
  log.update_s = update.Seconds();
  run->iteration = it;
  run->episodes += o.episodes;
  run->env_steps += steps;
  log.elapsed_s = run->elapsed_before_s + run->clock.Seconds();
  return log;
}

}  // namespace

int RunGail(const GailOptions& o, const GailReport& report) {
  CheckOptions(o);
  EpisodeFiles(o.data);  // a missing folder is refused before anything starts
  Run run(o);
  run.work =
      !o.work.empty() ? o.work : (fs::path(o.out).parent_path() / fs::path(o.out).stem()).string() + "_gail";
  run.state = (fs::path(run.work) / "state.pt").string();
  // a fresh run's --init is checked before anything is written
  std::unique_ptr<GailLearner> fresh;
  if (!fs::exists(run.state)) {
    if (o.resume) throw InputError("gail: --resume: " + run.work + " holds no run to resume (no state.pt)");
    fresh = MakeGailLearner(o, "");
  }
  fs::create_directories(run.work);
  const FileLock lock((fs::path(run.work) / "gail.lock").string());
  if (!lock.held()) {
    throw InputError("gail: " + run.work + " is in use by another gail (" + lock.why_not() +
                     "); one run a folder");
  }
  run.job = {&run.suite, o.exe, run.state, "", o.jobs, o.max_steps, WallLimits(run.suite)};
  Open(&run, std::move(fresh));
  if (run.iteration == 0) Commit(&run);  // the workers' first policy: the BC student's
  if (report && !run.logs.empty()) report(run.logs);
  if (Finished(run)) {
    std::fprintf(
        stderr,
        "gail: %s is complete (%d iterations, %lld env steps); raise --env-steps or --iterations to go on\n",
        run.work.c_str(), run.iteration, static_cast<long long>(run.env_steps));
    return 0;
  }
  while (!Finished(run)) {
    const GailIterationLog log = Iterate(&run);
    run.logs.push_back(log);
    Commit(&run);
    fs::remove_all(run.job.dir);
    if (report) report(run.logs);
    std::fprintf(
        stderr,
        "gail: iteration %d: %lld steps (%lld in all), mean DS %.2f, D accuracy expert %.3f policy %.3f, "
        "policy loss %.4f, value loss %.4f, entropy %.2f, std %.3f m, rollouts %.0f s, update %.1f s\n",
        log.iteration, static_cast<long long>(log.steps), static_cast<long long>(log.env_steps), log.mean_ds,
        log.d_acc_expert, log.d_acc_policy, log.policy_loss, log.value_loss, log.entropy, log.std_m,
        log.rollout_s, log.update_s);
  }
  return 0;
}

GailThroughput MeasureGailThroughput(const io::Suite& suite, const std::string& route_id,
                                     const std::string& exe, int jobs, int64_t steps) {
  const sim::RouteSpec* route = suite.FindRoute(route_id);
  if (!route) throw InputError(suite.file + ": no route '" + route_id + "'");
  const fs::path dir = fs::temp_directory_path() / ("roadschool_gail_bench_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  GailOptions o;
  o.init = (dir / "init.pt").string();
  o.threads = 2;
  WriteUntrainedStudent(StudentConfig{}, 1, o.init);  // the shipped students' architecture
  const std::unique_ptr<GailLearner> learner = MakeGailLearner(o, "");
  const std::string state = (dir / "state.pt").string();
  learner->Save(state, {});
  const int index = static_cast<int>(route - suite.routes.data());
  std::vector<EpisodePlan> plan;
  for (int k = 0; k < jobs; ++k) plan.push_back({index, k, k, Seed("gail noise", 1, k)});
  const RolloutJob job{&suite,
                       exe,
                       state,
                       dir.string(),
                       jobs,
                       steps,
                       std::vector<double>(suite.routes.size(), 60.0 + 0.2 * static_cast<double>(steps))};
  Timer rollouts;
  std::vector<Rollout> ran;
  for (std::optional<Rollout>& r : RunRollouts(job, plan, [](size_t, const Rollout*, const TaskEnd&) {})) {
    if (r) ran.push_back(std::move(*r));
  }
  GailThroughput t;
  t.jobs = jobs;
  t.rollout_s = rollouts.Seconds();
  if (ran.empty()) throw std::runtime_error("gail bench: no rollout ran");
  for (const Rollout& r : ran) t.env_steps += r.steps();
  learner->SetExpert(ran.front());
  Timer update;
  GailIterationLog log;
  log.steps = t.env_steps, log.env_steps = o.d_warmup_steps + t.env_steps;  // past D's warm-up: most of a run
  learner->Update(ran, 1, &log);
  t.update_s = update.Seconds();
  t.env_steps_per_s = static_cast<double>(t.env_steps) / (t.rollout_s + t.update_s);
  t.rollout_steps_per_s = static_cast<double>(t.env_steps) / t.rollout_s;
  fs::remove_all(dir);
  return t;
}

}  // namespace roadschool::learn
