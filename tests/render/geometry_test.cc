// The planar geometry the static scene is built from.

#include "render/geometry.h"

#include <gtest/gtest.h>

#include <cmath>

namespace roadschool::render {
namespace {

double TrianglesArea(const std::vector<Vec2>& p, const std::vector<int>& t) {
  double a = 0.0;
  for (size_t i = 0; i + 2 < t.size(); i += 3)
    a += std::abs(Cross(p[t[i + 1]] - p[t[i]], p[t[i + 2]] - p[t[i]])) / 2;
  return a;
}

TEST(Geometry, TriangulatesConcavePolygonsOfEitherOrientation) {
  // an L shape, clockwise, with its closing point repeated (as SUMO writes some shapes)
  const std::vector<Vec2> l = {{0, 0}, {0, 2}, {1, 2}, {1, 1}, {2, 1}, {2, 0}, {0, 0}};
  std::vector<Vec2> clean;
  std::vector<int> tris;
  Triangulate(l, &clean, &tris);
  EXPECT_EQ(clean.size(), 6u);
  EXPECT_EQ(tris.size(), 3u * 4u);
  EXPECT_NEAR(TrianglesArea(clean, tris), 3.0, 1e-9);
  // a junction shape of the grid's bay-start node
  const std::vector<Vec2> j = {{104, 1.6},     {104, -10},     {96, -10},     {96, -1.6},
                               {99.03, -0.77}, {100.97, 0.77}, {102.21, 1.36}};
  tris.clear();
  Triangulate(j, &clean, &tris);
  EXPECT_NEAR(TrianglesArea(clean, tris), std::abs(SignedArea2(clean)) / 2, 1e-6);
}

TEST(Geometry, OffsetsDashesAndCuts) {
  const std::vector<Vec2> line = {{0, 0}, {10, 0}, {10, 10}};
  const auto left = Offset(line, 1.0);
  EXPECT_NEAR(left[0].y, 1.0, 1e-9);
  EXPECT_NEAR(left[1].x, 9.0, 1e-9);  // the mitre of the corner
  EXPECT_NEAR(left[1].y, 1.0, 1e-9);
  EXPECT_NEAR(Length(Cut(line, 5.0, 15.0)), 10.0, 1e-9);
  const auto dashes = Dashes(line, 3.0, 5.0);
  ASSERT_EQ(dashes.size(), 3u);  // at 0, 8 and 16 m
  for (const auto& d : dashes) EXPECT_NEAR(Length(d), 3.0, 1e-9);
  // no piece starts with a repeated point (it would have no direction to offset along)
  for (const auto& d : Dashes(Resample(line, 4.0), 3.0, 5.0)) EXPECT_GT(Norm(d[1] - d[0]), 1e-6);
  EXPECT_EQ(Resample(line, 4.0).size(), 7u);
}

TEST(Geometry, DistancesToSegmentsAndPolygons) {
  EXPECT_DOUBLE_EQ(SegmentDistance({0, 0}, {2, 2}, {0, 2}, {2, 0}), 0.0);  // crossing
  EXPECT_NEAR(SegmentDistance({0, 0}, {1, 0}, {0, 1}, {1, 1}), 1.0, 1e-12);
  const std::vector<Vec2> square = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  EXPECT_TRUE(PointInPolygon({0.5, 0.5}, square));
  EXPECT_FALSE(PointInPolygon({1.5, 0.5}, square));
  EXPECT_DOUBLE_EQ(SegmentPolygonDistance({0.2, 0.2}, {0.3, 0.3}, square), 0.0);  // inside
  EXPECT_NEAR(SegmentPolygonDistance({3, 0}, {3, 1}, square), 2.0, 1e-12);
}

}  // namespace
}  // namespace roadschool::render
