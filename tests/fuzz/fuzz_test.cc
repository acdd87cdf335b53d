// Fuzzing the readers of user files: the suite loader, the run-log reader, the results reader
// and the CARLA route import. A seeded mutation loop (bit flips, byte sets, inserts of tokens that
// readers trip on, deletions, duplications, truncations) starts from real inputs: the
// shipped suites, a run log and a results file that `roadschool eval` writes here. Every
// mutant must load cleanly or give an InputError of one line; any other exception fails
// the test, a crash ends it, and a watchdog aborts on a hang. Each input is saved before
// it is read, so the one that crashed is left behind to become a regression test
// (tests/fuzz/regressions/<target>/, replayed first by every run).
//
// In `make test` each target runs a fixed number of mutants from a fixed seed (a few
// seconds, the same inputs every time). `make fuzz` sets FUZZ_SECONDS (per target) and
// runs until the time is up; FUZZ_SEED picks another seed, FUZZ_OUT where inputs are kept.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <thread>

#include "roadschool/eval/results.h"
#include "roadschool/eval/runlog.h"
#include "roadschool/io/carla_import.h"
#include "roadschool/io/suite.h"
#include "test_util.h"

namespace roadschool {
namespace {

namespace fs = std::filesystem;
using testing::ScratchDir;
using testing::Source;

double EnvNumber(const char* name, double fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::atof(v) : fallback;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// what a mutation may insert: tokens the readers' grammars and checks care about
const std::vector<std::string>& Tokens() {
  static const std::vector<std::string> t = {
      ".nan", ".inf", "-.inf", "1e308", "-1", "0", "1e999", "4294967295", "99999999999999999999", "../", "/",
      "\"\"", "''", ": ", "- ", "? ", "{", "}", "[", "]", ",", "&a ", "*a", "!!str ", "!!binary ", "<<: ", "\t",
      "\n", "\n  ", "\n    ", "#", "\"\\u0000\"", "null", "true", "~", "|", ">", "%YAML 1.2\n", "---\n", "...\n",
      "\xff\xfe", "\xc3\x28", "id: x\n", "map: grid\n", "pos: ", "seconds: ", "edge: A0B0", "per_hour: ",
      "\"score_composed\": ", "\"progress\": ", "\"records\": []", "\"index\": ", "1.5", "-0", "{}", "[]", "\\"};
  return t;
}

// little-endian values a binary length or count field may be overwritten with
constexpr uint32_t kInteresting32[] = {0u, 1u, 2u, 13u, 16u, 255u, 0x7FFFu, 0xFFFFu, 0x7FFFFFFFu, 0x80000000u,
                                       0xFFFFFFF0u, 0xFFFFFFFFu};

class Mutator {
 public:
  explicit Mutator(uint64_t seed) : rng_(seed) {}

  std::string Mutate(std::string s) {
    const int ops = 1 + static_cast<int>(Below(4));
    for (int i = 0; i < ops; ++i) Once(&s);
    return s;
  }

 private:
  size_t Below(size_t n) { return n == 0 ? 0 : std::uniform_int_distribution<size_t>(0, n - 1)(rng_); }

  void Once(std::string* s) {
    const size_t at = Below(s->size() + 1);
    switch (Below(8)) {
      case 0:  // flip a bit
        if (!s->empty()) (*s)[Below(s->size())] ^= static_cast<char>(1u << Below(8));
        break;
      case 1:  // set a byte
        if (!s->empty()) (*s)[Below(s->size())] = static_cast<char>(Below(256));
        break;
      case 2:  // insert a token
        s->insert(at, Tokens()[Below(Tokens().size())]);
        break;
      case 3:  // delete a range
        s->erase(at, 1 + Below(std::min<size_t>(64, s->size() - std::min(at, s->size()) + 1)));
        break;
      case 4: {  // duplicate a range elsewhere
        const size_t from = Below(s->size() + 1), n = Below(std::min<size_t>(200, s->size() - from + 1));
        s->insert(Below(s->size() + 1), s->substr(from, n));
        break;
      }
      case 5:  // truncate
        s->resize(Below(s->size() + 1));
        break;
      case 6: {  // overwrite 4 bytes with an interesting length or count
        if (s->size() < 4) break;
        const uint32_t v = kInteresting32[Below(std::size(kInteresting32))];
        std::memcpy(s->data() + Below(s->size() - 3), &v, 4);
        break;
      }
      default:  // change a digit (numbers are what the range checks read)
        for (size_t i = 0, start = Below(s->size() + 1); i < s->size(); ++i) {
          char& c = (*s)[(start + i) % s->size()];
          if (c >= '0' && c <= '9') {
            c = static_cast<char>('0' + Below(10));
            break;
          }
        }
    }
  }

  std::mt19937_64 rng_;
};

// one target: a reader of files, its seed inputs, and how many mutants `make test` runs
struct Target {
  std::string name;
  std::vector<std::string> seeds;  // file contents
  std::string extension;           // the mutant's file name ends so (the readers do not care)
  std::function<void(const std::string& path)> read;
  int test_iterations;
};

// aborts the process if an input takes longer than `limit_s` (a hang is a failure too)
class Watchdog {
 public:
  explicit Watchdog(double limit_s) : limit_s_(limit_s), thread_([this] { Run(); }) {}
  ~Watchdog() {
    stop_ = true;
    thread_.join();
  }
  void Beat(const std::string& input) {
    input_ = input;
    beat_ = Now();
  }

 private:
  static double Now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  }
  void Run() {
    while (!stop_) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      if (beat_ > 0 && Now() - beat_ > limit_s_) {
        std::fprintf(stderr, "fuzz: an input has run for more than %.0f s (a hang): %s\n", limit_s_, input_.c_str());
        std::abort();
      }
    }
  }
  double limit_s_;
  std::atomic<bool> stop_{false};
  std::atomic<double> beat_{0.0};
  std::string input_;  // written before beat_, read after it (only to print)
  std::thread thread_;
};

// runs `t`: the regression inputs, then mutants; returns how many mutants were read
int RunTarget(const Target& t, const fs::path& work) {
  const double seconds = EnvNumber("FUZZ_SECONDS", 0.0);
  const uint64_t seed = static_cast<uint64_t>(EnvNumber("FUZZ_SEED", 27.0));
  const char* keep = std::getenv("FUZZ_OUT");
  const fs::path out = keep && *keep ? fs::path(keep) / t.name : work / t.name;
  fs::create_directories(out);
  const std::string input = (out / ("input" + t.extension)).string();
  Watchdog watchdog(EnvNumber("FUZZ_HANG_SECONDS", 30.0));

  int clean = 0, refused = 0;
  const auto one = [&](const std::string& bytes, const std::string& what) {
    {
      std::ofstream f(input, std::ios::binary | std::ios::trunc);
      f << bytes;
    }
    watchdog.Beat(input);
    try {
      t.read(input);
      ++clean;
    } catch (const InputError& e) {
      ++refused;
      const std::string msg = e.what();
      if (msg.find('\n') != std::string::npos) {
        ADD_FAILURE() << t.name << " " << what << ": a message of more than one line: " << msg;
        return false;
      }
    } catch (const std::exception& e) {
      ADD_FAILURE() << t.name << " " << what << ": not an InputError: " << e.what() << " (input kept in "
                    << input << ")";
      return false;
    }
    return true;
  };

  // regressions first: inputs that once failed
  const fs::path regressions = fs::path(Source("tests/fuzz/regressions")) / t.name;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(regressions, ec)) {
    if (!one(Slurp(entry.path()), "regression " + entry.path().filename().string())) return 0;
  }
  for (size_t i = 0; i < t.seeds.size(); ++i) {
    if (!one(t.seeds[i], "seed " + std::to_string(i))) return 0;
  }
  Mutator m(seed);
  const auto start = std::chrono::steady_clock::now();
  int n = 0;
  for (;; ++n) {
    if (seconds > 0) {
      if (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >= seconds) break;
    } else if (n >= t.test_iterations) {
      break;
    }
    // mostly mutate a seed; sometimes a mutant of a mutant (deeper changes)
    std::string bytes = m.Mutate(t.seeds[n % t.seeds.size()]);
    if (n % 4 == 3) bytes = m.Mutate(bytes);
    if (!one(bytes, "mutant " + std::to_string(n) + " (seed " + std::to_string(seed) + ")")) {
      std::printf("fuzz %s: failed at mutant %d; the input is %s\n", t.name.c_str(), n, input.c_str());
      return n;
    }
  }
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("fuzz %s: %d mutants in %.1f s (%.0f/s), %d loaded, %d refused with an InputError\n",
              t.name.c_str(), n, took, n / std::max(took, 1e-9), clean, refused);
  return n;
}

