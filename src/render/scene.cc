#include "scene.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "geometry.h"
#include "roadschool/core/rng.h"

namespace roadschool::render {

const std::array<BevLayerInfo, kBevLayerCount> kBevLayers = {{
    {kBevRoad, 255},  // junction shapes
    {kBevRoad, 0},    // walking areas erase the road
    {kBevRoad, 255},  // car lanes
    {kBevSidewalk, 255},
    {kBevCrossing, 255},
    {kBevLaneSolid, 255},
    {kBevLaneDashed, 255},
    {kBevStopLine, 255},
    {kBevRoute, 255},
}};

namespace {

using map::EdgeFunction;

struct V3 {
  double x, y, z;
};
V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 CrossV(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
V3 Normalized(V3 a) {
  const double n = std::max(std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z), 1e-12);
  return {a.x / n, a.y / n, a.z / n};
}

struct Color {
  uint8_t r, g, b;
};

// colours of the static world
constexpr Color kAsphalt{64, 64, 68};
constexpr Color kWhitePaint{222, 222, 215};
constexpr Color kYellowPaint{226, 182, 48};
constexpr Color kSidewalk{152, 150, 142};
constexpr Color kKerb{178, 175, 168};
constexpr Color kGrass{82, 104, 60};
constexpr Color kPole{72, 74, 78};
constexpr Color kHead{34, 36, 34};
constexpr Color kFacades[] = {{184, 172, 152}, {152, 118, 98},  {204, 198, 186}, {124, 114, 108},
                              {172, 152, 130}, {142, 146, 152}, {194, 178, 160}, {118, 96, 84},
                              {166, 170, 160}, {210, 190, 160}};

// sidewalks and walking areas are raised by a kerb
constexpr double kKerb_m = 0.15;
constexpr double kMarkZ_m = 0.012;

int8_t Snorm(double v) { return static_cast<int8_t>(std::lround(std::clamp(v, -1.0, 1.0) * 127.0)); }

class Mesh {
 public:
  std::vector<MeshVertex> v;

  double grain = 0.0;  // [0, 1] random brightness variation baked into each vertex

