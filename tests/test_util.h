#pragma once
// Scenario builders and helpers shared by the tests (and mirrored by benchmark/). Header-only and
// free of io/: a module's test links only what it uses.

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>

#include "roadschool/map/network.h"
#include "roadschool/sim/scenario.h"
#include "roadschool/sim/world.h"

namespace roadschool::testing {

/// A shipped map's .net.xml in the build's maps folder (as io::ResolveMap finds it, without io/).
inline std::string MapFile(const std::string& map_name) {
  const std::filesystem::path file = std::filesystem::path(ROADSCHOOL_MAPS_DIR) / (map_name + ".net.xml");
  if (!std::filesystem::is_regular_file(file)) throw std::runtime_error("map " + map_name + " is not built");
  return file.lexically_normal().string();
}

/// A file shipped with SUMO (SUMO_HOME, or SUMO's data folder found at configure time).
inline std::string SumoFile(const std::string& relative) {
  const char* home = std::getenv("SUMO_HOME");
  return (std::filesystem::path(home && *home ? home : ROADSCHOOL_SUMO_HOME) / relative).lexically_normal().string();
}

/// A shipped map, loaded once per test program.
inline std::shared_ptr<const map::RoadNetwork> Net(const std::string& map_name) {
  static std::map<std::string, std::shared_ptr<const map::RoadNetwork>> cache;
  auto& net = cache[map_name];
  if (!net) net = std::make_shared<const map::RoadNetwork>(map::RoadNetwork::Load(MapFile(map_name)));
  return net;
}

/// A route between two edges with no background traffic (tests add what they need).
inline sim::RouteSpec Route(const std::string& map_name, const std::string& from, const std::string& to,
                            uint64_t seed = 1) {
  sim::RouteSpec r;
  r.id = "test";
  r.map = map_name;
  r.net_file = MapFile(map_name);
  r.start.edge = from;
  r.end.edge = to;
  r.traffic = "empty";
  r.pedestrians = "none";
  r.seed = seed;
  r.source = "test";
  return r;
}

/// What the roadschool binary printed (stdout and stderr) and its exit code.
struct CliResult {
  int code;
  std::string out;
};

/// Runs the roadschool binary with `args` (a shell command line).
inline CliResult RunCli(const std::string& args) {
  const std::string cmd = std::string(ROADSCHOOL_BINARY) + " " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  while (size_t n = fread(buf.data(), 1, buf.size(), pipe)) out.append(buf.data(), n);
  const int status = pclose(pipe);
  return {WEXITSTATUS(status), out};
}

/// A fresh temporary folder, roadschool_NAME_PID, removed with all in it when the test is done
/// (a test leaves nothing behind, passed or failed).
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& name)
      : path_(std::filesystem::temp_directory_path() / ("roadschool_" + name + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  operator const std::filesystem::path&() const { return path_; }
  std::filesystem::path operator/(const std::filesystem::path& p) const { return path_ / p; }
  std::string string() const { return path_.string(); }

 private:
  std::filesystem::path path_;
};

/// A path from the shipped source tree.
inline std::string Source(const std::string& relative) {
  return std::string(ROADSCHOOL_SOURCE_DIR) + "/" + relative;
}

/// A copy of the grid town, at `file`, whose signal A0 stays in its first phase for `seconds` (as
/// a game network's light that a player switches); returns `file`.
inline std::string FrozenGrid(const std::filesystem::path& file, int seconds) {
  std::ifstream in(MapFile("grid"));
  std::stringstream text;
  text << in.rdbuf();
  std::string xml = text.str();
  const size_t phase = xml.find("duration=\"", xml.find("<tlLogic id=\"A0\"")) + 10;
  xml.replace(phase, xml.find('"', phase) - phase, std::to_string(seconds));
  std::ofstream(file) << xml;
  return file.string();
}

}  // namespace roadschool::testing
