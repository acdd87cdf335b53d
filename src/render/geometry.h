#pragma once
// Planar geometry for building the static scene: polyline offsets, dashes,
// polygon triangulation, distances. Private to src/render.

#include <vector>

#include "roadschool/core/types.h"

namespace roadschool::render {

/// The polyline without consecutive duplicate points (closer than 1 mm).
std::vector<Vec2> Dedup(const std::vector<Vec2>& pts);
/// Splits segments longer than `max_m` so that every piece is at most that long.
std::vector<Vec2> Resample(const std::vector<Vec2>& pts, double max_m);
/// The polyline offset sideways by `d_m` (left positive), mitred (limited) at the joints.
std::vector<Vec2> Offset(const std::vector<Vec2>& pts, double d_m);
/// The pieces of a polyline that a dash pattern (on, off, starting on) covers.
std::vector<std::vector<Vec2>> Dashes(const std::vector<Vec2>& pts, double on_m, double off_m);
/// The sub-polyline between arc lengths s0 and s1.
std::vector<Vec2> Cut(const std::vector<Vec2>& pts, double s0_m, double s1_m);
double Length(const std::vector<Vec2>& pts);

/// Triangulates a simple polygon (either orientation, the closing point
/// optional) by ear clipping; appends index triples into `pts` (after
/// Dedup/closing removal: `clean` receives the polygon used). Falls back to
/// a fan for a degenerate polygon.
void Triangulate(const std::vector<Vec2>& polygon, std::vector<Vec2>* clean, std::vector<int>* triangles);
/// Twice the signed area (counter-clockwise positive).
double SignedArea2(const std::vector<Vec2>& polygon);

/// Distance between two segments (0 if they cross).
double SegmentDistance(Vec2 a, Vec2 b, Vec2 c, Vec2 d);
/// Distance between a segment and a convex or simple polygon (0 if it touches or lies inside).
double SegmentPolygonDistance(Vec2 a, Vec2 b, const std::vector<Vec2>& polygon);
bool PointInPolygon(Vec2 p, const std::vector<Vec2>& polygon);

}  // namespace roadschool::render