  void Tri(V3 a, V3 b, V3 c, V3 n, Color col, uint8_t mat) {
    for (V3 p : {a, b, c}) {
      Color k = col;
      if (grain > 0.0) {
        const double f = 1.0 + grain * (2.0 * PositionHash(p.x, p.y) - 1.0);
        k = {Clamp8(col.r * f), Clamp8(col.g * f), Clamp8(col.b * f)};
      }
      v.push_back({static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z), Snorm(n.x),
                   Snorm(n.y), Snorm(n.z), 0, k.r, k.g, k.b, mat});
    }
  }
  static uint8_t Clamp8(double x) { return static_cast<uint8_t>(std::clamp(x, 0.0, 255.0)); }
  // a value in [0, 1) that depends only on the (rounded) position: shared vertices agree
  static double PositionHash(double x, double y) {
    const int64_t ix = std::llround(x * 4.0), iy = std::llround(y * 4.0);
    uint64_t h =
        static_cast<uint64_t>(ix) * 0x9E3779B97F4A7C15ULL ^ static_cast<uint64_t>(iy) * 0xC2B2AE3D27D4EB4FULL;
    h ^= h >> 29;
    h *= 0xBF58476D1CE4E5B9ULL;
    h ^= h >> 32;
    return static_cast<double>(h >> 11) * 0x1.0p-53;
  }
  // a b c d around a face; the normal from the winding unless given
  void Quad(V3 a, V3 b, V3 c, V3 d, Color col, uint8_t mat) {
    const V3 n = Normalized(CrossV(b - a, c - a));
    Tri(a, b, c, n, col, mat);
    Tri(a, c, d, n, col, mat);
  }
  void QuadN(V3 a, V3 b, V3 c, V3 d, V3 n, Color col, uint8_t mat) {
    Tri(a, b, c, n, col, mat);
    Tri(a, c, d, n, col, mat);
  }
  // a flat strip between two polylines (same count) at height z, facing up
  void Strip(const std::vector<Vec2>& left, const std::vector<Vec2>& right, double z, Color col,
             uint8_t mat) {
    for (size_t i = 1; i < left.size() && i < right.size(); ++i) {
      const V3 a{right[i - 1].x, right[i - 1].y, z}, b{right[i].x, right[i].y, z};
      const V3 c{left[i].x, left[i].y, z}, d{left[i - 1].x, left[i - 1].y, z};
      QuadN(a, b, c, d, {0, 0, 1}, col, mat);
    }
  }
  // a vertical wall along a polyline from z0 to z1 whose outward side is `side` (+1 left, -1 right)
  void Wall(const std::vector<Vec2>& line, double z0, double z1, double side, Color col, uint8_t mat) {
    for (size_t i = 1; i < line.size(); ++i) {
      const Vec2 a = line[i - 1], b = line[i];
      const Vec2 t = b - a;
      const double len = Norm(t);
      if (len < 1e-6) continue;
      const V3 n{-t.y / len * side, t.x / len * side, 0.0};
      if (side < 0) {
        QuadN({a.x, a.y, z0}, {b.x, b.y, z0}, {b.x, b.y, z1}, {a.x, a.y, z1}, n, col, mat);
      } else {
        QuadN({b.x, b.y, z0}, {a.x, a.y, z0}, {a.x, a.y, z1}, {b.x, b.y, z1}, n, col, mat);
      }
    }
  }
  // a hexahedron: bottom corners 0..3 counter-clockwise seen from above, top 4..7 above them
  void Hex(const std::array<V3, 8>& c, Color col, uint8_t mat, bool bottom = false, uint8_t top_mat = 255,
           Color top_col = {0, 0, 0}) {
    for (int i = 0; i < 4; ++i) {
      const int j = (i + 1) % 4;
      Quad(c[i], c[j], c[j + 4], c[i + 4], col, mat);
    }
    if (top_mat == 255) {
      Quad(c[4], c[5], c[6], c[7], col, mat);
    } else {
      Quad(c[4], c[5], c[6], c[7], top_col, top_mat);
    }
    if (bottom) Quad(c[3], c[2], c[1], c[0], col, mat);
  }
  // an axis-aligned box in local coordinates
  void Box(double x0, double x1, double y0, double y1, double z0, double z1, Color col, uint8_t mat) {
    Hex({V3{x0, y0, z0}, V3{x1, y0, z0}, V3{x1, y1, z0}, V3{x0, y1, z0}, V3{x0, y0, z1}, V3{x1, y0, z1},
         V3{x1, y1, z1}, V3{x0, y1, z1}},
        col, mat);
  }
  // an oriented box in the map: centre, heading, size
  void OrientedBox(Vec2 c, double yaw, double length, double width, double z0, double z1, Color col,
                   uint8_t mat, uint8_t top_mat = 255, Color top_col = {0, 0, 0}) {
    const Pose2 pose{c.x, c.y, yaw};
    std::array<V3, 8> k;
    const Vec2 local[4] = {{-length / 2, -width / 2},
                           {length / 2, -width / 2},
                           {length / 2, width / 2},
                           {-length / 2, width / 2}};
    for (int i = 0; i < 4; ++i) {
      const Vec2 w = pose.ToWorld(local[i]);
      k[i] = {w.x, w.y, z0};
      k[i + 4] = {w.x, w.y, z1};
    }
    Hex(k, col, mat, false, top_mat, top_col);
  }
  void Polygon(const std::vector<Vec2>& poly, double z, Color col, uint8_t mat,
               std::vector<Vec2>* clean = nullptr) {
    std::vector<Vec2> p;
    std::vector<int> tris;
    Triangulate(poly, &p, &tris);
    for (size_t i = 0; i + 2 < tris.size(); i += 3) {
      const Vec2 a = p[tris[i]], b = p[tris[i + 1]], c = p[tris[i + 2]];
      Tri({a.x, a.y, z}, {b.x, b.y, z}, {c.x, c.y, z}, {0, 0, 1}, col, mat);
    }
    if (clean) *clean = p;
  }
};

// 2D triangles of one BEV layer
class Flat {
 public:
  std::vector<V2> v;
  void Tri(Vec2 a, Vec2 b, Vec2 c) {
    for (Vec2 p : {a, b, c}) v.push_back({static_cast<float>(p.x), static_cast<float>(p.y)});
  }
  void Strip(const std::vector<Vec2>& left, const std::vector<Vec2>& right) {
    for (size_t i = 1; i < left.size() && i < right.size(); ++i) {
      Tri(right[i - 1], right[i], left[i]);
      Tri(right[i - 1], left[i], left[i - 1]);
    }
  }
  void Band(const std::vector<Vec2>& centre, double width) {
    Strip(Offset(centre, width / 2), Offset(centre, -width / 2));
  }
  void Polygon(const std::vector<Vec2>& poly) {
    std::vector<Vec2> p;
    std::vector<int> tris;
    Triangulate(poly, &p, &tris);
    for (size_t i = 0; i + 2 < tris.size(); i += 3) Tri(p[tris[i]], p[tris[i + 1]], p[tris[i + 2]]);
  }
};

std::vector<Vec2> Shifted(const std::vector<Vec2>& pts, Vec2 origin) {
  std::vector<Vec2> out(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) out[i] = pts[i] - origin;
  return out;
}

// sorts triangles (3 vertices each) into cells by their centroid
template <class V>
void Bin(const std::vector<V>& verts, const StaticScene& s, std::vector<V>* out, Range* ranges,
         double* margin) {
  const int cells = s.cell_count();
  const size_t ntri = verts.size() / 3;
  std::vector<int> cell_of(ntri);
  std::vector<int> count(cells + 1, 0);
  for (size_t t = 0; t < ntri; ++t) {
    const V& a = verts[3 * t];
    const V& b = verts[3 * t + 1];
    const V& c = verts[3 * t + 2];
    const double cx = (a.x + b.x + c.x) / 3.0, cy = (a.y + b.y + c.y) / 3.0;
    for (const V* p : {&a, &b, &c}) *margin = std::max(*margin, std::hypot(p->x - cx, p->y - cy));
    const int ix = std::clamp(static_cast<int>(cx / s.cell_m), 0, s.nx - 1);
    const int iy = std::clamp(static_cast<int>(cy / s.cell_m), 0, s.ny - 1);
    cell_of[t] = s.Cell(ix, iy);
    ++count[cell_of[t] + 1];
  }
  for (int c = 0; c < cells; ++c) count[c + 1] += count[c];
  const int base = static_cast<int>(out->size());
  for (int c = 0; c < cells; ++c) ranges[c] = {base + 3 * count[c], 3 * (count[c + 1] - count[c])};
  out->resize(out->size() + verts.size());
  std::vector<int> next(count.begin(), count.end() - 1);
  for (size_t t = 0; t < ntri; ++t) {
    const int slot = next[cell_of[t]]++;
    for (int k = 0; k < 3; ++k) (*out)[base + 3 * slot + k] = verts[3 * t + k];
  }
}

// the order of a connection's direction across its lane, left to right
int DirOrder(char dir) {
  switch (dir) {
    case 't':
      return 0;
    case 'l':
      return 1;
    case 'L':
      return 2;
    case 's':
      return 3;
    case 'R':
      return 4;
    case 'r':
      return 5;
    default:
      return 3;
  }
}

// obstacles that buildings keep clear of: every lane as a fat polyline, every junction shape
class Clearance {
 public:
  Clearance(const map::RoadNetwork& net, Vec2 origin) {
    for (const auto& lane : net.lanes()) {
      const auto fn = net.edges()[lane.edge].function;
      const std::vector<Vec2> pts = Shifted(lane.shape, origin);
      if (fn == EdgeFunction::kWalkingArea) {
        polygons_.push_back(pts);
        continue;
      }
      for (size_t i = 1; i < pts.size(); ++i) Add({pts[i - 1], pts[i], lane.width_m / 2});
    }
    for (const auto& j : net.junctions()) {
      if (j.shape.size() >= 3) polygons_.push_back(Shifted(j.shape, origin));
    }
    for (size_t i = 0; i < polygons_.size(); ++i) {
      const auto& p = polygons_[i];
      for (size_t k = 0; k < p.size(); ++k) Add({p[k], p[(k + 1) % p.size()], 0.0, static_cast<int>(i)});
    }
  }

