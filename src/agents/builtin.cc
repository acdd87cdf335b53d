#include "roadschool/agents/builtin.h"

#include <cstdlib>
#include <sstream>

namespace roadschool::agents {

std::vector<ScriptedDriver::Segment> ScriptedDriver::Parse(const std::string& text) {
  std::vector<Segment> out;
  std::stringstream all(text);
  for (std::string part; std::getline(all, part, ';');) {
    if (part.empty()) continue;
    Segment seg;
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
    seg.controls = {steer, throttle, brake};
    seg.duration_s = seconds;
    out.push_back(seg);
  }
  if (out.empty()) throw InputError("agent scripted: needs at least one segment, e.g. scripted:0,0.5,0@10");
  return out;
}

vehicle::Controls ScriptedDriver::Act(const sim::WorldModel& model, const sim::WorldState& state) {
  // the controls for the step that starts now
  double t = state.time_s - model.dt_s;
  for (const Segment& seg : segments_) {
    if (t < seg.duration_s - 1e-9) return seg.controls;
    t -= seg.duration_s;
  }
  return {0.0, 0.0, 1.0};
}

std::unique_ptr<sim::Driver> MakeDriver(const std::string& agent) {
  if (agent == "idle") return std::make_unique<IdleDriver>();
  if (agent.rfind("scripted:", 0) == 0) {
    return std::make_unique<ScriptedDriver>(ScriptedDriver::Parse(agent.substr(9)));
  }
  throw InputError("unknown agent '" + agent + "' (known: idle, scripted:STEER,THROTTLE,BRAKE@SECONDS;...)");
}

}  // namespace roadschool::agents
