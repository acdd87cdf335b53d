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
