// roadschool collect: teacher demonstrations, one HDF5 file per episode plus a
// manifest (docs/datasets.md).

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string_view>
#include <vector>

#include "roadschool/agents/builtin.h"
#include "roadschool/core/process.h"
#include "roadschool/core/rng.h"
#include "roadschool/core/timer.h"
#include "roadschool/core/types.h"
#include "roadschool/io/suite.h"
#include "roadschool/learn/dataset.h"
#include "roadschool/render/bev.h"
#include "roadschool/render/conditions.h"
#include "roadschool/render/renderer.h"
#include "verbs.h"

namespace roadschool::cli {
namespace {

namespace fs = std::filesystem;

std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

// the shortest decimal that reads back as the same double (for configs and worker arguments)
std::string Number(double v) {
  char buf[32];
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

std::string Duration(double s) {
  char buf[32];
  const long t = std::lround(std::max(0.0, s));
  if (t < 100) {
    std::snprintf(buf, sizeof buf, "%ld s", t);
  } else {
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, t / 60 % 60, t % 60);
  }
  return buf;
}

// what collect was asked for: the same for every episode of a dataset
struct CollectConfig {
  std::string suite_file, agent;
  int64_t max_steps = 0;
  int repetitions = 1;
  double noise = 0.0;                   // perturbations started a second (a probability, [0, 1])
  std::vector<std::string> conditions;  // visual conditions cycled over the episodes; empty: the route's
  std::string driver;                   // DAgger: the agent whose controls are executed (empty: the teacher)
  double beta = 0.0;                    // DAgger: the teacher's share of the driving, drawn a second at a time
  int beta_seed = 0;                    // DAgger: the round, for the draws

  std::string Json() const {
    std::string list;
    for (const std::string& c : conditions) list += (list.empty() ? "" : ", ") + Quote(c);
    return "{\"suite_file\": " + Quote(suite_file) + ", \"agent\": " + Quote(agent) +
           ", \"max_steps\": " + std::to_string(max_steps) + ", \"repetitions\": " + std::to_string(repetitions) +
           ", \"noise\": " + Number(noise) + ", \"conditions\": [" + list + "]" +
           (driver.empty() ? "" : ", \"driver\": " + Quote(driver) + ", \"beta\": " + Number(beta) +
                                      ", \"beta_seed\": " + std::to_string(beta_seed)) + "}";
  }
};

// "a,b,c" into names, each a defined visual condition
std::vector<std::string> ParseConditions(const std::string& text) {
  std::vector<std::string> out;
  if (text.empty()) return out;
  std::string known;
  for (const render::Condition& c : render::Conditions()) known += (known.empty() ? "" : ", ") + c.name;
  for (const std::string& name : SplitCommas(text)) {
    if (name.empty()) throw InputError("collect: --conditions: an empty name (one of: " + known + ")");
    const bool defined = std::any_of(render::Conditions().begin(), render::Conditions().end(),
                                     [&](const render::Condition& c) { return c.name == name; });
    if (!defined) {
      throw InputError("collect: --conditions: unknown visual condition '" + name + "' (one of: " + known + ")");
    }
    out.push_back(name);
  }
  return out;
}

// the visual condition of episode (route, repetition): the list cycled in episode order
std::string ConditionOf(const CollectConfig& c, const sim::RouteSpec& route, size_t route_index, int repetition) {
  if (c.conditions.empty()) return route.condition;
  const size_t episode = route_index * static_cast<size_t>(c.repetitions) + static_cast<size_t>(repetition);
  return c.conditions[episode % c.conditions.size()];
}

std::string EpisodeName(const std::string& route, int repetition) {
  return route + "_rep" + std::to_string(repetition);
}

// Noise injection (DART; CARLA's data collection, Codevilla et al. 2018): now
// and then, a perturbation of 0.5-1.5 s adds a steer offset (and, in half of
// them, a throttle/brake offset) to the controls the car executes, ramped in and
// out. Only above 2 m/s, and 1 s of clean driving after each.
class Perturber {
 public:
  static constexpr double kMinSpeed_mps = 2.0;
  static constexpr double kRamp_s = 0.25;
  static constexpr double kGap_s = 1.0;

  // `rate`: the probability that a perturbation starts within a second of driving
  Perturber(double rate, uint64_t seed, double dt_s)
      : rng_(seed), dt_s_(dt_s), start_p_(rate >= 1.0 ? 1.0 : 1.0 - std::pow(1.0 - rate, dt_s)) {}

