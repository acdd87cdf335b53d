#pragma once
// The learned privileged teacher (learn/ internal; torch: included by net.h only): a network that
// drives from the semantic BEV and the measurements, with a waypoint branch per navigation command
// (Learning by Cheating's privileged agent, Chen et al. 2019). Its latent features and its head are
// what the `latent` student matches and drives through; its whole self drives the `perception`
// student's predicted BEV. Sources and defaults: docs/students.md.

#include <torch/torch.h>

#include "frames.h"
#include "roadschool/learn/student.h"

namespace roadschool::learn {

/// The BEV teacher's latent features: what its head reads beside the measurements.
inline constexpr int64_t kTeacherLatent = 256;

/// Packed BEV cells, int16 [B, rows, cols] (PackBev's bits), to floats [B, channels, rows, cols] of 0 / 1.
inline torch::Tensor UnpackBev(const torch::Tensor& cells, int channels) {
  const torch::Tensor bits = torch::pow(2, torch::arange(channels, torch::kInt32)).view({1, channels, 1, 1});
  return cells.to(torch::kInt32).unsqueeze(1).bitwise_and(bits).ne(0).to(torch::kFloat32);
}

/// Branches [B, kCommands, K, 2] to the waypoints of each sample's command [B, K, 2]: the command
/// one-hot is the measurements' columns 3 .. 3 + kCommands (MeasurementRow).
inline torch::Tensor SelectCommand(const torch::Tensor& branches, const torch::Tensor& measurements) {
  const torch::Tensor onehot = measurements.slice(1, 3, 3 + kCommands).view({-1, kCommands, 1, 1});
  return (branches * onehot).sum(1);
}

/// The BEV (every channel, pooled as the layout says) through four or more strided convolutions
/// with batch norm (5x5/2, then 3x3/2 down to 8 x 8 or less) and a 256-unit layer: the latent
/// features; the measurements (speed, target point, command) through a 64-unit layer; both to a
/// 256-unit layer and kCommands branches of kWaypoints waypoints.
struct BevTeacherImpl : torch::nn::Module {
  BevTeacherImpl(const BevLayout& layout, int width, int measurements) : channels(layout.channels) {
    namespace nn = torch::nn;
    nn::Sequential conv;
    int64_t in = layout.channels, out = width, rows = layout.rows(), cols = layout.cols();
    for (int i = 0; i < 4 || std::max(rows, cols) > 8; ++i) {
      const int k = i == 0 ? 5 : 3;
      conv->push_back(nn::Conv2d(nn::Conv2dOptions(in, out, k).stride(2).padding(k / 2)));
      conv->push_back(nn::BatchNorm2d(out));
      conv->push_back(nn::ReLU());
      rows = (rows + 1) / 2, cols = (cols + 1) / 2;
      in = out, out = std::min<int64_t>(4 * width, 2 * out);
    }
    conv->push_back(nn::Flatten());
    encoder = register_module("encoder", conv);
    bev_fc = register_module("bev_fc", nn::Linear(in * rows * cols, kTeacherLatent));
    measurement_fc = register_module("measurement_fc", nn::Linear(measurements, 64));
    head = register_module("head", nn::Sequential(nn::Linear(kTeacherLatent + 64, 256), nn::ReLU(),
                                                  nn::Linear(256, kCommands * kWaypoints * 2)));
  }
  /// BEV floats [B, C, rows, cols] to the latent features [B, kTeacherLatent] (after a ReLU)
  torch::Tensor Latent(const torch::Tensor& bev) {
    return torch::relu(bev_fc->forward(encoder->forward(bev)));
  }
  /// latent features and scaled measurements [B, M] to every command's waypoints [B, kCommands, K, 2] in
  /// metres
  torch::Tensor Branches(const torch::Tensor& latent, const torch::Tensor& scaled_measurements) {
    const torch::Tensor m = torch::relu(measurement_fc->forward(scaled_measurements));
    return head->forward(torch::cat({latent, m}, 1)).mul(10.0).view({-1, kCommands, kWaypoints, 2});
  }
  /// the head's parameters (measurement_fc and head): what `--finetune-head` trains on
  std::vector<torch::Tensor> HeadParameters() {
    std::vector<torch::Tensor> p = measurement_fc->parameters();
    for (const torch::Tensor& t : head->parameters()) p.push_back(t);
    return p;
  }
  int channels;
  torch::nn::Sequential encoder{nullptr}, head{nullptr};
  torch::nn::Linear bev_fc{nullptr}, measurement_fc{nullptr};
};
TORCH_MODULE(BevTeacher);

/// The perception student's decoder: the camera network's joint features to the teacher's BEV
/// (logits [B, C, rows, cols]): a layer to 64 x r0 x c0 (the layout's size halved until 8 or less),
/// then twice-nearest upsamplings, each with a 3x3 convolution, batch norm and a ReLU, then 1x1 to
/// the channels. As TransFuser's BEV decoder, from the features rather than a projection.
struct BevDecoderImpl : torch::nn::Module {
  BevDecoderImpl(int64_t joint, const BevLayout& layout) {
    namespace nn = torch::nn;
    r0 = layout.rows(), c0 = layout.cols();
    int ups = 0;
    while (std::max(r0, c0) > 8 && r0 % 2 == 0 && c0 % 2 == 0) r0 /= 2, c0 /= 2, ++ups;
    fc = register_module("fc", nn::Linear(joint, 64 * r0 * c0));
    nn::Sequential up;
    int64_t w = 64;
    for (int i = 0; i < ups; ++i) {
      const int64_t next = std::max<int64_t>(16, w / 2);
      up->push_back(
          nn::Upsample(nn::UpsampleOptions().scale_factor(std::vector<double>{2, 2}).mode(torch::kNearest)));
      up->push_back(nn::Conv2d(nn::Conv2dOptions(w, next, 3).padding(1)));
      up->push_back(nn::BatchNorm2d(next));
      up->push_back(nn::ReLU());
      w = next;
    }
    up->push_back(nn::Conv2d(nn::Conv2dOptions(w, layout.channels, 1)));
    decoder = register_module("decoder", up);
  }
  torch::Tensor forward(const torch::Tensor& joint) {
    return decoder->forward(torch::relu(fc->forward(joint)).view({-1, 64, r0, c0}));
  }
  int64_t r0 = 6, c0 = 6;
  torch::nn::Linear fc{nullptr};
  torch::nn::Sequential decoder{nullptr};
};
TORCH_MODULE(BevDecoder);

}  // namespace roadschool::learn
