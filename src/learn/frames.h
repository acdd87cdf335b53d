#pragma once
// The training set in memory: every frame of a list of episode folders, the
// camera downsampled for the student (learn/ internal).

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "roadschool/learn/student.h"

namespace roadschool::learn {

/// The BEV channels (docs/rendering.md) a student's auxiliary decoder paints: road, stop_line,
/// route, light_red, light_green, vehicle, pedestrian; each 192 x 192 channel max-pooled 4 x 4.
inline constexpr int kBevTargets = 7, kBevSize = 48, kBevPool = 4;
inline constexpr size_t kBevTargetBytes = static_cast<size_t>(kBevTargets) * kBevSize * kBevSize;  // a frame's
inline constexpr int kBevChannels[kBevTargets] = {0, 5, 6, 7, 9, 10, 11};
inline constexpr size_t kTeleBytes = static_cast<size_t>(kTeleWidth) * kTeleHeight * 3;  // a tele frame's

struct FrameSet {
  int width = 0, height = 0;      // [px] of the stored student frames
  std::vector<uint8_t> images;    // [N, H, W, 3] (empty when `compressed`)
  /// With `compressed`, the camera's frames as the episode files store them: each its HDF5 chunk
  /// (the full camera, deflated), back to back in `packed`, frame i at [packed_at[i], packed_at[i+1]);
  /// Image() inflates it (and halves it for a half-resolution student).
  bool compressed = false;
  std::vector<uint8_t> packed;
  std::vector<uint64_t> packed_at;  // [N + 1]
  std::vector<float> speed;       // [N]
  std::vector<int8_t> command;    // [N]
  std::vector<float> target;      // [N, 2]
  std::vector<float> waypoints;   // [N, kWaypoints, 2]
  std::vector<float> radar;       // [N, kRadarValues] measurements/radar (only when asked for)
  std::vector<uint8_t> tele;      // [N, kTeleHeight, kTeleWidth, 3] camera/tele (only when asked for)
  std::vector<int8_t> light;      // [N] measurements/light_ahead
  std::vector<int8_t> reason;     // [N] teacher/reason
  std::vector<float> controls;    // [N, 3] teacher/controls
  std::vector<uint8_t> bev;       // [N, kBevTargets, kBevSize, kBevSize] 0/1 (only when asked for)
  std::vector<int32_t> episode;   // [N] index into episode_files
  std::vector<int64_t> first;     // [N] the first frame of its episode
  std::vector<std::string> episode_files;
  int64_t size() const { return static_cast<int64_t>(speed.size()); }
  const uint8_t* image(int64_t i) const { return images.data() + i * width * height * 3; }
  /// Frame i, width x height x 3, into out; `scratch` holds a full frame while a compressed one is halved.
  void Image(int64_t i, uint8_t* out, std::vector<uint8_t>* scratch) const;
  /// [bytes] the camera frames' share of memory
  size_t image_bytes() const { return compressed ? packed.size() + 8 * packed_at.size() : images.size(); }
  const uint8_t* tele_image(int64_t i) const { return tele.data() + i * kTeleBytes; }
  const uint8_t* bev_target(int64_t i) const { return bev.data() + i * kBevTargetBytes; }
};

/// Reads every *.h5 episode of the folders (sorted by name, so the order is
/// the same on every machine); an entry may also be one .h5 file. At most
/// max_frames frames when > 0. Frames are stored at width x height: the camera's size
/// (copied) or half of it (Downsample2x). With `bev`, also the BEV targets of the auxiliary
/// decoder; with `radar`, the front radar's returns; with `tele`, the tele camera; with
/// `compressed`, the camera's frames stay deflated in memory (FrameSet::packed: ~10-20 KB a frame
/// against 110.6 KB). InputError naming the folder or file when one is missing or malformed.
FrameSet LoadFrames(const std::vector<std::string>& folders, int64_t max_frames, int width, int height,
                    bool bev = false, bool radar = false, bool tele = false, bool compressed = false);

}  // namespace roadschool::learn
