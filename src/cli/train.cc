// roadschool train: behaviour cloning of teacher demonstrations into a student
// checkpoint, with its CSV log and loss curve (docs/students.md).

#include <sys/resource.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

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
                "trajectories the head proposes, each with a probability (1: a single regression)")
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
  c->add_option("--threads", o->threads, "torch threads")->capture_default_str();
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
    f << "epoch,train_l1_m,val_l1_m,val_stop_accuracy,images_per_s,elapsed_s\n";
    for (const learn::EpochLog& e : r.epochs) {
      f << e.epoch << ',' << e.train_loss << ',' << e.val_loss << ',' << e.val_stop_accuracy << ','
        << e.images_per_s << ',' << e.elapsed_s << '\n';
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
              "  %d epochs in %.1f s (%.0f images/s; %.1f%% of it assembling batches), train L1 %.3f m, "
              "validation L1 %.3f m, peak memory %.0f MB\n"
              "  log %s, loss curve %s\n",
              o.out.c_str(), static_cast<long long>(r.episodes), static_cast<long long>(r.train_samples),
              static_cast<long long>(r.val_samples), r.dataset_mb, r.load_s, o.epochs, r.train_s,
              r.train_samples * o.epochs / std::max(1e-9, r.train_s), 100.0 * r.batch_s / std::max(1e-9, r.train_s),
              e.train_loss, e.val_loss,
              u.ru_maxrss / 1024.0, csv.c_str(), png.c_str());
  return r;
}

Verb AddTrain(CLI::App& app) {
  auto o = std::make_shared<learn::TrainOptions>();
  auto method = std::make_shared<std::string>("bc");
  Verb v;
  v.command = app.add_subcommand("train", "train a student on teacher demonstrations (behaviour cloning)");
  v.command->add_option("--method", *method, "bc (DAgger: roadschool dagger)")->capture_default_str();
  v.command->add_option("--data", o->data, "dataset folder(s) from roadschool collect, or .h5 episode files")->required();
  v.command->add_option("--out", o->out, "the checkpoint, e.g. models/bc.pt")->required();
  v.command->add_option("--init", o->init, "start from this checkpoint");
  AddTrainOptions(v.command, o.get());
  v.run = [o, method] {
    if (*method != "bc") throw InputError("train: --method must be bc (for DAgger run roadschool dagger)");
    o->student.method = "bc";
    TrainWithReport(*o);
    return 0;
  };
  return v;
}

}  // namespace roadschool::cli
