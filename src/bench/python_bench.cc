#include "python_bench.h"

#include <cstdio>
#include <stdexcept>
#include <ostream>

#include "roadschool/core/types.h"

namespace roadschool::bench {

nlohmann::json MeasurePython(const std::string& bench_suite_file, std::ostream& log) {
  // the measurement runs in a Python process of its own: the module is a copy of the library,
  // and libsumo runs one simulation a process
  const std::string command = std::string("PYTHONPATH='") + ROADSCHOOL_PYTHON_DIR + "' '" + ROADSCHOOL_PYTHON_EXE +
                              "' -m roadschool.bench --suite '" + bench_suite_file + "'";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) throw std::runtime_error("bench: cannot run " + command);
  std::string text;
  char buf[4096];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, pipe)) > 0;) text.append(buf, n);
  const int status = pclose(pipe);
  nlohmann::json figures = nlohmann::json::parse(text, nullptr, false);
  if (status != 0 || figures.is_discarded() || !figures.contains("overhead_ratio")) {
    log << "python: the measurement failed (" << command << ")\n";
    return {{"error", "the measurement failed: " + command}};
  }
  char line[200];
  std::snprintf(line, sizeof line,
                "python Env step (%s, front camera): %.0f steps/s from Python, %.0f in C++, overhead ratio %.3f "
                "(CPU time; wall %.3f)\n",
                figures.value("route", "").c_str(), figures.value("env_steps_per_s", 0.0),
                figures.value("cpp_steps_per_s", 0.0), figures.value("overhead_ratio", 0.0),
                figures.value("overhead_ratio_wall", 0.0));
  log << line << std::flush;
  return figures;
}

}  // namespace roadschool::bench
