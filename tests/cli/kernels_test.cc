// roadschool pins the math kernels itself (core/kernels.h): started with none of the settings, it
// restarts with them; ROADSCHOOL_NATIVE_KERNELS=1 keeps each library's own choice. The results
// file records which ran.

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "test_util.h"

namespace roadschool::testing {
namespace {

const std::string kClear = "env -u OPENBLAS_CORETYPE -u ONEDNN_MAX_CPU_ISA -u DNNL_MAX_CPU_ISA -u ATEN_CPU_CAPABILITY ";

// what the program prints and its exit code, started with `env_prefix` before it
CliResult RunWithEnv(const std::string& env_prefix, const std::string& args) {
  FILE* pipe = popen((env_prefix + ROADSCHOOL_BINARY + " " + args + " 2>&1").c_str(), "r");
  std::string out;
  char buf[512];
  while (size_t n = fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
  const int status = pclose(pipe);
  return {WEXITSTATUS(status), out};
}

TEST(Kernels, TheProgramPinsThemWhenStartedWithoutThem) {
  const CliResult pinned = RunWithEnv(kClear, "--version");
  EXPECT_EQ(pinned.code, 0);
  EXPECT_NE(pinned.out.find("math kernels avx2 (pinned)"), std::string::npos) << pinned.out;
  const CliResult native = RunWithEnv(kClear + "ROADSCHOOL_NATIVE_KERNELS=1 ", "--version");
  EXPECT_EQ(native.code, 0);
  EXPECT_NE(native.out.find("math kernels native (ROADSCHOOL_NATIVE_KERNELS=1)"), std::string::npos) << native.out;
}

TEST(Kernels, TheResultsFileRecordsThem) {
  ScratchDir dir("kernels");
  const std::string suite = (dir / "short.yaml").string();
  std::ofstream(suite) << "suite: short\nroutes:\n  - id: grid_short\n    map: grid\n    start: {edge: W0A0}\n"
                          "    end: {edge: A0B0}\n    traffic: empty\n    pedestrians: none\n"
                          "    time_limit: {policy: fixed, seconds: 3}\n";
  const std::string results = (dir / "idle.json").string();
  const CliResult r = RunWithEnv(kClear, "eval --suite " + suite + " --agent idle --quiet --out " + results);
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream in(results);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find("\"kernels\": \"avx2 (pinned)\""), std::string::npos) << ss.str().substr(0, 400);
}

}  // namespace
}  // namespace roadschool::testing