  // whether the rectangle (corners) keeps `gap_m` from every lane and junction
  bool Clear(const std::array<Vec2, 4>& rect, double gap_m) const {
    Vec2 lo = rect[0], hi = rect[0];
    for (Vec2 p : rect) {
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)};
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
    }
    const std::vector<Vec2> poly(rect.begin(), rect.end());
    const double reach = max_half_width_ + gap_m;
    for (int cy = Key(lo.y - reach); cy <= Key(hi.y + reach); ++cy) {
      for (int cx = Key(lo.x - reach); cx <= Key(hi.x + reach); ++cx) {
        auto it = cells_.find(Pack(cx, cy));
        if (it == cells_.end()) continue;
        for (int si : it->second) {
          const Seg& s = segs_[si];
          if (SegmentPolygonDistance(s.a, s.b, poly) < s.half_width + gap_m) return false;
        }
      }
    }
    // a rectangle wholly inside a junction or walking area touches none of its edges
    const Vec2 centre = 0.25 * (rect[0] + rect[1] + rect[2] + rect[3]);
    for (const auto& p : polygons_) {
      if (PointInPolygon(centre, p)) return false;
    }
    return true;
  }

 private:
  struct Seg {
    Vec2 a, b;
    double half_width;
    int polygon = -1;
  };
  static constexpr double kCell = 16.0;
  static int Key(double v) { return static_cast<int>(std::floor(v / kCell)); }
  static int64_t Pack(int x, int y) { return (static_cast<int64_t>(x) << 32) ^ static_cast<uint32_t>(y); }
  void Add(const Seg& s) {
    const int i = static_cast<int>(segs_.size());
    segs_.push_back(s);
    max_half_width_ = std::max(max_half_width_, s.half_width);
    for (int cy = Key(std::min(s.a.y, s.b.y)); cy <= Key(std::max(s.a.y, s.b.y)); ++cy) {
      for (int cx = Key(std::min(s.a.x, s.b.x)); cx <= Key(std::max(s.a.x, s.b.x)); ++cx) {
        cells_[Pack(cx, cy)].push_back(i);
      }
    }
  }
  std::vector<Seg> segs_;
  std::vector<std::vector<Vec2>> polygons_;
  std::unordered_map<int64_t, std::vector<int>> cells_;
  double max_half_width_ = 0.0;
};

uint64_t MapSeed(const map::RoadNetwork& net) {
  Hasher h;
  for (const auto& lane : net.lanes()) {
    h.Add(lane.id);
    h.Add(lane.shape.front().x);
    h.Add(lane.shape.front().y);
  }
  return h.value();
}

