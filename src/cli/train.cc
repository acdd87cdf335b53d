// roadschool train: behaviour cloning of teacher demonstrations into a student
// checkpoint, with its CSV log and loss curve (docs/students.md).

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <vector>

#include "roadschool/core/timer.h"
#include "roadschool/io/image.h"
#include "roadschool/learn/student.h"
#include "verbs.h"

namespace roadschool::cli {
namespace fs = std::filesystem;

std::string Replace(const std::string& path, const std::string& suffix) {
  return (fs::path(path).parent_path() / fs::path(path).stem()).string() + suffix;
}

void AddTrainOptions(CLI::App* c, learn::TrainOptions* o) {
  c->add_option_function<std::string>(
       "--method",
       [o](const std::string& m) {
         o->student.method = m;
         o->student.head = m == "bc" ? "regression" : m == "lbc" ? "branched" : m;
       },
       "bc (waypoint regression), gmm (mixture density), cvae (ACT), diffusion (Diffusion Policy); bev-teacher "
       "(privileged: from the BEV); lbc, latent, perception (camera students of a bev-teacher, --teacher)")
      ->check(CLI::IsMember({"bc", "gmm", "cvae", "diffusion", "bev-teacher", "lbc", "latent", "perception"}))
      ->default_str("bc");
  c->add_option("--epochs", o->epochs, "passes over the training frames")->capture_default_str();
  c->add_option("--batch", o->batch, "samples a step")->capture_default_str();
  c->add_option("--lr", o->lr, "AdamW learning rate (cosine schedule)")->capture_default_str();
  c->add_option("--seed", o->seed, "initialisation and shuffling")->capture_default_str();
  c->add_option("--history", o->student.history, "past frames besides the current one")->capture_default_str();
  c->add_option("--history-gap", o->student.history_gap, "steps between history frames")->capture_default_str();
  c->add_option("--speed-input", o->student.speed_input, "the network sees the ego speed (1) or not (0)")
      ->capture_default_str();
  c->add_option("--bev-aux", o->student.bev_aux,
                "train an auxiliary decoder of the bird's-eye view alongside (1) or not (0)")
      ->capture_default_str();
  c->add_option("--radar", o->student.radar, "the network sees the front radar's returns (1) or not (0)")
      ->capture_default_str();
  c->add_option("--tele", o->student.tele,
                "the network also sees the narrow tele camera, for the traffic lights ahead (1) or not (0)")
      ->capture_default_str();
  c->add_option("--modes", o->student.modes,
                "bc: trajectories the head proposes, each with a probability (1: a single regression); "
                "gmm: the mixture's components (default 6)")
      ->capture_default_str();
  c->add_option("--latent", o->student.latent, "cvae: the size of z (ACT's latent_dim)")->capture_default_str();
  c->add_option("--kl-weight", o->student.kl_weight, "cvae: the KL term's weight (ACT's kl_weight)")
      ->capture_default_str();
  c->add_option("--diffusion-steps", o->student.diffusion_steps,
                "diffusion: noise levels of the DDPM in training (Diffusion Policy's 100)")
      ->capture_default_str();
  c->add_option("--teacher", o->teacher,
                "lbc, latent, perception: the BEV teacher's checkpoint (roadschool train --method bev-teacher)");
  c->add_option("--finetune-head", o->student.finetune_head,
                "latent: train the teacher's head on with the student (1) or keep it frozen (0)")
      ->capture_default_str();
  c->add_option("--bev-pool", o->bev_pool, "bev-teacher: the BEV max-pooled n x n (1, 2 or 4) as its input")
      ->capture_default_str();
  c->add_option("--channels", o->student.channels, "width of the first convolution")->capture_default_str();
  c->add_option_function<std::string>(
       "--resolution",
       [o](const std::string& r) {
         const bool full = r == "full";
         o->student.width = full ? learn::kCameraWidth : learn::kHalfWidth;
         o->student.height = full ? learn::kCameraHeight : learn::kHalfHeight;
       },
       "the camera image as it is (full, 256 x 144) or averaged 2 x 2 (half, 128 x 72)")
      ->check(CLI::IsMember({"half", "full"}))
      ->default_str("full");
  c->add_option("--frame-stride", o->frame_stride, "train on every n-th frame")->capture_default_str();
  c->add_option("--val-fraction", o->val_fraction, "episodes held out for validation")->capture_default_str();
  c->add_option("--max-frames", o->max_frames, "at most this many frames (0: all)")->capture_default_str();
  c->add_option_function<std::string>(
       "--frames", [o](const std::string& f) { o->compressed_frames = f == "compressed"; },
       "camera frames in memory: raw (110.6 KB a frame) or compressed as the episode files keep them "
       "(~10-20 KB, inflated by the loader thread)")
      ->check(CLI::IsMember({"raw", "compressed"}))
      ->default_str("raw");
  c->add_option("--threads", o->threads, "torch threads")->capture_default_str();
}

void ResolveMethod(const CLI::App* c, learn::TrainOptions* o) {
  // the options that belong to some methods only, and the methods they belong to
  static const std::vector<std::pair<std::string, std::vector<std::string>>> kOwners = {
      {"--modes", {"bc", "gmm"}},
      {"--latent", {"cvae"}},
      {"--kl-weight", {"cvae"}},
      {"--diffusion-steps", {"diffusion"}},
      {"--teacher", {"lbc", "latent", "perception"}},
      {"--finetune-head", {"latent"}},
      {"--bev-pool", {"bev-teacher"}},
  };
  const std::string method = o->student.method;
  for (const auto& [option, methods] : kOwners) {
    if (c->count(option) == 0 || std::find(methods.begin(), methods.end(), method) != methods.end()) continue;
    std::string list;
    for (const std::string& m : methods) list += (list.empty() ? "" : ", ") + m;
    throw InputError(c->get_name() + ": " + option + " does not apply to --method " + method + " (it is an option of " +
                     list + ")");
  }
  // the methods' own defaults where the option was not given (docs/students.md)
  if (method == "gmm" && c->count("--modes") == 0) o->student.modes = 6;
  if (method != "bc" && method != "gmm") o->student.modes = 1;
  if (method == "bev-teacher") o->student.aux = false;  // no light, reason or stop heads: the BEV shows them
}

// a stage-2 student's distillation on the validation frames, before and after; a perception
// student's IoU a BEV channel
void PrintDistillation(const learn::TrainResult& r) {
  const learn::EpochLog& e = r.epochs.back();
  if (!std::isfinite(e.val_match) && !std::isfinite(e.train_match)) return;
  std::printf("  distillation term: train %.4f, validation %.4f (%.4f before training)\n", e.train_match, e.val_match,
              r.before.val_match);
  if (e.val_iou.empty()) return;
  static const char* const kNames[] = {"road", "sidewalk", "crossing", "lane_solid", "lane_dashed", "stop_line",
                                       "route", "light_red", "light_amber", "light_green", "vehicle", "pedestrian",
                                       "ego"};  // render/bev.h's order
  std::string line = "  validation IoU a BEV channel (before training):";
  char buf[96];
  for (size_t c = 0; c < e.val_iou.size(); ++c) {
    const double b = c < r.before.val_iou.size() ? r.before.val_iou[c] : std::nan("");
    std::snprintf(buf, sizeof buf, " %s %.3f (%.3f)", c < 13 ? kNames[c] : std::to_string(c).c_str(), e.val_iou[c], b);
    line += buf;
  }
  std::printf("%s\n", line.c_str());
}

// trains, printing progress with an ETA; writes OUT, OUT.csv and OUT.loss.png
learn::TrainResult TrainWithReport(const learn::TrainOptions& o) {
  const Timer clock;
  double last = -1, start = -1, start_frac = 0;  // the ETA counts from the first step (after loading)
  const auto progress = [&](int epoch, int64_t done, int64_t total, double loss) {
    const double t = clock.Seconds();
    const double frac = ((epoch - 1) + static_cast<double>(done) / total) / o.epochs;
    if (start < 0) start = t, start_frac = frac;
    if (t - last < 5.0 && done < total) return;
    last = t;
    const double rate = (frac - start_frac) / std::max(1e-9, t - start);
    std::fprintf(stderr, "train: epoch %d/%d  step %lld/%lld  loss %.3f m  %.0f s, ETA %.0f s\n", epoch, o.epochs,
                 static_cast<long long>(done), static_cast<long long>(total), loss, t,
                 rate > 0 ? (1.0 - frac) / rate : 0.0);
  };
  std::fprintf(stderr, "train: loading %s\n", o.data.front().c_str());
  const learn::TrainResult r = learn::Train(o, progress);
  // the log and the curve beside the checkpoint
  const std::string csv = Replace(o.out, ".csv"), png = Replace(o.out, ".loss.png");
  {
    std::ofstream f(csv + ".tmp");
    // a stage-2 student's distillation term too (the BEV teacher's students)
    const bool match = std::isfinite(r.epochs.back().train_match);
    f << "epoch,train_l1_m,val_l1_m,val_stop_accuracy,images_per_s,elapsed_s" << (match ? ",train_match,val_match" : "")
      << '\n';
    for (const learn::EpochLog& e : r.epochs) {
      f << e.epoch << ',' << e.train_loss << ',' << e.val_loss << ',' << e.val_stop_accuracy << ','
        << e.images_per_s << ',' << e.elapsed_s;
      if (match) f << ',' << e.train_match << ',' << e.val_match;
      f << '\n';
    }
    if (!f) throw InputError(csv + ": cannot write the training log");
  }
  fs::rename(csv + ".tmp", csv);
  io::Series train{"train L1", {}, {}}, val{"validation L1", {}, {}};
  for (const learn::EpochLog& e : r.epochs) {
    train.x.push_back(e.epoch), train.y.push_back(e.train_loss);
    val.x.push_back(e.epoch), val.y.push_back(e.val_loss);
  }
  io::WriteLineChart(png, "waypoint L1 [m]: " + fs::path(o.out).filename().string(), "epoch", {train, val});
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  const learn::EpochLog& e = r.epochs.back();
  std::printf("trained %s: %lld episodes, %lld train / %lld validation samples (%.0f MB in memory, loaded in %.1f s)\n"
              "  %d epochs in %.1f s (%.0f images/s; %.1f%% of it waiting for batches; the loader thread %.3f ms a "
              "sample), train L1 %.3f m, "
              "validation L1 %.3f m, peak memory %.0f MB\n"
              "  log %s, loss curve %s\n",
              o.out.c_str(), static_cast<long long>(r.episodes), static_cast<long long>(r.train_samples),
              static_cast<long long>(r.val_samples), r.dataset_mb, r.load_s, o.epochs, r.train_s,
              r.train_samples * o.epochs / std::max(1e-9, r.train_s), 100.0 * r.batch_s / std::max(1e-9, r.train_s),
              1e3 * r.loader_s / std::max<double>(1.0, static_cast<double>(r.train_samples) * o.epochs),
              e.train_loss, e.val_loss,
              u.ru_maxrss / 1024.0, csv.c_str(), png.c_str());
  PrintDistillation(r);
  return r;
}

Verb AddTrain(CLI::App& app) {
  auto o = std::make_shared<learn::TrainOptions>();
  Verb v;
  v.command = app.add_subcommand("train", "train a student on teacher demonstrations (behaviour cloning, a mixture "
                                          "density, ACT's CVAE, a diffusion policy; DAgger: roadschool dagger)");
  v.command->add_option("--data", o->data, "dataset folder(s) from roadschool collect, or .h5 episode files")->required();
  v.command->add_option("--out", o->out, "the checkpoint, e.g. models/bc.pt")->required();
  v.command->add_option("--init", o->init, "start from this checkpoint");
  AddTrainOptions(v.command, o.get());
  v.run = [o, c = v.command] {
    ResolveMethod(c, o.get());
    TrainWithReport(*o);
    return 0;
  };
  return v;
}

Verb AddEvalOpenLoop(CLI::App& app) {
  auto o = std::make_shared<learn::OpenLoopOptions>();
  auto json = std::make_shared<std::string>();
  Verb v;
  v.command = app.add_subcommand("eval-open-loop",
                                 "a student's samples against the teacher's waypoints on held-out episodes: "
                                 "minADE_k, minFDE_k, and a mixture's negative log-likelihood");
  v.command->add_option("--model", o->model, "a student checkpoint, with sampler settings: PATH[;key=value...]")
      ->required();
  v.command->add_option("--data", o->data, "held-out dataset folder(s) or .h5 episodes")->required();
  v.command->add_option("--k", o->ks, "samples a frame for minADE_k / minFDE_k")->capture_default_str();
  v.command->add_option("--frame-stride", o->frame_stride, "every n-th frame of an episode")->capture_default_str();
  v.command->add_option("--max-frames", o->max_frames, "at most this many frames (0: all)")->capture_default_str();
  v.command->add_option("--seed", o->seed, "the samplers' draws")->capture_default_str();
  v.command->add_option("--batch", o->batch, "frames a forward pass (1: as an agent runs it)")->capture_default_str();
  v.command->add_option("--threads", o->threads, "torch threads")->capture_default_str();
  v.command->add_option("--json", *json, "also write the figures to this JSON file");
  v.run = [o, json] {
    learn::OpenLoopResult r = learn::EvaluateOpenLoop(*o);
    if (r.head == "regression") r.head = "bc";
    std::string line = "open loop: " + o->model + " (" + r.head + ") on " + std::to_string(r.frames) + " frames:";
    char buf[128];
    std::string model;  // as a JSON string
    for (const char ch : o->model) {
      if (ch == '"' || ch == '\\') model += '\\';
      model += ch;
    }
    std::string js = "{\"model\": \"" + model + "\", \"head\": \"" + r.head + "\", \"frames\": " +
                     std::to_string(r.frames);
    for (size_t i = 0; i < r.ks.size(); ++i) {
      std::snprintf(buf, sizeof buf, "  minADE_%d %.3f m, minFDE_%d %.3f m", r.ks[i], r.min_ade_m[i], r.ks[i],
                    r.min_fde_m[i]);
      line += buf;
      std::snprintf(buf, sizeof buf, ", \"minADE_%d\": %.6g, \"minFDE_%d\": %.6g", r.ks[i], r.min_ade_m[i], r.ks[i],
                    r.min_fde_m[i]);
      js += buf;
    }
    if (std::isfinite(r.nll)) {
      std::snprintf(buf, sizeof buf, "  NLL %.2f nats", r.nll);
      line += buf;
      std::snprintf(buf, sizeof buf, ", \"nll\": %.6g", r.nll);
      js += buf;
    }
    std::printf("%s  (%.1f s)\n", line.c_str(), r.seconds);
    if (!json->empty()) {
      std::ofstream f(*json + ".tmp");
      f << js << "}\n";
      if (!f) throw InputError(*json + ": cannot write the open-loop figures");
      f.close();
      fs::rename(*json + ".tmp", *json);
    }
    return 0;
  };
  return v;
}

}  // namespace roadschool::cli
