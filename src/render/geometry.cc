#include "geometry.h"

#include <algorithm>
#include <cmath>

namespace roadschool::render {

std::vector<Vec2> Dedup(const std::vector<Vec2>& pts) {
  std::vector<Vec2> out;
  out.reserve(pts.size());
  for (Vec2 p : pts) {
    if (out.empty() || Norm(p - out.back()) > 1e-3) out.push_back(p);
  }
  return out;
}

std::vector<Vec2> Resample(const std::vector<Vec2>& pts, double max_m) {
  std::vector<Vec2> out;
  if (pts.empty()) return out;
  out.push_back(pts[0]);
  for (size_t i = 1; i < pts.size(); ++i) {
    const Vec2 a = pts[i - 1], b = pts[i];
    const int n = std::max(1, static_cast<int>(std::ceil(Norm(b - a) / max_m)));
    for (int k = 1; k <= n; ++k) out.push_back(a + (static_cast<double>(k) / n) * (b - a));
  }
  return out;
}

std::vector<Vec2> Offset(const std::vector<Vec2>& pts, double d_m) {
  const size_t n = pts.size();
  std::vector<Vec2> out(n);
  if (n < 2) return pts;
  const auto normal = [&](size_t i) {  // left normal of segment i -> i+1
    const Vec2 t = pts[i + 1] - pts[i];
    const double len = std::max(Norm(t), 1e-9);
    return Vec2{-t.y / len, t.x / len};
  };
  for (size_t i = 0; i < n; ++i) {
    Vec2 nv;
    if (i == 0) {
      nv = normal(0);
    } else if (i == n - 1) {
      nv = normal(n - 2);
    } else {
      const Vec2 n1 = normal(i - 1), n2 = normal(i);
      Vec2 m = n1 + n2;
      const double len = Norm(m);
      if (len < 1e-6) {
        nv = n2;
      } else {
        m = (1.0 / len) * m;
        const double c = std::max(Dot(m, n1), 0.35);  // limits the mitre to ~3x
        nv = (1.0 / c) * m;
      }
    }
    out[i] = pts[i] + d_m * nv;
  }
  return out;
}

double Length(const std::vector<Vec2>& pts) {
  double s = 0.0;
  for (size_t i = 1; i < pts.size(); ++i) s += Norm(pts[i] - pts[i - 1]);
  return s;
}

std::vector<Vec2> Cut(const std::vector<Vec2>& pts, double s0_m, double s1_m) {
  std::vector<Vec2> out;
  double s = 0.0;
  for (size_t i = 1; i < pts.size(); ++i) {
    const Vec2 a = pts[i - 1], b = pts[i];
    const double len = Norm(b - a);
    const double e = s + len;
    if (e > s0_m && s < s1_m && len > 0.0) {
      const double u0 = std::clamp((s0_m - s) / len, 0.0, 1.0);
      const double u1 = std::clamp((s1_m - s) / len, 0.0, 1.0);
      if (out.empty()) out.push_back(a + u0 * (b - a));
      const Vec2 p = a + u1 * (b - a);
      if (Norm(p - out.back()) > 1e-6) out.push_back(p);
    }
    s = e;
    if (s > s1_m) break;
  }
  return out;
}

std::vector<std::vector<Vec2>> Dashes(const std::vector<Vec2>& pts, double on_m, double off_m) {
  std::vector<std::vector<Vec2>> out;
  const double total = Length(pts);
  for (double s = 0.0; s < total; s += on_m + off_m) {
    auto piece = Cut(pts, s, std::min(s + on_m, total));
    if (piece.size() >= 2 && Length(piece) > 0.05) out.push_back(std::move(piece));
  }
  return out;
}

double SignedArea2(const std::vector<Vec2>& p) {
  double a = 0.0;
  for (size_t i = 0; i < p.size(); ++i) a += Cross(p[i], p[(i + 1) % p.size()]);
  return a;
}

namespace {

bool InTriangle(Vec2 p, Vec2 a, Vec2 b, Vec2 c) {
  const double d1 = Cross(b - a, p - a), d2 = Cross(c - b, p - b), d3 = Cross(a - c, p - c);
  return d1 >= 0 && d2 >= 0 && d3 >= 0;
}

}  // namespace

void Triangulate(const std::vector<Vec2>& polygon, std::vector<Vec2>* clean, std::vector<int>* tris) {
  std::vector<Vec2> p = Dedup(polygon);
  while (p.size() > 1 && Norm(p.front() - p.back()) < 1e-3) p.pop_back();
  *clean = p;
  if (p.size() < 3) return;
  std::vector<int> idx(p.size());
  for (size_t i = 0; i < p.size(); ++i) idx[i] = static_cast<int>(i);
  if (SignedArea2(p) < 0) std::reverse(idx.begin(), idx.end());
  // ear clipping, O(n^3) worst case: junction shapes have tens of points
  int guard = 0;
  while (idx.size() > 3 && guard < 10000) {
    ++guard;
    bool clipped = false;
    const size_t n = idx.size();
    for (size_t i = 0; i < n; ++i) {
      const int ia = idx[(i + n - 1) % n], ib = idx[i], ic = idx[(i + 1) % n];
      const Vec2 a = p[ia], b = p[ib], c = p[ic];
      if (Cross(b - a, c - b) <= 1e-9) continue;  // reflex or flat
      bool empty = true;
      for (size_t k = 0; k < n && empty; ++k) {
        const int ik = idx[k];
        if (ik == ia || ik == ib || ik == ic) continue;
        if (InTriangle(p[ik], a, b, c)) empty = false;
      }
      if (!empty) continue;
      tris->insert(tris->end(), {ia, ib, ic});
      idx.erase(idx.begin() + static_cast<long>(i));
      clipped = true;
      break;
    }
    if (!clipped) break;  // degenerate: fan the rest
  }
  for (size_t i = 1; i + 1 < idx.size(); ++i) tris->insert(tris->end(), {idx[0], idx[i], idx[i + 1]});
}

double SegmentDistance(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  const auto orient = [](Vec2 p, Vec2 q, Vec2 r) { return Cross(q - p, r - p); };
  const double o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (((o1 > 0) != (o2 > 0)) && ((o3 > 0) != (o4 > 0))) return 0.0;
  const auto point_seg = [](Vec2 p, Vec2 s0, Vec2 s1) {
    const Vec2 t = s1 - s0;
    const double len2 = Dot(t, t);
    const double u = len2 > 0 ? std::clamp(Dot(p - s0, t) / len2, 0.0, 1.0) : 0.0;
    return Norm(p - (s0 + u * t));
  };
  return std::min({point_seg(a, c, d), point_seg(b, c, d), point_seg(c, a, b), point_seg(d, a, b)});
}

bool PointInPolygon(Vec2 p, const std::vector<Vec2>& poly) {
  bool inside = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2 a = poly[i], b = poly[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) inside = !inside;
  }
  return inside;
}

double SegmentPolygonDistance(Vec2 a, Vec2 b, const std::vector<Vec2>& poly) {
  if (poly.size() < 3) return 1e9;
  if (PointInPolygon(a, poly) || PointInPolygon(b, poly)) return 0.0;
  double d = 1e9;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++)
    d = std::min(d, SegmentDistance(a, b, poly[j], poly[i]));
  return d;
}

}  // namespace roadschool::render
