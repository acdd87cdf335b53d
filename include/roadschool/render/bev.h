#pragma once
// The bird's-eye view (BEV): an ego-centric, north-free top-down semantic
// image. The ego sits at a fixed pixel facing up; each channel is a binary
// mask (0 or 255) of one kind of thing.

#include <array>
#include <cstdint>
#include <vector>

#include "roadschool/core/types.h"
#include "roadschool/render/image.h"

namespace roadschool::render {

/// The BEV channels, in tensor order (the order is part of the dataset contract).
enum BevChannel : int {
  kBevRoad = 0,    // drivable area: car lanes and junction interiors
  kBevSidewalk,    // sidewalks (lanes for pedestrians but not cars) and walking areas
  kBevCrossing,    // pedestrian crossings
  kBevLaneSolid,   // solid lane markings: edge borders of the carriageway
  kBevLaneDashed,  // dashed lane markings: between same-direction car lanes
  kBevStopLine,    // stop and yield lines (connections with state s, w, m, =)
  kBevRoute,       // the ego's route (WorldModel::path), 2 m wide
  kBevLightRed,    // light bars at stop lines, by the state of their link
  kBevLightAmber,
  kBevLightGreen,
  kBevVehicle,     // background vehicles (and static obstacles), true footprints
  kBevPedestrian,  // pedestrians (at least 1 m square so that they show)
  kBevEgo,         // the ego's footprint
  kBevChannelCount
};

/// Channel names in tensor order: "road", "sidewalk", ...
const std::array<const char*, kBevChannelCount>& BevChannelNames();

/// Size and scale of the BEV.
struct BevConfig {
  int width_px = 192;              // [px]
  int height_px = 192;             // [px]
  double pixels_per_m = 5.0;       // [px/m]
  double ego_row_fraction = 0.75;  // ego centre at this fraction of the height from the top (sees more ahead)
  double ego_col_fraction = 0.5;   // ego centre at this fraction of the width from the left

  /// Pixel coordinates (col, row; pixel centres at +0.5) of a point in the
  /// ego's body frame (x forward, y left): forward is up, left is left.
  Vec2 BodyToPixel(Vec2 body) const {
    return {ego_col_fraction * width_px - body.y * pixels_per_m,
            ego_row_fraction * height_px - body.x * pixels_per_m};
  }
};

/// One BEV frame: channels x height x width, each 0 or 255.
struct BevImage {
  int channels = 0, height = 0, width = 0;
  std::vector<uint8_t> data;  // [C, H, W], row 0 at the top (ahead of the ego)

  uint8_t At(int channel, int row, int col) const {
    return data[(static_cast<size_t>(channel) * height + row) * width + col];
  }
};

/// A colour picture of a BEV frame, for people (videos, snapshots).
void BevToRgb(const BevImage& bev, Image* out);

}  // namespace roadschool::render