  // the controls to execute for the teacher's `clean`; active() tells whether they differ
  vehicle::Controls Apply(const vehicle::Controls& clean, double speed_mps) {
    active_ = false;
    if (start_p_ <= 0.0) return clean;  // off: no draws, no change
    if (t_s_ < duration_s_ && speed_mps <= kMinSpeed_mps) End();
    if (t_s_ >= duration_s_) {
      if (gap_steps_ > 0) {
        --gap_steps_;
        return clean;
      }
      if (speed_mps <= kMinSpeed_mps || rng_.Uniform() >= start_p_) return clean;
      t_s_ = 0.0;
      duration_s_ = rng_.Uniform(0.5, 1.5);
      // one draw a statement: the order of the draws is fixed
      const double steer_sign = rng_.Uniform() < 0.5 ? -1.0 : 1.0;
      steer_ = steer_sign * rng_.Uniform(0.3, 0.6);
      accel_ = 0.0;
      if (rng_.Uniform() < 0.5) {
        const double accel_sign = rng_.Uniform() < 0.5 ? -1.0 : 1.0;
        accel_ = accel_sign * rng_.Uniform(0.2, 0.5);
      }
    }
    const double envelope = std::clamp(std::min((t_s_ + dt_s_) / kRamp_s, (duration_s_ - t_s_) / kRamp_s), 0.0, 1.0);
    vehicle::Controls c = clean;
    c.steer = std::clamp(clean.steer + envelope * steer_, -1.0, 1.0);
    if (accel_ != 0.0) {  // throttle minus brake, shifted
      const double a = std::clamp(clean.throttle - clean.brake + envelope * accel_, -1.0, 1.0);
      c.throttle = std::max(a, 0.0);
      c.brake = std::max(-a, 0.0);
    }
    active_ = true;
    t_s_ += dt_s_;
    if (t_s_ >= duration_s_) End();
    return c;
  }
  bool active() const { return active_; }

 private:
  void End() {
    t_s_ = duration_s_ = 0.0;
    gap_steps_ = std::lround(kGap_s / dt_s_);
  }

