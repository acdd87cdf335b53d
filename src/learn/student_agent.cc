// The student and TorchScript agents: camera + measurements -> waypoints ->
// controls (through the teacher's controllers, planner/control.h).

#include <deque>

#include "frames.h"
#include "generative.h"
#include "roadschool/agents/agent.h"
#include "roadschool/learn/dataset.h"
#include "roadschool/learn/student.h"
#include "roadschool/planner/control.h"
#include "roadschool/render/renderer.h"

namespace roadschool::learn {
namespace {

// What every student agent does with its waypoints: the students' controller (planner/control.h),
// never faster than the lane's limit, and the way out of a wait with no end.
class StudentControl {
 public:
  void Reset() { stopped_s_ = creep_s_ = 0.0; }
  /// The controls for `waypoints` (and the light head's probabilities, `light`; empty: none) dt
  /// after the last step; *path: what is driven (the waypoints, or the creep's).
  vehicle::Controls Step(const std::vector<Vec2>& waypoints, const std::vector<double>& light,
                         const agents::Measurements& m, const vehicle::VehicleParams& car, double dt,
                         const std::vector<Vec2>** path) {
    // the way out of a wait with no end (a student's "inertia": stopped, it predicts staying
    // stopped), as TransFuser's agents: stopped for kStuck_s, it creeps for kCreep_s; but not
    // while its own light head sees the light ahead red or amber (reds outlast 30 s), up to
    // kStuckAtRed_s
    stopped_s_ = m.speed_mps < 0.1 ? stopped_s_ + dt : 0.0;
    const bool sees_red = light.size() == kLights && light[kRedLight] + light[kAmberLight] > 0.5;
    if (stopped_s_ > (sees_red ? kStuckAtRed_s : kStuck_s)) creep_s_ = kCreep_s, stopped_s_ = 0.0;
    *path = &waypoints;
    if (creep_s_ > 0.0) {
      creep_s_ -= dt;
      creep_ = waypoints;
      const double scale = std::max(1.0, kCreep_mps * 2.0 * kWaypointDt_s / std::max(0.1, Norm(creep_[1])));
      for (Vec2& p : creep_) p = scale * p;
      if (Norm(creep_.back()) < 1.0) creep_ = {{1.0, 0.0}, {kCreep_mps, 0.0}};  // no direction: straight on
      *path = &creep_;
    }
    // the waypoints alone drive: the stop head shapes the features in training and decides nothing
    // (braking on it too scored no better, docs/students.md). Never faster than the lane's limit (0:
    // none known), as the teacher (a student that takes a wide arterial for a motorway would be)
    return follower_.Follow(**path, kWaypointDt_s, m.speed_mps, car, m.speed_limit_mps);
  }

