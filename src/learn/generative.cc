#include "generative.h"

#include <algorithm>
#include <cmath>

#include "roadschool/vehicle/physics.h"

namespace roadschool::learn {

NoiseSchedule SquaredCosineSchedule(int train_steps) {
  const auto alpha_bar = [](double u) {
    const double c = std::cos((u + 0.008) / 1.008 * kPi / 2.0);
    return c * c;
  };
  NoiseSchedule s;
  double prod = 1.0;
  for (int t = 0; t < train_steps; ++t) {
    const double beta =
        std::min(1.0 - alpha_bar((t + 1.0) / train_steps) / alpha_bar(static_cast<double>(t) / train_steps), 0.999);
    prod *= 1.0 - beta;
    s.betas.push_back(beta);
    s.alphas_cumprod.push_back(prod);
  }
  return s;
}

std::vector<int> DdimTimesteps(int train_steps, int inference_steps) {
  const int ratio = train_steps / inference_steps;
  std::vector<int> t;
  for (int i = inference_steps - 1; i >= 0; --i) t.push_back(i * ratio);
  return t;
}

DdimStep DdimCoefficients(const NoiseSchedule& s, int t, int prev) {
  const double a = s.alphas_cumprod.at(static_cast<size_t>(t));
  const double a_prev = prev >= 0 ? s.alphas_cumprod.at(static_cast<size_t>(prev)) : 1.0;
  return {std::sqrt(a), std::sqrt(1.0 - a), std::sqrt(a_prev), std::sqrt(1.0 - a_prev)};
}

DdpmStep DdpmCoefficients(const NoiseSchedule& s, int t) {
  const size_t i = static_cast<size_t>(t);
  const double a = s.alphas_cumprod.at(i), a_prev = t > 0 ? s.alphas_cumprod[i - 1] : 1.0;
  const double beta = s.betas[i], alpha = 1.0 - beta;
  DdpmStep d;
  d.sqrt_a = std::sqrt(a), d.sqrt_one_minus_a = std::sqrt(1.0 - a);
  // the posterior q(x_{t-1} | x_t, x0): mean c0 x0 + ct x_t, variance beta~ = (1 - a_prev) / (1 - a) beta
  d.c0 = std::sqrt(a_prev) * beta / (1.0 - a);
  d.ct = std::sqrt(alpha) * (1.0 - a_prev) / (1.0 - a);
  d.sigma = t > 0 ? std::sqrt(std::max(1e-20, (1.0 - a_prev) / (1.0 - a) * beta)) : 0.0;
  return d;
}

void Odometry::Step(double speed_mps, double steer, double dt_s, const vehicle::VehicleParams& car) {
  // the road wheels follow the command at the vehicle's rate limit (vehicle/physics.cc)
  const double cmd = std::clamp(steer, -1.0, 1.0) * car.max_steer_rad;
  const double max_delta = car.max_steer_rate_radps * dt_s;
  steer_rad_ += std::clamp(cmd - steer_rad_, -max_delta, max_delta);
  // a kinematic bicycle: yaw rate v tan(delta) / L, held over the step: the arc's chord, at the
  // midpoint heading
  const double turn = speed_mps * std::tan(steer_rad_) / car.wheelbase_m * dt_s;
  const double chord = speed_mps * dt_s * (std::abs(turn) > 1e-9 ? std::sin(turn / 2) / (turn / 2) : 1.0);
  const double mid = pose_.yaw_rad + 0.5 * turn;
  pose_.x += chord * std::cos(mid);
  pose_.y += chord * std::sin(mid);
  pose_.yaw_rad = WrapAngle(pose_.yaw_rad + turn);
}

void ChunkEnsemble::Add(double time_s, const Pose2& pose, std::vector<Vec2> waypoints) {
  chunks_.push_back({time_s, pose, std::move(waypoints)});
  while (chunks_.size() > max_chunks_) chunks_.pop_front();
}

namespace {

// a chunk's trajectory at tau [s] after it was made (tau in [0, n dt]): linear between its
// waypoints, from the car's place then (0, 0) at tau = 0; false past its last waypoint
bool At(const std::vector<Vec2>& w, double dt_s, double tau, Vec2* out) {
  const double u = tau / dt_s;  // in waypoint intervals; waypoint j (0-based) is at u = j + 1
  if (u < 0.0 || u > static_cast<double>(w.size()) + 1e-9) return false;
  const int k = std::min(static_cast<int>(std::floor(u)), static_cast<int>(w.size()) - 1);
  const Vec2 a = k == 0 ? Vec2{0.0, 0.0} : w[static_cast<size_t>(k - 1)], b = w[static_cast<size_t>(k)];
  const double f = u - k;
  *out = a + f * (b - a);
  return true;
}

}  // namespace

std::vector<Vec2> ChunkEnsemble::Current(double time_s, const Pose2& pose) const {
  std::vector<Vec2> out;
  if (chunks_.empty()) return out;
  const size_t n = chunks_.back().waypoints.size();
  for (size_t j = 0; j < n; ++j) {
    Vec2 sum{0.0, 0.0};
    double weights = 0.0;
    int i = 0;  // among the chunks that cover this moment, oldest first
    for (const Chunk& c : chunks_) {
      Vec2 p;
      if (!At(c.waypoints, dt_s_, time_s - c.time_s + dt_s_ * static_cast<double>(j + 1), &p)) continue;
      const double w = std::exp(-m_ * i++);
      sum = sum + w * pose.ToBody(c.pose.ToWorld(p));
      weights += w;
    }
    if (weights == 0.0) break;  // past every chunk's horizon
    out.push_back((1.0 / weights) * sum);
  }
  return out;
}

namespace {

double Number(const std::string& key, const std::string& v, const std::string& spec) {
  try {
    size_t used = 0;
    const double d = std::stod(v, &used);
    if (used == v.size() && std::isfinite(d)) return d;
  } catch (const std::exception&) {
  }
  throw InputError("student: '" + spec + "': " + key + "=" + v + " is not a number");
}

}  // namespace

SamplerSettings ParseStudentSpec(const std::string& spec, std::string* paths) {
  SamplerSettings s;
  const size_t semi = spec.find(';');
  *paths = spec.substr(0, semi);
  if (semi == std::string::npos) return s;
  std::string rest = spec.substr(semi + 1);
  size_t start = 0;
  while (start <= rest.size()) {
    const size_t end = std::min(rest.find(';', start), rest.size());
    const std::string item = rest.substr(start, end - start);
    start = end + 1;
    if (item.empty()) continue;
    const size_t eq = item.find('=');
    if (eq == std::string::npos) {
      throw InputError("student: '" + spec + "': '" + item + "' is not key=value (keys: sample, ensemble, m, "
                       "sampler, steps, execute)");
    }
    const std::string k = item.substr(0, eq), v = item.substr(eq + 1);
    s.given[k] = v;
    if (k == "sample" || k == "ensemble") {
      if (v != "0" && v != "1") throw InputError("student: '" + spec + "': " + k + " must be 0 or 1");
      (k == "sample" ? s.sample : s.ensemble) = v == "1";
    } else if (k == "m") {
      s.m = Number(k, v, spec);
      if (s.m < 0.0 || s.m > 10.0) throw InputError("student: '" + spec + "': m must be in [0, 10] (ACT's: 0.01)");
    } else if (k == "sampler") {
      if (v != "ddim" && v != "ddpm") throw InputError("student: '" + spec + "': sampler must be ddim or ddpm");
      s.sampler = v;
    } else if (k == "steps" || k == "execute") {
      const double d = Number(k, v, spec);
      if (d != std::floor(d) || d < 1 || d > 1000) {
        throw InputError("student: '" + spec + "': " + k + " must be a whole number >= 1");
      }
      (k == "steps" ? s.steps : s.execute) = static_cast<int>(d);
    } else {
      throw InputError("student: '" + spec + "': unknown setting '" + k +
                       "' (sample: gmm; ensemble, m: cvae; sampler, steps, execute: diffusion)");
    }
  }
  return s;
}

void CheckSamplerSettings(const SamplerSettings& s, const StudentConfig& student, const std::string& who) {
  const std::string& head = student.head;
  const int diffusion_steps = student.diffusion_steps;
  static const std::map<std::string, std::string> kOwner = {{"sample", "gmm"},       {"ensemble", "cvae"},
                                                            {"m", "cvae"},           {"sampler", "diffusion"},
                                                            {"steps", "diffusion"},  {"execute", "diffusion"}};
  for (const auto& [k, v] : s.given) {
    const std::string& owner = kOwner.at(k);
    if (owner != head) {
      throw InputError("student: " + who + " is a " + (head == "regression" ? "bc" : head) + " student; '" + k +
                       "' is a setting of " + owner + " students");
    }
  }
  if (head != "diffusion") return;
  if (s.sampler == "ddpm" && s.given.count("steps")) {
    throw InputError("student: " + who + ": steps is DDIM's; sampler=ddpm runs all " +
                     std::to_string(diffusion_steps) + " noise levels");
  }
  if (s.steps > diffusion_steps) {
    throw InputError("student: " + who + ": steps=" + std::to_string(s.steps) + " is more than its " +
                     std::to_string(diffusion_steps) + " noise levels (1.." + std::to_string(diffusion_steps) + ")");
  }
  if (s.execute > 40) {
    throw InputError("student: " + who + ": execute=" + std::to_string(s.execute) +
                     " steps is past half the plan's 4 s (1..40)");
  }
}

}  // namespace roadschool::learn
