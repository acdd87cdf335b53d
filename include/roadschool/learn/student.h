#pragma once
// Students: image-conditioned policies that learn from the teacher's
// demonstrations (behaviour cloning, history, DAgger), and the TorchScript
// models users export from Python. libtorch is private to learn/: this header
// does not include it. Contracts and figures: docs/students.md.

#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "roadschool/core/types.h"

namespace roadschool::agents {
class Agent;
}

namespace roadschool::learn {

/// The front camera of the sensors track: the student's input as it is (`--resolution full`, the
/// default) or averaged 2 x 2 (`half`).
inline constexpr int kCameraWidth = 256, kCameraHeight = 144;
inline constexpr int kHalfWidth = kCameraWidth / 2, kHalfHeight = kCameraHeight / 2;
/// The tele camera (render's "tele": 24 deg wide, looking 5 deg up from the front camera's place):
/// the traffic lights ahead, which the front camera shows 1-2 px wide at 35 m.
inline constexpr int kTeleWidth = 128, kTeleHeight = 72;
/// Waypoints a student predicts, 0.5 s apart (the teacher's labels).
inline constexpr int kWaypoints = 8;
inline constexpr double kWaypointDt_s = 0.5;
inline constexpr int kCommands = 6;  // agents::Command
inline constexpr int kRadarValues = 2 * 9;  // agents::kRadarSectors x (range, closing speed)
inline constexpr int kMaxModes = 16;        // StudentConfig::modes at most

/// 2 x 2 box average of an RGB image (H, W even) into out (H/2, W/2, 3).
void Downsample2x(const uint8_t* rgb, int width, int height, uint8_t* out);

/// What a student is: stored whole in its checkpoint.
struct StudentConfig {
  /// how it was trained: bc | gmm | cvae | diffusion | dagger | bev-teacher | lbc | latent | perception
  std::string method = "bc";
  /// What its head is (docs/students.md): "regression" (BC's waypoints, or --modes proposals),
  /// "gmm" (a mixture of `modes` Gaussians over the trajectory), "cvae" (ACT: a conditional VAE
  /// over the chunk of waypoints, `latent` values of z), "diffusion" (Diffusion Policy: a denoiser
  /// over the waypoints, `diffusion_steps` noise levels). Checkpoints without the key: regression.
  /// The privileged teacher and its students (docs/students.md, "A learned privileged teacher"):
  /// "bev-teacher" (the BEV and the measurements to a waypoint branch per command: no camera),
  /// "branched" (lbc: the camera's network with a branch per command), "latent" (the camera's
  /// network predicts the BEV teacher's latent features and drives through the teacher's head),
  /// "perception" (the camera's network paints the BEV and the frozen BEV teacher drives on it).
  std::string head = "regression";
  /// bev-teacher: its input's layout (frames.h BevLayout, "13x192x192/max2"); latent, perception,
  /// lbc: their teacher's. Empty for the other methods.
  std::string bev_layout;
  int teacher_channels = 0;    // latent, perception: the embedded teacher's first convolution's width
  bool finetune_head = false;  // latent: the teacher's head is trained on with the student (off: frozen)
  int latent = 32;             // cvae: z's size (ACT's latent_dim)
  double kl_weight = 10.0;     // cvae: the KL term's weight in training (ACT's kl_weight)
  int diffusion_steps = 100;   // diffusion: the DDPM's noise levels in training (Diffusion Policy's)
  int history = 0;            // past frames besides the current one (p(a_t | o_{t-K..t}))
  int history_gap = 5;        // [steps] between those frames (0.25 s)
  int width = kCameraWidth, height = kCameraHeight;  // the camera's size, or half of it
  int channels = 32;          // width of the first convolution (the others scale with it)
  /// Auxiliary heads (as LBC's and TCP's): the light ahead, the teacher's reason and its
  /// intent to stop, trained alongside (they shape the features; the waypoints alone drive).
  bool aux = true;
  /// The network sees the ego speed. Without it (as Codevilla et al. 2019 advise against the
  /// "inertia" of cloned policies: the speed now predicts the speed next, so the net learns to
  /// keep going and not to look), it reads motion from the image alone; the controller still
  /// uses the speed. Checkpoints without the key had it.
  bool speed_input = true;
  /// An auxiliary decoder (as TransFuser's BEV semantics): from the joint features it paints a
  /// coarse bird's-eye map of the scene around the car (road, stop lines, route, red and green
  /// lights, vehicles, pedestrians: the teacher's BEV, kept at 48 x 48), trained alongside and
  /// never run when driving. Off by default: it did not help (docs/students.md). Checkpoints
  /// without the key had none.
  bool bev_aux = false;
  /// The network sees the front radar (agents::ReadRadar: each sector's nearest range and closing
  /// speed) beside speed, target point and command. Checkpoints without the key had none.
  bool radar = false;
  /// The network also sees the tele camera (the current frame, through an encoder of its own).
  /// Checkpoints without the key had none.
  bool tele = false;
  /// Trajectories the head proposes (1 .. kMaxModes; 1: a single regression). With more, each
  /// comes with a probability; training is winner-takes-all (the proposal nearest the teacher's
  /// learns, the probabilities learn which one that was), so that different manoeuvres stay
  /// apart instead of meeting in the middle. Checkpoints without the key had one.
  int modes = 1;
  /// The rest of the training record (data, epochs, losses, time), as text.
  std::map<std::string, std::string> info;
  int frames() const { return history + 1; }
};

/// One step's input of a student: frames oldest first, each config.height x
/// config.width x 3 RGB (config.frames() of them).
struct StudentInput {
  std::vector<const uint8_t*> frames;
  float speed_mps = 0.0f;
  int command = 0;
  float target_point[2] = {0, 0};  // [m] ego frame
  float radar[kRadarValues] = {};  // the front radar a sector at a time from the right: range [m], closing [m/s]
  const uint8_t* tele = nullptr;   // kTeleHeight x kTeleWidth x 3 RGB, now (config.tele only)
};

/// What a policy predicts for a step.
struct PolicyOutput {
  std::vector<Vec2> waypoints;     // [m] ego frame, kWaypointDt_s apart: the most probable proposal
  /// A multimodal student's proposals (config().modes of them) and their probabilities (sum 1);
  /// empty for a single regression.
  std::vector<std::vector<Vec2>> modes;
  std::vector<double> probabilities;
  /// Its own light head's probabilities of the route's next light, kLights of them in the order of
  /// LightAhead (dataset.h); empty for a model without one (TorchScript, StudentConfig::aux off).
  std::vector<double> light;
};

/// A loaded policy.
class Policy {
 public:
  virtual ~Policy() = default;
  /// Its input's size (config().width x height): the front camera as it is (a TorchScript
  /// model, which resizes itself; a `--resolution full` student) or averaged 2 x 2.
  virtual const StudentConfig& config() const = 0;
  virtual PolicyOutput Predict(const StudentInput& input) = 0;
  /// Restarts its random draws (a sampling student's: gmm with sample=1, diffusion) from seed, so
  /// that a run is the same every time; others draw nothing.
  virtual void Reseed(uint64_t seed) { (void)seed; }
};

/// A student agent's run-time settings, from `student:PATH[,PATH...][;key=value...]`
/// (docs/students.md): `sample` (gmm: 1 draws a component and a trajectory instead of the likeliest
/// component's mean), `ensemble` and `m` (cvae: ACT's temporal ensemble of chunks, weights exp(-m i);
/// ensemble=0 drives each new chunk alone), `sampler` (diffusion: ddim | ddpm), `steps` (diffusion:
/// DDIM steps, 1..its noise levels), `execute` (diffusion: steps a plan is driven before the next,
/// 1..40). Unset values are the defaults below.
struct SamplerSettings {
  bool sample = false;
  bool ensemble = true;
  double m = 0.01;               // ACT's k = 0.01
  std::string sampler = "ddim";
  int steps = 4;                 // DDIM inference steps (theirs 10 on a GPU: here 10 cost ~20 ms a plan on one core)
  int execute = 10;              // [steps] 0.5 s: one waypoint's time
  std::map<std::string, std::string> given;  // the keys as written
};

/// Splits "PATHS;k=v;..." into the paths and the settings; InputError naming an unknown key or a
/// value out of range.
SamplerSettings ParseStudentSpec(const std::string& spec, std::string* paths);
/// The settings checked against a student's head (StudentConfig::head) and noise levels:
/// InputError naming the key that does not apply to it, or is out of its range; `who` names it.
void CheckSamplerSettings(const SamplerSettings& s, const StudentConfig& student, const std::string& who);

/// A student trained here (roadschool train / dagger), sampling with `settings` (checked against
/// it). InputError naming the file if it cannot be read or is not a roadschool student.
std::unique_ptr<Policy> LoadStudent(const std::string& path, const SamplerSettings& settings = {});
/// A TorchScript module exported from Python (contract: docs/students.md).
std::unique_ptr<Policy> LoadTorchScript(const std::string& path);

/// An ensemble: every member sees the same input, the output is their mean (waypoints, and the
/// light head's probabilities when every member has one); a multimodal member gives its most
/// probable proposal. The members' inputs must agree (camera size, history, tele); InputError
/// naming the first that differs otherwise. `names` (the members' files) go into the errors.
std::unique_ptr<Policy> MakeEnsemble(std::vector<std::unique_ptr<Policy>> members,
                                     const std::vector<std::string>& names);
/// `student:` agents' models: one checkpoint, or several joined by commas (an ensemble), with
/// `settings` for each.
std::unique_ptr<Policy> LoadStudents(const std::string& paths, const SamplerSettings& settings = {});

/// One step's input of the BEV teacher: the BEV packed in its layout (PackBev, src/learn/frames.h),
/// rows x cols cells of a bit a channel, and the measurements.
struct BevTeacherInput {
  const uint16_t* cells = nullptr;
  float speed_mps = 0.0f;
  int command = 0;
  float target_point[2] = {0, 0};  // [m] ego frame
};
/// A loaded BEV teacher (privileged): its waypoints for the input's command, and in `modes` the
/// branches of every command (kCommands of them, in agents::Command's order).
class BevPolicy {
 public:
  virtual ~BevPolicy() = default;
  virtual const StudentConfig& config() const = 0;
  virtual PolicyOutput Predict(const BevTeacherInput& input) = 0;
};
/// A bev-teacher checkpoint; InputError naming the file when it is not one (another method's).
std::unique_ptr<BevPolicy> LoadBevTeacher(const std::string& path);

/// Threads of torch's intra-op pool and of OpenBLAS (1 BLAS thread under
/// torch's threads: two of each oversubscribe two cores).
void SetThreads(int n);

/// Options of roadschool train.
struct TrainOptions {
  std::vector<std::string> data;  // dataset folders (each with *.h5 episodes)
  std::string out;                // the checkpoint to write
  StudentConfig student;
  int epochs = 8;
  int batch = 64;
  double lr = 1e-3;
  uint64_t seed = 1;
  int frame_stride = 2;           // train on every n-th frame of an episode
  double val_fraction = 0.1;      // episodes held out for validation
  int threads = 2;
  int64_t max_frames = 0;         // 0: all frames
  std::string init;               // start from this checkpoint (DAgger rounds)
  /// lbc, latent, perception: the BEV teacher's checkpoint (roadschool train --method bev-teacher).
  std::string teacher;
  /// bev-teacher: its input is the data's BEV max-pooled bev_pool x bev_pool (1, 2 or 4).
  int bev_pool = 2;
  /// The camera's frames stay compressed in memory as the episode files store them (~10-20 KB a
  /// frame against 110.6 KB raw), inflated a batch at a time by the loader thread.
  bool compressed_frames = false;
};

/// One epoch of the training log.
struct EpochLog {
  int epoch = 0;
  double train_loss = 0, val_loss = 0;  // mean L1 of waypoints [m]
  double val_stop_accuracy = 0;         // the stop head's, on the validation frames (NaN without it)
  double images_per_s = 0;              // training images (forward + backward) per wall second
  double elapsed_s = 0;
  /// The BEV teacher's students: the distillation term alone, in training and on the validation
  /// frames (lbc: L1 [m] to the teacher's branches; latent: the squared distance to the teacher's
  /// latent features, a feature; perception: the BEV's binary cross-entropy). NaN for the others.
  double train_match = std::nan(""), val_match = std::nan("");
  /// perception: the predicted BEV's intersection over union a channel (cells above one half),
  /// over the validation frames (NaN for a channel set nowhere in them and never predicted).
  std::vector<double> val_iou;
};

struct TrainResult {
  std::vector<EpochLog> epochs;
  int64_t train_samples = 0, val_samples = 0, episodes = 0;
  double load_s = 0, train_s = 0;
  double batch_s = 0;                 // of train_s: waiting for the loader thread's next batch
  double loader_s = 0;                // the loader thread's time assembling batches (inflating frames)
  double dataset_mb = 0;              // in memory
  /// The BEV teacher's students: the validation before the first step (epoch 0), to compare with.
  EpochLog before;
};

using TrainProgress = std::function<void(int epoch, int64_t done, int64_t total, double loss)>;

/// Loads the data, trains, writes the checkpoint (temp + rename). InputError
/// for a bad option or unreadable data.
TrainResult Train(const TrainOptions& options, const TrainProgress& progress = {});

}  // namespace roadschool::learn

