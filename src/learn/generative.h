#pragma once
// The arithmetic of the generative students that needs no torch (learn/ internal): the diffusion
// noise schedule and its samplers' coefficients (Diffusion Policy's, through diffusers), ACT's
// temporal ensemble of overlapping chunks, the dead reckoning that carries a plan from the frame
// it was predicted in to the car's frame now, and the run-time settings of `student:` agents.
// docs/students.md gives the sources and defaults.

#include <cstdint>
#include <deque>
#include <map>
#include <string>
#include <vector>

#include "roadschool/core/types.h"
#include "roadschool/learn/student.h"

namespace roadschool::vehicle {
struct VehicleParams;
}

namespace roadschool::learn {

/// A DDPM noise schedule of T levels: beta_t and alpha-bar_t = prod_{s <= t} (1 - beta_s), t = 0..T-1.
struct NoiseSchedule {
  std::vector<double> betas, alphas_cumprod;
  int steps() const { return static_cast<int>(betas.size()); }
};

/// diffusers' "squaredcos_cap_v2" (Nichol & Dhariwal 2021's cosine schedule, Diffusion Policy's
/// choice): alpha-bar(u) = cos((u + 0.008) / 1.008 * pi / 2)^2, beta_t = min(1 - alpha-bar((t+1)/T)
/// / alpha-bar(t/T), 0.999).
NoiseSchedule SquaredCosineSchedule(int train_steps);

/// DDIM's timesteps for S inference steps of T (diffusers' DDIMScheduler, "leading" spacing,
/// steps_offset 0): t_i = i * (T / S), from i = S - 1 down to 0.
std::vector<int> DdimTimesteps(int train_steps, int inference_steps);

/// One deterministic DDIM step (eta = 0) from t to prev (prev < 0: the end, alpha-bar = 1 as
/// set_alpha_to_one): x0 = (x_t - sqrt(1 - a_t) eps) / sqrt(a_t), clipped to [-1, 1], then
/// x_prev = sqrt(a_prev) x0 + sqrt(1 - a_prev) eps.
struct DdimStep {
  double sqrt_a = 1, sqrt_one_minus_a = 0, sqrt_a_prev = 1, sqrt_one_minus_a_prev = 0;
};
DdimStep DdimCoefficients(const NoiseSchedule& s, int t, int prev);

/// One ancestral DDPM step at t (diffusers' DDPMScheduler, variance "fixed_small", clip_sample):
/// x0 as DDIM's (clipped), then x_{t-1} = c0 x0 + ct x_t + sigma z, z ~ N(0, I) (sigma = 0 at t = 0).
struct DdpmStep {
  double sqrt_a = 1, sqrt_one_minus_a = 0, c0 = 1, ct = 0, sigma = 0;
};
DdpmStep DdpmCoefficients(const NoiseSchedule& s, int t);

/// Dead reckoning of the car's pose from what a sensors-track agent knows: its speed and the steer
/// it commanded (the road wheels follow at the vehicle's rate limit), a kinematic bicycle. The
/// frame is the pose at the last Reset.
class Odometry {
 public:
  void Reset() { pose_ = {}, steer_rad_ = 0.0; }
  /// Advances dt_s at speed_mps with the steer command steer in [-1, 1] held.
  void Step(double speed_mps, double steer, double dt_s, const vehicle::VehicleParams& car);
  const Pose2& pose() const { return pose_; }

 private:
  Pose2 pose_;
  double steer_rad_ = 0.0;  // [rad] the road wheels' angle, as the vehicle model follows the command
};

/// Overlapping plans (chunks): each a list of waypoints dt_s apart (the first at dt_s) in the car's
/// frame at the pose and time it was made. ACT's temporal ensembling (Zhao et al. 2023): the plan for
/// now is, waypoint by waypoint, the mean of every kept chunk's prediction for that moment (its
/// trajectory interpolated in time, carried into the car's frame now), weighted exp(-m * i) with i = 0
/// the oldest chunk that covers it (as ACT's code: the oldest weighs most). A waypoint no chunk
/// covers ends the plan. With max_chunks 1 it is a receding horizon: the newest plan, carried along.
class ChunkEnsemble {
 public:
  ChunkEnsemble(double m, int max_chunks, double dt_s) : m_(m), max_chunks_(max_chunks), dt_s_(dt_s) {}
  void Clear() { chunks_.clear(); }
  void Add(double time_s, const Pose2& pose, std::vector<Vec2> waypoints);
  /// The plan for time_s at pose (the same frame as the chunks'): up to the newest chunk's count.
  std::vector<Vec2> Current(double time_s, const Pose2& pose) const;
  size_t size() const { return chunks_.size(); }

 private:
  struct Chunk {
    double time_s;
    Pose2 pose;
    std::vector<Vec2> waypoints;
  };
  double m_;
  size_t max_chunks_;
  double dt_s_;
  std::deque<Chunk> chunks_;  // oldest first
};

}  // namespace roadschool::learn
