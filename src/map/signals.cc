#include "roadschool/map/signals.h"

#include <pugixml.hpp>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "roadschool/core/process.h"
#include "roadschool/core/types.h"

namespace roadschool::map {
namespace fs = std::filesystem;
namespace {

// FNV-1a over the network's bytes and the signal list: the cache key of a rebuild
uint64_t KeyOf(const std::string& net_file, const std::vector<std::string>& signals) {
  std::ifstream in(net_file, std::ios::binary);
  uint64_t h = 1469598103934665603ULL;
  auto mix = [&h](unsigned char c) { h = (h ^ c) * 1099511628211ULL; };
  char buf[1 << 16];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    for (std::streamsize i = 0; i < in.gcount(); ++i) mix(static_cast<unsigned char>(buf[i]));
  }
  for (const std::string& s : signals) {
    for (char c : s) mix(static_cast<unsigned char>(c));
    mix(0);
  }
  return h;
}

std::string Netconvert() {
  if (const char* env = std::getenv("ROADSCHOOL_NETCONVERT"); env && *env) return env;
  if (const char* path = std::getenv("PATH")) {
    std::istringstream dirs(path);
    for (std::string dir; std::getline(dirs, dir, ':');) {
      const fs::path p = fs::path(dir.empty() ? "." : dir) / "netconvert";
      if (::access(p.c_str(), X_OK) == 0) return p.string();
    }
  }
  return "netconvert";
}

// runs netconvert with `args`; throws InputError naming the network on failure
void RunNetconvert(const std::string& net_file, std::vector<std::string> args) {
  args.insert(args.begin(), Netconvert());
  for (const char* a : {"--no-warnings", "true", "--xml-validation", "never", "--xml-validation.net", "never"}) {
    args.push_back(a);
  }
  WorkerPool pool({.max_jobs = 1, .wall_limit_s = 600.0, .forward_stderr = false});
  pool.Add({.id = 0, .argv = args, .stdout_to_stderr = true});
  for (const TaskEnd& end : pool.Wait()) {
    if (!end.ok()) {
      throw InputError(net_file + ": its signals cannot be rebuilt: " + args[0] + " " + end.Describe() +
                       " (install SUMO's netconvert, or set ROADSCHOOL_NETCONVERT; or leave signals as_is)");
    }
  }
}

// link index of every connection a signal controls, by "from_lane>to_lane"
std::map<std::string, int> ControlledLinks(const pugi::xml_node& net, const std::string& signal) {
  std::map<std::string, int> links;
  for (pugi::xml_node c : net.children("connection")) {
    if (signal != c.attribute("tl").value()) continue;
    links[std::string(c.attribute("from").value()) + "_" + c.attribute("fromLane").value() + ">" +
          c.attribute("to").value() + "_" + c.attribute("toLane").value()] = c.attribute("linkIndex").as_int(-1);
  }
  return links;
}

pugi::xml_node LoadNet(pugi::xml_document* doc, const std::string& file, const std::string& net_file) {
  if (!doc->load_file(file.c_str()) || !doc->child("net")) {
    throw InputError(net_file + ": its signals cannot be rebuilt: netconvert wrote no readable network");
  }
  return doc->child("net");
}

// the rebuilt program of `signal`, its states indexed as the network's links; throws InputError
std::vector<SignalPhase> MappedProgram(const pugi::xml_node& original, const pugi::xml_node& rebuilt,
                                       const std::string& signal, const std::string& net_file) {
  const std::string what = net_file + ": signal '" + signal + "' cannot be rebuilt: ";
  const pugi::xml_node logic = rebuilt.find_child_by_attribute("tlLogic", "id", signal.c_str());
  if (!logic) throw InputError(what + "netconvert built no program for it");
  const std::map<std::string, int> ours = ControlledLinks(original, signal);
  const std::map<std::string, int> theirs = ControlledLinks(rebuilt, signal);
  size_t width = 0;
  for (const auto& [link, index] : ours) width = std::max(width, static_cast<size_t>(index + 1));
  for (const auto& [link, index] : ours) {
    if (!theirs.count(link)) throw InputError(what + "netconvert's program does not control link " + link);
  }
  for (const auto& [link, index] : theirs) {
    if (!ours.count(link)) throw InputError(what + "netconvert's program controls link " + link + ", the network's does not");
  }
  std::vector<SignalPhase> phases;
  for (pugi::xml_node ph : logic.children("phase")) {
    const std::string state = ph.attribute("state").value();
    std::string mapped(width, 'r');
    std::vector<char> set(width, 0);
    for (const auto& [link, index] : ours) {
      const int from = theirs.at(link);
      if (index < 0 || from < 0 || from >= static_cast<int>(state.size())) {
        throw InputError(what + "link " + link + " has no valid link index");
      }
      if (set[index] && mapped[index] != state[from]) {
        throw InputError(what + "links sharing its link index " + std::to_string(index) + " get different states");
      }
      mapped[index] = state[from];
      set[index] = 1;
    }
    phases.push_back({ph.attribute("duration").as_double(), 0.0, mapped});
  }
  if (phases.empty()) throw InputError(what + "netconvert's program has no phases");
  return phases;
}

std::string Escaped(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '&') out += "&amp;"; else if (c == '<') out += "&lt;"; else if (c == '"') out += "&quot;"; else out += c;
  }
  return out;
}

}  // namespace

