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

/// The BEV teacher's input layout (docs/students.md): every channel of the renderer's BEV
/// (channels x height x width as the datasets' `bev` store it: 13 x 192 x 192 at 5 px/m),
/// max-pooled pool x pool, kept as one bit a channel in a uint16 a cell. Checkpoints of the BEV
/// teacher and of the students that learn from it record it as text, "13x192x192/max2".
struct BevLayout {
  int channels = 13, height = 192, width = 192, pool = 2;
  int rows() const { return height / pool; }
  int cols() const { return width / pool; }
  size_t cells() const { return static_cast<size_t>(rows()) * cols(); }
  std::string Text() const;
  bool operator==(const BevLayout& o) const {
    return channels == o.channels && height == o.height && width == o.width && pool == o.pool;
  }
};
/// "13x192x192/max2" back to a layout; false when the text is not one this build reads (channels
/// 1..16, the size divisible by the pool, pool 1, 2 or 4).
bool ParseBevLayout(const std::string& text, BevLayout* out);
/// One BEV [channels, height, width] (0 / non-zero) max-pooled into layout.cells() cells, bit c of
/// a cell set when channel c is set anywhere in it.
void PackBev(const uint8_t* bev, const BevLayout& layout, uint16_t* out);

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
  /// The whole BEV in `teacher_bev`'s layout (PackBev): [N, rows, cols] (only when asked for).
  BevLayout teacher_bev;
  std::vector<uint16_t> bev_bits;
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
  const uint16_t* bev_cells(int64_t i) const { return bev_bits.data() + i * teacher_bev.cells(); }
};

/// The *.h5 episodes of the folders (each sorted by name), or the .h5 files given; InputError naming
/// a folder that is missing or has none.
std::vector<std::string> EpisodeFiles(const std::vector<std::string>& folders);
/// The layout of the first episode's `bev` (channels x height x width) pooled `pool` x `pool`: a BEV
/// teacher's input; InputError naming the file when no layout fits it.
BevLayout DataBevLayout(const std::vector<std::string>& folders, int pool);

/// Reads every *.h5 episode of the folders (sorted by name, so the order is
/// the same on every machine); an entry may also be one .h5 file. At most
/// max_frames frames when > 0. Frames are stored at width x height: the camera's size
/// (copied) or half of it (Downsample2x). With `bev`, also the BEV targets of the auxiliary
/// decoder; with `radar`, the front radar's returns; with `tele`, the tele camera; with
/// `compressed`, the camera's frames stay deflated in memory (FrameSet::packed: ~10-20 KB a frame
/// against 110.6 KB). With `teacher_bev`, also the whole BEV in that layout (FrameSet::bev_bits; the
/// episodes' `bev` must be [N, channels, height, width] as it says); with `camera` false, no camera
/// frames (the BEV teacher's training). InputError naming the folder or file when one is missing or
/// malformed.
FrameSet LoadFrames(const std::vector<std::string>& folders, int64_t max_frames, int width, int height,
                    bool bev = false, bool radar = false, bool tele = false, bool compressed = false,
                    const BevLayout* teacher_bev = nullptr, bool camera = true);

}  // namespace roadschool::learn
