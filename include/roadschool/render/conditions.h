#pragma once
// Visual conditions: sky, sun, fog, wet roads, rain, night. A route's
// RouteSpec.condition names one; every name of sim::kConditions is defined.

#include <string>
#include <string_view>
#include <vector>

namespace roadschool::render {

/// A linear colour, each component in [0, 1].
struct Rgb {
  float r = 0.0f, g = 0.0f, b = 0.0f;
};

/// How the scene looks: lighting, atmosphere, road surface.
struct Condition {
  std::string name;
  Rgb sky_zenith;                 // sky colour straight up
  Rgb sky_horizon;                // sky colour at the horizon (and of the distance haze)
  Rgb sun_color;                  // direct light colour times its strength
  double sun_elevation_deg = 45;  // [deg] above the horizon
  double sun_azimuth_deg = 135;   // [deg] counter-clockwise from east (map frame)
  bool sun_disc = true;           // draw the sun in the sky
  Rgb ambient;                    // light from the sky on an upward face
  Rgb ground_bounce;              // light from below on a downward face
  Rgb fog_color;                  // colour distant things fade into
  double fog_density_per_m = 0;   // [1/m] extinction: visibility ~ 3 / density
  double wetness = 0;             // [0, 1] dark, mirror-like roads
  double rain = 0;                // [0, 1] density of rain streaks
  double clouds = 0;              // [0, 1] cloud cover drawn in the sky
  bool night = false;             // headlights, lit lamps and windows
  double exposure = 1.0;          // [-] multiplies the final colour
};

/// The condition of this name; throws InputError naming the known ones.
const Condition& FindCondition(std::string_view name);
/// Every defined condition, in the order of sim::kConditions.
const std::vector<Condition>& Conditions();

}  // namespace roadschool::render