std::vector<FrozenPhase> FrozenSignals(const RoadNetwork& net) {
  std::vector<FrozenPhase> frozen;
  for (const SignalProgram& p : net.signal_programs()) {
    for (size_t i = 0; i < p.phases.size(); ++i) {
      const SignalPhase& ph = p.phases[i];
      const double longest = ph.max_duration_s > 0.0 && p.type != "static" ? ph.max_duration_s : ph.duration_s;
      if (ph.duration_s >= kFrozenPhase_s && longest >= kFrozenPhase_s) {
        frozen.push_back({p.id, p.program, static_cast<int>(i), ph.duration_s, ph.state});
        break;
      }
    }
  }
  return frozen;
}

std::string DefaultSignalPrograms(const std::string& net_file, const std::vector<std::string>& signals) {
  char key[32];
  std::snprintf(key, sizeof key, "%016llx", static_cast<unsigned long long>(KeyOf(net_file, signals)));
  const fs::path dir = fs::temp_directory_path() / "roadschool_signals";
  const fs::path out = dir / (std::string(key) + ".add.xml");
  std::error_code ec;
  if (fs::is_regular_file(out, ec)) return out.string();
  fs::create_directories(dir, ec);
  const fs::path work = dir / (std::string(key) + "." + std::to_string(::getpid()) + ".d");
  fs::create_directories(work, ec);
  struct Cleanup {
    fs::path p;
    ~Cleanup() {
      std::error_code e;
      fs::remove_all(p, e);
    }
  } cleanup{work};

  // the network as netconvert's plain files, then rebuilt without its signal programs (.tll.xml)
  const std::string plain = (work / "p").string();
  RunNetconvert(net_file, {"-s", net_file, "--plain-output-prefix", plain, "-o", (work / "same.net.xml").string()});
  const std::string rebuilt_file = (work / "rebuilt.net.xml").string();
  std::vector<std::string> args = {"-n", plain + ".nod.xml", "-e", plain + ".edg.xml", "-x", plain + ".con.xml",
                                   "-o", rebuilt_file};
  if (fs::is_regular_file(plain + ".typ.xml", ec)) {
    args.push_back("-t");
    args.push_back(plain + ".typ.xml");
  }
  RunNetconvert(net_file, args);

  pugi::xml_document original_doc, rebuilt_doc;
  const pugi::xml_node original = LoadNet(&original_doc, net_file, net_file);
  const pugi::xml_node rebuilt = LoadNet(&rebuilt_doc, rebuilt_file, net_file);
  std::ostringstream xml;
  xml << "<additional>\n";
  for (const std::string& signal : signals) {
    xml << "  <tlLogic id=\"" << Escaped(signal) << "\" type=\"static\" programID=\"" << kDefaultProgramId
        << "\" offset=\"0\">\n";
    for (const SignalPhase& ph : MappedProgram(original, rebuilt, signal, net_file)) {
      xml << "    <phase duration=\"" << ph.duration_s << "\" state=\"" << ph.state << "\"/>\n";
    }
    xml << "  </tlLogic>\n";
  }
  xml << "</additional>\n";
  const fs::path tmp = out.string() + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream f(tmp);
    f << xml.str();
    if (!f) throw InputError(net_file + ": cannot write its rebuilt signal programs to " + tmp.string());
  }
  fs::rename(tmp, out, ec);
  if (ec) throw InputError(net_file + ": cannot write its rebuilt signal programs to " + out.string());
  return out.string();
}

}  // namespace roadschool::map
