#pragma once
// Teacher demonstrations (roadschool collect, docs/datasets.md): the dataset
// recorder (a step observer: it renders what the teacher sees and records the
// teacher's label of every state), the collect driver (noise injection, DAgger's
// mix of student and teacher), one episode, and a whole collection in worker
// processes, resumable, that never replaces an episode file.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "roadschool/agents/builtin.h"
#include "roadschool/agents/observer.h"
#include "roadschool/core/rng.h"
#include "roadschool/io/suite.h"
#include "roadschool/learn/dataset.h"
#include "roadschool/render/bev.h"
#include "roadschool/render/renderer.h"

namespace roadschool::learn {

/// What collect was asked for: the same for every episode of a dataset (saved in each episode's
/// `config` attribute and the manifest).
struct CollectConfig {
  std::string suite_file, agent = "teacher";
  int64_t max_steps = 0;                // at most this many steps an episode (0: to its end)
  int repetitions = 1;
  double noise = 0.0;                   // perturbations started a second (a probability, [0, 1])
  std::vector<std::string> conditions;  // visual conditions cycled over the episodes; empty: the route's
  std::string driver;                   // DAgger: the agent whose controls are executed (empty: the teacher)
  double beta = 0.0;                    // DAgger: the teacher's share of the driving, drawn a second at a time
  int beta_seed = 0;                    // DAgger: the round, for the draws
  /// The config as the files keep it (JSON, numbers in their shortest exact form).
  std::string Json() const;
};

/// "a,b,c" into names, each a defined visual condition; InputError naming the unknown one.
std::vector<std::string> ParseConditions(const std::string& text);

/// The visual condition of episode (route, repetition): the list cycled in episode order.
std::string ConditionOf(const CollectConfig& c, const sim::RouteSpec& route, size_t route_index, int repetition);

/// ROUTE_rep{repetition}: the episode's file name without .h5.
std::string EpisodeName(const std::string& route, int repetition);

/// The state of the route's next light within 50 m (the datasets' light_ahead).
int8_t LightAhead(const sim::WorldModel& m, const sim::WorldState& s);

/// An episode's `events` attribute: the model's events and what became of them in `state`, a JSON
/// list of {"type", "at_m", "choice", "mode", "collided", "outcome"} (docs/datasets.md).
std::string EpisodeEventsJson(const sim::WorldModel& model, const sim::WorldState& state);
/// An episode's `teacher_style` attribute: planner::StyleName of the style the route's
/// teacher_style draws for the episode's seed; "" when the route has none.
std::string EpisodeTeacherStyle(const sim::WorldModel& model);

/// Noise injection (DART; CARLA's data collection, Codevilla et al. 2018): now
/// and then, a perturbation of 0.5-1.5 s adds a steer offset (and, in half of
/// them, a throttle/brake offset) to the controls the car executes, ramped in and
/// out. Only above 2 m/s, and 1 s of clean driving after each.
class Perturber {
 public:
  static constexpr double kMinSpeed_mps = 2.0;
  static constexpr double kRamp_s = 0.25;
  static constexpr double kGap_s = 1.0;

  /// `rate`: the probability that a perturbation starts within a second of driving
  Perturber(double rate, uint64_t seed, double dt_s);
  /// The controls to execute for the teacher's `clean`; active() tells whether they differ.
  vehicle::Controls Apply(const vehicle::Controls& clean, double speed_mps);
  bool active() const { return active_; }

 private:
  void End();

  Rng rng_;
  double dt_s_, start_p_;
  double t_s_ = 0.0, duration_s_ = 0.0;  // [s] into the perturbation, and its length (0: none)
  long gap_steps_ = 0;                   // steps of clean driving still due
  double steer_ = 0.0, accel_ = 0.0;
  bool active_ = false;
};

/// The dataset as a step observer: in the act phase it renders the front camera, the tele and
/// the BEV of the state the car acts on and lets its own teacher label that state; after the
/// step it appends the sample to the episode file, which appears on OnEnd. Attached to
/// collect's episodes, or to any run of eval::RunRoute (the agent drives, the teacher labels).
class DatasetRecorder : public agents::StepObserver {
 public:
  /// Called when the episode file is complete, before it moves into place; false: it is
  /// discarded (collect's workers write their note here, and check that their parent lives).
  using BeforePublish = std::function<bool(const DatasetRecorder&, const agents::EpisodeEnd&)>;
  /// The rig it renders (RenderConfig::cameras): the front camera, then the tele.
  static constexpr size_t kFront = 0, kTele = 1;
  /// The views a dataset records (the renderer's default sizes) in `condition` ("": the route's).
  static render::RenderConfig Views(const std::string& condition);

  /// Records into `path` (an .h5 episode). `meta`: suite, agent, repetition, config; the rest
  /// (route, map, seed, sizes) is filled in from the model on OnStart. `driver`: each sample's
  /// `driver` unless SetExecuted says otherwise (0: the teacher drove, 1: another agent).
  DatasetRecorder(std::string path, EpisodeMeta meta, render::RenderConfig views, int8_t driver = 0);
  ~DatasetRecorder() override;
  void set_before_publish(BeforePublish f) { before_publish_ = std::move(f); }

  void OnStart(const sim::WorldModel& model) override;
  void BeforeAct(const sim::WorldModel& model, const sim::WorldState& state) override;
  void OnStep(const agents::StepContext& step) override;
  void OnEnd(const agents::EpisodeEnd& end) override;

