#pragma once
// Student training and inference speed, for `roadschool bench`.

#include <nlohmann/json.hpp>

#include <iosfwd>

#include "roadschool/io/suite.h"

namespace roadschool::bench {

/// learn.*: training images per second (both cores), student inference
/// milliseconds per step (one core, median), closed-loop steps per second of a
/// student driving with its camera rendered (one core), on the grid town; and
/// learn.<method>.{train_images_per_s, infer_ms, infer_ms_p99} for bc, gmm, cvae and
/// diffusion (a replanning step with its default sampler, DDIM 10 steps); and
/// learn.{bev_teacher, lbc, latent, perception}.{infer_ms, infer_ms_p99}: the BEV teacher's step
/// from its packed BEV, its camera students' from the front camera.
nlohmann::json MeasureLearn(const io::Suite& bench_suite, std::ostream& log);

/// learn.gail.{env_steps_per_s, rollout_steps_per_s, rollout_s, update_s, env_steps, jobs}: one GAIL
/// iteration of an untrained student (the shipped architecture) on the grid route, an episode of
/// 1000 steps in each of two workers (both cores), then its update; env steps a wall second of the
/// whole. `exe`: this program (the workers run `exe gail-worker`).
nlohmann::json MeasureGail(const io::Suite& bench_suite, const std::string& exe, std::ostream& log);

}  // namespace roadschool::bench