 private:
  planner::WaypointFollower follower_;
  std::vector<Vec2> creep_;  // the waypoints scaled to the creep's speed while creeping
  static constexpr double kStuck_s = 30.0, kStuckAtRed_s = 60.0, kCreep_s = 1.5, kCreep_mps = 2.0;
  double stopped_s_ = 0.0, creep_s_ = 0.0;  // [s] stopped so far; creeping still due
};

class StudentAgent : public agents::Agent {
 public:
  /// `aeb`: the radar's emergency braking (agents::RadarEmergency) overrides the waypoints' controls.
  /// A cvae student's chunks are ensembled in time (ACT), a diffusion student's plan is driven for
  /// `execute` steps before the next (receding horizon), as `settings` say.
  StudentAgent(std::unique_ptr<Policy> policy, bool aeb, const SamplerSettings& settings)
      : policy_(std::move(policy)),
        aeb_(aeb),
        settings_(settings),
        head_(policy_->config().head),
        chunks_(head_ == "cvae" && settings.ensemble ? settings.m : 0.0,
                head_ == "cvae" && settings.ensemble ? kChunkSteps : 1, kWaypointDt_s) {}
  agents::Track track() const override { return agents::Track::kSensors; }
  agents::SensorSpec sensors() const override {
    agents::SensorSpec s;
    s.cameras = 1;
    s.radar = true;  // the network may see it (--radar 1), student-aeb brakes on it
    s.tele = policy_->config().tele;
    return s;
  }
  void Setup(const agents::AgentConfig& config) override {
    SetThreads(1);
    policy_->Reseed(config.seed);
    history_.clear();
    control_.Reset();
    last_time_s_ = -1.0;
    odometry_.Reset();
    chunks_.Clear();
    since_plan_ = 0;
    last_speed_mps_ = last_steer_ = 0.0;
  }
  vehicle::Controls RunStep(const agents::Observation& obs, double) override {
    if (!obs.cameras || obs.cameras->empty() || !obs.vehicle) throw agents::AgentError("student: no camera image");
    const render::Image& cam = obs.cameras->front();
    const StudentConfig& c = policy_->config();
    // the camera as it is (a full-resolution student, a TorchScript model), or averaged 2 x 2
    const bool full = cam.width == c.width && cam.height == c.height;
    if (!full && (cam.width != 2 * c.width || cam.height != 2 * c.height)) {
      throw agents::AgentError("student: the camera is " + std::to_string(cam.width) + "x" +
                               std::to_string(cam.height) + ", the model wants another size");
    }
    // the frame history, newest last: history * gap + 1 frames (the first repeated at the start)
    const size_t keep = static_cast<size_t>(c.history * c.history_gap + 1);
    // the oldest frame's buffer takes the new frame (no allocation a step once the history is full)
    std::vector<uint8_t> frame;
    if (history_.size() == keep) frame = std::move(history_.front()), history_.pop_front();
    frame.resize(static_cast<size_t>(c.width) * c.height * 3);
    if (full) {
      std::copy(cam.rgb.begin(), cam.rgb.end(), frame.begin());
    } else {
      Downsample2x(cam.rgb.data(), cam.width, cam.height, frame.data());
    }
    if (history_.empty()) history_.assign(keep - 1, frame);
    history_.push_back(std::move(frame));
    StudentInput in;
    for (int j = 0; j <= c.history; ++j) in.frames.push_back(history_[static_cast<size_t>(j * c.history_gap)].data());
    const agents::Measurements& m = obs.measurements;
    in.speed_mps = static_cast<float>(m.speed_mps);
    in.command = static_cast<int>(m.command);
    in.target_point[0] = static_cast<float>(m.target_point.x);
    in.target_point[1] = static_cast<float>(m.target_point.y);
    if (c.tele) {
      const render::Image* tele = obs.cameras->size() > 1 ? &(*obs.cameras)[1] : nullptr;
      if (!tele || tele->width != kTeleWidth || tele->height != kTeleHeight) {
        throw agents::AgentError("student: the tele camera is missing or not " + std::to_string(kTeleWidth) + "x" +
                                 std::to_string(kTeleHeight));
      }
      in.tele = tele->rgb.data();
    }
    static_assert(kRadarValues == 2 * agents::kRadarSectors);
    agents::RadarValues(m.radar, in.radar);
    const double dt = last_time_s_ < 0.0 ? 0.0 : obs.time_s - last_time_s_;
    last_time_s_ = obs.time_s;
    // where the car is now in the frame of the episode's start, from its speed and steer since
    odometry_.Step(0.5 * (last_speed_mps_ + m.speed_mps), last_steer_, dt, *obs.vehicle);
    Plan(in, obs.time_s);
    const std::vector<Vec2>* path = nullptr;
    vehicle::Controls u = control_.Step(waypoints_, last_.light, m, *obs.vehicle, dt, &path);
    if (aeb_ && agents::RadarEmergency(m.radar, *path, *obs.vehicle)) u.throttle = 0.0, u.brake = 1.0;
    last_speed_mps_ = m.speed_mps, last_steer_ = u.steer;
    return u;
  }
  const std::vector<Vec2>& waypoints() const { return waypoints_; }

