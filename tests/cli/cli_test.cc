// The command line as a user runs it: exit codes and what it prints.

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "test_util.h"

namespace {

using roadschool::testing::RunCli;
using Result = roadschool::testing::CliResult;

std::string Smoke() { return std::string(ROADSCHOOL_SOURCE_DIR) + "/scenarios/smoke.yaml"; }

TEST(Cli, HelpListsTheVerbs) {
  const Result r = RunCli("--help");
  EXPECT_EQ(r.code, 0);
  for (const char* verb : {"maps", "suites", "drive", "bench"}) EXPECT_NE(r.out.find(verb), std::string::npos);
}

TEST(Cli, MapsListsTheTowns) {
  const Result r = RunCli("maps");
  EXPECT_EQ(r.code, 0) << r.out;
  for (const char* town : {"grid", "suburb", "roundabout", "highway"}) {
    EXPECT_NE(r.out.find(town), std::string::npos) << r.out;
  }
}

TEST(Cli, SuitesValidatesTheShippedSuites) {
  const Result r = RunCli("suites");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("smoke"), std::string::npos);
}

TEST(Cli, DriveRunsARouteToItsEndAndSummarises) {
  const Result r = RunCli("drive --suite " + Smoke() + " --route grid_left --agent idle");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("grid_left:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("collision"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("blocked"), std::string::npos) << r.out;  // idle never moves
}

// a scripted ego that leaves its route (the highway merge's ramp): the run ends, and the process
// with it, cleanly (SUMO once crashed in the teardown: removing such an ego, then stepping)
TEST(Cli, DriveOfAnEgoOffItsRouteEndsCleanly) {
  const Result r = RunCli("drive --suite " + Smoke() + " --route highway_merge --agent 'scripted:0,0.5,0@6;0,0,1@4'");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("highway_merge:"), std::string::npos) << r.out;
}

