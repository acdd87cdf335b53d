#include "roadschool/render/hud.h"

#include <algorithm>
#include <cstdio>

namespace roadschool::render {

HudInfo HudFromState(const sim::WorldModel& model, const sim::WorldState& state) {
  HudInfo hud;
  hud.time_s = state.time_s;
  hud.speed_mps = state.ego.speed_mps;
  const double limit = sim::RouteSpeedLimit(model, state.route_s_m);
  if (limit > 0.0) hud.speed_limit_mps = limit;
  hud.steer = state.controls.steer;
  hud.throttle = state.controls.throttle;
  hud.brake = state.controls.brake;
  hud.progress = model.path.length_m() > 0 ? std::min(1.0, state.progress_m / model.path.length_m()) : 0.0;
  for (const auto& c : state.contacts) {
    char text[96];
    std::snprintf(text, sizeof text, "collision: %s %lld at %.1f m/s", ActorKindName(c.kind),
                  static_cast<long long>(c.actor), c.ego_speed_mps);
    hud.events.push_back(text);
  }
  return hud;
}

}  // namespace roadschool::render
