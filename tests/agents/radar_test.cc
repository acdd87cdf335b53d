// The front radar against footprints placed by hand (no SUMO needed).

#include <gtest/gtest.h>

#include "roadschool/agents/agent.h"

namespace roadschool::agents {
namespace {

constexpr int kCentre = kRadarSectors / 2;

struct Scene {
  sim::WorldModel model;
  sim::WorldState state;
  Scene(double yaw_rad = 0.0, double speed_mps = 10.0) {
    model.vehicle.length_m = 4.0;
    state.ego.pose = {100.0, 50.0, yaw_rad};
    state.ego.speed_mps = speed_mps;
  }
  // an actor whose centre is `ahead` metres in front of the ego's bumper, `left` to its left
  void Add(ActorKind kind, double ahead, double left, double length, double width, double speed = 0.0,
           double heading = 0.0, double z = 0.0) {
    Actor a;
    a.handle = static_cast<ActorHandle>(state.actors.size());
    a.kind = kind;
    const Vec2 p = state.ego.pose.ToWorld({2.0 + ahead, left});
    a.pose = {p.x, p.y, state.ego.pose.yaw_rad + heading};
    a.length_m = length, a.width_m = width, a.speed_mps = speed, a.z_m = z;
    state.actors.push_back(a);
  }
};

TEST(Radar, EmptyRoadReturnsNothing) {
  const Scene s;
  for (const RadarReturn& r : ReadRadar(s.model, s.state)) {
    EXPECT_DOUBLE_EQ(r.range_m, kRadarRange_m);
    EXPECT_DOUBLE_EQ(r.closing_mps, 0.0);
  }
}

TEST(Radar, StandingCarAheadGivesItsRearAndTheClosingSpeed) {
  for (const double yaw : {0.0, 1.3, -2.5}) {  // the same in any heading
    Scene s(yaw, 10.0);
    s.Add(ActorKind::kVehicle, 22.4, 0.0, 4.8, 2.0);  // its rear 20 m ahead of the bumper
    const RadarScan scan = ReadRadar(s.model, s.state);
    EXPECT_NEAR(scan[kCentre].range_m, 20.0, 0.01) << yaw;
    EXPECT_NEAR(scan[kCentre].closing_mps, 10.0, 0.01) << yaw;
    for (int k = 0; k < kRadarSectors; ++k) {
      if (k != kCentre) {
        EXPECT_DOUBLE_EQ(scan[k].range_m, kRadarRange_m) << k;  // 2 m wide at 20 m: +-2.9 deg
      }
    }
  }
}

TEST(Radar, LeadCarFasterThanTheEgoDrawsAway) {
  Scene s(0.0, 10.0);
  s.Add(ActorKind::kVehicle, 30.0, 0.0, 4.8, 2.0, 14.0);
  EXPECT_NEAR(ReadRadar(s.model, s.state)[kCentre].closing_mps, -4.0, 0.01);
}

TEST(Radar, PedestrianToTheLeftIsInTheLeftmostSector) {
  Scene s;
  // 30 deg left, 10 m away: sector (30 + 36) / 8 = 8 (sectors count from the right)
  s.Add(ActorKind::kPedestrian, 10.0 * std::cos(kPi / 6), 10.0 * std::sin(kPi / 6), 0.5, 0.5);
  const RadarScan scan = ReadRadar(s.model, s.state);
  EXPECT_NEAR(scan[kRadarSectors - 1].range_m, 10.0, 0.4);
  EXPECT_LT(scan[kRadarSectors - 1].range_m, 10.0);  // its near edge, not its centre
  for (int k = 0; k < kRadarSectors - 1; ++k) EXPECT_DOUBLE_EQ(scan[k].range_m, kRadarRange_m) << k;
}

TEST(Radar, NearestHidesWhatIsBehindAndOnlyTheFieldAheadCounts) {
  Scene s(0.5, 8.0);
  s.Add(ActorKind::kVehicle, 42.4, 0.0, 4.8, 2.0, 8.0);     // behind the nearer one: hidden
  s.Add(ActorKind::kVehicle, 22.4, 0.0, 4.8, 2.0, 8.0);     // moving with the ego: closing 0
  s.Add(ActorKind::kVehicle, -10.0, 0.0, 4.8, 2.0);         // behind the ego
  s.Add(ActorKind::kVehicle, 5.0, 30.0, 4.8, 2.0);          // beside it, outside the field
  s.Add(ActorKind::kVehicle, 6.0, 0.0, 4.8, 2.0, 0.0, 0.0, 6.0);  // on a bridge above
  s.Add(ActorKind::kVehicle, 80.0, 0.0, 4.8, 2.0);          // out of range
  const RadarScan scan = ReadRadar(s.model, s.state);
  EXPECT_NEAR(scan[kCentre].range_m, 20.0, 0.01);
  EXPECT_NEAR(scan[kCentre].closing_mps, 0.0, 1e-9);
  for (int k = 0; k < kRadarSectors; ++k) {
    if (k != kCentre) {
      EXPECT_DOUBLE_EQ(scan[k].range_m, kRadarRange_m) << k;
    }
  }
}

TEST(Radar, BearingIsOfTheNearestPoint) {
  Scene s;
  s.Add(ActorKind::kPedestrian, 10.0 * std::cos(kPi / 6), 10.0 * std::sin(kPi / 6), 0.5, 0.5);
  EXPECT_NEAR(ReadRadar(s.model, s.state)[kRadarSectors - 1].bearing_rad, kPi / 6, 0.03);
}

// the emergency brake: what is in the corridor of the path and would be reached within 1.5 s
TEST(Radar, EmergencyBrakeForWhatThePathMeetsSoon) {
  const vehicle::VehicleParams car;  // 4.8 x 1.85 m
  const std::vector<Vec2> straight = {{5, 0}, {10, 0}, {15, 0}, {20, 0}};
  const auto one = [](double range, double bearing, double closing) {
    RadarScan scan;
    scan[kCentre] = {range, bearing, closing};
    return scan;
  };
  EXPECT_TRUE(RadarEmergency(one(12.0, 0.0, 10.0), straight, car));    // 1.2 s away, dead ahead
  EXPECT_FALSE(RadarEmergency(one(20.0, 0.0, 10.0), straight, car));   // 2 s away
  EXPECT_FALSE(RadarEmergency(one(12.0, 0.0, -1.0), straight, car));   // drawing away
  EXPECT_FALSE(RadarEmergency(one(12.0, 0.3, 10.0), straight, car));   // 3.6 m to the left: the next lane
  EXPECT_FALSE(RadarEmergency(RadarScan{}, straight, car));            // nothing
  // a path that bends left meets what lies to the left, and not what is straight on
  const std::vector<Vec2> left = {{4, 0.5}, {8, 2}, {11, 4.5}, {13, 8}};
  EXPECT_TRUE(RadarEmergency(one(9.0, 0.5, 8.0), left, car));
  EXPECT_FALSE(RadarEmergency(one(12.0, 0.0, 10.0), left, car));
  // a car that means to stop (no path) still brakes for what is straight ahead
  EXPECT_TRUE(RadarEmergency(one(3.0, 0.0, 3.0), {{0.1, 0}, {0.1, 0}}, car));
}

}  // namespace
}  // namespace roadschool::agents
