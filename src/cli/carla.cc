// roadschool import-carla-routes: CARLA Leaderboard route files as a suite (docs/carla.md)

#include <charconv>
#include <cmath>
#include <cstdio>
#include <memory>

#include "roadschool/io/carla_import.h"
#include "verbs.h"

namespace roadschool::cli {
namespace {

// "X,Y" in metres
Vec2 ParseOffset(const std::string& text) {
  const size_t comma = text.find(',');
  double v[2] = {0, 0};
  bool ok = comma != std::string::npos;
  for (int i = 0; ok && i < 2; ++i) {
    const char* b = text.data() + (i == 0 ? 0 : comma + 1);
    const char* e = i == 0 ? text.data() + comma : text.data() + text.size();
    const auto [end, ec] = std::from_chars(b, e, v[i]);
    ok = b != e && ec == std::errc() && end == e && std::isfinite(v[i]) && std::abs(v[i]) <= 1e7;
  }
  if (!ok)
    throw InputError("--offset: '" + text.substr(0, 40) +
                     "' is not X,Y in metres (e.g. --offset 0.06,328.61)");
  return {v[0], v[1]};
}

}  // namespace

Verb AddImportCarlaRoutes(CLI::App& app) {
  Verb v;
  v.command = app.add_subcommand(
      "import-carla-routes", "a CARLA Leaderboard route file as a suite on a SUMO network (docs/carla.md)");
  auto o = std::make_shared<io::CarlaImportOptions>();
  auto offset = std::make_shared<std::string>();
  v.command->add_option("routes", o->routes_file, "the CARLA route file (routes_*.xml)")->required();
  v.command
      ->add_option("--net", o->net, "the SUMO network of its town (a .net.xml, a built map or sumo:RELATIVE)")
      ->required();
  v.command->add_option("--offset", *offset,
                        "X,Y: network x = CARLA x + X, y = Y - CARLA y (default: the network's netOffset)");
  v.command->add_option("--town", o->town,
                        "the network's CARLA town (default: the network's file name, e.g. Town01)");
  v.command->add_option("--out", o->out, "the suite file to write")->required();
  v.command->add_option("--name", o->suite_name, "the suite's name (default: the out file's name)");
  v.run = [o, offset] {
    if (!offset->empty()) {
      o->offset = ParseOffset(*offset);
      o->has_offset = true;
    }
    const io::CarlaImport imp = io::ImportCarlaRoutes(*o);
    for (const std::string& line : io::CarlaImportReport(imp)) std::printf("%s\n", line.c_str());
    std::printf("wrote %s\n", o->out.c_str());
    return 0;
  };
  return v;
}

}  // namespace roadschool::cli
