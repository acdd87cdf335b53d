#pragma once
// The simulator as an environment, a step at a time: the C++ side of roadschool.Env
// (module.cc binds it). An episode is an eval::RouteEpisode, the loop eval's RunRoute runs, so
// an episode stepped here is scored and recorded as `roadschool eval` scores and records it.
// No pybind11 here: module.cc turns what this gives into numpy arrays and dicts.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "roadschool/agents/agent.h"
#include "roadschool/agents/builtin.h"
#include "roadschool/eval/episode.h"
#include "roadschool/io/suite.h"
#include "roadschool/render/bev.h"

namespace roadschool::python {

/// Whether an Env's episode holds this process's simulation (libsumo runs one a process).
bool ActiveEnv();

using io::DataFile;

struct EnvOptions {
  std::string suite_file;                 // e.g. "scenarios/smoke.yaml"
  std::string route;                      // a route id of the suite
  std::optional<uint64_t> seed;           // replaces the route's seed (none: the suite's)
  int repetition = 0;                     // seed + repetition, as eval's repetitions
  /// what the observation holds: camera names of the rig (front, left, right, rear,
  /// front_wide, tele), "bev" (privileged track only) and "radar"
  std::vector<std::string> sensors = {"front"};
  std::string track = "sensors";          // sensors | privileged
  std::string condition;                  // visual condition ("": the route's)
  std::string traffic;                    // empty | regular | dense ("": the route's)
  std::string rules;                      // scoring rule set ("": the default)
};

/// What the teacher would do in the current state.
struct TeacherLabel {
  vehicle::Controls controls;
  std::vector<Vec2> waypoints;  // [m] ego frame, 0.5 s apart
  std::string reason;
};

class Env {
 public:
  /// Loads the suite and checks every option; throws InputError with the CLI's messages.
  explicit Env(const EnvOptions& options);
  ~Env();

  /// A new episode (SUMO restarts), up to the act phase of its first step. `seed`: the route
  /// seed from now on (none: keep the current one).
  void Reset(std::optional<uint64_t> seed);
  /// Finishes the step with the controls (criteria, scores), then, unless the episode ended,
  /// runs the next step up to its act phase. Throws std::logic_error after the end.
  void Step(const vehicle::Controls& controls);
  /// The controls the students' controller (planner::WaypointFollower) drives waypoints with.
  vehicle::Controls FollowWaypoints(const std::vector<Vec2>& waypoints_m) const;
  /// Ends the episode (its simulation closes) without a new one: another Env may then run.
  void Close();
  bool done() const { return episode_ && episode_->done(); }
  bool started() const { return episode_ != nullptr; }

  // the current observation (after Reset or Step)
  const agents::Observation& observation() const { return *obs_; }
  /// The cameras rendered for this observation, in the rig's order (front first); their pixels
  /// may be taken (moved out).
  std::vector<render::Image>* cameras();
  const std::vector<std::string>& camera_names() const { return camera_names_; }
  /// Which of the rendered cameras the options asked for (indices into cameras()).
  const std::vector<int>& wanted_cameras() const { return wanted_cameras_; }
  /// The BEV of this observation (null unless asked for); its data may be taken.
  render::BevImage* bev() { return wants_bev_ ? &bev_ : nullptr; }
  bool wants_radar() const { return spec_.radar; }
  bool privileged() const { return spec_.privileged; }

  /// The teacher's label of the current state. The teacher starts at the first call and then
  /// plans every step (it keeps state from step to step, as when it drives).
  const TeacherLabel& Teacher();

  eval::RouteEpisode& episode() { return *episode_; }
  const sim::WorldState& state() const { return episode_->state(); }
  const EnvOptions& options() const { return options_; }
  uint64_t seed() const;
  /// The episode's record (eval's, as in a results file), once it has ended.
  eval::RouteRecord Record();

 private:
  void ObserveNow(bool begin_step);
  void PlanTeacher();

  EnvOptions options_;
  io::Suite suite_;
  int route_index_ = 0;
  agents::SensorSpec spec_;
  std::vector<std::string> camera_names_;  // rendered, in the rig's order
  std::vector<int> wanted_cameras_;
  bool wants_bev_ = false;
  std::unique_ptr<agents::Agent> agent_;  // declares the sensors; the controls come from outside
  std::unique_ptr<eval::RouteEpisode> episode_;
  const agents::Observation* obs_ = nullptr;
  struct Views;                            // the BEV renderer
  std::unique_ptr<Views> views_;
  render::BevImage bev_;
  std::unique_ptr<agents::TeacherAgent> teacher_;
  std::unique_ptr<agents::AgentDriver> teacher_driver_;
  TeacherLabel label_;
  bool label_fresh_ = false;
  std::optional<eval::RouteRecord> record_;
};

}  // namespace roadschool::python
