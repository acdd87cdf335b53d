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

}  // namespace roadschool::bench
