#pragma once
// Background cars brake for the ego standing or moving in their way (docs/sumo.md, "Traffic
// brakes for the ego"): SUMO's car-following sees the ego only as a vehicle on the lane it is
// mapped to, and misses it where its footprint lies across other lanes (standing inside a large
// junction, swinging wide in a turn, pushed off its lane). CARLA's Traffic Manager has the same
// stage (its collision stage: a boundary along each vehicle's way ahead, the hero's box included).

#include <utility>
#include <vector>

#include "roadschool/core/actor.h"
#include "roadschool/map/network.h"
#include "roadschool/vehicle/physics.h"

namespace roadschool::sim {

/// [m/s] a speed cap for each background car (role kTraffic) whose way ahead — along its lane,
/// then straight on — meets the ego's footprint soon: the speed from which it stops
/// kStandoff_m short of the ego at a brake SUMO's cars have (the ego's speed away from it
/// added).
std::vector<std::pair<ActorHandle, double>> CapsForEgoInTheWay(const map::RoadNetwork& net,
                                                               const vehicle::EgoState& ego, double ego_z_m,
                                                               const vehicle::VehicleParams& car,
                                                               const std::vector<Actor>& actors);

}  // namespace roadschool::sim