// a real run log and results file: one short route of `roadschool eval`, with traffic
class Fuzz : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir("fuzz");
    const fs::path suite = *dir_ / "one.yaml";
    std::ofstream(suite) << "suite: one\nroutes:\n  - id: grid_left\n    map: grid\n    start: {edge: W0A0}\n"
                            "    end: {edge: B0B1}\n    traffic: dense\n    pedestrians: regular\n"
                            "    time_limit: {policy: fixed, seconds: 2}\n";
    const std::string results = (*dir_ / "r.json").string();
    const std::string cmd = std::string(ROADSCHOOL_BINARY) + " eval --quiet --suite " + suite.string() +
                            " --agent 'scripted:0,0.6,0@2' --out " + results + " >/dev/null 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    const eval::Results r = eval::ReadResults(results);
    ASSERT_EQ(r.records.size(), 1u);
    results_ = Slurp(results);
    run_log_ = Slurp(r.records[0].run_log);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static ScratchDir* dir_;
  static std::string results_, run_log_;
};
ScratchDir* Fuzz::dir_ = nullptr;
std::string Fuzz::results_, Fuzz::run_log_;

TEST_F(Fuzz, SuiteLoader) {
  Target t{"suite", {}, ".yaml", [](const std::string& path) { io::LoadSuite(path); }, 300};
  for (const auto& entry : fs::directory_iterator(Source("scenarios"))) {
    if (entry.path().extension() == ".yaml") t.seeds.push_back(Slurp(entry.path()));
  }
  std::sort(t.seeds.begin(), t.seeds.end());  // the same order on every machine
  ASSERT_GE(t.seeds.size(), 5u);
  EXPECT_GT(RunTarget(t, *dir_), 0);
}

