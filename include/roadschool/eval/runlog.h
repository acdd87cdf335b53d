#pragma once
// Run logs: a compact binary record of every step of a route (ego state,
// controls, actors, lights, events), enough to re-render the run without
// re-running the agent. Format: docs/runlog.md.

#include <cstdint>
#include <cstdio>
#include <string>
#include <unordered_map>
#include <vector>

#include "roadschool/eval/criteria.h"

namespace roadschool::eval {

/// What a log says of the run as a whole.
struct RunLogHeader {
  std::string suite_file;
  std::string route;
  int repetition = 0;
  uint64_t seed = 0;
  std::string agent;
  std::string map;
  std::string condition;
  double dt_s = 0.05;
  double vehicle_length_m = 0.0, vehicle_width_m = 0.0;
  double route_length_m = 0.0;
  std::vector<std::string> light_ids;  // the order of each step's light states
};

/// One step, as logged.
struct RunLogStep {
  int64_t step = 0;
  double time_s = 0.0;
  Pose2 ego;
  double speed_mps = 0.0, steer_rad = 0.0;
  vehicle::Controls controls;
  double route_s_m = 0.0, progress_m = 0.0;
  std::vector<Actor> actors;
  std::vector<std::vector<Light>> lights;  // states, in header.light_ids order
  std::vector<Event> events;        // emitted this step (type, actor, value)
};

class RunLogWriter {
 public:
  /// Opens `path` (a temporary file beside it until Close renames it). The
  /// header is written with the first step (light ids come from it).
  RunLogWriter(const std::string& path, const RunLogHeader& header);
  ~RunLogWriter();
  void Write(const sim::WorldState& state, const Event* events, size_t n_events);
  /// Finishes the file; a log that was never closed stays a .tmp file.
  void Close();

 private:
  void Put(const void* p, size_t n);
  void WriteHeader(const sim::WorldState& first);
  std::string path_, tmp_;
  RunLogHeader header_;
  bool header_written_ = false;
  std::FILE* f_ = nullptr;
  std::vector<uint8_t> buf_;
  std::vector<char> known_;  // by handle: footprint already written
};

class RunLogReader {
 public:
  /// Opens a log; throws InputError naming the file if it is not one.
  explicit RunLogReader(const std::string& path);
  ~RunLogReader();
  const RunLogHeader& header() const { return header_; }
  /// Reads the next step; false at the end.
  bool Next(RunLogStep* step);

 private:
  void ReadHeader();
  void Get(void* p, size_t n);
  InputError Corrupt(const std::string& what) const;
  std::string path_;
  std::FILE* f_ = nullptr;
  uint64_t left_ = 0;  // bytes of the file not read yet: bounds every length read from it
  RunLogHeader header_;
  struct Footprint {
    ActorKind kind = ActorKind::kVehicle;
    double length_m = 0, width_m = 0;
  };
  std::unordered_map<int32_t, Footprint> footprints_;  // by handle (a map: a handle is not a size to allocate)
};

}  // namespace roadschool::eval
