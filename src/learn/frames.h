#pragma once
// The training set in memory: every frame of a list of episode folders, the
// camera downsampled for the student (learn/ internal).

#include <cstdint>
#include <string>
#include <vector>

namespace roadschool::learn {

struct FrameSet {
  int width = 0, height = 0;      // [px] of the stored student frames
  std::vector<uint8_t> images;    // [N, H, W, 3]
  std::vector<float> speed;       // [N]
  std::vector<int8_t> command;    // [N]
  std::vector<float> target;      // [N, 2]
  std::vector<float> waypoints;   // [N, kWaypoints, 2]
  std::vector<int8_t> light;      // [N] measurements/light_ahead
  std::vector<int8_t> reason;     // [N] teacher/reason
  std::vector<float> controls;    // [N, 3] teacher/controls
  std::vector<int32_t> episode;   // [N] index into episode_files
  std::vector<int64_t> first;     // [N] the first frame of its episode
  std::vector<std::string> episode_files;
  int64_t size() const { return static_cast<int64_t>(speed.size()); }
  const uint8_t* image(int64_t i) const { return images.data() + i * width * height * 3; }
};

/// Reads every *.h5 episode of the folders (sorted by name, so the order is
/// the same on every machine); an entry may also be one .h5 file. At most
/// max_frames frames when > 0. Frames are stored at width x height: the camera's size
/// (copied) or half of it (Downsample2x).
/// InputError naming the folder or file when one is missing or malformed.
FrameSet LoadFrames(const std::vector<std::string>& folders, int64_t max_frames, int width, int height);

}  // namespace roadschool::learn