  Rng rng_;
  double dt_s_, start_p_;
  double t_s_ = 0.0, duration_s_ = 0.0;  // [s] into the perturbation, and its length (0: none)
  long gap_steps_ = 0;                   // steps of clean driving still due
  double steer_ = 0.0, accel_ = 0.0;
  bool active_ = false;
};

// the state of the next light of the route within 50 m (learn::LightAhead)
int8_t LightAhead(const sim::WorldModel& m, const sim::WorldState& s) {
  const double front = s.route_s_m + 0.5 * m.vehicle.length_m;
  for (const map::JunctionEntry& j : m.path.junctions()) {
    if (j.control != map::Control::kTrafficLight || j.s_m < front - 0.5) continue;
    if (j.s_m - front > 50.0) return learn::kNoLight;
    switch (ShowsColour(sim::LinkState(s.lights, j.tl, j.link_index))) {
      case LightColour::kRed: return learn::kRedLight;
      case LightColour::kAmber: return learn::kAmberLight;
      case LightColour::kGreen: return learn::kGreenLight;
      case LightColour::kDark: return learn::kNoLight;
    }
  }
  return learn::kNoLight;
}

// renders what the teacher sees, lets it act, and records the pair
class Recorder : public sim::Driver {
 public:
  /// the rig it renders (RenderConfig::cameras): the front camera, then the tele (a student may ask for it)
  static constexpr size_t kFront = 0, kTele = 1;
  /// `student`: DAgger's other driver (null: the teacher alone); it drives
  /// a second at a time unless a draw with probability beta gives the teacher that second.
  Recorder(const sim::WorldModel& model, const render::RenderConfig& views, Perturber perturber,
           learn::EpisodeWriter* writer, std::unique_ptr<agents::Agent> student = nullptr, double beta = 1.0,
           uint64_t mix_seed = 0)
      : model_(model), renderer_(model, views), driver_(&teacher_, model), perturber_(perturber),
        writer_(writer), cameras_(2), student_(std::move(student)), beta_(beta), mix_(mix_seed) {
    if (student_) student_driver_ = std::make_unique<agents::AgentDriver>(student_.get(), model, &cameras_);
  }
  vehicle::Controls Act(const sim::WorldModel& model, const sim::WorldState& s) override {
    render::Image& camera = cameras_[kFront];
    renderer_.RenderCamera(s, kFront, &camera);
    renderer_.RenderCamera(s, kTele, &cameras_[kTele]);
    renderer_.RenderBev(s, &bev_);
    const vehicle::Controls c = driver_.Act(model, s);  // the label: the teacher's, from this state
    vehicle::Controls executed = perturber_.Apply(c, s.ego.speed_mps);
    int8_t driver = 0;
    if (student_driver_) {
      // the student sees every frame (its history stays whole) and drives when the second is its
      const vehicle::Controls sc = student_driver_->Act(model, s);
      if (step_ % segment_steps_ == 0) student_turn_ = mix_.Uniform() >= beta_;
      if (student_turn_) executed = sc, driver = 1;
      ++step_;
    }
    const agents::Measurements& m = driver_.last_measurements();
    learn::Sample x;
    x.camera = camera.rgb.data();
    x.tele = cameras_[kTele].rgb.data();
    x.bev = bev_.data.data();
    x.speed_mps = static_cast<float>(m.speed_mps);
    x.command = static_cast<int8_t>(m.command);
    x.target_point[0] = static_cast<float>(m.target_point.x);
    x.target_point[1] = static_cast<float>(m.target_point.y);
    agents::RadarValues(agents::ReadRadar(model, s), x.radar);  // the students' sensor, recorded
    x.light_ahead = LightAhead(model_, s);
    x.controls[0] = static_cast<float>(c.steer);
    x.controls[1] = static_cast<float>(c.throttle);
    x.controls[2] = static_cast<float>(c.brake);
    waypoints_.clear();
    for (const Vec2& w : teacher_.waypoints()) waypoints_.push_back(static_cast<float>(w.x)), waypoints_.push_back(static_cast<float>(w.y));
    waypoints_.resize(16, 0.0f);
    x.waypoints = waypoints_.data();
    x.reason = static_cast<int8_t>(teacher_.reason_code());
    x.noise = perturber_.active() && driver == 0 ? 1 : 0;
    x.driver = driver;
    noise_steps_ += x.noise;
    student_steps_ += driver;
    writer_->Append(x);
    return executed;
  }
  int64_t noise_steps() const { return noise_steps_; }
  int64_t student_steps() const { return student_steps_; }
  const render::Image& camera() const { return cameras_.front(); }
  const render::BevImage& bev() const { return bev_; }
  render::Renderer& renderer() { return renderer_; }

