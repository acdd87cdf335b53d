#include "roadschool/render/bev.h"

namespace roadschool::render {

const std::array<const char*, kBevChannelCount>& BevChannelNames() {
  static const std::array<const char*, kBevChannelCount> names = {
      "road",      "sidewalk",    "crossing",    "lane_solid", "lane_dashed", "stop_line", "route",
      "light_red", "light_amber", "light_green", "vehicle",    "pedestrian",  "ego"};
  return names;
}

void BevToRgb(const BevImage& bev, Image* out) {
  out->Resize(bev.width, bev.height);
  struct Paint {
    int channel;
    uint8_t r, g, b;
    float alpha;
  };
  // painted in this order over a dark background
  static const Paint kPaint[] = {
      {kBevRoad, 72, 72, 78, 1.0f},          {kBevSidewalk, 128, 128, 122, 1.0f},
      {kBevCrossing, 170, 170, 176, 1.0f},   {kBevRoute, 40, 110, 200, 0.55f},
      {kBevLaneDashed, 200, 200, 200, 1.0f}, {kBevLaneSolid, 245, 245, 245, 1.0f},
      {kBevStopLine, 255, 255, 255, 1.0f},   {kBevLightRed, 235, 30, 30, 1.0f},
      {kBevLightAmber, 245, 180, 0, 1.0f},   {kBevLightGreen, 30, 210, 60, 1.0f},
      {kBevVehicle, 0, 190, 255, 1.0f},      {kBevPedestrian, 255, 90, 210, 1.0f},
      {kBevEgo, 255, 230, 40, 1.0f},
  };
  // channel by channel over the whole picture (the planes are contiguous)
  const size_t plane = static_cast<size_t>(bev.width) * bev.height;
  uint8_t* rgb = out->rgb.data();
  for (size_t i = 0; i < plane; ++i) {
    rgb[3 * i] = 18;
    rgb[3 * i + 1] = 22;
    rgb[3 * i + 2] = 20;
  }
  for (const Paint& p : kPaint) {
    if (p.channel >= bev.channels) continue;
    const uint8_t* mask = bev.data.data() + p.channel * plane;
    const int a = static_cast<int>(p.alpha * 256.0f);  // 8.8 fixed point
    for (size_t i = 0; i < plane; ++i) {
      if (!mask[i]) continue;
      uint8_t* px = rgb + 3 * i;
      px[0] = static_cast<uint8_t>(px[0] + ((a * (p.r - px[0])) >> 8));
      px[1] = static_cast<uint8_t>(px[1] + ((a * (p.g - px[1])) >> 8));
      px[2] = static_cast<uint8_t>(px[2] + ((a * (p.b - px[2])) >> 8));
    }
  }
}

}  // namespace roadschool::render
