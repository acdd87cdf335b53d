#pragma once
// The generative students' heads (learn/ internal; torch: included by net.h only): a mixture
// density head (gmm), ACT's conditional VAE with a transformer (cvae) and Diffusion Policy's 1-D
// temporal U-Net with FiLM conditioning (diffusion). Each takes the shared encoder's features and
// the teacher's waypoints in training (a loss), and gives waypoints [B, k, K, 2] in metres when
// sampled. Sources and defaults: docs/students.md.

#include <torch/torch.h>

#include <cmath>

#include "generative.h"
#include "roadschool/learn/student.h"

namespace roadschool::learn {

/// Waypoints [m] in the heads' units: / kWaypointScale_m (the regression head's factor too).
inline constexpr double kWaypointScale_m = 10.0;
inline constexpr int kWaypointValues = 2 * kWaypoints;

/// K diagonal Gaussians over the whole future trajectory (K x 16 values) and their logits: the
/// negative log-likelihood trains it; log sigma stays in [-5, 2] (0.07 m .. 74 m).
struct GmmHeadImpl : torch::nn::Module {
  GmmHeadImpl(int64_t in, int64_t k) : k(k) {
    namespace nn = torch::nn;
    mlp = register_module("mlp", nn::Sequential(nn::Linear(in, 256), nn::ReLU(),
                                                nn::Linear(256, k * (2 * kWaypointValues + 1))));
  }
  /// means, log sigmas [B, K, kWaypoints, 2] (scaled units), logits [B, K]
  std::tuple<torch::Tensor, torch::Tensor, torch::Tensor> forward(const torch::Tensor& joint) {
    const torch::Tensor h = mlp->forward(joint);
    const int64_t b = h.size(0), n = k * kWaypointValues;
    const torch::Tensor mean = h.slice(1, 0, n).view({b, k, kWaypoints, 2});
    const torch::Tensor log_sigma = (h.slice(1, n, 2 * n).div(3.5).tanh() * 3.5 - 1.5).view({b, k, kWaypoints, 2});
    return {mean, log_sigma, h.slice(1, 2 * n)};
  }
  /// log p(waypoints) [B], in nats of the scaled units
  torch::Tensor LogLikelihood(const torch::Tensor& joint, const torch::Tensor& waypoints_m) {
    const auto [mean, log_sigma, logits] = forward(joint);
    const torch::Tensor x = waypoints_m.div(kWaypointScale_m).unsqueeze(1);  // [B, 1, K, 2]
    const torch::Tensor z = (x - mean) * torch::exp(-log_sigma);
    const torch::Tensor per = (-0.5 * z * z - log_sigma).sum({2, 3}) - 0.5 * kWaypointValues * std::log(2 * kPi);
    return torch::logsumexp(torch::log_softmax(logits, 1) + per, 1);
  }
  int64_t k;
  torch::nn::Sequential mlp{nullptr};
};
TORCH_MODULE(GmmHead);

/// ACT (Zhao et al. 2023), at this problem's size: a transformer encoder over [CLS, the observation's
/// features, the teacher's chunk of waypoints] gives q(z | a, o); a transformer over [z, the
/// measurements' and tele's features, the image's feature map as tokens] and a decoder of one learnt
/// query a waypoint predict the chunk. z = 0 (the prior's mean) when driving.
struct CvaeHeadImpl : torch::nn::Module {
  static constexpr int64_t kDim = 128, kHeads = 4, kFeedForward = 512;
  CvaeHeadImpl(int64_t joint_in, int64_t map_channels, int64_t map_tokens, int64_t extra_in, int64_t latent)
      : latent(latent) {
    namespace nn = torch::nn;
    const auto enc_layer = [] {
      return nn::TransformerEncoderLayer(nn::TransformerEncoderLayerOptions(kDim, kHeads).dim_feedforward(kFeedForward).dropout(0.1));
    };
    // q(z | a, o)
    cls = register_parameter("cls", torch::randn({1, 1, kDim}) * 0.02);
    obs_proj = register_module("obs_proj", nn::Linear(joint_in, kDim));
    action_proj = register_module("action_proj", nn::Linear(2, kDim));
    posterior_pos = register_parameter("posterior_pos", torch::randn({2 + kWaypoints, 1, kDim}) * 0.02);
    posterior = register_module("posterior", nn::TransformerEncoder(nn::TransformerEncoderOptions(enc_layer(), 2)));
    latent_out = register_module("latent_out", nn::Linear(kDim, 2 * latent));
    // p(a | z, o)
    z_proj = register_module("z_proj", nn::Linear(latent, kDim));
    map_proj = register_module("map_proj", nn::Linear(map_channels, kDim));
    extra_proj = register_module("extra_proj", nn::Linear(extra_in, kDim));
    memory_pos = register_parameter("memory_pos", torch::randn({2 + map_tokens, 1, kDim}) * 0.02);
    memory = register_module("memory", nn::TransformerEncoder(nn::TransformerEncoderOptions(enc_layer(), 2)));
    queries = register_parameter("queries", torch::randn({kWaypoints, 1, kDim}) * 0.02);
    decoder = register_module(
        "decoder", nn::TransformerDecoder(nn::TransformerDecoderOptions(
                       nn::TransformerDecoderLayer(
                           nn::TransformerDecoderLayerOptions(kDim, kHeads).dim_feedforward(kFeedForward).dropout(0.1)),
                       1)));
    action_out = register_module("action_out", nn::Linear(kDim, 2));
  }
  /// mu, logvar [B, latent] of q(z | a, o)
  std::pair<torch::Tensor, torch::Tensor> Posterior(const torch::Tensor& joint, const torch::Tensor& waypoints_m) {
    const int64_t b = joint.size(0);
    const torch::Tensor actions = action_proj->forward(waypoints_m.div(kWaypointScale_m)).transpose(0, 1);  // [K, B, D]
    const torch::Tensor tokens =
        torch::cat({cls.expand({1, b, kDim}), obs_proj->forward(joint).unsqueeze(0), actions}, 0) + posterior_pos;
    const torch::Tensor h = latent_out->forward(posterior->forward(tokens).select(0, 0));
    return {h.slice(1, 0, latent), h.slice(1, latent)};
  }
  /// the chunk [B, K, 2] in metres from z [B, latent], the image's map [B, C, HW] and the rest [B, E]
  torch::Tensor Decode(const torch::Tensor& z, const torch::Tensor& map, const torch::Tensor& extra) {
    const int64_t b = z.size(0);
    const torch::Tensor tokens = torch::cat({z_proj->forward(z).unsqueeze(0), extra_proj->forward(extra).unsqueeze(0),
                                             map_proj->forward(map.permute({2, 0, 1}))},
                                            0) +
                                 memory_pos;
    const torch::Tensor mem = memory->forward(tokens);
    const torch::Tensor out = decoder->forward(queries.expand({kWaypoints, b, kDim}), mem);
    return action_out->forward(out).transpose(0, 1).mul(kWaypointScale_m);
  }
  int64_t latent;
  torch::Tensor cls, posterior_pos, memory_pos, queries;
  torch::nn::Linear obs_proj{nullptr}, action_proj{nullptr}, latent_out{nullptr}, z_proj{nullptr}, map_proj{nullptr},
      extra_proj{nullptr}, action_out{nullptr};
  torch::nn::TransformerEncoder posterior{nullptr}, memory{nullptr};
  torch::nn::TransformerDecoder decoder{nullptr};
};
TORCH_MODULE(CvaeHead);

/// Diffusion Policy's ConditionalResidualBlock1D: two (conv k, GroupNorm 8, Mish) blocks, the first's
/// output modulated by FiLM from the condition (a scale and a bias a channel). The FiLM layers of all
/// blocks are one linear layer of the head (the same maths, one matrix product a pass: at batch 1
/// the U-Net's cost is its number of small ops).
struct FilmBlockImpl : torch::nn::Module {
  FilmBlockImpl(int64_t in, int64_t out) : out(out) {
    namespace nn = torch::nn;
    conv1 = register_module("conv1", nn::Conv1d(nn::Conv1dOptions(in, out, 5).padding(2)));
    norm1 = register_module("norm1", nn::GroupNorm(nn::GroupNormOptions(8, out)));
    conv2 = register_module("conv2", nn::Conv1d(nn::Conv1dOptions(out, out, 5).padding(2)));
    norm2 = register_module("norm2", nn::GroupNorm(nn::GroupNormOptions(8, out)));
    if (in != out) residual = register_module("residual", nn::Conv1d(nn::Conv1dOptions(in, out, 1)));
  }
  /// film: this block's scales and biases [B, 2C]
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& film) {
    torch::Tensor h = torch::mish(norm1->forward(conv1->forward(x)));
    const torch::Tensor f = film.unsqueeze(2);  // [B, 2C, 1]
    h = f.slice(1, 0, out) * h + f.slice(1, out);
    h = torch::mish(norm2->forward(conv2->forward(h)));
    return h + (residual ? residual->forward(x) : x);
  }
  int64_t out;
  torch::nn::Conv1d conv1{nullptr}, conv2{nullptr}, residual{nullptr};
  torch::nn::GroupNorm norm1{nullptr}, norm2{nullptr};
};
TORCH_MODULE(FilmBlock);