TEST(Cli, BadInputExitsTwoWithOneLine) {
  const roadschool::testing::ScratchDir dir("cli_bad");
  const std::string bad = (dir / "bad.yaml").string();
  std::ofstream(bad) << "suite: x\nroutes:\n  - id: a\n    mapp: grid\n";
  for (const std::string& args :
       {"drive --suite " + bad + " --route a", "drive --suite " + Smoke() + " --route nope",
        "drive --suite " + Smoke() + " --route grid_left --agent wizard",
        "drive --suite " + Smoke() + " --route grid_left --agent scripted:1,2", "suites " + bad,
        std::string("drive --suite missing.yaml --route a"), std::string("frobnicate")}) {
    const Result r = RunCli(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.out;
    EXPECT_FALSE(r.out.empty());
    if (args.rfind("frobnicate", 0) != 0) {
      EXPECT_EQ(r.out.find('\n'), r.out.size() - 1) << "one line: " << r.out;
      EXPECT_EQ(r.out.rfind("roadschool: ", 0), 0u) << r.out;
    }
  }
}

// issue 27: a route id ../../escaped put eval's run log outside the output folder
TEST(Cli, EvalAndCollectRefuseARouteIdThatIsAPath) {
  const roadschool::testing::ScratchDir dir("cli_traversal");
  const std::string suite = (dir / "a" / "b" / "s.yaml").string();
  std::filesystem::create_directories(dir / "a" / "b");
  std::ofstream(suite) << "suite: x\nroutes:\n  - id: ../../escaped\n    map: grid\n    start: {edge: W0A0}\n"
                          "    end: {edge: B0B1}\n    time_limit: {policy: fixed, seconds: 1}\n";
  const std::string out = (dir / "a" / "b" / "out").string();
  for (const std::string& args : {"eval --suite " + suite + " --agent idle --out " + out + "/r.json",
                                  "collect --suite " + suite + " --out " + out + "/data"}) {
    const Result r = RunCli(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.out;
    EXPECT_EQ(r.out.find('\n'), r.out.size() - 1) << "one line: " << r.out;
    EXPECT_NE(r.out.find("s.yaml:3: id: route id '../../escaped' is not a plain file name"), std::string::npos)
        << r.out;
  }
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
    EXPECT_EQ(entry.path().filename().string().find("escaped"), std::string::npos) << entry.path();
  }
}

// issue 27: a run log's header length 0xFFFFFFF0 allocated 4.3 GB, 0xFFFFFFFF gave std::bad_alloc
// under a memory limit; under 2 GB of address space each is now the one-line error, exit 2
TEST(Cli, RenderOfACorruptRunLogIsOneLineUnderAMemoryLimit) {
  const roadschool::testing::ScratchDir dir("cli_render_bad");
  const std::string header = "{\"suite_file\":\"" + Smoke() +
                             "\",\"route\":\"grid_left\",\"repetition\":0,\"seed\":1,\"agent\":\"idle\","
                             "\"map\":\"grid\",\"condition\":\"clear_noon\",\"dt_s\":0.05,"
                             "\"vehicle_length_m\":4.5,\"vehicle_width_m\":1.9,\"route_length_m\":300.0,"
                             "\"light_ids\":[]}";
  const auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  const std::string magic("RSLOG2\n\0", 8);
  // a step: step and time, ten floats, then `fresh` new actors with this handle, and `actors` actors
  const auto step = [&](uint32_t fresh, int32_t handle, uint32_t actors) {
    std::string b(8 + 8 + 40, '\0');
    b += u32(fresh);
    if (fresh == 1) b += std::string(reinterpret_cast<const char*>(&handle), 4) + std::string(9, '\0');
    b += u32(actors) + std::string(4, '\0');
    return u32(static_cast<uint32_t>(b.size())) + b;
  };
  const std::pair<const char*, std::string> logs[] = {
      {"header_fffffff0", magic + u32(0xFFFFFFF0u)},
      {"header_ffffffff", magic + u32(0xFFFFFFFFu)},
      {"step_fffffff0", magic + u32(static_cast<uint32_t>(header.size())) + header + u32(0xFFFFFFF0u)},
      {"actors_ffffffff", magic + u32(static_cast<uint32_t>(header.size())) + header + step(0, 0, 0xFFFFFFFFu)},
      {"handle_7fffffff", magic + u32(static_cast<uint32_t>(header.size())) + header + step(1, 0x7FFFFFFF, 1)},
  };
  for (const auto& [name, bytes] : logs) {
    const std::string log = (dir / (std::string(name) + ".rslog")).string();
    std::ofstream(log, std::ios::binary) << bytes;
    const std::string cmd = "(ulimit -v 2000000; " + std::string(ROADSCHOOL_BINARY) + " render " + log + " --out " +
                            (dir / "x.mp4").string() + ") 2>&1";
    FILE* pipe = popen(cmd.c_str(), "r");
    std::string out;
    char buf[4096];
    while (size_t n = fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
    const int code = WEXITSTATUS(pclose(pipe));
    EXPECT_EQ(code, 2) << name << ": " << out;
    EXPECT_EQ(out.find('\n'), out.size() - 1) << name << ": one line: " << out;
    EXPECT_NE(out.find(log + ": the run log is truncated or corrupt"), std::string::npos) << name << ": " << out;
  }
}

TEST(Cli, CollectRefusesBadAugmentationOptionsWithOneLine) {
  const auto out = std::filesystem::temp_directory_path() / ("roadschool_cli_collect_" + std::to_string(::getpid()));
  std::filesystem::remove_all(out);
  const std::string base = "collect --suite " + Smoke() + " --out " + out.string();
  const Result bad = RunCli(base + " --conditions night,sunny_noon");
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_EQ(bad.out.find('\n'), bad.out.size() - 1) << "one line: " << bad.out;
  EXPECT_EQ(bad.out.rfind("roadschool: ", 0), 0u) << bad.out;
  for (const char* word : {"--conditions", "'sunny_noon'", "clear_noon", "night", "rain"}) {
    EXPECT_NE(bad.out.find(word), std::string::npos) << word << ": " << bad.out;
  }
  for (const std::string& args : {base + " --conditions night,", base + " --noise 1.5", base + " --noise -0.1",
                                  base + " --repetitions 0"}) {
    const Result r = RunCli(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.out;
    EXPECT_EQ(r.out.find('\n'), r.out.size() - 1) << "one line: " << r.out;
  }
  EXPECT_FALSE(std::filesystem::exists(out)) << "refused before any work";
}

// issue 27, 10: a results path that cannot be: one line, exit 2, nothing left behind
TEST(Cli, EvalRefusesAnImpossibleOutPathWithOneLine) {
  const roadschool::testing::ScratchDir dir("cli_out");
  std::ofstream(dir / "afile") << "a file, not a folder";
  const std::string eval = "eval --suite " + Smoke() + " --agent idle --out ";
  const std::pair<std::string, std::string> cases[] = {
      {eval + (dir / "afile" / "out.json").string(), "afile is a file, not a folder"},
      {eval + (dir / "afile" / "deeper" / "out.json").string(), "afile is a file, not a folder"},
      {eval + "''", "--out: give a results file"},
      {eval + dir.string(), "is a folder; give a file"},
      {"merge " + (dir / "afile").string() + " --out ''", "roadschool: "},
  };
  for (const auto& [args, says] : cases) {
    const Result r = RunCli(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.out;
    EXPECT_EQ(r.out.find('\n'), r.out.size() - 1) << "one line: " << r.out;
    EXPECT_EQ(r.out.rfind("roadschool: ", 0), 0u) << r.out;
    EXPECT_NE(r.out.find(says), std::string::npos) << r.out;
  }
  // only the file the test made is there: no temporary, no lock, no logs folder
  int files = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir.string())) {
    ++files;
    EXPECT_EQ(e.path().filename(), "afile");
  }
  EXPECT_EQ(files, 1);
  // a folder this user cannot write in (root can write anywhere: then there is nothing to refuse)
  if (::geteuid() != 0) {
    std::filesystem::create_directories(dir / "ro");
    std::filesystem::permissions(dir / "ro", std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
    const Result r = RunCli(eval + (dir / "ro" / "out.json").string());
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("cannot write in"), std::string::npos) << r.out;
    std::filesystem::permissions(dir / "ro", std::filesystem::perms::owner_all);
  }
}

}  // namespace
