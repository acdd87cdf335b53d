#include "roadschool/render/camera.h"


#include "roadschool/core/types.h"

namespace roadschool::render {

namespace {

std::vector<CameraConfig> StandardCameras() {
  std::vector<CameraConfig> all;
  CameraConfig c;  // front: on the roof line, looking slightly down
  all.push_back(c);
  c = {};
  c.name = "left";  // on the left mirror, looking 60 deg out
  c.x_m = 0.9;
  c.y_m = 0.95;
  c.z_m = 1.2;
  c.yaw_deg = 60.0;
  all.push_back(c);
  c.name = "right";
  c.y_m = -0.95;
  c.yaw_deg = -60.0;
  all.push_back(c);
  c = {};
  c.name = "rear";
  c.x_m = -2.5;
  c.z_m = 1.3;
  c.yaw_deg = 180.0;
  all.push_back(c);
  c = {};
  c.name = "front_wide";
  c.fov_deg = 120.0;
  all.push_back(c);
  c = {};
  c.name = "offset_left";  // the front camera moved 1 m left (recovery views)
  c.y_m = 1.0;
  all.push_back(c);
  c.name = "offset_right";
  c.y_m = -1.0;
  all.push_back(c);
  c = {};
  c.name = "tele";  // narrow, looking up: the traffic lights ahead, from ~18 m out to well past stopping distance
  c.width_px = 128;
  c.height_px = 72;
  c.fov_deg = 24.0;
  c.pitch_deg = 5.0;
  all.push_back(c);
  return all;
}

}  // namespace

std::vector<std::string> CameraNames() {
  std::vector<std::string> names;
  for (const auto& c : StandardCameras()) names.push_back(c.name);
  return names;
}

CameraConfig NamedCamera(const std::string& name) {
  for (const auto& c : StandardCameras()) {
    if (c.name == name) return c;
  }
  std::string list;
  for (const auto& n : CameraNames()) list += (list.empty() ? "" : ", ") + n;
  throw InputError("unknown camera '" + name + "' (one of: " + list + ")");
}

std::vector<CameraConfig> ParseCameraRig(const std::string& names) {
  std::vector<CameraConfig> rig;
  for (const std::string& name : SplitCommas(names)) {
    if (!name.empty()) rig.push_back(NamedCamera(name));
  }
  if (rig.empty())
    throw InputError("empty camera list '" + names + "' (give names such as front,left,right)");
  return rig;
}

}  // namespace roadschool::render
