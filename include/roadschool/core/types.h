#pragma once
// Core value types shared by every module: planar poses, errors, hashing.

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace roadschool {

inline constexpr double kPi = 3.14159265358979323846;

/// A point in the map frame (metres; x east, y north).
struct Vec2 {
  double x = 0.0;  // [m]
  double y = 0.0;  // [m]
};

inline Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
inline Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
inline Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
inline double Dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
inline double Cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
inline double Norm(Vec2 a) { return std::hypot(a.x, a.y); }

/// A planar pose: position of the body's centre and yaw (radians,
/// counter-clockwise from east), the convention of every module past traffic/.
struct Pose2 {
  double x = 0.0;        // [m]
  double y = 0.0;        // [m]
  double yaw_rad = 0.0;  // [rad] counter-clockwise from +x (east)

  Vec2 Position() const { return {x, y}; }
  Vec2 Heading() const { return {std::cos(yaw_rad), std::sin(yaw_rad)}; }
  /// Maps a point from this pose's body frame (x forward, y left) to the map.
  Vec2 ToWorld(Vec2 body) const {
    const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
    return {x + c * body.x - s * body.y, y + s * body.x + c * body.y};
  }
  /// Maps a map point into this pose's body frame.
  Vec2 ToBody(Vec2 world) const {
    const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
    const double dx = world.x - x, dy = world.y - y;
    return {c * dx + s * dy, -s * dx + c * dy};
  }
};

/// The corners of a rectangle (a footprint) centred on `centre`, in order round it.
inline std::array<Vec2, 4> RectCorners(const Pose2& centre, double length_m, double width_m) {
  const double l = 0.5 * length_m, w = 0.5 * width_m;
  return {centre.ToWorld({-l, -w}), centre.ToWorld({l, -w}), centre.ToWorld({l, w}), centre.ToWorld({-l, w})};
}

/// Whether two rectangles (corners in order round each) come closer than `gap_m` along any of
/// their axes (separating axes: 0 = they overlap).
bool RectsOverlap(const std::array<Vec2, 4>& a, const std::array<Vec2, 4>& b, double gap_m = 0.0);

/// Wraps an angle to (-pi, pi].
inline double WrapAngle(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

/// SUMO reports compass degrees (0 = north, clockwise); we use yaw in radians
/// (0 = east, counter-clockwise). These two convert between them.
inline double CompassDegToYaw(double compass_deg) {
  return WrapAngle((90.0 - compass_deg) * kPi / 180.0);
}
inline double YawToCompassDeg(double yaw_rad) {
  double deg = 90.0 - yaw_rad * 180.0 / kPi;
  deg = std::fmod(deg, 360.0);
  return deg < 0.0 ? deg + 360.0 : deg;
}

/// The shortest decimal that reads back as the same double (configs, worker arguments, options).
inline std::string NumberText(double v) {
  char buf[32];
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

/// "a,b,,c" into its fields, empty ones kept ("" is one empty field): the caller says what an
/// empty one means (skipped, or an error naming the option).
inline std::vector<std::string> SplitCommas(std::string_view text) {
  std::vector<std::string> fields;
  for (size_t from = 0;;) {
    const size_t comma = text.find(',', from);
    fields.emplace_back(text.substr(from, comma == std::string_view::npos ? comma : comma - from));
    if (comma == std::string_view::npos) return fields;
    from = comma + 1;
  }
}

/// An error a user can fix: bad input, a missing file, an unknown key.
/// The message is one line naming the file, line or key and the fix.
/// The CLI prints it and exits with code 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A 64-bit FNV-1a hash builder, used for the simulation state hash.
class Hasher {
 public:
  void Add(const void* data, size_t size) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < size; ++i) {
      h_ ^= p[i];
      h_ *= 1099511628211ULL;
    }
  }
  void Add(double v) { Add(&v, sizeof v); }
  void Add(int64_t v) { Add(&v, sizeof v); }
  void Add(std::string_view s) { Add(s.data(), s.size()); }
  uint64_t value() const { return h_; }

 private:
  uint64_t h_ = 14695981039346656037ULL;
};

}  // namespace roadschool