TEST_F(Fuzz, RunLogReader) {
  const Target t{"runlog", {run_log_}, ".rslog",
                 [](const std::string& path) {
                   eval::RunLogReader log(path);
                   eval::RunLogStep step;
                   while (log.Next(&step)) {
                   }
                 },
                 1500};
  ASSERT_GT(run_log_.size(), 1000u);
  EXPECT_GT(RunTarget(t, *dir_), 0);
}

TEST_F(Fuzz, ResultsReader) {
  // what is read is written again and read back (the leaderboard and merge rely on both)
  const Target t{"results", {results_}, ".json",
                 [](const std::string& path) {
                   const eval::Results r = eval::ReadResults(path);
                   eval::Summarize(r);
                   eval::WriteResults(path + ".again", r);
                   eval::ReadResults(path + ".again");
                 },
                 1500};
  EXPECT_GT(RunTarget(t, *dir_), 0);
}

// a CARLA route file on grid (its netOffset is 0,0: CARLA x, y is the network's x, -y): a route's
// positions every 30 m, with scenarios we map and one we do not; each mutant is imported whole
// (read, snapped, routed, written, loaded again)
TEST_F(Fuzz, CarlaRouteImport) {
  sim::RouteSpec spec = testing::Route("grid", "W1A1", "D1E1");
  const sim::WorldModel model = sim::BuildWorldModel(spec, testing::Net("grid"));
  std::string routes = "<routes>\n<route id=\"0\" town=\"grid\">\n<waypoints>\n";
  char buf[160];
  for (double s = 0.0; s < model.path.length_m(); s += 30.0) {
    const Vec2 p = model.path.PointAt(s);
    std::snprintf(buf, sizeof buf, "<position x=\"%.2f\" y=\"%.2f\" z=\"0.0\"/>\n", p.x, -p.y);
    routes += buf;
  }
  routes += "</waypoints>\n<scenarios>\n";
  for (const auto& [type, at] : {std::pair<const char*, double>{"HardBreakRoute", 150.0}, {"Accident", 110.0},
                                 {"ControlLoss", 60.0}, {"OppositeVehicleRunningRedLight", 100.0}}) {
    double heading;
    const Vec2 p = model.path.PointAt(at, &heading);
    std::snprintf(buf, sizeof buf, "<scenario name=\"%s_1\" type=\"%s\"><trigger_point x=\"%.2f\" y=\"%.2f\" z=\"0\" yaw=\"%.1f\"/>",
                  type, type, p.x, -p.y, -heading * 57.29577951308232);
    routes += std::string(buf) + "<distance value=\"20\"/><direction value=\"right\"/></scenario>\n";
  }
  routes += "</scenarios>\n</route>\n</routes>\n";
  const std::string out = (*dir_ / "carla.yaml").string();
  const Target t{"carla_routes", {routes}, ".xml",
                 [out](const std::string& path) {
                   io::CarlaImportOptions o;
                   o.routes_file = path;
                   o.net = "grid";
                   o.out = out;
                   io::ImportCarlaRoutes(o);
                 },
                 150};
  EXPECT_GT(RunTarget(t, *dir_), 0);
}

}  // namespace
}  // namespace roadschool
