#pragma once
// Teacher demonstrations: one HDF5 file per episode, readable with h5py and no
// roadschool code (schema: docs/datasets.md). Written step by step into
// chunked, extendible datasets, to a temporary file moved into place on Close,
// never over an existing file.

#include <cstdint>
#include <memory>
#include <string>

#include "roadschool/agents/agent.h"

namespace roadschool::learn {

/// The datasets' `light_ahead` (the route's next light within 50 m), which a student's light head
/// also predicts, in this order.
enum LightAhead : int8_t { kNoLight = 0, kRedLight = 1, kAmberLight = 2, kGreenLight = 3 };
inline constexpr int kLights = 4;

/// What an episode file says of itself (HDF5 attributes of the root group).
struct EpisodeMeta {
  std::string suite, route, map, condition, agent;
  uint64_t seed = 0;                                  // the episode's seed: the route's + repetition
  int repetition = 0;                                 // which run of the route (collect --repetitions)
  double dt_s = 0.05;
  int camera_width = 0, camera_height = 0;           // [px]
  int tele_width = 0, tele_height = 0;               // [px] of camera/tele (0: none recorded)
  int bev_channels = 0, bev_height = 0, bev_width = 0;
  int waypoints = 8;                                  // planned points per step
  std::string config_json;                           // the resolved collect config
  /// Known at the episode's end, written when the file is finished (EpisodeWriter::SetEnd); for
  /// analysis only, never a student input. The teacher's style this episode (planner::StyleName,
  /// "" when the route has none), and the route's events with what became of them: a JSON list of
  /// {"type", "at_m", "choice", "mode", "collided", "outcome"} (docs/datasets.md). Read back from a
  /// file written before them: both "".
  std::string teacher_style;
  std::string events_json = "[]";
};

/// One step's sample. Pointers must hold the sizes the meta declares.
struct Sample {
  const uint8_t* camera = nullptr;  // [H, W, 3] RGB
  const uint8_t* tele = nullptr;    // [tele H, W, 3] RGB, the tele camera (when the meta has one)
  const uint8_t* bev = nullptr;     // [C, H, W]
  float speed_mps = 0.0f;
  int8_t command = 0;               // agents::Command
  float target_point[2] = {0, 0};   // [m] ego frame
  /// the front radar, a sector at a time from the right: range [m], closing speed [m/s]
  float radar[2 * agents::kRadarSectors] = {};
  int8_t light_ahead = kNoLight;    // LightAhead
  float controls[3] = {0, 0, 0};    // the teacher's steer, throttle, brake
  const float* waypoints = nullptr; // [waypoints, 2] ego frame
  int8_t reason = 0;                // planner::Reason
  int8_t noise = 0;                 // 1: the executed controls were perturbed this step (collect --noise)
  int8_t driver = 0;                // whose controls were executed: 0 the teacher, 1 the student (DAgger)
};

class EpisodeWriter {
 public:
  /// Creates `path` (as a temporary beside it, PATH.tmp.PID, until Close); InputError if it cannot.
  EpisodeWriter(const std::string& path, const EpisodeMeta& meta);
  /// A writer never published leaves nothing behind (its temporary goes).
  ~EpisodeWriter();
  EpisodeWriter(const EpisodeWriter&) = delete;
  EpisodeWriter& operator=(const EpisodeWriter&) = delete;
  void Append(const Sample& sample);
  /// The meta's end fields (teacher_style, events_json), written by Finish; std::logic_error once
  /// finished.
  void SetEnd(const std::string& teacher_style, const std::string& events_json);
  /// Finish() then Publish().
  void Close();
  /// Completes the temporary file (no more Append).
  void Finish();
  /// Moves the finished file into place; InputError if `path` exists already: an episode
  /// file is never replaced.
  void Publish();
  int64_t steps() const { return steps_; }
  const std::string& path() const { return path_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_, tmp_;
  std::string teacher_style_, events_json_ = "[]";
  int64_t steps_ = 0;
  bool published_ = false;
};

/// What an episode file says of itself: its root attributes (format "roadschool episode 1"), and
/// the sizes of its datasets (camera/front, camera/tele, bev, teacher/waypoints). A file written
/// before an attribute existed reads it as empty (teacher_style and events_json ""). InputError
/// naming the file when it is not an HDF5 episode.
EpisodeMeta ReadEpisodeMeta(const std::string& path);

}  // namespace roadschool::learn