 private:
  // the waypoints to drive now: the policy's (every step), ACT's ensemble of its chunks (cvae), or
  // the last plan carried along until `execute` steps have passed (diffusion)
  void Plan(const StudentInput& in, double time_s) {
    const bool replan = head_ != "diffusion" || chunks_.size() == 0 || ++since_plan_ >= settings_.execute;
    if (replan) {
      last_ = policy_->Predict(in);
      since_plan_ = 0;
      if (head_ != "cvae" && head_ != "diffusion") {
        waypoints_ = last_.waypoints;
        return;
      }
      chunks_.Add(time_s, odometry_.pose(), last_.waypoints);
    }
    waypoints_ = chunks_.Current(time_s, odometry_.pose());
  }

  std::unique_ptr<Policy> policy_;
  bool aeb_;
  std::deque<std::vector<uint8_t>> history_;
  StudentControl control_;
  std::vector<Vec2> waypoints_;  // the network's
  double last_time_s_ = -1.0;
  static constexpr int kChunkSteps = 80;  // a chunk's 4 s at 20 Hz: the chunks that overlap now
  SamplerSettings settings_;
  std::string head_;
  Odometry odometry_;
  ChunkEnsemble chunks_;
  PolicyOutput last_;
  int since_plan_ = 0;
  double last_speed_mps_ = 0.0, last_steer_ = 0.0;
};

// The BEV teacher (privileged): it renders the BEV of the world state (as collect does for the
// datasets), packs it in its layout and drives its waypoints through the students' controller.
class BevTeacherAgent : public agents::Agent {
 public:
  BevTeacherAgent(std::unique_ptr<BevPolicy> policy, const std::string& path) : policy_(std::move(policy)) {
    if (!ParseBevLayout(policy_->config().bev_layout, &layout_)) {
      throw InputError(path + ": its BEV layout '" + policy_->config().bev_layout + "' is not one this roadschool reads");
    }
    const render::BevConfig bev;
    const BevLayout here{render::kBevChannelCount, bev.height_px, bev.width_px, layout_.pool};
    if (!(here == layout_)) {
      throw InputError(path + ": it reads the BEV as " + layout_.Text() + ", the renderer draws " + here.Text() +
                       " (a teacher of other data: train it on this roadschool's datasets)");
    }
    cells_.resize(layout_.cells());
  }
  agents::Track track() const override { return agents::Track::kPrivileged; }
  agents::SensorSpec sensors() const override {
    agents::SensorSpec s;
    s.privileged = true;
    s.bev = true;
    return s;
  }
  void Setup(const agents::AgentConfig&) override {
    SetThreads(1);
    renderer_.reset(), model_ = nullptr;
    control_.Reset();
    last_time_s_ = -1.0;
  }
  vehicle::Controls RunStep(const agents::Observation& obs, double) override {
    if (!obs.model || !obs.world || !obs.vehicle) {
      throw agents::AgentError("bev-teacher: no world state (it drives on the privileged track)");
    }
    if (!renderer_ || model_ != obs.model) {  // a new episode's map and route
      render::RenderConfig c;
      c.cameras.clear();
      renderer_ = std::make_unique<render::Renderer>(*obs.model, c);
      model_ = obs.model;
    }
    renderer_->RenderBev(*obs.world, &bev_);
    PackBev(bev_.data.data(), layout_, cells_.data());
    const agents::Measurements& m = obs.measurements;
    BevTeacherInput in;
    in.cells = cells_.data();
    in.speed_mps = static_cast<float>(m.speed_mps);
    in.command = static_cast<int>(m.command);
    in.target_point[0] = static_cast<float>(m.target_point.x);
    in.target_point[1] = static_cast<float>(m.target_point.y);
    waypoints_ = policy_->Predict(in).waypoints;
    const double dt = last_time_s_ < 0.0 ? 0.0 : obs.time_s - last_time_s_;
    last_time_s_ = obs.time_s;
    const std::vector<Vec2>* path = nullptr;
    return control_.Step(waypoints_, {}, m, *obs.vehicle, dt, &path);
  }

