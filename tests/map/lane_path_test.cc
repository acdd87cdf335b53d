#include "roadschool/map/lane_path.h"

#include <gtest/gtest.h>

#include <cmath>

#include "test_util.h"

namespace roadschool::map {
namespace {

using roadschool::testing::Net;

std::vector<int> Edges(const RoadNetwork& net, std::initializer_list<const char*> ids) {
  std::vector<int> out;
  for (const char* id : ids) out.push_back(net.FindEdge(id));
  return out;
}

TEST(LanePath, LeftTurnAtALightHasItsStopLineLightAndLaneChange) {
  const auto net = Net("grid");
  const auto route = net->FastestCarRoute(net->FindEdge("A0B0"), net->FindEdge("B1C1"));
  const LanePath path = LanePath::Build(*net, route, 10.0, 50.0);
  ASSERT_GT(path.length_m(), 100.0);
  // the centreline runs along the lane of each segment, but where it changes lanes
  for (double s = 0.0; s < path.length_m(); s += 2.0) {
    bool changing = false;
    for (const LaneChange& c : path.lane_changes()) changing |= std::abs(s - c.s_m) < 30.0;
    if (changing) continue;
    double d;
    net->lanes()[path.SegmentAt(s).lane].Project(path.PointAt(s), &d);
    EXPECT_LT(d, 0.3) << "s=" << s;
  }
  // every junction with a light on the way is in order, with its link
  ASSERT_FALSE(path.junctions().empty());
  double last = -1.0;
  int lights = 0;
  for (const JunctionEntry& j : path.junctions()) {
    EXPECT_GT(j.s_m, last);
    EXPECT_GE(j.exit_s_m, j.s_m);
    last = j.exit_s_m;
    if (j.control == Control::kTrafficLight) {
      ++lights;
      EXPECT_FALSE(j.tl.empty());
      EXPECT_GE(j.link_index, 0);
    }
  }
  EXPECT_GE(lights, 2);  // B0 and B1 are signalized
  // the left turn at B0 leaves from the left-most lane: the route changes lanes to it
  EXPECT_FALSE(path.lane_changes().empty());
  // sidewalks cross the route at signalized junctions
  EXPECT_FALSE(path.crossings().empty());
  for (const CrossingOnPath& c : path.crossings()) {
    EXPECT_GE(c.s_m, 0.0);
    EXPECT_LE(c.s_m, path.length_m());
  }
}

TEST(LanePath, ProjectInvertsPointAt) {
  const auto net = Net("grid");
  const auto route = net->FastestCarRoute(net->FindEdge("A0B0"), net->FindEdge("B1C1"));
  const LanePath path = LanePath::Build(*net, route, 10.0, 50.0);
  for (double s = 0.0; s < path.length_m(); s += 7.3) {
    double heading, lateral;
    const Vec2 p = path.PointAt(s, &heading);
    // a point 1 m to the left of the path
    const Vec2 left = p + Vec2{-std::sin(heading), std::cos(heading)};
    const double back = path.Project(left, s, &lateral);
    EXPECT_NEAR(back, s, 1.5) << "s=" << s;
    EXPECT_NEAR(lateral, 1.0, 0.3) << "s=" << s;
  }
}

TEST(LanePath, UnconnectedEdgesAreAnInputError) {
  const auto net = Net("grid");
  EXPECT_THROW(LanePath::Build(*net, Edges(*net, {"A0B0", "C3D3"}), 0.0, 10.0), InputError);
}

TEST(LanePath, StraightRouteStaysInItsLane) {
  const auto net = Net("grid");
  const auto route = net->FastestCarRoute(net->FindEdge("A0B0"), net->FindEdge("B0C0"));
  ASSERT_EQ(net->edges()[route.back()].id, "B0C0");
  const LanePath path = LanePath::Build(*net, route, 5.0, 60.0);
  for (const PathSegment& seg : path.segments()) EXPECT_TRUE(net->lanes()[seg.lane].allows_car);
  // the centreline runs east along y ~ const
  const Vec2 a = path.PointAt(0.0), b = path.PointAt(path.length_m());
  EXPECT_GT(b.x - a.x, 100.0);
  EXPECT_LT(std::abs(b.y - a.y), 4.0);
}

}  // namespace
}  // namespace roadschool::map
