#include "ego_in_the_way.h"

#include <algorithm>
#include <cmath>

namespace roadschool::sim {
namespace {

constexpr double kNear_m = 60.0;        // cars farther than this from the ego are not looked at
constexpr double kLookMin_m = 3.0;      // [m] the way ahead looked along, at least
constexpr double kLookTime_s = 1.0;     // [s] ... and this long at the car's speed, plus its stopping distance
constexpr double kLookMax_m = 45.0;
constexpr double kBrake_mps2 = 4.0;     // below SUMO's passenger-car decel (4.5): a cap it can follow
constexpr double kStandoff_m = 1.5;     // [m] where the car stops short of the ego
constexpr double kStep_m = 0.5;         // [m] the footprint's steps along the way ahead
constexpr double kSideMargin_m = 0.25;  // [m] each side of the car's footprint
constexpr double kOnLane_m = 1.0;       // [m] the car follows its lane's shape when this near its centre
constexpr double kMaxCap_mps = 30.0;    // caps above this bind no car: not sent

}  // namespace

std::vector<std::pair<ActorHandle, double>> CapsForEgoInTheWay(const map::RoadNetwork& net,
                                                               const vehicle::EgoState& ego, double ego_z_m,
                                                               const vehicle::VehicleParams& car,
                                                               const std::vector<Actor>& actors) {
  std::vector<std::pair<ActorHandle, double>> caps;
  const std::array<Vec2, 4> ego_box = RectCorners(ego.pose, car.length_m, car.width_m);
  const Vec2 ego_velocity = ego.speed_mps * ego.pose.Heading() +
                            ego.lateral_mps * Vec2{-std::sin(ego.pose.yaw_rad), std::cos(ego.pose.yaw_rad)};
  const double ego_reach = 0.5 * std::hypot(car.length_m, car.width_m);
  for (const Actor& a : actors) {
    if (a.kind != ActorKind::kVehicle || a.role != ActorRole::kTraffic) continue;
    if (std::abs(a.z_m - ego_z_m) > kLevelSeparation_m) continue;
    const Vec2 to_ego = ego.pose.Position() - a.pose.Position();
    const double v = std::max(a.speed_mps, 0.0);
    const double look = std::min(kLookMax_m, kLookMin_m + v * kLookTime_s + v * v / (2.0 * kBrake_mps2));
    const double dist = Norm(to_ego);
    if (dist > kNear_m || dist > look + a.length_m + ego_reach) continue;
    if (Dot(to_ego, a.pose.Heading()) < -(0.5 * a.length_m + ego_reach)) continue;  // behind it
    // its lane's shape ahead, while it has one and is on it
    const map::Lane* lane = a.lane >= 0 ? &net.lanes()[a.lane] : nullptr;
    Vec2 front = a.pose.ToWorld({0.5 * a.length_m, 0.0});
    double lane_s = 0.0;
    if (lane) {
      double off;
      lane_s = lane->Project(front, &off);
      double heading;
      lane->PointAt(lane_s, &heading);
      if (off > kOnLane_m || std::abs(WrapAngle(heading - a.pose.yaw_rad)) > 0.25 * kPi) lane = nullptr;
    }
    double yaw = a.pose.yaw_rad;
    double hit = -1.0;
    for (double g = 0.0; g <= look; g += kStep_m) {
      if (g > 0.0) {
        if (lane && lane_s + g < lane->length_m) lane->PointAt(lane_s + g, &yaw);
        front = front + kStep_m * Vec2{std::cos(yaw), std::sin(yaw)};
      }
      const Pose2 at{front.x - 0.5 * a.length_m * std::cos(yaw), front.y - 0.5 * a.length_m * std::sin(yaw), yaw};
      if (RectsOverlap(RectCorners(at, a.length_m, a.width_m + 2.0 * kSideMargin_m), ego_box)) {
        hit = g;
        break;
      }
    }
    if (hit < 0.0) continue;
    // the ego moving on along the car's way leaves it room to stop in
    const double away = std::max(0.0, Dot(ego_velocity, Vec2{std::cos(yaw), std::sin(yaw)}));
    const double cap = std::sqrt(away * away + 2.0 * kBrake_mps2 * std::max(0.0, hit - kStandoff_m));
    if (cap < kMaxCap_mps) caps.emplace_back(a.handle, cap);
  }
  return caps;
}

}  // namespace roadschool::sim
