#include "roadschool/render/conditions.h"

#include "roadschool/core/types.h"
#include "roadschool/sim/scenario.h"

namespace roadschool::render {

namespace {

std::vector<Condition> MakeConditions() {
  std::vector<Condition> all;
  Condition c;

  c = {};
  c.name = "clear_noon";
  c.sky_zenith = {0.24f, 0.44f, 0.84f};
  c.sky_horizon = {0.68f, 0.80f, 0.95f};
  c.sun_color = {0.86f, 0.83f, 0.77f};
  c.sun_elevation_deg = 62;
  c.sun_azimuth_deg = 150;
  c.ambient = {0.44f, 0.48f, 0.54f};
  c.ground_bounce = {0.20f, 0.20f, 0.18f};
  c.fog_color = c.sky_horizon;
  c.fog_density_per_m = 0.0008;
  c.clouds = 0.15;
  all.push_back(c);

  c = {};
  c.name = "clear_morning";
  c.sky_zenith = {0.30f, 0.47f, 0.80f};
  c.sky_horizon = {0.88f, 0.80f, 0.70f};
  c.sun_color = {0.95f, 0.80f, 0.60f};
  c.sun_elevation_deg = 16;
  c.sun_azimuth_deg = 25;
  c.ambient = {0.36f, 0.38f, 0.45f};
  c.ground_bounce = {0.17f, 0.15f, 0.12f};
  c.fog_color = c.sky_horizon;
  c.fog_density_per_m = 0.0016;
  c.clouds = 0.2;
  all.push_back(c);

  c = {};
  c.name = "cloudy";
  c.sky_zenith = {0.56f, 0.59f, 0.63f};
  c.sky_horizon = {0.74f, 0.76f, 0.78f};
  c.sun_color = {0.16f, 0.16f, 0.16f};
  c.sun_elevation_deg = 50;
  c.sun_azimuth_deg = 120;
  c.sun_disc = false;
  c.ambient = {0.68f, 0.69f, 0.72f};
  c.ground_bounce = {0.24f, 0.24f, 0.24f};
  c.fog_color = c.sky_horizon;
  c.fog_density_per_m = 0.003;
  c.clouds = 1.0;
  all.push_back(c);

  c = {};
  c.name = "sunset";
  c.sky_zenith = {0.20f, 0.26f, 0.52f};
  c.sky_horizon = {0.98f, 0.56f, 0.30f};
  c.sun_color = {1.00f, 0.56f, 0.26f};
  c.sun_elevation_deg = 6;
  c.sun_azimuth_deg = 195;
  c.ambient = {0.30f, 0.27f, 0.32f};
  c.ground_bounce = {0.14f, 0.10f, 0.08f};
  c.fog_color = {0.90f, 0.58f, 0.38f};
  c.fog_density_per_m = 0.0018;
  c.clouds = 0.35;
  c.exposure = 1.05;
  all.push_back(c);

  c = all.back();
  c.name = "wet_sunset";
  c.ambient = {0.26f, 0.24f, 0.29f};
  c.sky_zenith = {0.24f, 0.26f, 0.42f};
  c.fog_density_per_m = 0.0035;
  c.wetness = 1.0;
  c.clouds = 0.6;
  all.push_back(c);

  c = {};
  c.name = "night";
  c.sky_zenith = {0.008f, 0.012f, 0.035f};
  c.sky_horizon = {0.04f, 0.05f, 0.09f};
  c.sun_color = {0.07f, 0.08f, 0.12f};  // moonlight
  c.sun_elevation_deg = 40;
  c.sun_azimuth_deg = 300;
  c.sun_disc = false;
  c.ambient = {0.035f, 0.04f, 0.06f};
  c.ground_bounce = {0.01f, 0.01f, 0.015f};
  c.fog_color = {0.03f, 0.035f, 0.06f};
  c.fog_density_per_m = 0.002;
  c.night = true;
  all.push_back(c);

  c = {};
  c.name = "fog";
  c.sky_zenith = {0.70f, 0.72f, 0.74f};
  c.sky_horizon = {0.74f, 0.75f, 0.76f};
  c.sun_color = {0.22f, 0.22f, 0.21f};
  c.sun_elevation_deg = 40;
  c.sun_disc = false;
  c.ambient = {0.60f, 0.61f, 0.63f};
  c.ground_bounce = {0.25f, 0.25f, 0.25f};
  c.fog_color = {0.73f, 0.74f, 0.75f};
  c.fog_density_per_m = 0.035;  // ~85 m visibility
  c.clouds = 1.0;
  all.push_back(c);

  c = {};
  c.name = "rain";
  c.sky_zenith = {0.38f, 0.40f, 0.44f};
  c.sky_horizon = {0.54f, 0.56f, 0.59f};
  c.sun_color = {0.10f, 0.10f, 0.10f};
  c.sun_elevation_deg = 45;
  c.sun_disc = false;
  c.ambient = {0.46f, 0.47f, 0.51f};
  c.ground_bounce = {0.18f, 0.18f, 0.19f};
  c.fog_color = {0.50f, 0.52f, 0.55f};
  c.fog_density_per_m = 0.012;
  c.wetness = 1.0;
  c.rain = 1.0;
  c.clouds = 1.0;
  c.exposure = 0.95;
  all.push_back(c);
  return all;
}

}  // namespace

const std::vector<Condition>& Conditions() {
  static const std::vector<Condition> all = MakeConditions();
  return all;
}

const Condition& FindCondition(std::string_view name) {
  for (const Condition& c : Conditions()) {
    if (c.name == name) return c;
  }
  std::string list;
  for (const Condition& c : Conditions()) list += (list.empty() ? "" : ", ") + c.name;
  throw InputError("unknown visual condition '" + std::string(name) + "' (one of: " + list + ")");
}

}  // namespace roadschool::render
