// Poses and angles: SUMO's compass degrees against our yaw.

#include "roadschool/core/types.h"

#include <gtest/gtest.h>

#include <cmath>

namespace roadschool {
namespace {

constexpr double kEps = 1e-12;

// SUMO: 0 deg = north, clockwise; ours: 0 rad = east (+x), counter-clockwise. yaw = 90 deg - angle
TEST(Compass, CompassDegreesToYaw) {
  EXPECT_NEAR(CompassDegToYaw(0.0), kPi / 2, kEps);     // north: +y
  EXPECT_NEAR(CompassDegToYaw(90.0), 0.0, kEps);        // east: +x
  EXPECT_NEAR(CompassDegToYaw(180.0), -kPi / 2, kEps);  // south: -y
  EXPECT_NEAR(CompassDegToYaw(270.0), kPi, kEps);       // west: -x, as +pi (yaw in (-pi, pi])
  EXPECT_NEAR(CompassDegToYaw(45.0), kPi / 4, kEps);    // north-east
  // wraps: a full turn more or less is the same direction
  EXPECT_NEAR(CompassDegToYaw(450.0), 0.0, kEps);  // 90 deg: east
  EXPECT_NEAR(CompassDegToYaw(-90.0), kPi, kEps);  // 270 deg: west
  EXPECT_NEAR(CompassDegToYaw(359.0), kPi / 2 + kPi / 180.0, kEps);
}

TEST(Compass, YawToCompassDegrees) {
  EXPECT_NEAR(YawToCompassDeg(kPi / 2), 0.0, 1e-9);
  EXPECT_NEAR(YawToCompassDeg(0.0), 90.0, 1e-9);
  EXPECT_NEAR(YawToCompassDeg(-kPi / 2), 180.0, 1e-9);
  EXPECT_NEAR(YawToCompassDeg(kPi), 270.0, 1e-9);
  EXPECT_NEAR(YawToCompassDeg(-kPi), 270.0, 1e-9);
  // wraps into [0, 360)
  EXPECT_NEAR(YawToCompassDeg(2 * kPi), 90.0, 1e-9);
  EXPECT_NEAR(YawToCompassDeg(-3 * kPi / 2), 0.0, 1e-9);
  EXPECT_NEAR(YawToCompassDeg(kPi / 2 - kPi / 180.0), 1.0, 1e-9);
  for (double yaw = -10.0; yaw < 10.0; yaw += 0.37) {
    const double deg = YawToCompassDeg(yaw);
    EXPECT_GE(deg, 0.0);
    EXPECT_LT(deg, 360.0);
  }
}

TEST(Compass, BothWaysRoundTrip) {
  for (double deg = 0.0; deg < 360.0; deg += 7.5) {
    EXPECT_NEAR(YawToCompassDeg(CompassDegToYaw(deg)), deg, 1e-9) << deg;
  }
  for (double yaw = -kPi + 0.01; yaw <= kPi; yaw += 0.1) {
    EXPECT_NEAR(CompassDegToYaw(YawToCompassDeg(yaw)), yaw, 1e-12) << yaw;
  }
}

TEST(WrapAngle, IntoMinusPiPi) {
  EXPECT_NEAR(WrapAngle(3 * kPi), kPi, kEps);
  EXPECT_NEAR(WrapAngle(-kPi), kPi, kEps);
  EXPECT_NEAR(WrapAngle(kPi + 0.5), -kPi + 0.5, kEps);
  EXPECT_NEAR(WrapAngle(-7.0), -7.0 + 2 * kPi, kEps);
}

}  // namespace
}  // namespace roadschool
