// roadschool eval, merge, leaderboard (and the hidden eval-worker).

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "roadschool/eval/leaderboard.h"
#include "roadschool/eval/runner.h"
#include "roadschool/io/video.h"
#include "verbs.h"

namespace roadschool::cli {
namespace {

agents::Track ParseTrack(const std::string& t) {
  if (t == "sensors") return agents::Track::kSensors;
  if (t == "privileged") return agents::Track::kPrivileged;
  throw InputError("--track: unknown track '" + t + "' (sensors or privileged)");
}

}  // namespace

void ParseShard(const std::string& text, int* index, int* count) {
  if (text.empty()) return;
  int i = -1, n = -1;
  char slash = 0;
  if (std::sscanf(text.c_str(), "%d%c%d", &i, &slash, &n) != 3 || slash != '/' || n < 1 || i < 0 || i >= n) {
    throw InputError("--shard: '" + text + "' is not i/N with 0 <= i < N, e.g. --shard 0/4");
  }
  *index = i;
  *count = n;
}

Verb AddEval(CLI::App& app) {
  struct Args {
    eval::EvalOptions o;
    std::string track = "sensors", shard;
  };
  auto a = std::make_shared<Args>();
  Verb v;
  v.command = app.add_subcommand("eval", "evaluate an agent on a suite, leaderboard-style (results JSON)");
  v.command->add_option("--suite", a->o.suite_file, "suite file, e.g. scenarios/smoke.yaml")->required();
  v.command->add_option("--agent", a->o.agent, "agent: idle, scripted:..., ...")->required();
  v.command->add_option("--out", a->o.out, "results file, e.g. results/idle.json")->required();
  v.command->add_option("--jobs", a->o.jobs, "worker processes at once")->capture_default_str();
  v.command->add_flag("--resume", a->o.resume, "continue the results file, skipping finished routes");
  v.command->add_flag("--retry-crashed", a->o.retry_crashed,
                      "with --resume: run again the routes that crashed (Simulation crashed, Agent crashed)");
  v.command->add_option("--shard", a->shard, "run the slice i/N of the routes (merge joins shards)");
  v.command->add_option("--repetitions", a->o.repetitions, "runs of every route (seed + repetition)")
      ->capture_default_str();
  v.command->add_option("--track", a->track, "sensors (default) or privileged")->capture_default_str();
  v.command->add_option("--route-timeout", a->o.route_wall_limit_s,
                        "wall-clock seconds a route may take (0: 60 + 2 x its time limit)");
  v.command->add_flag("--quiet", a->o.quiet, "no progress lines");
  v.command->add_option("--videos", a->o.videos_dir, "write a video of every route into this folder");
  v.command->add_option("--traffic", a->o.traffic, "run every route at this density: empty, regular, dense");
  v.command->add_option("--rules", a->o.rules,
                        "scoring rule set: leaderboard-1.0 (default), leaderboard-2.0, bench2drive (docs/results.md)");
  v.run = [a] {
    a->o.suite_file = DataFile(a->o.suite_file);
    if (!a->o.videos_dir.empty()) std::filesystem::create_directories(a->o.videos_dir);
    a->o.track = ParseTrack(a->track);
    ParseShard(a->shard, &a->o.shard_index, &a->o.shard_count);
    a->o.exe = std::filesystem::canonical("/proc/self/exe").string();
    return eval::RunEval(a->o, std::cerr);
  };
  return v;
}

Verb AddEvalWorker(CLI::App& app) {
  struct Args {
    std::string suite, agent, track = "sensors", record, log, video, traffic, rules;
    int route_index = 0, repetition = 0, index = 0;
  };
  auto a = std::make_shared<Args>();
  Verb v;
  v.command = app.add_subcommand("eval-worker", "");  // empty description: hidden, eval runs it
  v.command->add_option("--suite", a->suite)->required();
  v.command->add_option("--route-index", a->route_index)->required();
  v.command->add_option("--repetition", a->repetition)->required();
  v.command->add_option("--index", a->index)->required();
  v.command->add_option("--agent", a->agent)->required();
  v.command->add_option("--track", a->track);
  v.command->add_option("--record", a->record)->required();
  v.command->add_option("--log", a->log);
  v.command->add_option("--video", a->video);
  v.command->add_option("--traffic", a->traffic);
  v.command->add_option("--rules", a->rules);
  v.run = [a] {
    const io::Suite suite = io::LoadSuite(a->suite);
    if (a->route_index < 0 || a->route_index >= static_cast<int>(suite.routes.size())) {
      throw InputError(a->suite + ": no route index " + std::to_string(a->route_index));
    }
    eval::RouteRun run;
    run.index = a->index;
    run.route_index = a->route_index;
    run.repetition = a->repetition;
    run.agent = a->agent;
    run.track = ParseTrack(a->track);
    run.run_log = a->log;
    run.video = a->video;
    run.traffic = a->traffic;
    run.rules = a->rules;
    // the recorders RunRoute calls after each step (its run log is its own)
    std::unique_ptr<io::VideoRecorder> video;
    agents::Observers observers;
    if (!a->video.empty()) {
      video = std::make_unique<io::VideoRecorder>(a->video, a->agent);
      observers.push_back(video.get());
    }
    const eval::RouteRecord r = eval::RunRoute(suite, run, observers);
    eval::WriteFileAtomic(a->record, eval::RecordToJson(r));
    return 0;
  };
  return v;
}

Verb AddMerge(CLI::App& app) {
  struct Args {
    std::vector<std::string> files;
    std::string out;
  };
  auto a = std::make_shared<Args>();
  Verb v;
  v.command = app.add_subcommand("merge", "join shard results (eval --shard i/N) into one file");
  v.command->add_option("files", a->files, "shard results files")->required();
  v.command->add_option("--out", a->out, "merged results file")->required();
  v.run = [a] {
    const eval::Results merged = eval::MergeResults(a->files);
    eval::WriteResults(a->out, merged);
    const eval::Summary s = eval::Summarize(merged);
    const std::string incomplete = eval::Incompleteness(merged);
    if (!incomplete.empty()) {
      // the file is written (entry_status Started), and the exit code says it is not the whole run
      std::printf("merge: %s: %s, entry_status Started, DS %.2f over the whole run\n", a->out.c_str(),
                  incomplete.c_str(), s.driving_score);
      return 3;
    }
    std::printf("merge: %s: %d of %d routes, DS %.2f\n", a->out.c_str(), s.records, merged.total,
                s.driving_score);
    return 0;
  };
  return v;
}

Verb AddLeaderboard(CLI::App& app) {
  struct Args {
    std::vector<std::string> files;
    std::string out = "leaderboard";
    std::string reference;
  };
  auto a = std::make_shared<Args>();
  Verb v;
  v.command = app.add_subcommand("leaderboard", "rank results files: markdown table and an HTML page");
  v.command->add_option("files", a->files, "results files")->required();
  v.command->add_option("--out", a->out, "folder for leaderboard.md and index.html")->capture_default_str();
  v.command->add_option(
      "--reference", a->reference,
      "the results file (one of those given) whose agent's modes at choice points the others' are "
      "compared with (default: the first teacher's)");
  v.run = [a] {
    std::string table;
    const eval::LeaderboardFiles f = eval::WriteLeaderboard(a->files, a->out, &table, a->reference);
    std::printf("%s\nleaderboard: %s, %s\n", table.c_str(), f.markdown.c_str(), f.html.c_str());
    return 0;
  };
  return v;
}

}  // namespace roadschool::cli
