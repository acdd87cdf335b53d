#pragma once
// Training batches: samples of a FrameSet as tensors (learn/ internal; torch: train.cc and
// gail_torch.cc).

#include <torch/torch.h>

#include <vector>

#include "frames.h"
#include "roadschool/learn/student.h"

namespace roadschool::learn {

/// A batch of samples as tensors: images uint8 [B, 3F, H, W], measurements (MeasurementRow), the
/// tele's uint8 [B, 3, h, w] (a tele student's), and the labels (waypoints [B, K, 2] m, light,
/// reason, stop; the BEV decoder's targets; the BEV teacher's packed cells, int16 [B, rows, cols]).
struct Batch {
  torch::Tensor images, measurements, tele, waypoints, light, reason, stop, bev, cells;
};

/// The samples idx[begin, end) of `d` for a student of config `c` (its history frames, oldest
/// first, clamped to each episode's first frame).
Batch MakeBatch(const FrameSet& d, const StudentConfig& c, const std::vector<int64_t>& idx, size_t begin,
                size_t end);

}  // namespace roadschool::learn
