#include "roadschool/agents/agent.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <thread>

#include "roadschool/agents/builtin.h"
#include "roadschool/render/renderer.h"

namespace roadschool::agents {
namespace {

constexpr double kPassedPoint_m = 2.0;  // a plan point this close behind... is passed

Command JunctionCommand(char dir) {
  switch (dir) {
    case 'l':
    case 'L':
    case 't':
      return Command::kLeft;
    case 'r':
    case 'R':
      return Command::kRight;
    default:
      return Command::kStraight;
  }
}

struct Kind {
  std::string prefix, usage;
  AgentFactory make;
};
std::vector<Kind>& Kinds() {
  static std::vector<Kind> kinds;
  return kinds;
}

}  // namespace

void RegisterAgentKind(const std::string& prefix, AgentFactory factory, const std::string& usage) {
  for (Kind& k : Kinds()) {
    if (k.prefix == prefix) {
      k = {prefix, usage, std::move(factory)};
      return;
    }
  }
  Kinds().push_back({prefix, usage, std::move(factory)});
}

const char* TrackName(Track t) { return t == Track::kPrivileged ? "privileged" : "sensors"; }

const char* CommandName(Command c) {
  switch (c) {
    case Command::kLaneFollow: return "LANEFOLLOW";
    case Command::kLeft: return "LEFT";
    case Command::kRight: return "RIGHT";
    case Command::kStraight: return "STRAIGHT";
    case Command::kChangeLaneLeft: return "CHANGELANELEFT";
    case Command::kChangeLaneRight: return "CHANGELANERIGHT";
  }
  return "LANEFOLLOW";
}

std::vector<PlanPoint> MakeRoutePlan(const sim::WorldModel& model, double spacing_m) {
  const map::LanePath& path = model.path;
  const auto& lanes = model.net->lanes();
  std::vector<PlanPoint> key;  // junctions and lane changes
  for (const map::JunctionEntry& j : path.junctions()) {
    key.push_back({path.PointAt(j.s_m), j.s_m, JunctionCommand(model.net->connections()[j.connection].dir)});
    key.push_back({path.PointAt(j.exit_s_m), j.exit_s_m, Command::kLaneFollow});
  }
  for (const map::LaneChange& c : path.lane_changes()) {
    // SUMO numbers lanes from the right: a higher index is to the left
    const bool left = lanes[c.to_lane].index > lanes[c.from_lane].index;
    const double start = std::max(0.0, c.s_m - 15.0);
    key.push_back({path.PointAt(start), start, left ? Command::kChangeLaneLeft : Command::kChangeLaneRight});
    key.push_back({path.PointAt(c.s_m + 15.0), std::min(path.length_m(), c.s_m + 15.0), Command::kLaneFollow});
  }
  key.push_back({path.PointAt(path.length_m()), path.length_m(), Command::kLaneFollow});
  std::sort(key.begin(), key.end(), [](const PlanPoint& a, const PlanPoint& b) { return a.s_m < b.s_m; });

  // fill gaps longer than the spacing with lane-follow points
  std::vector<PlanPoint> plan;
  double last = 0.0;
  plan.push_back({path.PointAt(0.0), 0.0, Command::kLaneFollow});
  for (const PlanPoint& k : key) {
    const int fill = static_cast<int>(std::floor((k.s_m - last) / spacing_m));
    for (int i = 1; i <= fill; ++i) {
      const double s = last + (k.s_m - last) * i / (fill + 1);
      plan.push_back({path.PointAt(s), s, plan.back().command == Command::kLaneFollow
                                              ? Command::kLaneFollow
                                              : plan.back().command});
    }
    if (k.s_m - plan.back().s_m < 1.0 && plan.size() > 1) {
      plan.back() = k;  // a key point replaces a filler at the same place
    } else {
      plan.push_back(k);
    }
    last = k.s_m;
  }
  return plan;
}

// drives like idle until `at_s`, then fails in the chosen way
class FaultAgent : public IdleAgent {
 public:
  FaultAgent(std::string mode, double at_s) : mode_(std::move(mode)), at_s_(at_s) {}
  vehicle::Controls RunStep(const Observation& obs, double time_s) override {
    if (time_s >= at_s_) {
      if (mode_ == "throw") throw std::runtime_error("fault agent: thrown on purpose");
      if (mode_ == "abort") std::abort();
      for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));  // hang
    }
    return IdleAgent::RunStep(obs, time_s);
  }

 private:
  std::string mode_;
  double at_s_;
};

