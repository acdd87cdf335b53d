#pragma once
// The student network (learn/ internal; includes torch: keep it to model.cc
// and train.cc). An encoder in the style of the Nature DQN (8x8/4, 4x4/2,
// 3x3/2 convolutions with batch norm) over the stacked frames, a small MLP
// over speed, target point and command, and a head that regresses the
// waypoints. Inputs are normalised inside forward(), so callers pass raw
// uint8 images and SI measurements.

#include <torch/torch.h>

#include "roadschool/learn/student.h"

namespace roadschool::learn {

struct StudentNetImpl : torch::nn::Module {
  explicit StudentNetImpl(const StudentConfig& c) {
    namespace nn = torch::nn;
    const int w = c.channels;
    encoder = register_module(
        "encoder",
        nn::Sequential(nn::Conv2d(nn::Conv2dOptions(3 * c.frames(), w, 8).stride(4).padding(2)),
                       nn::BatchNorm2d(w), nn::ReLU(),
                       nn::Conv2d(nn::Conv2dOptions(w, 2 * w, 4).stride(2).padding(1)), nn::BatchNorm2d(2 * w),
                       nn::ReLU(), nn::Conv2d(nn::Conv2dOptions(2 * w, 4 * w, 3).stride(2).padding(1)),
                       nn::BatchNorm2d(4 * w), nn::ReLU(), nn::Flatten()));
    const int64_t features = encoder->forward(torch::zeros({1, 3 * c.frames(), c.height, c.width})).size(1);
    image_fc = register_module("image_fc", nn::Linear(features, 256));
    measurement_fc = register_module("measurement_fc", nn::Linear(3 + kCommands, 64));
    head = register_module("head", nn::Sequential(nn::Linear(256 + 64, 256), nn::ReLU(),
                                                  nn::Linear(256, 2 * kWaypoints)));
  }

  /// images: uint8 [B, 3F, H, W]; measurements: float [B, 3 + kCommands]
  /// (speed m/s, target x, y m, command one-hot). Returns waypoints [B, K, 2] in metres.
  torch::Tensor forward(const torch::Tensor& images, const torch::Tensor& measurements) {
    const torch::Tensor x = images.to(torch::kFloat32).div(255.0).sub(0.5);
    const torch::Tensor f = torch::relu(image_fc->forward(encoder->forward(x)));
    const torch::Tensor scale = torch::tensor({0.1f, 0.05f, 0.05f, 1.f, 1.f, 1.f, 1.f, 1.f, 1.f});
    const torch::Tensor m = torch::relu(measurement_fc->forward(measurements * scale));
    return head->forward(torch::cat({f, m}, 1)).mul(10.0).view({-1, kWaypoints, 2});
  }

  torch::nn::Sequential encoder{nullptr}, head{nullptr};
  torch::nn::Linear image_fc{nullptr}, measurement_fc{nullptr};
};
TORCH_MODULE(StudentNet);

/// Measurements row: speed, target (clamped to +-60 m), command one-hot.
inline void MeasurementRow(float speed, const float target[2], int command, float* row) {
  row[0] = speed;
  row[1] = std::clamp(target[0], -60.0f, 60.0f);
  row[2] = std::clamp(target[1], -60.0f, 60.0f);
  for (int k = 0; k < kCommands; ++k) row[3 + k] = k == command ? 1.0f : 0.0f;
}

/// Checkpoints: the network's parameters and buffers, and the config as strings.
void SaveStudent(StudentNet& net, const StudentConfig& config, const std::string& path);
StudentNet LoadStudentNet(const std::string& path, StudentConfig* config);

}  // namespace roadschool::learn
