#pragma once
// GAIL (generative adversarial imitation learning, Ho & Ermon 2016): a student that learns in
// closed loop to drive so that a discriminator cannot tell its (state, action) pairs from the
// teacher's. The policy is a Gaussian over the waypoints a BC student predicts (its mean: the
// student's head; a learned log-std a coordinate); the discriminator D(s, a) reads the student's
// image features (frozen: the BC encoder's), the measurements and the waypoints. Each iteration
// the policy drives episodes of the suite in worker processes, D is trained to tell the
// teacher's pairs (a collect dataset) from the policy's, and the policy is improved by PPO
// (Schulman et al. 2017) on the reward -log(1 - D(s, a)). Defaults and sources: docs/students.md.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "roadschool/io/suite.h"

namespace roadschool::learn {

/// Options of roadschool gail. Every field but `env_steps`, `iterations`, `jobs`, `threads`,
/// `resume` and `exe` decides the run's result: a run resumes only with the same ones.
struct GailOptions {
  std::string suite_file = "scenarios/train.yaml";  // the policy drives its routes, cycled
  std::vector<std::string> data;  // the teacher's demonstrations (roadschool collect folders or .h5)
  std::string init;               // the BC student the policy starts from (roadschool train --method bc)
  std::string out;                // the student checkpoint, written after every iteration
  std::string work;               // the run's folder (state, rollouts); "": OUT without .pt + "_gail"
  int64_t env_steps = 200000;     // [steps] the run ends once its rollouts have driven this many
  int iterations = 0;             // and after this many iterations (0: no limit)
  int episodes = 4;               // rollout episodes an iteration (routes cycled, a new seed each round)
  int64_t max_steps = 0;          // [steps] an episode at most (0: to its route's end)
  int jobs = 2;                   // rollout worker processes at once
  double env_reward = 0.0;        // W: the reward also has -W x each step's infractions (EnvPenalty); 0: off
  double init_std_m = 0.25;       // [m] the policy's standard deviation a waypoint coordinate at the start
  // PPO (Schulman et al. 2017; Stable-Baselines3's defaults)
  double gamma = 0.99;         // discount a step (20 Hz: a horizon of ~5 s)
  double gae_lambda = 0.95;    // GAE's lambda
  double clip = 0.2;           // the ratio's clip range
  double lr = 3e-4;            // Adam's learning rate of the value head and the log-std
  double head_lr = 1e-5;       // and of the student's layers above its image features (pretrained)
  int ppo_epochs = 10;         // passes over an iteration's steps
  int minibatch = 64;          // steps a gradient step
  double value_coef = 0.5;     // the value loss's weight
  double entropy_coef = 0.0;   // the entropy bonus's weight
  double max_grad_norm = 0.5;  // gradients clipped to this norm
  double target_kl = 0.0;      // > 0: an update stops once a minibatch's approximate KL passes 1.5 x this
  // the discriminator (Ho & Ermon's two hidden layers of 100 tanh units; Kostrikov's GAIL: Adam at
  // 1e-3, 5 epochs an iteration, 100 in its first 10 updates of 2048 steps (its warm-up: here the
  // iterations that start before 20480 env steps), batches of 128, a gradient penalty of 10)
  double d_lr = 1e-3;
  int d_epochs = 5;
  int64_t d_warmup_steps = 20480;
  int d_warmup_epochs = 100;
  int d_batch = 128;
  double grad_penalty = 10.0;
  int expert_stride = 2;          // every n-th frame of the demonstrations is an expert pair
  int64_t max_expert_frames = 0;  // at most this many expert pairs (0: all)
  uint64_t seed = 1;              // the policy's noise, the minibatches
  int threads = 2;                // torch threads computing the expert's features (the updates use one,
                                  // the workers one each)
  bool resume = false;            // refuse to start unless the work folder holds a run to resume
  std::string exe;                // this program (workers run `exe gail-worker ...`)
};

/// One iteration of a GAIL run: a row of its CSV.
struct GailIterationLog {
  int iteration = 0;
  int64_t env_steps = 0;     // [steps] of the run's rollouts so far, this iteration's included
  int64_t steps = 0;         // [steps] this iteration's
  int episodes = 0;          // this iteration's that ran (failed workers left out)
  double mean_ds = 0;        // the mean driving score of this iteration's episodes (0-100)
  double mean_rc = 0;        // their mean route completion (0-100)
  double d_acc_expert = 0;   // D's accuracy on expert pairs after its update (D > 1/2), 0-1
  double d_acc_policy = 0;   // on this iteration's policy pairs (D < 1/2)
  double d_loss = 0;         // D's binary cross-entropy (mean over its steps)
  double policy_loss = 0;    // PPO's clipped surrogate (mean over its steps)
  double value_loss = 0;     // the value head's squared error (normalised returns)
  double entropy = 0;        // [nats] the policy's entropy after the update (16 coordinates)
  double mean_reward = 0;    // -log(1 - D) a step, before any env reward or normalisation
  double std_m = 0;          // [m] the mean standard deviation a coordinate after the update
  double approx_kl = 0;      // the update's approximate KL (Stable-Baselines3's estimate)
  double clip_fraction = 0;  // the share of steps whose ratio was clipped
  double rollout_s = 0, update_s = 0, elapsed_s = 0;  // [s] wall: rollouts, update, the run so far
};

/// The runs' CSV (a header and a row an iteration), and back (InputError naming `source`).
std::string GailCsv(const std::vector<GailIterationLog>& logs);
std::vector<GailIterationLog> ParseGailCsv(const std::string& text, const std::string& source);

/// Called after every iteration with every iteration of the run so far (a resumed run's earlier
/// ones too): the CLI writes the CSV and the learning curve.
using GailReport = std::function<void(const std::vector<GailIterationLog>& logs)>;

/// The whole run: refuses (InputError, exit 2) a bad option, no expert data, an --init that is not
/// a BC camera student, a work folder holding another run (or none, with `resume`) or a run that
/// another process holds; resumes a run from its last saved iteration. Writes OUT (a student
/// checkpoint that `student:OUT` drives: the policy's mean) and the work folder's state (temp +
/// rename, one file: the commit of an iteration) after every iteration. Returns the exit code.
int RunGail(const GailOptions& options, const GailReport& report = {});

/// A rollout worker's episode (roadschool gail-worker): the policy of the state file drives route
/// `route_index` of the suite (seed + `repetition`), sampling its waypoints with `noise_seed`, for
/// at most `max_steps`; the steps go to `out` (temp + rename). Returns the exit code.
struct GailWorkerOptions {
  std::string suite_file, state, out;
  int route_index = 0, repetition = 0, index = 0;
  int64_t max_steps = 0;
  uint64_t noise_seed = 0;
};
int RunGailWorker(const GailWorkerOptions& options);

/// For benchmarks: one GAIL iteration of an untrained student of the default architecture, `jobs`
/// episodes of `steps` steps each on route `route_id` of the suite in `jobs` workers, then the
/// update (the rollouts standing in for the expert's pairs: speed does not depend on them).
struct GailThroughput {
  int jobs = 0;
  int64_t env_steps = 0;
  double rollout_s = 0, update_s = 0;
  double env_steps_per_s = 0;      // env steps / (rollouts + update)
  double rollout_steps_per_s = 0;  // env steps / rollouts
};
GailThroughput MeasureGailThroughput(const io::Suite& suite, const std::string& route_id,
                                     const std::string& exe, int jobs, int64_t steps);

}  // namespace roadschool::learn