std::unique_ptr<Agent> MakeAgent(const std::string& name) {
  if (name == "idle") return std::make_unique<IdleAgent>();
  if (name == "teacher") return std::make_unique<TeacherAgent>();
  if (name == "teacher-plan") return std::make_unique<TeacherPlanAgent>();
  if (name.rfind("fault:", 0) == 0) {
    const std::string spec = name.substr(6);
    const size_t at = spec.find('@');
    const std::string mode = spec.substr(0, at);
    char* end = nullptr;
    const double seconds = at == std::string::npos ? -1.0 : std::strtod(spec.c_str() + at + 1, &end);
    if ((mode != "throw" && mode != "abort" && mode != "hang") || seconds < 0 || !end || *end) {
      throw InputError("agent '" + name + "': write fault:throw@SECONDS, fault:abort@SECONDS or fault:hang@SECONDS");
    }
    return std::make_unique<FaultAgent>(mode, seconds);
  }
  if (name.rfind("scripted:", 0) == 0) {
    return std::make_unique<ScriptedAgent>(ScriptedAgent::Parse(name.substr(9)));
  }
  std::string known = "teacher, teacher-plan, idle, scripted:STEER,THROTTLE,BRAKE@SECONDS;...";
  for (const Kind& k : Kinds()) {
    if (name.rfind(k.prefix + ":", 0) == 0) return k.make(name.substr(k.prefix.size() + 1));
    known += ", " + k.usage;
  }
  throw InputError("unknown agent '" + name + "' (known: " + known + ")");
}

void CheckTrack(const Agent& agent, Track run_track, const std::string& agent_name) {
  const bool wants_privileged = agent.sensors().privileged || agent.track() == Track::kPrivileged;
  if (run_track == Track::kSensors && wants_privileged) {
    throw InputError("agent '" + agent_name +
                     "' asks for privileged world state, which the sensors track refuses; "
                     "run it with --track privileged");
  }
}

struct AgentDriver::Views {
  render::Renderer renderer;
  std::vector<render::Image> cameras;
  Views(const sim::WorldModel& model, int count, bool tele)
      : renderer(model, Rig(count, tele)), cameras(static_cast<size_t>(count + (tele ? 1 : 0))) {}
  static render::RenderConfig Rig(int count, bool tele) {
    // the standard rig in order: front, left, right, rear, front_wide
    const std::vector<std::string> names = render::CameraNames();
    if (count > static_cast<int>(names.size())) {
      throw InputError("the agent asks for " + std::to_string(count) + " cameras; the rig has " +
                       std::to_string(names.size()));
    }
    render::RenderConfig c;
    c.cameras.clear();
    for (int i = 0; i < count; ++i) c.cameras.push_back(render::NamedCamera(names[static_cast<size_t>(i)]));
    if (tele) c.cameras.push_back(render::NamedCamera("tele"));
    return c;
  }
};

AgentDriver::AgentDriver(Agent* agent, const sim::WorldModel& model, const std::vector<render::Image>* given)
    : agent_(agent), plan_(MakeRoutePlan(model)), privileged_(agent->sensors().privileged),
      radar_(agent->sensors().radar) {
  obs_.plan = &plan_;
  obs_.vehicle = &model.vehicle;
  const int cameras = agent->sensors().cameras;
  const bool tele = agent->sensors().tele;
  if (given) {
    if (static_cast<int>(given->size()) < cameras + (tele ? 1 : 0)) {
      throw InputError("the agent asks for more cameras than given");
    }
    obs_.cameras = given;
  } else if (cameras > 0 || tele) {
    views_ = std::make_unique<Views>(model, cameras, tele);
    obs_.cameras = &views_->cameras;
  }
}

AgentDriver::~AgentDriver() = default;

std::vector<render::Image>* AgentDriver::rendered_cameras() { return views_ ? &views_->cameras : nullptr; }

vehicle::Controls AgentDriver::Act(const sim::WorldModel& model, const sim::WorldState& state) {
  const Observation& obs = Observe(model, state);
  try {
    return agent_->RunStep(obs, state.time_s);
  } catch (const std::exception& e) {
    throw AgentError(e.what());
  }
}

const Observation& AgentDriver::Observe(const sim::WorldModel& model, const sim::WorldState& state) {
  // the next plan point ahead of the ego, and the command that holds now
  while (next_ + 1 < plan_.size() && plan_[next_].s_m < state.route_s_m + kPassedPoint_m) ++next_;
  Command command = plan_[next_].command;
  for (const map::JunctionEntry& j : model.path.junctions()) {
    if (state.route_s_m >= j.s_m && state.route_s_m <= j.exit_s_m) {
      command = JunctionCommand(model.net->connections()[j.connection].dir);
    }
  }
  Measurements& m = obs_.measurements;
  m.speed_mps = state.ego.speed_mps;
  m.command = command;
  m.target_point = state.ego.pose.ToBody(plan_[next_].position);
  m.route_progress = std::clamp(state.progress_m / model.path.length_m(), 0.0, 1.0);
  m.speed_limit_mps = sim::RouteSpeedLimit(model, state.route_s_m);
  if (radar_) m.radar = ReadRadar(model, state);
  obs_.time_s = state.time_s;
  obs_.model = privileged_ ? &model : nullptr;
  obs_.world = privileged_ ? &state : nullptr;
  if (views_) {
    for (size_t i = 0; i < views_->cameras.size(); ++i) views_->renderer.RenderCamera(state, i, &views_->cameras[i]);
  }
  return obs_;
}

}  // namespace roadschool::agents