 private:
  std::unique_ptr<BevPolicy> policy_;
  BevLayout layout_;
  std::unique_ptr<render::Renderer> renderer_;
  const sim::WorldModel* model_ = nullptr;  // the renderer's
  render::BevImage bev_;
  std::vector<uint16_t> cells_;
  StudentControl control_;
  std::vector<Vec2> waypoints_;
  double last_time_s_ = -1.0;
};

class Ensemble : public Policy {
 public:
  explicit Ensemble(std::vector<std::unique_ptr<Policy>> members) : members_(std::move(members)) {}
  const StudentConfig& config() const override { return members_.front()->config(); }
  void Reseed(uint64_t seed) override {
    for (size_t i = 0; i < members_.size(); ++i) members_[i]->Reseed(seed + i);
  }
  PolicyOutput Predict(const StudentInput& input) override {
    PolicyOutput mean;
    mean.waypoints.assign(kWaypoints, Vec2{0.0, 0.0});
    mean.light.assign(kLights, 0.0);
    const double w = 1.0 / static_cast<double>(members_.size());
    for (const auto& m : members_) {
      const PolicyOutput out = m->Predict(input);
      for (size_t k = 0; k < mean.waypoints.size(); ++k)
        mean.waypoints[k] = mean.waypoints[k] + w * out.waypoints.at(k);
      if (out.light.size() != kLights) mean.light.clear();
      for (size_t k = 0; k < mean.light.size(); ++k) mean.light[k] += w * out.light[k];
    }
    return mean;
  }

 private:
  std::vector<std::unique_ptr<Policy>> members_;
};

}  // namespace

std::unique_ptr<Policy> MakeEnsemble(std::vector<std::unique_ptr<Policy>> members,
                                     const std::vector<std::string>& names) {
  if (members.empty()) throw InputError("an ensemble needs at least one model");
  const StudentConfig& a = members.front()->config();
  for (size_t i = 1; i < members.size(); ++i) {
    const StudentConfig& b = members[i]->config();
    if (b.width != a.width || b.height != a.height || b.history != a.history || b.history_gap != a.history_gap ||
        b.tele != a.tele || b.head != a.head) {
      throw InputError(names.at(i) + ": its input (camera size, history, tele) or head is not that of " +
                       names.front() + ": an ensemble's members must see the same input and be of one kind");
    }
  }
  if (members.size() == 1) return std::move(members.front());
  return std::make_unique<Ensemble>(std::move(members));
}

std::unique_ptr<Policy> LoadStudents(const std::string& paths, const SamplerSettings& settings) {
  std::vector<std::unique_ptr<Policy>> members;
  std::vector<std::string> names;
  for (const std::string& path : SplitCommas(paths)) {
    if (path.empty()) throw InputError("student: '" + paths + "' has an empty model path (MODEL.pt[,MODEL2.pt...])");
    names.push_back(path);
    members.push_back(LoadStudent(path, settings));
  }
  return MakeEnsemble(std::move(members), names);
}

std::unique_ptr<agents::Agent> MakeStudentAgent(std::unique_ptr<Policy> policy, bool aeb,
                                                const SamplerSettings& settings) {
  return std::make_unique<StudentAgent>(std::move(policy), aeb, settings);
}

namespace {

std::unique_ptr<agents::Agent> FromSpec(const std::string& spec, bool aeb) {
  std::string paths;
  const SamplerSettings settings = ParseStudentSpec(spec, &paths);
  return MakeStudentAgent(LoadStudents(paths, settings), aeb, settings);
}

}  // namespace

void RegisterStudentAgents() {
  agents::RegisterAgentKind(
      "student", [](const std::string& spec) { return FromSpec(spec, false); },
      "student:MODEL.pt[,MODEL2.pt...][;key=value...]");
  agents::RegisterAgentKind(
      "student-aeb", [](const std::string& spec) { return FromSpec(spec, true); },
      "student-aeb:MODEL.pt[,MODEL2.pt...][;key=value...]");
  agents::RegisterAgentKind(
      "bev-teacher",
      [](const std::string& path) -> std::unique_ptr<agents::Agent> {
        return std::make_unique<BevTeacherAgent>(LoadBevTeacher(path), path);
      },
      "bev-teacher:MODEL.pt (privileged)");
  agents::RegisterAgentKind(
      "torchscript", [](const std::string& path) { return MakeStudentAgent(LoadTorchScript(path), false); },
      "torchscript:MODEL.pt");
}

}  // namespace roadschool::learn