// buildings along the streets, off the road, the same for the same map
void PlaceBuildings(const map::RoadNetwork& net, Vec2 origin, Mesh* facades, Mesh* roofs, int* count) {
  const Clearance clear(net, origin);
  Rng rng(MapSeed(net));
  std::vector<std::array<Vec2, 4>> placed;
  std::unordered_map<int64_t, std::vector<int>> placed_cells;
  const auto cell_key = [](Vec2 p) {
    return (static_cast<int64_t>(std::floor(p.x / 40.0)) << 32) ^
           static_cast<uint32_t>(static_cast<int32_t>(std::floor(p.y / 40.0)));
  };
  for (const auto& edge : net.edges()) {
    if (edge.function != EdgeFunction::kNormal || edge.lanes.empty() || !edge.allows_car) continue;
    const auto& outer = net.lanes()[edge.lanes.front()];
    if (outer.speed_mps > 20.0) continue;  // motorways run through open land
    const std::vector<Vec2> centre = Shifted(outer.shape, origin);
    const double length = Length(centre);
    double s = 4.0 + rng.Uniform(0.0, 6.0);
    while (s < length - 8.0) {
      const double along = rng.Uniform(9.0, 22.0);
      const double depth = rng.Uniform(9.0, 20.0);
      const double setback = rng.Uniform(2.0, 6.0);
      const double height = rng.Uniform(0.0, 1.0) < 0.7 ? rng.Uniform(6.0, 14.0) : rng.Uniform(14.0, 32.0);
      const Color facade = kFacades[rng.Index(std::size(kFacades))];
      const double mid = std::min(s + along / 2, length);
      double heading = 0.0;
      const std::vector<Vec2> piece = Cut(centre, std::max(0.0, mid - 0.5), std::min(length, mid + 0.5));
      if (piece.size() < 2) break;
      const Vec2 dir = piece.back() - piece.front();
      heading = std::atan2(dir.y, dir.x);
      const Vec2 at = piece.front() + 0.5 * dir;
      const double lateral = -(outer.width_m / 2 + setback + depth / 2);
      const Pose2 pose{at.x, at.y, heading};
      const Vec2 c = pose.ToWorld({0.0, lateral});
      const std::array<Vec2, 4> rect = {
          pose.ToWorld({-along / 2, lateral - depth / 2}), pose.ToWorld({along / 2, lateral - depth / 2}),
          pose.ToWorld({along / 2, lateral + depth / 2}), pose.ToWorld({-along / 2, lateral + depth / 2})};
      bool ok = clear.Clear(rect, 1.5);
      for (int dy = -1; dy <= 1 && ok; ++dy) {
        for (int dx = -1; dx <= 1 && ok; ++dx) {
          auto it = placed_cells.find(cell_key(c + Vec2{dx * 40.0, dy * 40.0}));
          if (it == placed_cells.end()) continue;
          for (int i : it->second) ok = ok && !RectsOverlap(rect, placed[i], 1.0);
        }
      }
      if (!ok) {
        s += 3.0;
        continue;
      }
      placed_cells[cell_key(c)].push_back(static_cast<int>(placed.size()));
      placed.push_back(rect);
      const Color roof{static_cast<uint8_t>(facade.r * 0.55), static_cast<uint8_t>(facade.g * 0.55),
                       static_cast<uint8_t>(facade.b * 0.55)};
      Mesh block;
      block.OrientedBox(c, heading, along, depth, 0.0, height, facade, kMatBuilding, kMatRoof, roof);
      for (size_t i = 0; i < block.v.size(); i += 3) {
        Mesh* to = block.v[i].material == kMatRoof ? roofs : facades;
        to->v.insert(to->v.end(), block.v.begin() + static_cast<long>(i),
                     block.v.begin() + static_cast<long>(i) + 3);
      }
      s += along + rng.Uniform(1.5, 6.0);
    }
  }
  *count = static_cast<int>(placed.size());
}

// builds one StaticScene: the steps, in order, share the scene, its BEV layers and camera meshes
struct SceneBuild {
  // line widths in the camera; long straight pieces stay long (llvmpipe pays ~70 ns a
  // triangle); curves keep their points
  static constexpr double kCamLine_m = 0.2, kCamStop_m = 0.45;
  static constexpr double kPiece_m = 24.0;

  const map::RoadNetwork& net;
  const map::LanePath& path;
  const std::vector<map::Lane>& lanes;
  const std::vector<map::Edge>& edges;
  StaticScene s;
  double bev_line_m = 0.0, bev_stop_m = 0.0, bev_bar_m = 0.0;  // [m] line widths in the BEV
  std::array<Flat, kBevLayerCount> layers;
  Mesh surfaces, details, facades;
  std::unordered_map<std::string, std::vector<int>> car_edges_at;  // junction -> car edges from or to it
  std::unordered_map<std::string, int> tl_index;                   // tl id -> index into s.tl_ids
  std::vector<std::vector<int>> tl_conns;                          // per lane: its signalled connections
  std::vector<char> stop_kind;                                     // per lane: 's' stop, 'y' yield, 0

  SceneBuild(const map::RoadNetwork& n, const map::LanePath& p, const BevConfig& bev)
      : net(n), path(p), lanes(n.lanes()), edges(n.edges()) {
    constexpr double kMargin_m = 320.0;  // ground around the map, past the camera's haze
    s.origin = net.min_corner() - Vec2{kMargin_m, kMargin_m};
    const Vec2 extent = net.max_corner() - s.origin + Vec2{kMargin_m, kMargin_m};
    s.nx = std::max(1, static_cast<int>(std::ceil(extent.x / s.cell_m)));
    s.ny = std::max(1, static_cast<int>(std::ceil(extent.y / s.cell_m)));
    while ((1 << s.bits) < std::max(s.nx, s.ny)) ++s.bits;

    // line widths: real in the camera, at least ~1.5 px in the BEV
    const double px_m = 1.0 / bev.pixels_per_m;
    bev_line_m = std::max(0.15, 1.5 * px_m);
    bev_stop_m = std::max(0.5, 2.0 * px_m);
    bev_bar_m = std::max(1.0, 3.0 * px_m);
    surfaces.grain = 0.07;
  }

  StaticScene Build() {
    JunctionShapes();
    IndexCarEdges();
    for (const auto& edge : edges) {
      RoadSurface(edge);
      LaneShapes(edge);
    }
    StopLinesAndBars();
    SignalHeads();
    // the route: a 2 m band along the driven centreline
    {
      std::vector<Vec2> pts = Resample(Dedup(Shifted(path.points(), s.origin)), kPiece_m);
      if (pts.size() >= 2) layers[kLayerRoute].Band(pts, 2.0);
    }
    PlaceBuildings(net, s.origin, &facades, &surfaces, &s.buildings);
    // (the ground is no mesh: the renderer's background pass paints it where nothing else is)
    BinAll();
    return std::move(s);
  }

