#pragma once
// What a video's head-up display shows, as a plain struct: drive fills in
// what the simulation knows; the evaluator adds the navigation command, the
// teacher's reason and infractions as they happen.

#include <string>
#include <vector>

#include "roadschool/sim/world.h"

namespace roadschool::render {

struct HudInfo {
  std::string title;               // e.g. the route id and the agent
  double time_s = 0.0;             // [s] simulated time
  double speed_mps = 0.0;          // [m/s] ego speed
  double speed_limit_mps = -1.0;   // [m/s] of the ego's lane; < 0 hides it
  double steer = 0.0;              // [-1, 1] applied controls
  double throttle = 0.0;           // [0, 1]
  double brake = 0.0;              // [0, 1]
  double progress = 0.0;           // [0, 1] route completion
  std::vector<std::string> lines;  // extra text lines, shown while given
  std::vector<std::string>
      events;  // what happened this step (collision, infraction): shown for a few seconds
};

/// What the simulation knows: time, speed and the limit of the route's lane,
/// the applied controls, route progress, and one event per contact begun this
/// step ("collision: vehicle 12 at 5.3 m/s"). `title` and `lines` stay empty.
HudInfo HudFromState(const sim::WorldModel& model, const sim::WorldState& state);

}  // namespace roadschool::render
