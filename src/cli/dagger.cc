// roadschool dagger: DAgger (Ross et al., 2011). The student drives the train
// suite (mixed with the teacher by a schedule), the privileged teacher labels
// every state it visits, the data is aggregated and the student retrained.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "roadschool/core/process.h"
#include "roadschool/core/timer.h"
#include "verbs.h"

namespace roadschool::cli {
namespace fs = std::filesystem;

namespace {

// runs a step of DAgger (a collection) as a child in the worker pool: it dies with dagger
int Run(const std::vector<std::string>& args) {
  std::string line;
  for (const std::string& a : args) line += (line.empty() ? "" : " ") + a;
  std::fprintf(stderr, "dagger: %s\n", line.c_str());
  WorkerPool pool({.max_jobs = 1});
  pool.Add({.id = 0, .argv = args});
  TaskEnd end;
  while (!pool.Done()) {
    for (const TaskEnd& e : pool.Wait()) end = e;
  }
  if (end.start_failed) throw InputError("dagger: cannot start " + args.front() + ": " + end.stderr_tail);
  return end.ok() ? 0 : end.exit_code > 0 ? end.exit_code : 1;
}

}  // namespace

Verb AddDagger(CLI::App& app) {
  struct Args {
    std::string suite = "scenarios/train.yaml", work, schedule = "exponential";
    double beta = 0.5;
    int rounds = 2, jobs = 2, round_epochs = 0;
    int64_t max_steps = 0;
    bool warm_start = false;
  };
  auto a = std::make_shared<Args>();
  auto o = std::make_shared<learn::TrainOptions>();
  Verb v;
  v.command = app.add_subcommand("dagger", "DAgger: the student drives, the teacher labels, retrain on the aggregate");
  v.command->add_option("--suite", a->suite, "the suite the student drives in")->capture_default_str();
  v.command->add_option("--data", o->data, "the teacher's demonstrations (roadschool collect)")->required();
  v.command->add_option("--out", o->out, "the final student, e.g. models/dagger.pt")->required();
  v.command->add_option("--work", a->work, "folder for each round's data and student (default: OUT without .pt)");
  v.command->add_option("--rounds", a->rounds, "rounds of driving, labelling and retraining")->capture_default_str();
  v.command->add_option("--beta", a->beta, "teacher share of the driving in round 1")->capture_default_str();
  v.command->add_option("--schedule", a->schedule,
                        "beta of round i: exponential (beta^i), constant (beta) or zero (the student alone)")
      ->capture_default_str();
  v.command->add_option("--init", o->init, "round 0's student (default: train one by BC on --data)");
  v.command->add_option("--round-epochs", a->round_epochs, "epochs of each retraining (default: --epochs)");
  v.command->add_flag("--warm-start", a->warm_start,
                      "retrain each round from the previous round's weights (default: from scratch on the aggregate)");
  v.command->add_option("--jobs", a->jobs, "collection worker processes")->capture_default_str();
  v.command->add_option("--max-steps", a->max_steps, "at most this many steps a route when collecting (0: all)");
  AddTrainOptions(v.command, o.get());
  v.run = [a, o, c = v.command] {
    ResolveMethod(c, o.get());
    if (a->rounds < 1 || a->rounds > 20) throw InputError("dagger: --rounds must be in [1, 20]");
    if (!(a->beta >= 0 && a->beta <= 1)) throw InputError("dagger: --beta must be in [0, 1]");
    if (a->schedule != "exponential" && a->schedule != "constant" && a->schedule != "zero") {
      throw InputError("dagger: --schedule must be exponential, constant or zero");
    }
    const std::string work = a->work.empty() ? (fs::path(o->out).parent_path() / fs::path(o->out).stem()).string() +
                                                   "_rounds"
                                             : a->work;
    fs::create_directories(work);
    const std::string exe = fs::canonical("/proc/self/exe").string();
    const Timer clock;
    learn::TrainOptions t = *o;
    // bc's DAgger is "dagger"; lbc's ("lbc-dagger": every round relabelled by the BEV teacher on
    // the frames' BEV) and the others' keep their name
    t.student.method = o->student.method == "bc" ? "dagger" : o->student.method + "-dagger";
    std::string student = o->init;
    if (student.empty()) {
      t.out = (fs::path(work) / "round0.pt").string();
      std::fprintf(stderr, "dagger: round 0: behaviour cloning on %s\n", o->data.front().c_str());
      TrainWithReport(t);
      student = t.out;
    }
    for (int r = 1; r <= a->rounds; ++r) {
      const double beta = a->schedule == "exponential" ? std::pow(a->beta, r)
                          : a->schedule == "constant"  ? a->beta
                                                       : 0.0;
      const std::string data = (fs::path(work) / ("round" + std::to_string(r))).string();
      std::fprintf(stderr, "dagger: round %d/%d: the student %s drives (teacher share %.3f), %.0f s elapsed\n", r,
                   a->rounds, student.c_str(), beta, clock.Seconds());
      fs::remove_all(data);
      char beta_s[32];
      std::snprintf(beta_s, sizeof beta_s, "%.6g", beta);
      const int rc = Run({exe, "collect", "--suite", a->suite, "--out", data, "--jobs", std::to_string(a->jobs),
                          "--driver", (o->student.method == "bev-teacher" ? "bev-teacher:" : "student:") + student, "--beta", beta_s, "--beta-seed", std::to_string(r), "--max-steps", std::to_string(a->max_steps)});
      if (rc != 0) throw InputError("dagger: round " + std::to_string(r) + "'s collection failed (exit " +
                                    std::to_string(rc) + ")");
      t.data.push_back(data);
      t.init = a->warm_start ? student : "";
      if (a->round_epochs > 0) t.epochs = a->round_epochs;
      t.out = r == a->rounds ? o->out : (fs::path(work) / ("round" + std::to_string(r) + ".pt")).string();
      t.student.info["dagger_round"] = std::to_string(r);
      t.student.info["dagger_beta"] = beta_s;
      TrainWithReport(t);
      student = t.out;
    }
    std::printf("dagger: %d rounds in %.0f s; the student: %s\n", a->rounds, clock.Seconds(), o->out.c_str());
    return 0;
  };
  return v;
}

}  // namespace roadschool::cli