  // junction shapes: drivable (walking areas, drawn later, take their corners back)
  void JunctionShapes() {
    for (const auto& j : net.junctions()) {
      if (j.shape.size() < 3 || j.type == "internal") continue;
      const auto shape = Shifted(j.shape, s.origin);
      layers[kLayerJunction].Polygon(shape);
      surfaces.Polygon(shape, 0.0, kAsphalt, kMatAsphalt);
    }
  }

  // for yellow centre lines: an edge has traffic the other way when a car edge that
  // meets it end to end (or through a turn bay's node) runs back alongside its left side
  void IndexCarEdges() {
    for (size_t ei = 0; ei < edges.size(); ++ei) {
      const auto& e = edges[ei];
      if (e.function != EdgeFunction::kNormal || !e.allows_car) continue;
      car_edges_at[e.from_junction].push_back(static_cast<int>(ei));
      car_edges_at[e.to_junction].push_back(static_cast<int>(ei));
    }
  }
  bool TwoWay(const map::Edge& e, const map::Lane& leftmost) const {
    double heading = 0.0;
    const Vec2 mid = leftmost.PointAt(leftmost.shape_s.back() / 2, &heading);
    const Vec2 left_side = mid + (leftmost.width_m / 2) * Vec2{-std::sin(heading), std::cos(heading)};
    for (const std::string* j : {&e.from_junction, &e.to_junction}) {
      auto it = car_edges_at.find(*j);
      if (it == car_edges_at.end()) continue;
      for (int oi : it->second) {
        const auto& o = edges[oi];
        if (&o == &e || o.lanes.empty()) continue;
        const map::Lane& ol = lanes[o.lanes.back()];
        double d = 0.0;
        const double os = ol.Project(left_side, &d);
        double oh = 0.0;
        ol.PointAt(os, &oh);
        if (d < ol.width_m / 2 + 6.0 && std::cos(oh - heading) < -0.7) return true;
      }
    }
    return false;
  }
  static bool IsSidewalk(const map::Lane& l) { return l.allows_pedestrian && !l.allows_car; }

  // the camera's road surface: one strip per run of adjacent non-sidewalk lanes (the
  // junction-internal lanes lie on their junction's shape, drawn already: drawing them
  // again would shade the junction ten times over)
  void RoadSurface(const map::Edge& edge) {
    if (edge.function != EdgeFunction::kNormal && edge.function != EdgeFunction::kConnector) return;
    size_t k = 0;
    while (k < edge.lanes.size()) {
      if (IsSidewalk(lanes[edge.lanes[k]])) {
        ++k;
        continue;
      }
      size_t e = k;
      while (e + 1 < edge.lanes.size() && !IsSidewalk(lanes[edge.lanes[e + 1]])) ++e;
      const map::Lane& right_lane = lanes[edge.lanes[k]];
      const map::Lane& left_lane = lanes[edge.lanes[e]];
      const auto rc = Resample(Dedup(Shifted(right_lane.shape, s.origin)), kPiece_m);
      const auto lc = Resample(Dedup(Shifted(left_lane.shape, s.origin)), kPiece_m);
      if (rc.size() == lc.size() && rc.size() >= 2) {
        surfaces.Strip(Offset(lc, left_lane.width_m / 2), Offset(rc, -right_lane.width_m / 2), 0.0, kAsphalt,
                       kMatAsphalt);
      } else {  // lanes with different shapes: one strip each
        for (size_t q = k; q <= e; ++q) {
          const map::Lane& l = lanes[edge.lanes[q]];
          const auto c = Resample(Dedup(Shifted(l.shape, s.origin)), kPiece_m);
          if (c.size() >= 2)
            surfaces.Strip(Offset(c, l.width_m / 2), Offset(c, -l.width_m / 2), 0.0, kAsphalt, kMatAsphalt);
        }
      }
      k = e + 1;
    }
  }

  // each lane of an edge: walking areas, crossings, sidewalks, car lanes and their markings
  void LaneShapes(const map::Edge& edge) {
    for (size_t k = 0; k < edge.lanes.size(); ++k) {
      const map::Lane& lane = lanes[edge.lanes[k]];
      const std::vector<Vec2> centre = Resample(Dedup(Shifted(lane.shape, s.origin)), kPiece_m);
      if (centre.size() < 2) continue;
      const double hw = lane.width_m / 2;
      const auto left = Offset(centre, hw), right = Offset(centre, -hw);
      switch (edge.function) {
        case EdgeFunction::kWalkingArea:
          WalkingArea(centre);
          break;
        case EdgeFunction::kCrossing:
          Crossing(centre, left, right, hw);
          break;
        case EdgeFunction::kInternal:
        case EdgeFunction::kNormal:
        case EdgeFunction::kConnector:
          RoadLane(edge, k, centre, left, right, hw);
          break;
      }
    }
  }

