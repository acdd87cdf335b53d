// roadschool collect: teacher demonstrations, one HDF5 file per episode plus a
// manifest (docs/datasets.md).

#include "roadschool/learn/collect.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>

#include "roadschool/core/process.h"
#include "roadschool/core/timer.h"
#include "roadschool/core/types.h"
#include "roadschool/planner/style.h"
#include "roadschool/render/camera.h"
#include "roadschool/render/conditions.h"

namespace roadschool::learn {
namespace {

namespace fs = std::filesystem;

// a JSON string: quotes and backslashes escaped, control characters as \u00XX
std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
      out += buf;
      continue;
    }
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace

std::string CollectConfig::Json() const {
  std::string list;
  for (const std::string& c : conditions) list += (list.empty() ? "" : ", ") + Quote(c);
  return "{\"suite_file\": " + Quote(suite_file) + ", \"agent\": " + Quote(agent) +
         ", \"max_steps\": " + std::to_string(max_steps) + ", \"repetitions\": " + std::to_string(repetitions) +
         ", \"noise\": " + NumberText(noise) + ", \"conditions\": [" + list + "]" +
         (driver.empty() ? "" : ", \"driver\": " + Quote(driver) + ", \"beta\": " + NumberText(beta) +
                                    ", \"beta_seed\": " + std::to_string(beta_seed)) + "}";
}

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

std::string ConditionOf(const CollectConfig& c, const sim::RouteSpec& route, size_t route_index, int repetition) {
  if (c.conditions.empty()) return route.condition;
  const size_t episode = route_index * static_cast<size_t>(c.repetitions) + static_cast<size_t>(repetition);
  return c.conditions[episode % c.conditions.size()];
}

std::string EpisodeName(const std::string& route, int repetition) {
  return route + "_rep" + std::to_string(repetition);
}

int8_t LightAhead(const sim::WorldModel& m, const sim::WorldState& s) {
  const double front = s.route_s_m + 0.5 * m.vehicle.length_m;
  for (const map::JunctionEntry& j : m.path.junctions()) {
    if (j.control != map::Control::kTrafficLight || j.s_m < front - 0.5) continue;
    if (j.s_m - front > 50.0) return kNoLight;
    switch (ShowsColour(sim::LinkState(s.lights, j.tl, j.link_index))) {
      case LightColour::kRed: return kRedLight;
      case LightColour::kAmber: return kAmberLight;
      case LightColour::kGreen: return kGreenLight;
      case LightColour::kDark: return kNoLight;
    }
  }
  return kNoLight;
}

// ---- noise injection ----

Perturber::Perturber(double rate, uint64_t seed, double dt_s)
    : rng_(seed), dt_s_(dt_s), start_p_(rate >= 1.0 ? 1.0 : 1.0 - std::pow(1.0 - rate, dt_s)) {}

vehicle::Controls Perturber::Apply(const vehicle::Controls& clean, double speed_mps) {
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

void Perturber::End() {
  t_s_ = duration_s_ = 0.0;
  gap_steps_ = std::lround(kGap_s / dt_s_);
}

// ---- the dataset recorder ----

render::RenderConfig DatasetRecorder::Views(const std::string& condition) {
  render::RenderConfig views;
  views.condition = condition;
  views.cameras.resize(kFront + 1);  // the default rig's front camera, then the tele
  views.cameras.push_back(render::NamedCamera("tele"));
  return views;
}

DatasetRecorder::DatasetRecorder(std::string path, EpisodeMeta meta, render::RenderConfig views, int8_t driver)
    : path_(std::move(path)), meta_(std::move(meta)), views_(std::move(views)), default_driver_(driver),
      cameras_(2) {}

DatasetRecorder::~DatasetRecorder() = default;

void DatasetRecorder::OnStart(const sim::WorldModel& model) {
  const sim::RouteSpec& route = model.route;
  meta_.route = route.id;
  meta_.map = route.map;
  meta_.condition = views_.condition.empty() ? route.condition : views_.condition;
  meta_.seed = route.seed;
  meta_.dt_s = model.dt_s;
  const render::CameraConfig &front = views_.cameras[kFront], &tele = views_.cameras[kTele];
  meta_.camera_width = front.width_px, meta_.camera_height = front.height_px;
  meta_.tele_width = tele.width_px, meta_.tele_height = tele.height_px;
  meta_.bev_channels = render::kBevChannelCount;
  meta_.bev_height = views_.bev.height_px, meta_.bev_width = views_.bev.width_px;
  writer_ = std::make_unique<EpisodeWriter>(path_, meta_);
  renderer_ = std::make_unique<render::Renderer>(model, views_);
  teacher_driver_ = std::make_unique<agents::AgentDriver>(&teacher_, model);
}

void DatasetRecorder::BeforeAct(const sim::WorldModel& model, const sim::WorldState& s) {
  // what the teacher sees, and its label: the controls from this state
  renderer_->RenderCamera(s, kFront, &cameras_[kFront]);
  renderer_->RenderCamera(s, kTele, &cameras_[kTele]);
  renderer_->RenderBev(s, &bev_);
  label_ = teacher_driver_->Act(model, s);
  measurements_ = teacher_driver_->last_measurements();
  Sample& x = sample_;
  x.camera = cameras_[kFront].rgb.data();
  x.tele = cameras_[kTele].rgb.data();
  x.bev = bev_.data.data();
  x.speed_mps = static_cast<float>(measurements_.speed_mps);
  x.command = static_cast<int8_t>(measurements_.command);
  x.target_point[0] = static_cast<float>(measurements_.target_point.x);
  x.target_point[1] = static_cast<float>(measurements_.target_point.y);
  agents::RadarValues(agents::ReadRadar(model, s), x.radar);  // the students' sensor, recorded
  x.light_ahead = LightAhead(model, s);
  x.controls[0] = static_cast<float>(label_.steer);
  x.controls[1] = static_cast<float>(label_.throttle);
  x.controls[2] = static_cast<float>(label_.brake);
  waypoints_.clear();
  for (const Vec2& w : teacher_.waypoints()) {
    waypoints_.push_back(static_cast<float>(w.x)), waypoints_.push_back(static_cast<float>(w.y));
  }
  waypoints_.resize(16, 0.0f);
  x.waypoints = waypoints_.data();
  x.reason = static_cast<int8_t>(teacher_.reason_code());
  noise_ = 0, driver_ = default_driver_;  // unless the driver says otherwise
}

void DatasetRecorder::OnStep(const agents::StepContext&) {
  sample_.noise = noise_;
  sample_.driver = driver_;
  noise_frames_ += noise_;
  student_frames_ += driver_;
  writer_->Append(sample_);
  ++frames_;
}

std::string EpisodeEventsJson(const sim::WorldModel& model, const sim::WorldState& state) {
  std::string out = "[";
  for (size_t i = 0; i < model.events.size(); ++i) {
    const sim::PlannedEvent& e = model.events[i];
    const sim::EventStatus none;
    const sim::EventStatus& st = i < state.events.size() ? state.events[i] : none;
    char at[32];
    std::snprintf(at, sizeof at, "%.2f", e.at_m);  // [m], to the centimetre
    out += std::string(i ? ", " : "") + "{\"type\": " + Quote(e.spec.type) + ", \"at_m\": " + at +
           ", \"choice\": " + (e.choice ? "true" : "false") + ", \"mode\": " + Quote(st.mode) +
           ", \"collided\": " + (st.collided ? "true" : "false") + ", \"outcome\": " + Quote(st.outcome) +
           "}";
  }
  return out + "]";
}

std::string EpisodeTeacherStyle(const sim::WorldModel& model) {
  if (model.route.teacher_style.empty()) return "";
  return planner::StyleName(planner::EpisodeStyle(model));
}

void DatasetRecorder::OnEnd(const agents::EpisodeEnd& end) {
  // what the episode's end tells of it (its teacher's style, its events' modes), then the file is complete
  writer_->SetEnd(EpisodeTeacherStyle(end.model), EpisodeEventsJson(end.model, end.state));
  writer_->Finish();
  if (before_publish_ && !before_publish_(*this, end)) return;  // the writer's temporary goes with it
  writer_->Publish();
}

// ---- collect's driver ----

CollectDriver::CollectDriver(const sim::WorldModel& model, DatasetRecorder* recorder, Perturber perturber,
                             std::unique_ptr<agents::Agent> student, double beta, uint64_t mix_seed)
    : recorder_(recorder), perturber_(perturber), student_(std::move(student)), beta_(beta), mix_(mix_seed) {
  // the student sees the recorder's images (its history stays whole)
  if (student_) student_driver_ = std::make_unique<agents::AgentDriver>(student_.get(), model, &recorder->cameras());
}

CollectDriver::~CollectDriver() = default;

vehicle::Controls CollectDriver::Act(const sim::WorldModel& model, const sim::WorldState& s) {
  const vehicle::Controls& label = recorder_->label();
  vehicle::Controls executed = perturber_.Apply(label, s.ego.speed_mps);
  int8_t driver = 0;
  if (student_driver_) {
    // the student sees every frame and drives when the second is its
    const vehicle::Controls sc = student_driver_->Act(model, s);
    if (step_ % segment_steps_ == 0) student_turn_ = mix_.Uniform() >= beta_;
    if (student_turn_) executed = sc, driver = 1;
    ++step_;
  }
  recorder_->SetExecuted(perturber_.active() && driver == 0, driver);
  return executed;
}

// ---- one episode ----

EpisodeResult CollectEpisode(const io::Suite& suite, size_t route_index, int rep, const std::string& file,
                             const CollectConfig& config, const agents::Observers& observers,
                             DatasetRecorder::BeforePublish before_publish) {
  const sim::RouteSpec& route0 = suite.routes.at(route_index);
  sim::RouteSpec route = route0;
  route.seed = route0.seed + static_cast<uint64_t>(rep);
  const sim::WorldModel model = sim::BuildWorldModel(route, suite.NetworkOf(route0));
  EpisodeMeta meta;
  meta.suite = suite.name;
  meta.agent = config.agent;
  meta.repetition = rep;
  meta.config_json = config.Json();
  DatasetRecorder recorder(file, meta, DatasetRecorder::Views(ConditionOf(config, route0, route_index, rep)));
  recorder.set_before_publish(std::move(before_publish));
  // the noise stream: its own seed from the route's seed and the repetition
  Hasher h;
  h.Add(std::string_view("collect noise"));
  h.Add(static_cast<int64_t>(route0.seed));
  h.Add(static_cast<int64_t>(rep));
  std::unique_ptr<agents::Agent> student;
  Hasher mix;
  if (!config.driver.empty()) {
    student = agents::MakeAgent(config.driver);
    // a sensors-track student; or the learned privileged teacher (its DAgger, the planner labelling)
    const bool bev_teacher = config.driver.rfind("bev-teacher:", 0) == 0;
    agents::CheckTrack(*student, bev_teacher ? agents::Track::kPrivileged : agents::Track::kSensors, config.driver);
    agents::AgentConfig ac;
    ac.name = config.driver, ac.route_id = route.id, ac.seed = route.seed;
    student->Setup(ac);
    mix.Add(std::string_view("collect mix"));
    mix.Add(static_cast<int64_t>(route.seed));
    mix.Add(static_cast<int64_t>(config.beta_seed));
  }
  CollectDriver driver(model, &recorder, Perturber(config.noise, h.value(), model.dt_s), std::move(student),
                       config.beta, mix.value());
  agents::Observers all = {&recorder};
  all.insert(all.end(), observers.begin(), observers.end());
  sim::Simulation sim(model);
  agents::RunObserved(sim, driver, all, recorder.teacher(), recorder.measurements(), config.max_steps);
  return {recorder.frames(), recorder.noise_frames(), recorder.student_frames(), sim::EndReasonName(sim.state().end)};
}

// ---- a collection: the folder, the workers, the manifest ----

namespace {

constexpr const char* kMarker = "collecting.json";  // a collect under way: its config (docs/datasets.md)

struct Episode {
  size_t route;
  int rep;
  std::string name;  // ROUTE_repK
  size_t index;      // in the whole collect's plan (its shard: index % N)
};

// the episodes, route by route and repetitions within, as eval plans its runs; of a shard i/N,
// those whose index % N == i (eval's split)
std::vector<Episode> PlanEpisodes(const io::Suite& suite, int repetitions, int shard_index = 0,
                                  int shard_count = 1) {
  std::vector<Episode> plan;
  for (size_t i = 0; i < suite.routes.size(); ++i) {
    for (int k = 0; k < repetitions; ++k) {
      const size_t index = i * static_cast<size_t>(repetitions) + static_cast<size_t>(k);
      if (index % static_cast<size_t>(shard_count) != static_cast<size_t>(shard_index)) continue;
      plan.push_back({i, k, EpisodeName(suite.routes[i].id, k), index});
    }
  }
  return plan;
}

std::string ShardName(int index, int count) { return std::to_string(index) + "/" + std::to_string(count); }

// who speaks in messages: "collect: ", "collect --shard 1/3: ", "collect --merge: "
std::string Who(const CollectOptions& o) {
  if (o.merge) return "collect --merge: ";
  return o.shard_count > 1 ? "collect --shard " + ShardName(o.shard_index, o.shard_count) + ": "
                           : "collect: ";
}

// the marker of a collect under way: its config, and for a collect split into shards, their count
std::string MarkerText(const CollectOptions& o) {
  return o.config.Json() + "\n" + (o.shard_count > 1 ? "shards " + std::to_string(o.shard_count) + "\n" : "");
}

// the shard count a marker names (1: not split)
int ShardsOf(const std::string& marker) {
  const size_t at = marker.find("\nshards ");
  return at == std::string::npos ? 1 : std::max(1, std::atoi(marker.c_str() + at + 8));
}

// a marker's config (its first line)
std::string FirstLine(const std::string& text) { return text.substr(0, text.find('\n')); }

// the lock a collect (or a shard of one) holds on its folder while it runs
fs::path LockOf(const std::string& out, int shard_index, int shard_count) {
  if (shard_count <= 1) return fs::path(out) / "collecting.lock";
  return fs::path(out) /
         ("collecting.shard-" + std::to_string(shard_index) + "-of-" + std::to_string(shard_count) + ".lock");
}

// a worker's note: the manifest's counts of its episode, written before the episode appears
fs::path NoteOf(const std::string& out, const std::string& name) { return fs::path(out) / (name + ".done"); }

void WriteNote(const fs::path& note, const EpisodeResult& r) {
  const std::string tmp = note.string() + ".tmp." + std::to_string(::getpid());  // the pool's temporary name
  std::ofstream(tmp) << r.frames << " " << r.noise_frames << " " << r.student_frames << " " << r.end << "\n";
  fs::rename(tmp, note);
}

EpisodeResult ReadNote(const fs::path& note) {
  EpisodeResult r;
  std::ifstream in(note);
  in >> r.frames >> r.noise_frames >> r.student_frames;
  std::getline(in >> std::ws, r.end);
  if (!in && r.end.empty()) throw InputError(note.string() + ": unreadable episode note; remove it to redo the episode");
  return r;
}

std::string ReadText(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// a file in a folder without a marker that is not a collect's starting (a marker's temporary, a
// shard's lock): "" when there is none
std::string ForeignFile(const fs::path& out) {
  for (const fs::directory_entry& e : fs::directory_iterator(out)) {
    const std::string f = e.path().filename().string();
    const bool starting =
        f.rfind(std::string(kMarker) + ".tmp.", 0) == 0 ||
        (f.rfind("collecting.", 0) == 0 && f.size() > 5 && f.substr(f.size() - 5) == ".lock");
    if (!starting) return f;
  }
  return "";
}

// the marker, made at once or not at all (a temporary linked into place): false when another
// collect (a shard starting at the same time) made it first
bool CreateMarker(const fs::path& marker, const std::string& text) {
  const std::string tmp = marker.string() + ".tmp." + std::to_string(::getpid());
  std::ofstream(tmp) << text;
  const bool made = ::link(tmp.c_str(), marker.c_str()) == 0;
  const int err = errno;
  fs::remove(tmp);
  if (!made && err != EEXIST)
    throw InputError(marker.string() + ": cannot create it (" + std::strerror(err) + ")");
  return made;
}

// a collect under way in the folder (its marker `theirs`): refused unless it is this one (with
// --resume) or, for a shard, a collect of the same options split into as many shards
void CheckMarker(const CollectOptions& o, const std::string& theirs) {
  const fs::path marker = fs::path(o.out) / kMarker;
  const int n = ShardsOf(theirs);
  if (n == 1 && o.shard_count == 1 && !o.resume) {
    throw InputError(Who(o) + o.out + ": holds a collect that did not finish (" + kMarker +
                     "); pass --resume to finish it, or choose another --out");
  }
  if (FirstLine(theirs) != o.config.Json()) {
    throw InputError(Who(o) + marker.string() + ": that collect had other options (" +
                     FirstLine(theirs).substr(0, 400) + "); " +
                     (n > 1 ? "every shard needs" : "--resume needs") + " the same ones");
  }
  if (n == o.shard_count) return;
  if (n == 1) {
    throw InputError(Who(o) + o.out + ": holds a collect that was not split into shards (" + kMarker +
                     "); finish it with collect --resume and no --shard, or choose another --out");
  }
  if (o.shard_count == 1) {
    throw InputError(Who(o) + o.out + ": holds a collect split into " + std::to_string(n) + " shards (" +
                     kMarker + "): run each with --shard i/" + std::to_string(n) + ", then collect --merge");
  }
  throw InputError(Who(o) + o.out + ": holds a collect split into " + std::to_string(n) + " shards (" +
                   kMarker + "), not " + std::to_string(o.shard_count) +
                   ": every shard of it needs --shard i/" + std::to_string(n));
}

// What is in the dataset folder: refuses anything but a new or empty folder, (resume) a stopped
// collect of the same options, or (a shard) a collect of the same options and shard count under
// way. True when the dataset is complete already.
bool PrepareFolder(const CollectOptions& o) {
  const fs::path out(o.out);
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec))
    throw InputError(Who(o) + o.out + ": is a file, not a folder");
  fs::create_directories(out);
  if (fs::exists(out / "manifest.json")) {
    if (!o.resume) throw InputError(Who(o) + o.out + ": holds a dataset already; choose another --out");
    if (ReadText(out / "manifest.json").find("\"config\": " + o.config.Json()) == std::string::npos) {
      throw InputError(Who(o) + (out / "manifest.json").string() +
                       ": that dataset had other options (its config); "
                       "--resume needs the same ones");
    }
    return true;
  }
  if (!fs::exists(out / kMarker)) {
    // a folder of someone else's files: nothing in it is touched
    const std::string foreign = ForeignFile(out);
    if (!foreign.empty()) {
      throw InputError(Who(o) + o.out + ": is not empty and not a collect's dataset (it holds '" + foreign +
                       "'); collect writes only into a new or empty folder: choose another --out");
    }
    if (CreateMarker(out / kMarker, MarkerText(o))) return false;
  }
  CheckMarker(o, ReadText(out / kMarker));
  return false;
}

// resume: which episodes of `plan` are finished (an episode file and its note); what a killed
// worker of them left (a temporary, a note without its episode) is removed, so the episode is
// redone (a shard's plan: the temporaries of other shards' episodes, whose workers may be
// running, are theirs)
std::vector<bool> FinishedEpisodes(const std::string& out, const std::vector<Episode>& plan) {
  std::vector<std::string> leftovers;
  for (const fs::directory_entry& e : fs::directory_iterator(out)) {
    const std::string f = e.path().filename().string();
    const size_t tmp = f.find(".h5.tmp.") != std::string::npos ? f.find(".h5.tmp.") : f.find(".done.tmp.");
    const bool planned =
        tmp != std::string::npos &&
        std::any_of(plan.begin(), plan.end(), [&](const Episode& ep) { return ep.name == f.substr(0, tmp); });
    if (planned || f == "manifest.json.tmp") leftovers.push_back(e.path().string());
  }
  for (const std::string& f : leftovers) fs::remove(f);
  std::vector<bool> finished;
  for (const Episode& e : plan) {
    const fs::path file = fs::path(out) / (e.name + ".h5"), note = NoteOf(out, e.name);
    const bool has_file = fs::exists(file), has_note = fs::exists(note);
    if (has_file && !has_note) {
      throw InputError(file.string() + ": an episode without its note (" + note.filename().string() +
                       "), not written by this collect; move it away to collect the episode again");
    }
    if (!has_file && has_note) fs::remove(note);
    finished.push_back(has_file && has_note);
  }
  return finished;
}

std::vector<std::string> WorkerArgs(const io::Suite& suite, const CollectOptions& o, const Episode& e) {
  const CollectConfig& c = o.config;
  std::vector<std::string> args = {o.exe, "collect", "--suite", suite.file, "--out", o.out, "--agent", c.agent,
                                   "--max-steps", std::to_string(c.max_steps),
                                   "--repetitions", std::to_string(c.repetitions),
                                   "--noise", NumberText(c.noise),
                                   "--route", suite.routes[e.route].id,
                                   "--repetition", std::to_string(e.rep),
                                   "--parent", std::to_string(::getpid())};
  std::string conditions;
  for (const std::string& name : c.conditions) conditions += (conditions.empty() ? "" : ",") + name;
  if (!conditions.empty()) args.insert(args.end(), {"--conditions", conditions});
  if (!c.driver.empty()) {
    args.insert(args.end(), {"--driver", c.driver, "--beta", NumberText(c.beta), "--beta-seed", std::to_string(c.beta_seed)});
  }
  if (!o.videos_dir.empty()) args.insert(args.end(), {"--video", (fs::path(o.videos_dir) / (e.name + ".mp4")).string()});
  return args;
}

// the workers: one process an episode (libsumo holds one simulation per process), `jobs` at
// once, in the one worker pool (each with a wall-clock limit; they die with this process); a
// failed worker is reported and the others go on. Returns the failed episodes.
std::vector<std::string> RunWorkers(const io::Suite& suite, const CollectOptions& o, const std::vector<Episode>& todo,
                                    size_t total) {
  WorkerPool pool({.max_jobs = o.jobs});
  for (size_t i = 0; i < todo.size(); ++i) {
    const Episode& e = todo[i];
    const sim::RouteSpec& route = suite.routes[e.route];
    // time enough for the slowest machines to render three views a step (a hung worker still ends)
    const double limit_s = 120.0 + 10.0 * sim::BuildWorldModel(route, suite.NetworkOf(route)).time_limit_s;
    pool.Add({.id = static_cast<int>(i),
              .argv = WorkerArgs(suite, o, e),
              .env = {"OPENBLAS_NUM_THREADS=1", "LP_NUM_THREADS=0"},
              .wall_limit_s = limit_s,
              .outputs = {(fs::path(o.out) / (e.name + ".h5")).string(), NoteOf(o.out, e.name).string()}});
  }
  Timer clock;
  size_t done = 0;
  const size_t finished_before = total - todo.size();
  int64_t frames_done = 0;
  std::vector<std::string> failed;
  while (!pool.Done()) {
    for (const TaskEnd& end : pool.Wait()) {
      const Episode& e = todo[static_cast<size_t>(end.id)];
      ++done;
      const std::string name = suite.routes[e.route].id + " rep" + std::to_string(e.rep);
      const fs::path note = NoteOf(o.out, e.name), file = fs::path(o.out) / (e.name + ".h5");
      if (!end.ok() || !fs::exists(note) || !fs::exists(file)) {
        const std::string how = end.ok() ? "no episode written" : end.Describe();
        std::fprintf(stderr, "[%zu/%zu] %-32s FAILED: %s\n", finished_before + done, total, name.c_str(), how.c_str());
        failed.push_back(name + ": " + how);
        continue;
      }
      const EpisodeResult r = ReadNote(note);
      frames_done += r.frames;
      // progress: the wall time an episode so far (the workers' overlap included) times those left
      const double elapsed = clock.Seconds();
      const double eta = elapsed / static_cast<double>(done) * static_cast<double>(todo.size() - done);
      std::fprintf(stderr, "[%zu/%zu] %-32s %6lld frames, %s | %lld frames, %s elapsed, ETA %s\n",
                   finished_before + done, total, name.c_str(), static_cast<long long>(r.frames), r.end.c_str(),
                   static_cast<long long>(frames_done), DurationText(elapsed).c_str(), DurationText(eta).c_str());
    }
  }
  return failed;
}

// the manifest, from the workers' notes, in plan order; the notes and the marker go
EpisodeResult WriteManifest(const io::Suite& suite, const CollectOptions& o, const std::vector<Episode>& plan) {
  std::ostringstream episodes;
  EpisodeResult sum;
  for (size_t i = 0; i < plan.size(); ++i) {
    const Episode& e = plan[i];
    const sim::RouteSpec& route = suite.routes[e.route];
    const EpisodeResult r = ReadNote(NoteOf(o.out, e.name));
    sum.frames += r.frames;
    sum.noise_frames += r.noise_frames;
    sum.student_frames += r.student_frames;
    episodes << (i ? ",\n    " : "") << "{\"file\": " << Quote(e.name + ".h5") << ", \"route\": " << Quote(route.id)
             << ", \"repetition\": " << e.rep << ", \"seed\": " << route.seed + static_cast<uint64_t>(e.rep)
             << ", \"condition\": " << Quote(ConditionOf(o.config, route, e.route, e.rep))
             << ", \"frames\": " << r.frames << ", \"noise_frames\": " << r.noise_frames
             << ", \"student_frames\": " << r.student_frames << ", \"end\": " << Quote(r.end) << "}";
  }
  const std::string manifest = "{\n  \"format\": \"roadschool dataset 1\",\n  \"suite\": " + Quote(suite.name) +
                               ",\n  \"suite_file\": " + Quote(suite.file) + ",\n  \"agent\": " + Quote(o.config.agent) +
                               ",\n  \"config\": " + o.config.Json() +
                               ",\n  \"episodes_count\": " + std::to_string(plan.size()) +
                               ",\n  \"frames\": " + std::to_string(sum.frames) +
                               ",\n  \"noise_frames\": " + std::to_string(sum.noise_frames) +
                               ",\n  \"student_frames\": " + std::to_string(sum.student_frames) +
                               ",\n  \"episodes\": [\n    " + episodes.str() + "\n  ]\n}\n";
  const std::string tmp = (fs::path(o.out) / "manifest.json.tmp").string();
  std::ofstream(tmp) << manifest;
  fs::rename(tmp, fs::path(o.out) / "manifest.json");
  for (const Episode& e : plan) fs::remove(NoteOf(o.out, e.name));
  fs::remove(fs::path(o.out) / kMarker);
  return sum;
}

}  // namespace

namespace {

// a shard's episodes that are finished already without --resume: refused, nothing touched
void CheckShardStart(const CollectOptions& o, const std::vector<Episode>& plan) {
  if (o.shard_count <= 1 || o.resume) return;
  for (const Episode& e : plan) {
    if (fs::exists(fs::path(o.out) / (e.name + ".h5"))) {
      throw InputError(Who(o) + o.out + ": holds this shard's " + e.name +
                       ".h5 already; pass --resume to finish the shard");
    }
  }
}

void PrintDone(const CollectOptions& o, size_t episodes, const EpisodeResult& sum, double seconds) {
  std::printf("%s%s: %zu episodes, %lld frames", Who(o).c_str(), o.out.c_str(), episodes,
              static_cast<long long>(sum.frames));
  if (o.config.noise > 0) std::printf(", %lld perturbed", static_cast<long long>(sum.noise_frames));
  if (!o.config.driver.empty()) {
    std::printf(", %lld driven by %s", static_cast<long long>(sum.student_frames), o.config.driver.c_str());
  }
  if (o.merge) {
    std::printf(" (%d shards joined)\n", o.shard_count);
    return;
  }
  std::printf(" (%.1f s, %d worker%s)\n", seconds, o.jobs, o.jobs == 1 ? "" : "s");
}

}  // namespace

int RunCollect(const io::Suite& suite, const CollectOptions& o) {
  if (o.merge) return MergeCollectShards(suite, o);
  if (o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count) {
    throw InputError("collect: --shard i/N needs 0 <= i < N");
  }
  if (PrepareFolder(o)) {
    std::printf("%s%s: complete already (manifest.json); nothing to resume\n", Who(o).c_str(), o.out.c_str());
    return 0;
  }
  // one process a collect (a shard of one): a second one would write the same episodes
  const FileLock lock(LockOf(o.out, o.shard_index, o.shard_count).string());
  if (!lock.held()) {
    throw InputError(Who(o) + o.out + ": " + (o.shard_count > 1 ? "this shard" : "this collect") +
                     " is being collected by another process (" + lock.why_not() + "); one job a shard");
  }
  const std::vector<Episode> plan = PlanEpisodes(suite, o.config.repetitions, o.shard_index, o.shard_count);
  CheckShardStart(o, plan);
  const std::vector<bool> finished = FinishedEpisodes(o.out, plan);
  std::vector<Episode> todo;
  for (size_t i = 0; i < plan.size(); ++i) {
    if (!finished[i]) todo.push_back(plan[i]);
  }
  const int reps = o.config.repetitions;
  std::fprintf(
      stderr, "%s%s: %zu routes x %d repetition%s = %zu episodes%s%s, %d worker%s\n", Who(o).c_str(),
      suite.name.c_str(), suite.routes.size(), reps, reps == 1 ? "" : "s",
      suite.routes.size() * static_cast<size_t>(reps),
      o.shard_count > 1 ? (", " + std::to_string(plan.size()) + " of them in this shard").c_str() : "",
      todo.size() < plan.size() ? (", " + std::to_string(plan.size() - todo.size()) + " done already").c_str()
                                : "",
      o.jobs, o.jobs == 1 ? "" : "s");
  if (!o.videos_dir.empty()) fs::create_directories(o.videos_dir);
  Timer clock;
  const std::vector<std::string> failed = RunWorkers(suite, o, todo, plan.size());
  if (!failed.empty()) {
    for (const std::string& f : failed) std::fprintf(stderr, "collect: failed: %s\n", f.c_str());
    std::fprintf(stderr,
                 "%s%s: %zu of %zu episodes failed; the finished ones are kept (no manifest yet): "
                 "run the same command with --resume to collect the rest\n",
                 Who(o).c_str(), o.out.c_str(), failed.size(), plan.size());
    return 1;
  }
  if (o.shard_count > 1) {
    // the manifest is the merge's, once every shard is done
    EpisodeResult sum;
    for (const Episode& e : plan) {
      const EpisodeResult r = ReadNote(NoteOf(o.out, e.name));
      sum.frames += r.frames, sum.noise_frames += r.noise_frames, sum.student_frames += r.student_frames;
    }
    PrintDone(o, plan.size(), sum, clock.Seconds());
    std::printf("%sonce all %d shards are done: the same command with --merge instead of --shard\n",
                Who(o).c_str(), o.shard_count);
    return 0;
  }
  const EpisodeResult sum = WriteManifest(suite, o, plan);
  PrintDone(o, plan.size(), sum, clock.Seconds());
  return 0;
}

int MergeCollectShards(const io::Suite& suite, const CollectOptions& o) {
  const fs::path out(o.out), marker = out / kMarker;
  if (!fs::exists(marker)) {
    if (fs::exists(out / "manifest.json") &&
        ReadText(out / "manifest.json").find("\"config\": " + o.config.Json()) != std::string::npos) {
      std::printf("%s%s: complete already (manifest.json); nothing to merge\n", Who(o).c_str(),
                  o.out.c_str());
      return 0;
    }
    throw InputError(Who(o) + o.out + ": no collect split into shards is under way here (no " + kMarker +
                     "); --merge joins the shards of collect --shard i/N, with their options");
  }
  const std::string theirs = ReadText(marker);
  const int n = ShardsOf(theirs);
  if (n == 1) {
    throw InputError(Who(o) + o.out + ": holds a collect that was not split into shards (" + kMarker +
                     "); finish it with collect --resume");
  }
  if (FirstLine(theirs) != o.config.Json()) {
    throw InputError(Who(o) + marker.string() + ": the shards had other options (" +
                     FirstLine(theirs).substr(0, 400) + "); --merge needs the same ones");
  }
  // no shard may be running (its lock is held); one lock at a time (N may pass the open files' limit)
  for (int s = 0; s < n; ++s) {
    const FileLock lock(LockOf(o.out, s, n).string());
    if (!lock.held()) {
      throw InputError(Who(o) + o.out + ": shard " + ShardName(s, n) + " is still being collected (" +
                       lock.why_not() + "); merge once every shard has ended");
    }
  }
  // every episode with its note, looked at without touching anything
  const std::vector<Episode> plan = PlanEpisodes(suite, o.config.repetitions);
  std::vector<bool> shard_missing(static_cast<size_t>(n), false);
  size_t missing = 0;
  std::string example;
  for (const Episode& e : plan) {
    const bool has_file = fs::exists(out / (e.name + ".h5")), has_note = fs::exists(NoteOf(o.out, e.name));
    if (has_file && !has_note) {
      throw InputError(Who(o) + (out / (e.name + ".h5")).string() + ": an episode without its note (" +
                       e.name + ".done), not written by these shards; move it away and run its shard again");
    }
    if (has_file) continue;
    shard_missing[e.index % static_cast<size_t>(n)] = true;
    if (missing++ == 0) example = e.name + ".h5";
  }
  if (missing > 0) {
    std::string shards;
    for (int s = 0; s < n; ++s) {
      if (shard_missing[static_cast<size_t>(s)]) shards += (shards.empty() ? "" : ", ") + ShardName(s, n);
    }
    throw InputError(Who(o) + o.out + ": shard" + (shards.find(',') == std::string::npos ? " " : "s ") +
                     shards + " not finished (" + std::to_string(missing) + " of " +
                     std::to_string(plan.size()) + " episodes missing, e.g. " + example +
                     "): run them with --resume, then merge; nothing written");
  }
  FinishedEpisodes(o.out, plan);  // what killed workers left goes
  CollectOptions joined = o;
  joined.shard_count = n;
  const EpisodeResult sum = WriteManifest(suite, joined, plan);
  PrintDone(joined, plan.size(), sum, 0.0);
  return 0;
}

int RunCollectWorker(const io::Suite& suite, const CollectOptions& o, const std::string& route_id, int repetition,
                     int parent, const agents::Observers& observers) {
  const sim::RouteSpec* route = suite.FindRoute(route_id);
  if (!route) throw InputError(suite.file + ": no route '" + route_id + "'");
  const size_t index = static_cast<size_t>(route - suite.routes.data());
  const fs::path note = NoteOf(o.out, EpisodeName(route_id, repetition));
  bool orphaned = false;
  // the note first, then the episode: an episode file in the folder always has its note; an
  // orphan (its collect was killed) publishes nothing
  const auto before_publish = [&](const DatasetRecorder& r, const agents::EpisodeEnd& end) {
    orphaned = parent > 0 && ::getppid() != parent;
    if (orphaned) return false;
    WriteNote(note, {r.frames(), r.noise_frames(), r.student_frames(), sim::EndReasonName(end.state.end)});
    return true;
  };
  const fs::path file = fs::path(o.out) / (EpisodeName(route_id, repetition) + ".h5");
  CollectEpisode(suite, index, repetition, file.string(), o.config, observers, before_publish);
  if (orphaned) {
    std::fprintf(stderr, "collect: %s: the collect that started this worker is gone; nothing written\n",
                 file.string().c_str());
    return 3;
  }
  return 0;
}

}  // namespace roadschool::learn