  /// The teacher's label of the state being acted on (after BeforeAct).
  const vehicle::Controls& label() const { return label_; }
  /// The images of that state: the front camera, then the tele (what a student driver sees).
  const std::vector<render::Image>& cameras() const { return cameras_; }
  /// Who drove this step: `noise`, the executed controls were perturbed; `driver`, as Sample::driver.
  void SetExecuted(bool noise, int8_t driver) { noise_ = noise ? 1 : 0, driver_ = driver; }
  /// The labelling teacher and its measurements of this step (for a HUD).
  const agents::TeacherAgent& teacher() const { return teacher_; }
  const agents::Measurements& measurements() const { return measurements_; }
  int64_t frames() const { return frames_; }
  int64_t noise_frames() const { return noise_frames_; }
  int64_t student_frames() const { return student_frames_; }

 private:
  std::string path_;
  EpisodeMeta meta_;
  render::RenderConfig views_;
  int8_t default_driver_;
  BeforePublish before_publish_;
  std::unique_ptr<render::Renderer> renderer_;
  std::unique_ptr<EpisodeWriter> writer_;
  agents::TeacherAgent teacher_;
  std::unique_ptr<agents::AgentDriver> teacher_driver_;
  agents::Measurements measurements_;
  std::vector<render::Image> cameras_;  // the front camera and the tele
  render::BevImage bev_;
  std::vector<float> waypoints_;
  Sample sample_;
  vehicle::Controls label_;
  int8_t noise_ = 0, driver_ = 0;
  int64_t frames_ = 0, noise_frames_ = 0, student_frames_ = 0;
};

/// collect's driver: the teacher's label (from the recorder), perturbed by the Perturber; with a
/// student (DAgger), the student drives a second at a time unless a draw with probability
/// `beta` gives the teacher that second. Tells the recorder who drove.
class CollectDriver : public sim::Driver {
 public:
  CollectDriver(const sim::WorldModel& model, DatasetRecorder* recorder, Perturber perturber,
                std::unique_ptr<agents::Agent> student = nullptr, double beta = 1.0, uint64_t mix_seed = 0);
  ~CollectDriver() override;
  vehicle::Controls Act(const sim::WorldModel& model, const sim::WorldState& state) override;

 private:
  DatasetRecorder* recorder_;
  Perturber perturber_;
  std::unique_ptr<agents::Agent> student_;
  std::unique_ptr<agents::AgentDriver> student_driver_;
  double beta_;
  Rng mix_;
  int64_t step_ = 0, segment_steps_ = 20;  // a second at 20 Hz
  bool student_turn_ = false;
};

/// One collected episode, as its manifest entry counts it.
struct EpisodeResult {
  int64_t frames = 0, noise_frames = 0, student_frames = 0;
  std::string end;  // sim::EndReasonName
};

/// Repetition `rep` of route `route_index` into `file` (an .h5); the seed is eval's (route seed
/// + repetition), so eval's repetition k drives the same traffic. `observers` are attached too
/// (a video); `before_publish` as DatasetRecorder's.
EpisodeResult CollectEpisode(const io::Suite& suite, size_t route_index, int rep, const std::string& file,
                             const CollectConfig& config, const agents::Observers& observers = {},
                             DatasetRecorder::BeforePublish before_publish = {});

/// A whole collection (the parent of the workers).
struct CollectOptions {
  CollectConfig config;
  std::string out;         // the dataset folder
  int jobs = 1;            // worker processes at once
  bool resume = false;     // finish a stopped collect in `out`: skip its finished episodes
  std::string videos_dir;  // a video of every episode here ("": none)
  std::string exe;         // this program (workers run `exe collect ... --route R --repetition K`)
  /// A shard of a collect split over several jobs (a cluster's array job): the episodes whose
  /// index (route x repetitions + repetition, eval's) % shard_count == shard_index, written into
  /// the one folder the other shards write into; the manifest waits for `merge`.
  int shard_index = 0, shard_count = 1;
  bool merge = false;  // write the manifest of a collect whose shards are all done
};

/// Collects every route x repetition of the suite (of a shard: its episodes) into
/// `options.out`, one worker process an episode, then writes the manifest (of a shard: not, the
/// merge does). Refuses (InputError) a folder that is not new, empty, (with resume) a stopped
/// collect of the same options, or (a shard) a collect of the same options split into as many
/// shards; and a collect or shard that another process is running (a lock in the folder).
/// Returns the exit code: 0, or 1 when an episode's worker failed (the others are kept; --resume
/// collects the rest). With options.merge: MergeCollectShards.
int RunCollect(const io::Suite& suite, const CollectOptions& options);

/// The manifest of a collect split into shards, once every shard has finished: refuses
/// (InputError, nothing written) other options than the shards', a shard still running, and a
/// shard with episodes missing (named). A merged dataset is the one a single collect writes.
int MergeCollectShards(const io::Suite& suite, const CollectOptions& options);

/// A worker's episode: collects it, then writes DIR/EPISODE.done (the manifest's counts) and
/// moves the episode into place, unless `parent` (> 0) is no longer this process's parent.
/// Returns the exit code (3: the parent died, nothing published).
int RunCollectWorker(const io::Suite& suite, const CollectOptions& options, const std::string& route, int repetition,
                     int parent, const agents::Observers& observers = {});

}  // namespace roadschool::learn