  void WalkingArea(const std::vector<Vec2>& centre) {
    layers[kLayerWalkErase].Polygon(centre);
    layers[kLayerSidewalk].Polygon(centre);
    std::vector<Vec2> p;
    surfaces.Polygon(centre, kKerb_m, kSidewalk, kMatConcrete, &p);
    // kerbs around it (those against sidewalks are hidden inside them)
    if (p.size() >= 3) {
      p.push_back(p.front());
      details.Wall(p, 0.0, kKerb_m, SignedArea2(p) > 0 ? -1.0 : 1.0, kKerb, kMatConcrete);
    }
  }

  void Crossing(const std::vector<Vec2>& centre, const std::vector<Vec2>& left,
                const std::vector<Vec2>& right, double hw) {
    layers[kLayerCrossing].Strip(left, right);
    // zebra: bars across the walking direction, 0.5 m wide, 1 m apart
    const double len = Length(centre);
    for (double a = 0.5; a + 0.5 < len; a += 1.0) {
      const auto bar = Cut(centre, a, a + 0.5);
      if (bar.size() < 2) continue;
      details.Strip(Offset(bar, hw - 0.25), Offset(bar, -(hw - 0.25)), kMarkZ_m, kWhitePaint, kMatMarking);
    }
  }

  // a sidewalk along a road, or a car lane with its markings (the k-th lane of its edge)
  void RoadLane(const map::Edge& edge, size_t k, const std::vector<Vec2>& centre,
                const std::vector<Vec2>& left, const std::vector<Vec2>& right, double hw) {
    const map::Lane& lane = lanes[edge.lanes[k]];
    if (IsSidewalk(lane)) {
      if (edge.function == EdgeFunction::kInternal) return;
      layers[kLayerSidewalk].Strip(left, right);
      surfaces.Strip(left, right, kKerb_m, kSidewalk, kMatConcrete);
      // kerbs on the sides that face a road of the same edge (the outer sides face away from it)
      if (k + 1 < edge.lanes.size() && !IsSidewalk(lanes[edge.lanes[k + 1]])) {
        details.Wall(left, 0.0, kKerb_m, 1.0, kKerb, kMatConcrete);
      }
      if (k > 0 && !IsSidewalk(lanes[edge.lanes[k - 1]])) {
        details.Wall(right, 0.0, kKerb_m, -1.0, kKerb, kMatConcrete);
      }
      return;
    }
    if (lane.allows_car) layers[kLayerCarLane].Strip(left, right);
    if (edge.function != EdgeFunction::kNormal || !lane.allows_car) return;
    // markings: solid at the carriageway's borders, dashed between car lanes
    const bool car_right = k > 0 && lanes[edge.lanes[k - 1]].allows_car;
    const bool car_left = k + 1 < edge.lanes.size() && lanes[edge.lanes[k + 1]].allows_car;
    // keep the border lines inside the lane by half a line
    LaneLine(Offset(centre, -(hw - kCamLine_m / 2)), car_right, kWhitePaint);
    if (!car_left) {
      LaneLine(Offset(centre, hw - kCamLine_m / 2), false, TwoWay(edge, lane) ? kYellowPaint : kWhitePaint);
    }
  }

  // a lane line along a border: into the BEV's solid or dashed layer and the camera's details
  void LaneLine(const std::vector<Vec2>& border, bool dashed, Color col) {
    if (dashed) {
      for (const auto& d : Dashes(border, 3.0, 5.0)) {
        layers[kLayerLaneDashed].Band(d, bev_line_m);
        details.Strip(Offset(d, kCamLine_m / 2), Offset(d, -kCamLine_m / 2), kMarkZ_m, col, kMatMarking);
      }
    } else {
      layers[kLayerLaneSolid].Band(border, bev_line_m);
      details.Strip(Offset(border, kCamLine_m / 2), Offset(border, -kCamLine_m / 2), kMarkZ_m, col,
                    kMatMarking);
    }
  }

  // stop and yield lines, light bars and signal heads, per from-lane
  void StopLinesAndBars() {
    tl_conns.resize(lanes.size());
    stop_kind.assign(lanes.size(), 0);
    for (size_t ci = 0; ci < net.connections().size(); ++ci) {
      const map::Connection& c = net.connections()[ci];
      const map::Lane& from = lanes[c.from_lane];
      if (!from.allows_car || edges[from.edge].function != EdgeFunction::kNormal) continue;
      if (!c.tl.empty()) {
        if (!tl_index.count(c.tl)) {
          tl_index[c.tl] = static_cast<int>(s.tl_ids.size());
          s.tl_ids.push_back(c.tl);
        }
        tl_conns[c.from_lane].push_back(static_cast<int>(ci));
      }
      if (c.state == 's' || c.state == 'w') stop_kind[c.from_lane] = 's';
      if ((c.state == 'm' || c.state == '=') && stop_kind[c.from_lane] != 's') stop_kind[c.from_lane] = 'y';
    }
    for (size_t li = 0; li < lanes.size(); ++li) StopLineAndBars(li);
  }