namespace roadschool::learn {

/// roadschool eval-open-loop: a student's predictions against the teacher's on held-out episodes.
struct OpenLoopOptions {
  std::vector<std::string> data;  // dataset folders or .h5 episodes (held out from training)
  std::string model;              // a checkpoint, with sampler settings: PATH[;key=value...]
  std::vector<int> ks = {1, 6};   // minADE_k / minFDE_k over k samples
  int frame_stride = 2;           // every n-th frame of an episode
  int64_t max_frames = 0;         // 0: all
  int batch = 32;
  int threads = 1;
  uint64_t seed = 1;              // the samplers' draws
};
struct OpenLoopResult {
  std::string head;
  int64_t frames = 0;
  std::vector<int> ks;
  /// [m] over the frames, the mean of the smallest of k samples' mean (ADE) and final (FDE) L2
  /// distances to the teacher's waypoints
  std::vector<double> min_ade_m, min_fde_m;
  /// gmm: the mean negative log-likelihood of the teacher's trajectory [nats, coordinates in
  /// metres]; NaN for students without a likelihood
  double nll = 0;
  double seconds = 0;
};
/// InputError for a bad option, model or data.
OpenLoopResult EvaluateOpenLoop(const OpenLoopOptions& options);

/// For benchmarks: training images per second of the student network on
/// random frames (forward, backward and an optimiser step) with `threads`.
double MeasureTrainImagesPerSecond(const StudentConfig& config, int batch, int steps, int threads);
/// Writes a student with random (seeded) parameters: benchmarks and tests of
/// the plumbing, never a result.
void WriteUntrainedStudent(const StudentConfig& config, uint64_t seed, const std::string& path);

/// The agent that drives a policy: its waypoints through the students' controller, capped at the
/// lane's speed limit, the way out of an endless wait (stopped 30 s, it creeps 1.5 s at 2 m/s;
/// up to 60 s while its own light head sees a red or amber ahead), and with `aeb` the radar's
/// emergency braking. What the agent kinds below make of a loaded policy.
/// A cvae policy drives ACT's temporal ensemble of its chunks, a diffusion policy each plan for
/// `settings.execute` steps (receding horizon), both carried along by dead reckoning from the speed
/// and the commanded steer.
std::unique_ptr<agents::Agent> MakeStudentAgent(std::unique_ptr<Policy> policy, bool aeb,
                                                const SamplerSettings& settings = {});

/// Adds the agents "student:PATH.pt" (LoadStudent), "student-aeb:PATH.pt" (the same with the
/// radar's emergency braking over its controls, agents::RadarEmergency) and "torchscript:PATH.pt"
/// (LoadTorchScript) to agents::MakeAgent. All are sensors-track agents: the front camera and
/// radar, speed, the navigation command and target point, nothing more.
/// Each uses one torch thread (an evaluation worker a core). And "bev-teacher:PATH.pt"
/// (LoadBevTeacher), a privileged-track agent: it renders the BEV of the world state and drives
/// its waypoints through the same controller.
void RegisterStudentAgents();

}  // namespace roadschool::learn