 private:
  const sim::WorldModel& model_;
  render::Renderer renderer_;
  agents::TeacherAgent teacher_;
  agents::AgentDriver driver_;
  Perturber perturber_;
  learn::EpisodeWriter* writer_;
  int64_t noise_steps_ = 0, student_steps_ = 0;
  std::vector<render::Image> cameras_;  // the front camera and the tele (which a student may ask for)
  render::BevImage bev_;
  std::unique_ptr<agents::Agent> student_;
  std::unique_ptr<agents::AgentDriver> student_driver_;
  double beta_;
  Rng mix_;
  int64_t step_ = 0, segment_steps_ = 20;  // a second at 20 Hz
  bool student_turn_ = false;
  std::vector<float> waypoints_;
};

struct EpisodeResult {
  int64_t frames = 0, noise_frames = 0, student_frames = 0;
  std::string end;
};

// repetition `rep` of route `route_index` into DIR/ROUTE_rep{rep}.h5; the seed
// is eval's (route seed + repetition), so eval's repetition k drives the same traffic
EpisodeResult CollectEpisode(const io::Suite& suite, size_t route_index, int rep, const std::string& out,
                             const CollectConfig& config) {
  const sim::RouteSpec& route0 = suite.routes.at(route_index);
  sim::RouteSpec route = route0;
  route.seed = route0.seed + static_cast<uint64_t>(rep);
  const sim::WorldModel model = sim::BuildWorldModel(route, suite.NetworkOf(route0));
  render::RenderConfig views;
  views.condition = ConditionOf(config, route0, route_index, rep);
  learn::EpisodeMeta meta;
  meta.suite = suite.name;
  meta.route = route.id;
  meta.map = route.map;
  meta.condition = views.condition;
  meta.agent = config.agent;
  meta.seed = route.seed;
  meta.repetition = rep;
  meta.dt_s = model.dt_s;
  // the sizes are the renderer's defaults (the Recorder renders with them)
  views.cameras.resize(Recorder::kFront + 1);  // the default rig's front camera, then the tele
  views.cameras.push_back(render::NamedCamera("tele"));
  const render::CameraConfig &front = views.cameras[Recorder::kFront], &tele = views.cameras[Recorder::kTele];
  meta.camera_width = front.width_px, meta.camera_height = front.height_px;
  meta.tele_width = tele.width_px, meta.tele_height = tele.height_px;
  meta.bev_channels = render::kBevChannelCount;
  meta.bev_height = views.bev.height_px, meta.bev_width = views.bev.width_px;
  meta.config_json = config.Json();
  // the noise stream: its own seed from the route's seed and the repetition
  Hasher h;
  h.Add(std::string_view("collect noise"));
  h.Add(static_cast<int64_t>(route0.seed));
  h.Add(static_cast<int64_t>(rep));
  learn::EpisodeWriter writer((fs::path(out) / (EpisodeName(route.id, rep) + ".h5")).string(), meta);
  std::unique_ptr<agents::Agent> student;
  Hasher mix;
  if (!config.driver.empty()) {
    student = agents::MakeAgent(config.driver);
    agents::CheckTrack(*student, agents::Track::kSensors, config.driver);
    agents::AgentConfig ac;
    ac.name = config.driver, ac.route_id = route.id, ac.seed = route.seed;
    student->Setup(ac);
    mix.Add(std::string_view("collect mix"));
    mix.Add(static_cast<int64_t>(route.seed));
    mix.Add(static_cast<int64_t>(config.beta_seed));
  }
  Recorder rec(model, views, Perturber(config.noise, h.value(), model.dt_s), &writer, std::move(student),
               config.beta, mix.value());
  sim::Simulation sim(model);
  sim.Run(rec, config.max_steps);
  writer.Close();
  return {writer.steps(), rec.noise_steps(), rec.student_steps(), sim::EndReasonName(sim.state().end)};
}

}  // namespace

Verb AddCollect(CLI::App& app) {
  struct Args {
    std::string suite, agent = "teacher", out, route, conditions;
    int64_t max_steps = 0;
    int jobs = 1, repetitions = 1, repetition = 0, beta_seed = 0;
    double noise = 0.0, beta = 0.0;
    std::string driver;
  };
  auto a = std::make_shared<Args>();
  Verb v;
  v.command = app.add_subcommand("collect", "record teacher demonstrations: HDF5 episodes and a manifest");
  v.command->add_option("--suite", a->suite, "suite file, e.g. scenarios/train.yaml")->required();
  v.command->add_option("--agent", a->agent, "the demonstrator (teacher)")->capture_default_str();
  v.command->add_option("--out", a->out, "dataset folder, e.g. data/train")->required();
  v.command->add_option("--max-steps", a->max_steps, "at most this many steps a route (0: to its end)");
  v.command->add_option("--jobs", a->jobs, "worker processes at once (one episode each)")->capture_default_str();
  v.command->add_option("--repetitions", a->repetitions, "episodes of every route, seed + repetition as eval's")
      ->capture_default_str();
  v.command->add_option("--noise", a->noise,
                        "probability a second of a 0.5-1.5 s perturbation of the executed controls (0: off); "
                        "the labels stay the teacher's")
      ->capture_default_str();
  v.command->add_option("--conditions", a->conditions,
                        "visual conditions, e.g. clear_noon,night,rain, cycled over the episodes "
                        "(default: each route's own)");
  v.command->add_option("--driver", a->driver,
                        "DAgger: this agent drives (e.g. student:models/bc.pt) while the teacher labels every step");
  v.command->add_option("--beta", a->beta, "DAgger: the teacher's share of the driving (drawn a second at a time)")
      ->capture_default_str();
  v.command->add_option("--beta-seed", a->beta_seed, "DAgger: seed of those draws (the round)")->capture_default_str();
  v.command->add_option("--route", a->route, "")->group("");            // a worker's route (collect runs it)
  v.command->add_option("--repetition", a->repetition, "")->group("");  // and its repetition
  v.run = [a] {
    if (a->agent != "teacher") throw InputError("collect: --agent must be teacher (the only agent that gives labels)");
    if (a->jobs < 1 || a->jobs > 256) throw InputError("collect: --jobs must be in [1, 256]");
    if (a->repetitions < 1 || a->repetitions > 100000) {
      throw InputError("collect: --repetitions must be in [1, 100000]");
    }
    if (!(a->noise >= 0.0 && a->noise <= 1.0)) {
      throw InputError("collect: --noise must be a probability a second, in [0, 1] (0: off)");
    }
    if (a->repetition < 0 || a->repetition >= a->repetitions) {
      throw InputError("collect: --repetition must be in [0, --repetitions)");
    }
    CollectConfig config;
    config.agent = a->agent;
    config.max_steps = a->max_steps;
    config.repetitions = a->repetitions;
    config.noise = a->noise;
    config.conditions = ParseConditions(a->conditions);
    if (!(a->beta >= 0.0 && a->beta <= 1.0)) throw InputError("collect: --beta must be in [0, 1]");
    config.driver = a->driver;
    config.beta = a->beta;
    config.beta_seed = a->beta_seed;
    if (!a->driver.empty() && a->route.empty()) {
      // refused here, before any worker starts: an unknown agent, a missing model, a privileged agent
      const std::unique_ptr<agents::Agent> probe = agents::MakeAgent(a->driver);
      agents::CheckTrack(*probe, agents::Track::kSensors, a->driver);
    }
    const io::Suite suite = io::LoadSuite(DataFile(a->suite));
    config.suite_file = suite.file;
    if (!a->route.empty()) {
      // worker: one episode, and a note of it for the manifest
      const sim::RouteSpec* route = suite.FindRoute(a->route);
      if (!route) throw InputError(suite.file + ": no route '" + a->route + "'");
      const size_t index = static_cast<size_t>(route - suite.routes.data());
      const EpisodeResult r = CollectEpisode(suite, index, a->repetition, a->out, config);
      const fs::path note = fs::path(a->out) / (EpisodeName(a->route, a->repetition) + ".done");
      std::ofstream(note.string() + ".tmp") << r.frames << " " << r.noise_frames << " " << r.student_frames << " "
                                            << r.end << "\n";
      fs::rename(note.string() + ".tmp", note);
      return 0;
    }
    if (fs::exists(fs::path(a->out) / "manifest.json")) {
      throw InputError(a->out + ": holds a dataset already; choose another --out");
    }
    fs::create_directories(a->out);
    // the episodes, route by route and repetitions within, as eval plans its runs
    struct Episode {
      size_t route;
      int rep;
    };
    std::vector<Episode> plan;
    for (size_t i = 0; i < suite.routes.size(); ++i) {
      for (int k = 0; k < a->repetitions; ++k) plan.push_back({i, k});
    }
    std::fprintf(stderr, "collect: %s: %zu routes x %d repetition%s = %zu episodes, %d worker%s\n",
                 suite.name.c_str(), suite.routes.size(), a->repetitions, a->repetitions == 1 ? "" : "s",
                 plan.size(), a->jobs, a->jobs == 1 ? "" : "s");
    const auto note_of = [&](const Episode& e) {
      return fs::path(a->out) / (EpisodeName(suite.routes[e.route].id, e.rep) + ".done");
    };
    // workers: one process an episode (libsumo holds one simulation per process)
    const std::string exe = fs::canonical("/proc/self/exe").string();
    setenv("OPENBLAS_NUM_THREADS", "1", 1);
    setenv("LP_NUM_THREADS", "0", 1);
    Timer clock;
    size_t next = 0, done = 0;
    int64_t frames_done = 0;
    std::vector<std::pair<pid_t, size_t>> running;
    while (next < plan.size() || !running.empty()) {
      while (next < plan.size() && static_cast<int>(running.size()) < a->jobs) {
        const Episode& e = plan[next];
        std::vector<std::string> args = {exe, "collect", "--suite", suite.file, "--out", a->out, "--agent", a->agent,
                                         "--max-steps", std::to_string(a->max_steps),
                                         "--repetitions", std::to_string(a->repetitions),
                                         "--noise", Number(a->noise),
                                         "--route", suite.routes[e.route].id,
                                         "--repetition", std::to_string(e.rep)};
        if (!a->conditions.empty()) args.insert(args.end(), {"--conditions", a->conditions});
        if (!a->driver.empty()) {
          args.insert(args.end(), {"--driver", a->driver, "--beta", Number(a->beta), "--beta-seed",
                                   std::to_string(a->beta_seed)});
        }
        const pid_t pid = SpawnProcess(args);
        if (pid < 0) throw InputError(exe + ": cannot start a collect worker");
        running.push_back({pid, next++});
      }
      int status = 0;
      const pid_t pid = wait(&status);
      auto it = std::find_if(running.begin(), running.end(), [&](const auto& r) { return r.first == pid; });
      if (it == running.end()) continue;
      const Episode e = plan[it->second];
      const std::string name = suite.routes[e.route].id + " rep" + std::to_string(e.rep);
      if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        throw InputError("collect: the worker for " + name + " failed (status " + std::to_string(status) + ")");
      }
      running.erase(it);
      ++done;
      int64_t n = 0, noisy = 0, student = 0;
      std::string end;
      {
        std::ifstream in(note_of(e));
        in >> n >> noisy >> student;
        std::getline(in >> std::ws, end);
      }
      frames_done += n;
      // progress: the wall time an episode so far (the workers' overlap included) times those left
      const double elapsed = clock.Seconds();
      const double eta = elapsed / static_cast<double>(done) * static_cast<double>(plan.size() - done);
      std::fprintf(stderr, "[%zu/%zu] %-32s %6lld frames, %s | %lld frames, %s elapsed, ETA %s\n", done,
                   plan.size(), name.c_str(), static_cast<long long>(n), end.c_str(),
                   static_cast<long long>(frames_done), Duration(elapsed).c_str(), Duration(eta).c_str());
    }
    // the manifest, from the workers' notes, in plan order
    std::ostringstream episodes;
    int64_t frames = 0, noise_frames = 0, student_frames = 0;
    for (size_t i = 0; i < plan.size(); ++i) {
      const Episode& e = plan[i];
      const sim::RouteSpec& route = suite.routes[e.route];
      const fs::path note = note_of(e);
      std::ifstream in(note);
      int64_t n = 0, noisy = 0, student = 0;
      std::string end;
      in >> n >> noisy >> student;
      std::getline(in >> std::ws, end);
      fs::remove(note);
      frames += n;
      noise_frames += noisy;
      student_frames += student;
      episodes << (i ? ",\n    " : "") << "{\"file\": " << Quote(EpisodeName(route.id, e.rep) + ".h5")
               << ", \"route\": " << Quote(route.id) << ", \"repetition\": " << e.rep
               << ", \"seed\": " << route.seed + static_cast<uint64_t>(e.rep)
               << ", \"condition\": " << Quote(ConditionOf(config, route, e.route, e.rep)) << ", \"frames\": " << n
               << ", \"noise_frames\": " << noisy << ", \"student_frames\": " << student
               << ", \"end\": " << Quote(end) << "}";
    }
    const std::string manifest = "{\n  \"format\": \"roadschool dataset 1\",\n  \"suite\": " + Quote(suite.name) +
                                 ",\n  \"suite_file\": " + Quote(suite.file) + ",\n  \"agent\": " + Quote(a->agent) +
                                 ",\n  \"config\": " + config.Json() +
                                 ",\n  \"episodes_count\": " + std::to_string(plan.size()) +
                                 ",\n  \"frames\": " + std::to_string(frames) +
                                 ",\n  \"noise_frames\": " + std::to_string(noise_frames) +
                                 ",\n  \"student_frames\": " + std::to_string(student_frames) +
                                 ",\n  \"episodes\": [\n    " +
                                 episodes.str() + "\n  ]\n}\n";
    const std::string tmp = (fs::path(a->out) / "manifest.json.tmp").string();
    std::ofstream(tmp) << manifest;
    fs::rename(tmp, fs::path(a->out) / "manifest.json");
    std::printf("collect: %s: %zu episodes, %lld frames", a->out.c_str(), plan.size(), static_cast<long long>(frames));
    if (a->noise > 0) std::printf(", %lld perturbed", static_cast<long long>(noise_frames));
    if (!a->driver.empty()) std::printf(", %lld driven by %s", static_cast<long long>(student_frames), a->driver.c_str());
    std::printf(" (%.1f s, %d worker%s)\n", clock.Seconds(), a->jobs, a->jobs == 1 ? "" : "s");
    return 0;
  };
  return v;
}

}  // namespace roadschool::cli
