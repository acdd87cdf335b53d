#pragma once
// Perspective cameras mounted on the ego.

#include <string>
#include <vector>

namespace roadschool::render {

/// One camera: intrinsics and its mount on the ego (relative to the
/// footprint centre on the ground, body frame: x forward, y left, z up).
struct CameraConfig {
  std::string name = "front";
  int width_px = 256;       // [px]
  int height_px = 144;      // [px]
  double fov_deg = 90.0;    // [deg] horizontal field of view
  double x_m = 1.3;         // [m] forward of the ego centre
  double y_m = 0.0;         // [m] left of the ego centre
  double z_m = 1.5;         // [m] above the ground
  double yaw_deg = 0.0;     // [deg] left of the ego's heading
  double pitch_deg = -4.0;  // [deg] up from horizontal (negative looks down)
  double near_m = 0.3;      // [m] near clip plane
  double far_m = 300.0;     // [m] far clip plane
};

/// A named camera of the standard rig: "front" (the default), "left" and
/// "right" (on the mirrors, 60 deg out), "rear", "front_wide" (120 deg).
/// Throws InputError for another name, naming the known ones.
CameraConfig NamedCamera(const std::string& name);
/// Names of the standard cameras.
std::vector<std::string> CameraNames();
/// Parses a comma-separated list of camera names ("front,left,right").
std::vector<CameraConfig> ParseCameraRig(const std::string& names);

}  // namespace roadschool::render