/// Diffusion Policy's ConditionalUnet1D over the waypoints (2 channels, K long), channels kDims
/// (theirs: 256/512/1024 and more; here a fourth, for one CPU core), the noise level's sinusoidal
/// embedding (kStepDim) and the observation's features as the global condition.
struct DiffusionHeadImpl : torch::nn::Module {
  static constexpr int64_t kStepDim = 64, kDims[3] = {32, 64, 128};
  DiffusionHeadImpl(int64_t cond_in, int train_steps) : schedule(SquaredCosineSchedule(train_steps)) {
    namespace nn = torch::nn;
    step_mlp = register_module("step_mlp", nn::Sequential(nn::Linear(kStepDim, 4 * kStepDim), nn::Mish(),
                                                          nn::Linear(4 * kStepDim, kStepDim)));
    const int64_t cond = kStepDim + cond_in;
    const int64_t dims[4] = {2, kDims[0], kDims[1], kDims[2]};
    const auto block = [&](nn::ModuleList& list, int64_t in, int64_t out) {
      list->push_back(FilmBlock(in, out));
      film_at.push_back(film_at.back() + 2 * out);  // its scales and biases in film_all's output
    };
    film_at.push_back(0);
    for (int i = 0; i < 3; ++i) {
      block(down, dims[i], dims[i + 1]);
      block(down, dims[i + 1], dims[i + 1]);
      if (i < 2) downsample->push_back(nn::Conv1d(nn::Conv1dOptions(dims[i + 1], dims[i + 1], 3).stride(2).padding(1)));
    }
    block(mid, kDims[2], kDims[2]);
    block(mid, kDims[2], kDims[2]);
    for (int i = 2; i >= 1; --i) {  // (dim_in, dim_out) = (dims[i], dims[i+1]) for i = 2, 1
      block(up, 2 * dims[i + 1], dims[i]);
      block(up, dims[i], dims[i]);
      upsample->push_back(nn::ConvTranspose1d(nn::ConvTranspose1dOptions(dims[i], dims[i], 4).stride(2).padding(1)));
    }
    film_all = register_module("film_all", nn::Linear(cond, film_at.back()));
    register_module("down", down), register_module("downsample", downsample), register_module("mid", mid);
    register_module("up", up), register_module("upsample", upsample);
    final_block = register_module("final_block", nn::Sequential(nn::Conv1d(nn::Conv1dOptions(kDims[0], kDims[0], 5).padding(2)),
                                                               nn::GroupNorm(nn::GroupNormOptions(8, kDims[0])), nn::Mish(),
                                                               nn::Conv1d(nn::Conv1dOptions(kDims[0], 2, 1))));
    // the waypoints' range per coordinate (Diffusion Policy's min-max normaliser to [-1, 1]), from the data
    low = register_buffer("low", torch::zeros({2}));
    high = register_buffer("high", torch::ones({2}));
  }
  /// the predicted noise [B, 2, K] of x [B, 2, K] at levels t [B] (int64)
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& t, const torch::Tensor& global) {
    const int64_t half = kStepDim / 2;
    const torch::Tensor freq = torch::exp(torch::arange(half, torch::kFloat32) * (-std::log(10000.0) / (half - 1)));
    const torch::Tensor arg = t.to(torch::kFloat32).unsqueeze(1) * freq.unsqueeze(0);
    const torch::Tensor cond = torch::cat({step_mlp->forward(torch::cat({arg.sin(), arg.cos()}, 1)), global}, 1);
    const torch::Tensor films = film_all->forward(torch::mish(cond));
    size_t n = 0;  // the blocks in order: down, mid, up
    const auto film = [&] {
      const torch::Tensor f = films.slice(1, film_at[n], film_at[n + 1]);
      ++n;
      return f;
    };
    torch::Tensor h = x;
    std::vector<torch::Tensor> skips;
    for (int i = 0; i < 3; ++i) {
      h = down[2 * i]->as<FilmBlock>()->forward(h, film());
      h = down[2 * i + 1]->as<FilmBlock>()->forward(h, film());
      skips.push_back(h);
      if (i < 2) h = downsample[i]->as<torch::nn::Conv1d>()->forward(h);
    }
    for (int i = 0; i < 2; ++i) h = mid[i]->as<FilmBlock>()->forward(h, film());
    for (int i = 0; i < 2; ++i) {
      h = torch::cat({h, skips[2 - i]}, 1);
      h = up[2 * i]->as<FilmBlock>()->forward(h, film());
      h = up[2 * i + 1]->as<FilmBlock>()->forward(h, film());
      h = upsample[i]->as<torch::nn::ConvTranspose1d>()->forward(h);
    }
    return final_block->forward(h);
  }
  /// waypoints [B, K, 2] in metres to the normalised [B, 2, K], and back
  torch::Tensor Normalise(const torch::Tensor& w) const {
    return ((w - low) / (high - low) * 2 - 1).transpose(1, 2);
  }
  torch::Tensor Denormalise(const torch::Tensor& x) const { return (x.transpose(1, 2) + 1) / 2 * (high - low) + low; }
  /// Diffusion Policy's training loss: the noise's MSE at a uniform level
  torch::Tensor Loss(const torch::Tensor& waypoints_m, const torch::Tensor& global) {
    const torch::Tensor x0 = Normalise(waypoints_m);
    const int64_t b = x0.size(0);
    const torch::Tensor t = torch::randint(0, schedule.steps(), {b}, torch::kInt64);
    const torch::Tensor noise = torch::randn_like(x0);
    const torch::Tensor a = torch::tensor(schedule.alphas_cumprod, torch::kFloat64).to(torch::kFloat32).index({t}).view({b, 1, 1});
    const torch::Tensor xt = a.sqrt() * x0 + (1 - a).sqrt() * noise;
    return torch::mse_loss(forward(xt, t, global), noise);
  }
  /// samples [B, K, 2] in metres from N(0, I) noise, by DDIM (`steps` of them) or DDPM (all levels)
  torch::Tensor Sample(const torch::Tensor& global, const std::string& sampler, int steps, torch::Generator& gen) {
    const int64_t b = global.size(0);
    torch::Tensor x = torch::randn({b, 2, kWaypoints}, gen);
    if (sampler == "ddpm") {
      for (int t = schedule.steps() - 1; t >= 0; --t) {
        const DdpmStep c = DdpmCoefficients(schedule, t);
        const torch::Tensor eps = forward(x, torch::full({b}, t, torch::kInt64), global);
        const torch::Tensor x0 = ((x - c.sqrt_one_minus_a * eps) / c.sqrt_a).clamp(-1, 1);
        x = c.c0 * x0 + c.ct * x;
        if (t > 0) x = x + c.sigma * torch::randn(x.sizes(), gen);
      }
      return Denormalise(x);
    }
    const std::vector<int> ts = DdimTimesteps(schedule.steps(), steps);
    for (size_t i = 0; i < ts.size(); ++i) {
      const DdimStep c = DdimCoefficients(schedule, ts[i], i + 1 < ts.size() ? ts[i + 1] : -1);
      const torch::Tensor eps = forward(x, torch::full({b}, ts[i], torch::kInt64), global);
      const torch::Tensor x0 = ((x - c.sqrt_one_minus_a * eps) / c.sqrt_a).clamp(-1, 1);
      x = c.sqrt_a_prev * x0 + c.sqrt_one_minus_a_prev * eps;
    }
    return Denormalise(x);
  }
  NoiseSchedule schedule;
  torch::nn::Sequential step_mlp{nullptr}, final_block{nullptr};
  torch::nn::Linear film_all{nullptr};
  std::vector<int64_t> film_at;  // block i's FiLM values are film_all's [film_at[i], film_at[i + 1])
  torch::nn::ModuleList down, downsample, mid, up, upsample;
  torch::Tensor low, high;
};
TORCH_MODULE(DiffusionHead);

}  // namespace roadschool::learn
