#include "roadschool/vehicle/physics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace roadschool::vehicle {
namespace {

constexpr double kDt = 0.05;

void Drive(PhysicsWorld* w, Controls c, double seconds) {
  for (int i = 0; i < static_cast<int>(std::round(seconds / kDt)); ++i) w->Step(c, kDt);
}

TEST(Physics, FullThrottleAcceleratesLikeASedan) {
  PhysicsWorld w(VehicleParams{}, {0, 0, 0}, 0.0);
  Drive(&w, {0, 1, 0}, 1.0);
  // ~3.3 m/s^2 at low speed, less with drag and rolling resistance
  EXPECT_GT(w.ego().speed_mps, 2.5);
  EXPECT_LT(w.ego().speed_mps, 3.6);
  // 0-100 km/h in 7-11 s, as mid-size sedans (power-limited at speed)
  double t = 1.0;
  while (w.ego().speed_mps < 100.0 / 3.6 && t < 20.0) {
    w.Step({0, 1, 0}, kDt);
    t += kDt;
  }
  EXPECT_GT(t, 7.0);
  EXPECT_LT(t, 11.0);
  EXPECT_NEAR(w.ego().pose.y, 0.0, 1e-3);  // straight ahead
  EXPECT_NEAR(w.ego().pose.yaw_rad, 0.0, 1e-4);
}

TEST(Physics, FullBrakeStopsInTheTextbookDistance) {
  const double v0 = 20.0;
  PhysicsWorld w(VehicleParams{}, {0, 0, 0}, v0);
  Drive(&w, {0, 0, 1}, 5.0);
  EXPECT_NEAR(w.ego().speed_mps, 0.0, 1e-6);
  // v^2 / (2 a) = 25 m at 8 m/s^2, a little less with drag
  EXPECT_NEAR(w.ego().pose.x, v0 * v0 / (2 * 8.0), 2.0);
  // and it stays stopped, never rolls backwards
  const double x = w.ego().pose.x;
  Drive(&w, {0, 0, 1}, 2.0);
  EXPECT_NEAR(w.ego().pose.x, x, 1e-6);
}

TEST(Physics, CoastingSlowsDown) {
  PhysicsWorld w(VehicleParams{}, {0, 0, 0}, 15.0);
  Drive(&w, {0, 0, 0}, 5.0);
  EXPECT_LT(w.ego().speed_mps, 15.0);
  EXPECT_GT(w.ego().speed_mps, 12.0);
}

TEST(Physics, LowSpeedTurnFollowsTheBicycleGeometry) {
  VehicleParams p;
  PhysicsWorld w(p, {0, 0, 0}, 0.0);
  // creep at ~3 m/s with the wheel at full left lock, then hold the speed
  Drive(&w, {1, 0.3, 0}, 2.0);
  double min_x = 1e9, max_x = -1e9, min_y = 1e9, max_y = -1e9;
  for (int i = 0; i < 400; ++i) {
    const double v = w.ego().speed_mps;
    w.Step({1, v < 3.0 ? 0.3 : 0.0, 0}, kDt);
    const Vec2 rear = w.ego().pose.ToWorld({-0.5 * p.wheelbase_m, 0});
    min_x = std::min(min_x, rear.x), max_x = std::max(max_x, rear.x);
    min_y = std::min(min_y, rear.y), max_y = std::max(max_y, rear.y);
  }
  // the rear axle circles with radius wheelbase / tan(steer)
  const double radius = p.wheelbase_m / std::tan(p.max_steer_rad);
  EXPECT_NEAR(0.5 * (max_x - min_x), radius, 0.15 * radius);
  EXPECT_NEAR(0.5 * (max_y - min_y), radius, 0.15 * radius);
  EXPECT_GT(w.ego().yaw_rate_radps, 0.0);  // positive steer turns left
}

TEST(Physics, ABrakedCarAtAStandstillDoesNotCreepOrSpin) {
  PhysicsWorld w(VehicleParams{}, {0, 0, 0}, 0.0);
  Drive(&w, {0.5, 0.4, 0}, 3.0);  // a curve
  Drive(&w, {0.0, 0.0, 1}, 4.0);  // then stop, wheel straightening
  const Pose2 stopped = w.ego().pose;
  Drive(&w, {0.0, 0.0, 1}, 5.0);
  EXPECT_NEAR(w.ego().pose.x, stopped.x, 1e-6);
  EXPECT_NEAR(w.ego().pose.y, stopped.y, 1e-6);
  EXPECT_NEAR(w.ego().pose.yaw_rad, stopped.yaw_rad, 1e-6);
  EXPECT_EQ(w.ego().yaw_rate_radps, 0.0);
}

TEST(Physics, SteeringIsRateLimited) {
  VehicleParams p;
  PhysicsWorld w(p, {0, 0, 0}, 10.0);
  w.Step({1, 0, 0}, kDt);
  EXPECT_NEAR(w.ego().steer_rad, p.max_steer_rate_radps * kDt, 1e-9);
  Drive(&w, {1, 0, 0}, 2.0);
  EXPECT_NEAR(w.ego().steer_rad, p.max_steer_rad, 1e-9);
}

TEST(Physics, HighSpeedLockSlidesInsteadOfTurningOnTheSpot) {
  VehicleParams p;
  PhysicsWorld w(p, {0, 0, 0}, 25.0);
  Drive(&w, {1, 0, 0}, 2.0);
  // lateral acceleration is bounded by tyre friction (mu g ~ 8.8 m/s^2)
  const double v = std::hypot(w.ego().speed_mps, w.ego().lateral_mps);
  EXPECT_LT(std::abs(w.ego().yaw_rate_radps * v), 1.3 * p.tyre_friction * 9.81);
}

Actor Box(ActorHandle h, double x, double y, ActorKind kind = ActorKind::kVehicle) {
  Actor a;
  a.handle = h;
  a.kind = kind;
  a.pose = {x, y, 0};
  a.length_m = kind == ActorKind::kPedestrian ? 0.3 : 4.5;
  a.width_m = kind == ActorKind::kPedestrian ? 0.5 : 1.8;
  return a;
}

TEST(Physics, ContactsAreReportedOncePerActorPerEpisode) {
  PhysicsWorld w(VehicleParams{}, {0, 0, 0}, 5.0);
  std::vector<Actor> actors = {Box(7, 12.0, 0.0), Box(9, 30.0, 0.0, ActorKind::kPedestrian),
                               Box(11, 10.0, 40.0)};
  int events_7 = 0, events_9 = 0, events_11 = 0;
  for (int i = 0; i < 200; ++i) {
    w.MirrorActors(actors);
    w.Step({0, 0.2, 0}, kDt);
    for (const Contact& c : w.new_contacts()) {
      events_7 += c.actor == 7;
      events_9 += c.actor == 9;
      events_11 += c.actor == 11;
      if (c.actor == 9) {
        EXPECT_EQ(c.kind, ActorKind::kPedestrian);
      }
      if (c.actor == 7) {
        EXPECT_EQ(c.kind, ActorKind::kVehicle);
      }
    }
  }
  // the ego drove through both (sensor bodies: no bounce), each counted once
  EXPECT_GT(w.ego().pose.x, 40.0);
  EXPECT_EQ(events_7, 1);
  EXPECT_EQ(events_9, 1);
  EXPECT_EQ(events_11, 0);
  EXPECT_EQ(w.actor_count(), 3);
}

TEST(Physics, AnActorThatComesBackIsANewEpisode) {
  PhysicsWorld w(VehicleParams{}, {0, 0, 0}, 0.0);
  int events = 0;
  for (int i = 0; i < 60; ++i) {
    // the actor sits on the ego for 10 steps, away for 10, and again
    const bool on = (i / 10) % 2 == 0;
    w.MirrorActors({Box(3, on ? 1.0 : 50.0, 0.0)});
    w.Step({0, 0, 1}, kDt);
    events += static_cast<int>(w.new_contacts().size());
  }
  EXPECT_EQ(events, 3);
}

TEST(Physics, ActorsOnAnotherLevelAreNoContacts) {
  // the ego on a bridge 5.5 m up: a car on the road under it is no contact, one beside it on
  // the bridge is; and back on the ground, the same car under it is
  PhysicsWorld w(VehicleParams{}, {0, 0, 0}, 0.0);
  Actor below = Box(4, 1.0, 0.0), beside = Box(5, 1.0, 0.5);
  below.z_m = 0.0, beside.z_m = 5.0;
  int events_below = 0, events_beside = 0;
  for (int i = 0; i < 40; ++i) {
    w.SetEgoElevation(i < 20 ? 5.5 : 0.0);
    // (the car below leaves and comes back at step 20: a new contact episode)
    below.pose.x = i == 19 ? 50.0 : 1.0;
    w.MirrorActors({below, beside});
    w.Step({0, 0, 1}, kDt);
    for (const Contact& c : w.new_contacts()) events_below += c.actor == 4, events_beside += c.actor == 5;
  }
  EXPECT_EQ(events_beside, 1);
  EXPECT_EQ(events_below, 1);  // only once the ego was down on its level
}

TEST(Physics, ActorsThatLeaveAreRemoved) {
  PhysicsWorld w(VehicleParams{}, {0, 0, 0}, 0.0);
  w.MirrorActors({Box(1, 20, 0), Box(2, 30, 0)});
  EXPECT_EQ(w.actor_count(), 2);
  w.MirrorActors({Box(2, 31, 0)});
  EXPECT_EQ(w.actor_count(), 1);
}

TEST(Physics, StaticObstacleContactsAreStaticKind) {
  PhysicsWorld w(VehicleParams{}, {0, 0, 0}, 5.0);
  w.AddStaticObstacle({{10, -3}, {12, -3}, {12, 3}, {10, 3}});
  int events = 0;
  for (int i = 0; i < 100; ++i) {
    w.MirrorActors({});
    w.Step({0, 0.2, 0}, kDt);
    for (const Contact& c : w.new_contacts()) {
      EXPECT_EQ(c.kind, ActorKind::kStatic);
      ++events;
    }
  }
  EXPECT_GE(events, 1);
}

}  // namespace
}  // namespace roadschool::vehicle