  void StopLineAndBars(size_t li) {
    const map::Lane& lane = lanes[li];
    const std::vector<Vec2> centre = Dedup(Shifted(lane.shape, s.origin));
    if (centre.size() < 2) return;
    const double len = Length(centre), hw = lane.width_m / 2;
    if (stop_kind[li]) {
      const auto bar = Cut(centre, std::max(0.0, len - bev_stop_m), len);
      layers[kLayerStopLine].Strip(Offset(bar, hw), Offset(bar, -hw));
      const auto cam = Cut(centre, std::max(0.0, len - kCamStop_m), len);
      if (stop_kind[li] == 's') {
        details.Strip(Offset(cam, hw - 0.1), Offset(cam, -(hw - 0.1)), kMarkZ_m, kWhitePaint, kMatMarking);
      } else {
        // yield: a dashed line across the lane
        for (double a = -hw + 0.15; a + 0.4 < hw; a += 0.7) {
          details.Strip(Offset(cam, a + 0.4), Offset(cam, a), kMarkZ_m, kWhitePaint, kMatMarking);
        }
      }
    }
    auto& conns = tl_conns[li];
    if (conns.empty()) return;
    std::sort(conns.begin(), conns.end(), [&](int a, int b) {
      return DirOrder(net.connections()[a].dir) < DirOrder(net.connections()[b].dir);
    });
    double heading = 0.0;
    const Vec2 end = lane.PointAt(lane.shape_s.back(), &heading) - s.origin;
    const Pose2 at{end.x, end.y, heading};
    const double n = static_cast<double>(conns.size());
    for (size_t k = 0; k < conns.size(); ++k) {
      const map::Connection& c = net.connections()[conns[k]];
      const double y = hw - (k + 0.5) * lane.width_m / n;  // left to right across the lane
      const Vec2 p = at.ToWorld({-bev_bar_m / 2, y});
      s.bars.push_back({static_cast<float>(p.x),
                        static_cast<float>(p.y),
                        static_cast<float>(heading),
                        static_cast<float>(bev_bar_m),
                        static_cast<float>(lane.width_m / n),
                        {tl_index[c.tl], c.link_index}});
    }
    // white stop line across a signalised lane too
    const auto cam = Cut(centre, std::max(0.0, len - kCamStop_m), len);
    details.Strip(Offset(cam, hw - 0.1), Offset(cam, -(hw - 0.1)), kMarkZ_m, kWhitePaint, kMatMarking);
  }

  // signal heads: over each signalised lane on the far side of its junction, on a mast arm
  void SignalHeads() {
    for (const auto& edge : edges) {
      if (edge.function != EdgeFunction::kNormal) continue;
      std::vector<int> signal_lanes;
      for (int li : edge.lanes) {
        if (!tl_conns[li].empty()) signal_lanes.push_back(li);
      }
      if (signal_lanes.empty()) continue;
      const int j = net.FindJunction(edge.to_junction);
      std::vector<Vec2> far;
      std::vector<double> heads_heading;
      for (int li : signal_lanes) {
        const map::Lane& lane = lanes[li];
        double heading = 0.0;
        const Vec2 end = lane.PointAt(lane.shape_s.back(), &heading);
        const Vec2 dir{std::cos(heading), std::sin(heading)};
        double across = j >= 0 ? 2.0 * Dot(net.junctions()[j].position - end, dir) : 20.0;
        across = std::clamp(across, 8.0, 60.0);
        far.push_back(end + (across + 1.5) * dir - s.origin);
        heads_heading.push_back(heading);
        LightHead head;
        head.x = static_cast<float>(far.back().x);
        head.y = static_cast<float>(far.back().y);
        head.z = 5.2f;
        head.facing = static_cast<float>(heading + kPi);
        for (int ci : tl_conns[li]) {
          head.links.push_back({tl_index[net.connections()[ci].tl], net.connections()[ci].link_index});
        }
        s.heads.push_back(head);
        details.OrientedBox(far.back(), heading, 0.36, 0.42, 4.62, 5.78, kHead, kMatPlain);
      }
      // pole at the right of the rightmost head, arm across to the leftmost
      const double heading = heads_heading.front();
      const Pose2 right{far.front().x, far.front().y, heading};
      const double right_w = lanes[signal_lanes.front()].width_m;
      const Vec2 pole = right.ToWorld({0.0, -(right_w / 2 + 1.6)});
      details.OrientedBox(pole, heading, 0.26, 0.26, 0.0, 6.1, kPole, kMatPlain);
      const Vec2 tip = far.back();
      const Vec2 mid = 0.5 * (pole + tip);
      const double arm_len = Norm(tip - pole) + 0.4;
      const double arm_yaw = std::atan2(tip.y - pole.y, tip.x - pole.x);
      details.OrientedBox(mid, arm_yaw, arm_len, 0.16, 5.8, 5.96, kPole, kMatPlain);
    }
  }

  // bin everything into cells
  void BinAll() {
    const int cells = s.cell_count();
    s.bev_ranges.assign(static_cast<size_t>(kBevLayerCount) * cells, {});
    for (int l = 0; l < kBevLayerCount; ++l) {
      Bin(layers[l].v, s, &s.bev_vertices, &s.bev_ranges[static_cast<size_t>(l) * cells], &s.bev_margin_m);
    }
    s.main_ranges.assign(cells, {});
    s.detail_ranges.assign(cells, {});
    s.facade_ranges.assign(cells, {});
    Bin(surfaces.v, s, &s.mesh, s.main_ranges.data(), &s.mesh_margin_m);
    Bin(details.v, s, &s.mesh, s.detail_ranges.data(), &s.mesh_margin_m);
    Bin(facades.v, s, &s.mesh, s.facade_ranges.data(), &s.mesh_margin_m);
  }
};

}  // namespace

StaticScene BuildStaticScene(const map::RoadNetwork& net, const map::LanePath& path, const BevConfig& bev) {
  return SceneBuild(net, path, bev).Build();
}

