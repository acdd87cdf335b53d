#pragma once
// GAIL's parts between the run (gail.cc) and the torch plugin (gail_torch.cc), torch-free
// (learn/ internal; tests reach in): what a rollout records, and the learner that updates the
// discriminator and the policy.

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "roadschool/learn/gail.h"
#include "roadschool/learn/student.h"

namespace roadschool::learn {

/// The action: the policy's waypoints, kWaypoints x (x, y) in metres, ego frame.
inline constexpr int kGailAction = 2 * kWaypoints;

/// An episode of the policy (a worker's), a step a row; or the expert's pairs (features,
/// measurements and actions only).
struct Rollout {
  int feature_size = 0;             // F: the student's frozen image features (256, + 128 with the tele)
  int measurement_size = 0;         // M: its measurements row (MeasurementRow)
  std::vector<float> features;      // [T, F]
  std::vector<float> measurements;  // [T, M] raw (unscaled)
  std::vector<float> actions;       // [T, kGailAction] the sampled waypoints [m]
  std::vector<float> log_probs;     // [T] of the actions under the policy that drove
  std::vector<float> values;        // [T] its value head's
  std::vector<float> penalties;     // [T] the step's infractions, EnvPenalty (>= 0)
  bool truncated = false;           // cut at max_steps (not ended): its last value bootstraps
  double driving_score = 0, route_completion = 0;
  std::string route, status;  // the suite's route id; the record's status
  int64_t steps() const { return static_cast<int64_t>(actions.size() / kGailAction); }
  /// Keeps the first n steps.
  void Trim(int64_t n);
};

/// A rollout file (temp + rename); InputError naming the file when it is not one.
void WriteRollout(const std::string& path, const Rollout& r);
Rollout ReadRollout(const std::string& path);

/// The infractions of a step, events named as eval::EventName: each event of a penalty factor f
/// costs 1 - f (a pedestrian 0.5, a vehicle 0.4, a red light 0.3, a stop 0.2: the Leaderboard's
/// table), an event that fails the route 1, the others (percentages of the route) nothing.
double EnvPenalty(const std::vector<std::string>& events);

/// The discriminator and the policy (the torch plugin's), made from a BC student (a fresh run) or
/// from a saved state (a resumed run, a worker).
class GailLearner {
 public:
  virtual ~GailLearner() = default;
  virtual const StudentConfig& student() const = 0;
  virtual int feature_size() const = 0;
  virtual int measurement_size() const = 0;
  /// The expert's pairs: the frozen features of every options.expert_stride-th frame of
  /// options.data with the teacher's waypoints, read from `cache` when it holds them, else
  /// computed (with progress on stderr) and written there. InputError naming a file of the data
  /// that lacks what the student reads.
  virtual void LoadExpert(const GailOptions& options, const std::string& cache) = 0;
  /// The expert's pairs given (tests, benchmarks): features, measurements and actions of `expert`.
  virtual void SetExpert(const Rollout& expert) = 0;
  virtual int64_t expert_size() const = 0;
  /// One update on an iteration's rollouts: D (its epochs; its warm-up's while the env steps before
  /// the iteration, log->env_steps - log->steps, are fewer than d_warmup_steps), then the rewards, then PPO;
  /// the figures into `log` (D's accuracies and loss, the policy's losses, entropy, std). `seed`: the
  /// minibatches' and the expert samples' draws.
  virtual void Update(const std::vector<Rollout>& rollouts, uint64_t seed, GailIterationLog* log) = 0;
  /// Samples the policy's actions for r's features and measurements (fills actions, log_probs,
  /// values), drawing with `seed`; the policy's mean actions [T, kGailAction].
  virtual void Act(Rollout* r, uint64_t seed) = 0;
  virtual std::vector<float> Mean(const Rollout& r) = 0;
  /// The run's state in one file (temp + rename) with `meta` (strings the run keeps), and the
  /// meta of the state it was loaded from (empty for a fresh one).
  virtual void Save(const std::string& path, const std::map<std::string, std::string>& meta) = 0;
  virtual const std::map<std::string, std::string>& meta() const = 0;
  /// The policy as a student checkpoint (method gail; `info` into its config's info).
  virtual void SaveStudent(const std::string& path, const std::map<std::string, std::string>& info) = 0;
};

/// From options.init (state ""; InputError naming it unless it is a BC camera student), or from a
/// saved state (InputError naming it when it is not one).
std::unique_ptr<GailLearner> MakeGailLearner(const GailOptions& options, const std::string& state);
/// A worker's policy, from a saved state: a Policy that samples its waypoints (drawing with
/// `seed`) and appends each step to *record (features, measurements, action, log-prob, value).
std::unique_ptr<Policy> LoadGailRolloutPolicy(const std::string& state, uint64_t seed, Rollout* record);

}  // namespace roadschool::learn
