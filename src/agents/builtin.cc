#include "roadschool/agents/builtin.h"

#include "roadschool/planner/style.h"

#include <sstream>
#include <stdexcept>

#include "roadschool/planner/control.h"
#include "roadschool/planner/teacher.h"

namespace roadschool::agents {

std::vector<ScriptedAgent::Segment> ScriptedAgent::Parse(const std::string& text) {
  std::vector<Segment> out;
  std::stringstream all(text);
  for (std::string part; std::getline(all, part, ';');) {
    if (part.empty()) continue;
    double steer, throttle, brake, seconds;
    char c1, c2, at;
    std::stringstream ss(part);
    if (!(ss >> steer >> c1 >> throttle >> c2 >> brake >> at >> seconds) || c1 != ',' || c2 != ',' ||
        at != '@' || !(ss >> std::ws).eof()) {
      throw InputError("agent scripted: bad segment '" + part +
                       "'; write STEER,THROTTLE,BRAKE@SECONDS, e.g. scripted:0,0.5,0@10;0,0,1@5");
    }
    if (steer < -1 || steer > 1 || throttle < 0 || throttle > 1 || brake < 0 || brake > 1 || seconds <= 0) {
      throw InputError("agent scripted: segment '" + part +
                       "' is out of range (steer in [-1,1], throttle and brake in [0,1], seconds > 0)");
    }
    out.push_back({{steer, throttle, brake}, seconds});
  }
  if (out.empty()) throw InputError("agent scripted: needs at least one segment, e.g. scripted:0,0.5,0@10");
  return out;
}

vehicle::Controls ScriptedAgent::RunStep(const Observation& obs, double time_s) {
  (void)obs;
  double t = time_s - sim::kDefaultDt_s;
  for (const Segment& seg : segments_) {
    if (t < seg.duration_s - 1e-9) return seg.controls;
    t -= seg.duration_s;
  }
  return {0.0, 0.0, 1.0};
}

struct TeacherAgent::Impl {
  std::unique_ptr<planner::Teacher> teacher;
  const sim::WorldModel* model = nullptr;
  planner::TeacherOutput last;
};

TeacherAgent::TeacherAgent() : impl_(std::make_unique<Impl>()) {}
TeacherAgent::~TeacherAgent() = default;

vehicle::Controls TeacherAgent::RunStep(const Observation& obs, double time_s) {
  (void)time_s;
  if (!obs.model || !obs.world) throw std::runtime_error("the teacher needs the privileged world state");
  if (impl_->model != obs.model) {
    // the route's style for this episode (none: the defaults), drawn from the episode's seed
    const planner::TeacherStyle style = planner::EpisodeStyle(*obs.model);
    impl_->teacher = std::make_unique<planner::Teacher>(*obs.model, planner::Styled({}, style));
    impl_->model = obs.model;
  }
  impl_->last = impl_->teacher->Plan(*obs.world);
  return impl_->last.controls;
}

vehicle::Controls TeacherPlanAgent::RunStep(const Observation& obs, double time_s) {
  const vehicle::Controls own = TeacherAgent::RunStep(obs, time_s);
  if (!obs.vehicle) return own;
  return planner::WaypointFollower{}.Follow(waypoints(), planner::TeacherConfig{}.waypoint_dt_s,
                                            obs.measurements.speed_mps, *obs.vehicle,
                                            obs.measurements.speed_limit_mps);
}

const char* TeacherAgent::reason() const { return planner::ReasonName(impl_->last.reason); }
int TeacherAgent::reason_code() const { return static_cast<int>(impl_->last.reason); }
const std::vector<Vec2>& TeacherAgent::waypoints() const { return impl_->last.waypoints; }

}  // namespace roadschool::agents