std::vector<MeshVertex> CarMesh() {
  Mesh m;
  // a blob shadow first (translucent, under everything)
  m.QuadN({-0.56, -0.6, 0.01}, {0.56, -0.6, 0.01}, {0.56, 0.6, 0.01}, {-0.56, 0.6, 0.01}, {0, 0, 1},
          {0, 0, 0}, kMatShadow);
  const Color tyre{24, 24, 26};
  for (double x : {-0.31, 0.31}) m.Box(x - 0.075, x + 0.075, -0.5, 0.5, 0.0, 0.26, tyre, kMatPlain);
  const Color body{255, 255, 255};  // times the tint
  m.Box(-0.5, 0.5, -0.48, 0.48, 0.13, 0.47, body, kMatPaint);
  // cabin with a raked windscreen and rear window: glass sides, painted roof
  const std::array<V3, 8> cabin = {V3{-0.34, -0.44, 0.47}, V3{0.22, -0.44, 0.47},  V3{0.22, 0.44, 0.47},
                                   V3{-0.34, 0.44, 0.47},  V3{-0.24, -0.40, 0.93}, V3{0.06, -0.40, 0.93},
                                   V3{0.06, 0.40, 0.93},   V3{-0.24, 0.40, 0.93}};
  m.Hex(cabin, {150, 170, 185}, kMatGlass, false, kMatPaint, body);
  // lamps on the front and back faces
  const Color head{235, 235, 220}, tail{200, 20, 20};
  for (double side : {-1.0, 1.0}) {
    const double y0 = side * 0.26, y1 = side * 0.44;
    m.QuadN({0.502, std::min(y0, y1), 0.33}, {0.502, std::max(y0, y1), 0.33}, {0.502, std::max(y0, y1), 0.42},
            {0.502, std::min(y0, y1), 0.42}, {1, 0, 0}, head, kMatHeadLight);
    m.QuadN({-0.502, std::max(y0, y1), 0.33}, {-0.502, std::min(y0, y1), 0.33},
            {-0.502, std::min(y0, y1), 0.42}, {-0.502, std::max(y0, y1), 0.42}, {-1, 0, 0}, tail,
            kMatTailLight);
  }
  return m.v;
}

std::vector<MeshVertex> BoxMesh(uint8_t material) {
  Mesh m;
  m.QuadN({-0.54, -0.58, 0.01}, {0.54, -0.58, 0.01}, {0.54, 0.58, 0.01}, {-0.54, 0.58, 0.01}, {0, 0, 1},
          {0, 0, 0}, kMatShadow);
  const Color tyre{24, 24, 26};
  for (double x : {-0.36, 0.36}) m.Box(x - 0.05, x + 0.05, -0.5, 0.5, 0.0, 0.14, tyre, kMatPlain);
  m.Box(-0.5, 0.5, -0.5, 0.5, 0.1, 1.0, {255, 255, 255}, material);
  // a windscreen band and lamps at the front, lamps at the back
  m.QuadN({0.503, -0.46, 0.55}, {0.503, 0.46, 0.55}, {0.503, 0.46, 0.88}, {0.503, -0.46, 0.88}, {1, 0, 0},
          {140, 160, 175}, kMatGlass);
  for (double side : {-1.0, 1.0}) {
    const double y0 = std::min(side * 0.3, side * 0.45), y1 = std::max(side * 0.3, side * 0.45);
    m.QuadN({0.503, y0, 0.16}, {0.503, y1, 0.16}, {0.503, y1, 0.22}, {0.503, y0, 0.22}, {1, 0, 0},
            {235, 235, 220}, kMatHeadLight);
    m.QuadN({-0.503, y1, 0.16}, {-0.503, y0, 0.16}, {-0.503, y0, 0.22}, {-0.503, y1, 0.22}, {-1, 0, 0},
            {200, 20, 20}, kMatTailLight);
  }
  return m.v;
}

std::vector<MeshVertex> FarVehicleMesh() {
  Mesh m;
  m.QuadN({-0.54, -0.58, 0.01}, {0.54, -0.58, 0.01}, {0.54, 0.58, 0.01}, {-0.54, 0.58, 0.01}, {0, 0, 1},
          {0, 0, 0}, kMatShadow);
  m.Box(-0.5, 0.5, -0.5, 0.5, 0.0, 0.85, {255, 255, 255}, kMatPaint);
  return m.v;
}

std::vector<MeshVertex> PedestrianMesh() {
  Mesh m;
  m.QuadN({-0.7, -0.7, 0.01}, {0.7, -0.7, 0.01}, {0.7, 0.7, 0.01}, {-0.7, 0.7, 0.01}, {0, 0, 1}, {0, 0, 0},
          kMatShadow);
  m.Box(-0.3, 0.3, -0.32, 0.32, 0.0, 0.5, {48, 52, 74}, kMatPlain);        // legs
  m.Box(-0.38, 0.38, -0.5, 0.5, 0.5, 0.83, {255, 255, 255}, kMatPaint);    // torso (tinted)
  m.Box(-0.26, 0.26, -0.24, 0.24, 0.85, 1.0, {206, 164, 134}, kMatPlain);  // head
  return m.v;
}

std::vector<MeshVertex> LampMesh() {
  Mesh m;
  m.QuadN({0, -0.5, -0.5}, {0, 0.5, -0.5}, {0, 0.5, 0.5}, {0, -0.5, 0.5}, {1, 0, 0}, {255, 255, 255},
          kMatEmissive);
  return m.v;
}

}  // namespace roadschool::render
