#include "roadschool/planner/style.h"

#include <cstdio>
#include <cstdlib>

#include "roadschool/core/rng.h"

namespace roadschool::planner {
namespace {

constexpr double kAssertiveGap = 0.7, kCautiousGap = 1.3;  // "random"'s two gap acceptances
constexpr double kCruiseMin = 0.80, kCruiseMax = 0.95;      // "random"'s cruise speeds, x the limit
constexpr uint64_t kStyleStream = 0x5354594C45ULL;          // "STYLE": the style's own random stream

// parses "key=value,key=value"; "" on success, else why not
std::string Parse(const std::string& spec, TeacherStyle* out) {
  size_t at = 0;
  while (at < spec.size()) {
    const size_t comma = spec.find(',', at);
    const std::string item = spec.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
    at = comma == std::string::npos ? spec.size() : comma + 1;
    const size_t eq = item.find('=');
    if (eq == std::string::npos) return "'" + item + "' is not key=value";
    const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
    if (key == "side") {
      if (value != "left" && value != "right") return "side must be left or right, not '" + value + "'";
      out->side = value;
      continue;
    }
    if (key != "gap" && key != "cruise") return "unknown key '" + key + "' (side, gap, cruise)";
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (value.empty() || *end) return key + " must be a number, not '" + value + "'";
    if (key == "gap") {
      if (!(v >= 0.3 && v <= 3.0)) return "gap must be in [0.3, 3]";
      out->gap = v;
    } else {
      if (!(v >= 0.3 && v <= 1.0)) return "cruise must be in [0.3, 1] (a share of the speed limit)";
      out->cruise = v;
    }
  }
  return "";
}

}  // namespace

std::string CheckStyleSpec(const std::string& spec) {
  if (spec.empty() || spec == "random") return "";
  TeacherStyle style;
  return Parse(spec, &style);
}

TeacherStyle DrawStyle(const std::string& spec, uint64_t seed) {
  TeacherStyle style;
  if (spec.empty()) return style;
  if (spec == "random") {
    Rng rng(seed * 0x9E3779B97F4A7C15ULL ^ kStyleStream);
    style.side = rng.Uniform() < 0.5 ? "left" : "right";
    style.gap = rng.Uniform() < 0.5 ? kAssertiveGap : kCautiousGap;
    style.cruise = rng.Uniform(kCruiseMin, kCruiseMax);
    return style;
  }
  const std::string why = Parse(spec, &style);
  if (!why.empty()) throw InputError("teacher style '" + spec + "': " + why);
  return style;
}

TeacherStyle EpisodeStyle(const sim::WorldModel& model) {
  Hasher h;
  h.Add(model.route.id);
  h.Add(static_cast<int64_t>(model.traffic.seed));
  return DrawStyle(model.route.teacher_style, h.value());
}

std::string StyleName(const TeacherStyle& s) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "side=%s,gap=%.2f,cruise=%.2f", s.side.empty() ? "default" : s.side.c_str(), s.gap,
                s.cruise);
  return buf;
}

TeacherConfig Styled(TeacherConfig c, const TeacherStyle& s) {
  if (s.side == "left") c.pass_side = PassSide::kLeft;
  if (s.side == "right") c.pass_side = PassSide::kRight;
  c.speed_fraction = s.cruise;
  c.yield_horizon_s *= s.gap;
  c.yield_clear_margin_s *= s.gap;
  c.gap_behind_min_m *= s.gap;
  c.gap_behind_s *= s.gap;
  c.gap_closing_s *= s.gap;
  c.gap_ahead_min_m *= s.gap;
  c.gap_ahead_s *= s.gap;
  return c;
}

}  // namespace roadschool::planner
