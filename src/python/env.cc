#include "env.h"

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "roadschool/agents/builtin.h"
#include "roadschool/planner/control.h"
#include "roadschool/planner/teacher.h"
#include "roadschool/render/camera.h"
#include "roadschool/render/conditions.h"
#include "roadschool/render/renderer.h"

namespace roadschool::python {
namespace fs = std::filesystem;

namespace {

// the agent an Env's episode runs: it declares the sensors; the controls come from outside
class EnvAgent : public agents::Agent {
 public:
  EnvAgent(agents::Track track, agents::SensorSpec spec) : track_(track), spec_(spec) {}
  agents::Track track() const override { return track_; }
  agents::SensorSpec sensors() const override { return spec_; }
  vehicle::Controls RunStep(const agents::Observation&, double) override {
    throw std::logic_error("the Env's agent is driven from outside");
  }

 private:
  agents::Track track_;
  agents::SensorSpec spec_;
};

// the one Env whose episode holds this process's simulation (libsumo runs one a process)
const Env* g_active = nullptr;

}  // namespace

bool ActiveEnv() { return g_active != nullptr; }

struct Env::Views {
  render::Renderer renderer;
  explicit Views(const sim::WorldModel& model) : renderer(model, NoCameras()) {}
  static render::RenderConfig NoCameras() {
    render::RenderConfig c;
    c.cameras.clear();
    return c;
  }
};

Env::Env(const EnvOptions& options) : options_(options) {
  suite_ = io::LoadSuite(DataFile(options.suite_file));
  const sim::RouteSpec& route = suite_.Route(options.route);
  route_index_ = static_cast<int>(&route - suite_.routes.data());
  if (options.repetition < 0) throw InputError("repetition must be >= 0");
  if (options.track != "sensors" && options.track != "privileged") {
    throw InputError("track: unknown track '" + options.track + "' (sensors or privileged)");
  }
  const bool privileged = options.track == "privileged";
  if (!options.traffic.empty() && options.traffic != "empty" && options.traffic != "regular" &&
      options.traffic != "dense") {
    throw InputError("traffic: unknown density '" + options.traffic + "' (empty, regular or dense)");
  }
  if (!options.rules.empty()) eval::Rules(options.rules);  // an unknown rule set is refused here
  if (!options.condition.empty()) {
    render::FindCondition(options.condition);  // an unknown condition is refused here
    suite_.routes[static_cast<size_t>(route_index_)].condition = options.condition;
  }
  if (options.seed) suite_.routes[static_cast<size_t>(route_index_)].seed = *options.seed;

  // the sensors: rig cameras (the renderer draws the rig's first N), the tele, the BEV, the radar
  const std::vector<std::string> rig = render::CameraNames();
  std::vector<std::string> wanted;
  for (const std::string& name : options.sensors) {
    const auto at = std::find(rig.begin(), rig.end(), name);
    if (at != rig.end()) {
      spec_.cameras = std::max(spec_.cameras, static_cast<int>(at - rig.begin()) + 1);
      wanted.push_back(name);
    } else if (name == "tele") {
      spec_.tele = true;
      wanted.push_back(name);
    } else if (name == "bev") {
      if (!privileged) {
        throw InputError("sensors: 'bev' is privileged (the semantic map of the world); use track='privileged'");
      }
      wants_bev_ = true;
    } else if (name == "radar") {
      spec_.radar = true;
    } else {
      std::string known;
      for (const std::string& n : rig) known += n + ", ";
      throw InputError("sensors: unknown sensor '" + name + "' (known: " + known + "tele, bev, radar)");
    }
  }
  spec_.privileged = privileged;
  for (int i = 0; i < spec_.cameras; ++i) camera_names_.push_back(rig[static_cast<size_t>(i)]);
  if (spec_.tele) camera_names_.push_back("tele");
  for (const std::string& name : wanted) {
    const int index = static_cast<int>(std::find(camera_names_.begin(), camera_names_.end(), name) -
                                       camera_names_.begin());
    if (std::find(wanted_cameras_.begin(), wanted_cameras_.end(), index) == wanted_cameras_.end()) {
      wanted_cameras_.push_back(index);
    }
  }
  agent_ = std::make_unique<EnvAgent>(privileged ? agents::Track::kPrivileged : agents::Track::kSensors, spec_);
}

Env::~Env() {
  views_.reset();
  episode_.reset();
  if (g_active == this) g_active = nullptr;
}

uint64_t Env::seed() const {
  return suite_.routes[static_cast<size_t>(route_index_)].seed + static_cast<uint64_t>(options_.repetition);
}

void Env::Reset(std::optional<uint64_t> seed) {
  if (g_active && g_active != this) {
    throw InputError("one Env a process: libsumo runs one simulation a process; close() the other Env "
                     "first, or run Envs in separate processes");
  }
  Close();  // the old episode goes first: its SUMO closes before the new one starts
  if (seed) suite_.routes[static_cast<size_t>(route_index_)].seed = *seed;

  eval::RouteRun run;
  run.index = route_index_;
  run.route_index = route_index_;
  run.repetition = options_.repetition;
  run.agent = "python-env";
  run.track = spec_.privileged ? agents::Track::kPrivileged : agents::Track::kSensors;
  run.traffic = options_.traffic;
  run.rules = options_.rules;
  episode_ = std::make_unique<eval::RouteEpisode>(suite_, run);
  g_active = this;
  episode_->Start(agent_.get());
  if (wants_bev_) views_ = std::make_unique<Views>(episode_->model());
  ObserveNow(true);
}

void Env::Close() {
  teacher_driver_.reset();
  teacher_.reset();
  label_fresh_ = false;
  record_.reset();
  views_.reset();
  episode_.reset();
  obs_ = nullptr;
  if (g_active == this) g_active = nullptr;
}

void Env::ObserveNow(bool begin_step) {
  // a running episode: its next step up to the act phase; an ended one: its last state
  obs_ = begin_step ? &episode_->Observe() : &episode_->driver().Observe(episode_->model(), episode_->state());
  if (views_) views_->renderer.RenderBev(episode_->state(), &bev_);
  label_fresh_ = false;
  if (teacher_ && begin_step) PlanTeacher();
}

void Env::Step(const vehicle::Controls& controls) {
  if (!episode_) throw std::logic_error("call reset() before step()");
  if (episode_->done()) throw std::logic_error("the episode has ended: call reset() for a new one");
  episode_->Act(controls);
  ObserveNow(!episode_->done());
}

vehicle::Controls Env::FollowWaypoints(const std::vector<Vec2>& waypoints_m) const {
  const agents::Measurements& m = obs_->measurements;
  return planner::WaypointFollower{}.Follow(waypoints_m, planner::TeacherConfig{}.waypoint_dt_s, m.speed_mps,
                                            episode_->model().vehicle, m.speed_limit_mps);
}

std::vector<render::Image>* Env::cameras() { return episode_ ? episode_->driver().rendered_cameras() : nullptr; }

void Env::PlanTeacher() {
  label_.controls = teacher_driver_->Act(episode_->model(), episode_->state());
  label_.waypoints = teacher_->waypoints();
  label_.reason = teacher_->reason();
  label_fresh_ = true;
}

const TeacherLabel& Env::Teacher() {
  if (!episode_) throw std::logic_error("call reset() before teacher()");
  if (episode_->done()) throw std::logic_error("the episode has ended: the teacher labels running states");
  if (!teacher_) {
    teacher_ = std::make_unique<agents::TeacherAgent>();
    teacher_driver_ = std::make_unique<agents::AgentDriver>(teacher_.get(), episode_->model());
  }
  if (!label_fresh_) PlanTeacher();
  return label_;
}

eval::RouteRecord Env::Record() {
  if (!episode_) throw std::logic_error("call reset() before record()");
  if (!episode_->done()) throw std::logic_error("the episode has not ended: record() is its final record");
  if (!record_) record_ = episode_->Finish();
  return *record_;
}

}  // namespace roadschool::python
