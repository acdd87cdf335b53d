#include "roadschool/eval/leaderboard.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "roadschool/core/rng.h"

namespace roadschool::eval {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Bench2Drive's ability table, as it is: `Ability` in tools/ability_benchmark.py of
// Thinklab-SJTU/Bench2Drive v0.0.4 (its Traffic_Signs list names some types twice; a type counts once)
struct AbilityTypes {
  const char* ability;
  std::vector<std::string> types;
};
const std::vector<AbilityTypes>& AbilityTable() {
  static const std::vector<AbilityTypes> table = {
      {"Overtaking",
       {"Accident", "AccidentTwoWays", "ConstructionObstacle", "ConstructionObstacleTwoWays",
        "HazardAtSideLaneTwoWays", "HazardAtSideLane", "ParkedObstacleTwoWays", "ParkedObstacle",
        "VehicleOpensDoorTwoWays"}},
      {"Merging",
       {"CrossingBicycleFlow", "EnterActorFlow", "HighwayExit", "InterurbanActorFlow", "HighwayCutIn",
        "InterurbanAdvancedActorFlow", "MergerIntoSlowTrafficV2", "MergerIntoSlowTraffic",
        "NonSignalizedJunctionLeftTurn", "NonSignalizedJunctionRightTurn",
        "NonSignalizedJunctionLeftTurnEnterFlow", "ParkingExit", "SequentialLaneChange",
        "SignalizedJunctionLeftTurn", "SignalizedJunctionRightTurn", "SignalizedJunctionLeftTurnEnterFlow"}},
      {"Emergency_Brake",
       {"BlockedIntersection", "DynamicObjectCrossing", "HardBreakRoute", "OppositeVehicleTakingPriority",
        "OppositeVehicleRunningRedLight", "ParkingCutIn", "PedestrianCrossing", "ParkingCrossingPedestrian",
        "StaticCutIn", "VehicleTurningRoute", "VehicleTurningRoutePedestrian", "ControlLoss"}},
      {"Give_Way", {"InvadingTurn", "YieldToEmergencyVehicle"}},
      {"Traffic_Signs",
       {"BlockedIntersection",
        "OppositeVehicleTakingPriority",
        "OppositeVehicleRunningRedLight",
        "PedestrianCrossing",
        "VehicleTurningRoute",
        "VehicleTurningRoutePedestrian",
        "EnterActorFlow",
        "CrossingBicycleFlow",
        "NonSignalizedJunctionLeftTurn",
        "NonSignalizedJunctionRightTurn",
        "NonSignalizedJunctionLeftTurnEnterFlow",
        "OppositeVehicleTakingPriority",
        "OppositeVehicleRunningRedLight",
        "PedestrianCrossing",
        "SignalizedJunctionLeftTurn",
        "SignalizedJunctionRightTurn",
        "SignalizedJunctionLeftTurnEnterFlow",
        "T_Junction",
        "VanillaNonSignalizedTurn",
        "VanillaSignalizedTurnEncounterGreenLight",
        "VanillaSignalizedTurnEncounterRedLight",
        "VanillaNonSignalizedTurnEncounterStopsign",
        "VehicleTurningRoute",
        "VehicleTurningRoutePedestrian"}},
  };
  return table;
}

bool Tests(const std::string& scenario_type, const AbilityTypes& a) {
  return std::find(a.types.begin(), a.types.end(), scenario_type) != a.types.end();
}

// the 95% interval of an agent's mean driving score: kResamples percentile-bootstrap resamples from
// one seeded stream, so the page is the same on every run
constexpr int kResamples = 10000;
constexpr uint64_t kBootstrapSeed = 23;
constexpr double kLowerQuantile = 0.025, kUpperQuantile = 0.975;

struct SuiteRun {
  std::string suite, file;
  Results results;
  Summary summary;
  bool complete = true;  // every route of the run has its record (and the file says Finished or Crashed)
  std::vector<std::vector<std::string>> types;  // per record: its scenario types (ScenarioTypesOf)
};

struct Tally {
  int successes = 0, routes = 0;
};

// a choice point: a route's event (its index in roadschool.scenarios) with a way round on either side
struct ChoicePoint {
  std::string route;
  int event = 0;
  std::string type;
  bool operator<(const ChoicePoint& o) const {
    return route != o.route ? route < o.route : event != o.event ? event < o.event : type < o.type;
  }
  bool operator==(const ChoicePoint& o) const {
    return route == o.route && event == o.event && type == o.type;
  }
};

struct Entry {
  std::string agent;
  std::vector<SuiteRun> runs;
  double ds = 0, rc = 0, ip = 0, success = 0, per_km = 0;
  double ds_lo = 0, ds_hi = 0;                      // 95% bootstrap interval of ds
  std::map<std::string, double> infraction_counts;  // by type, over all runs
  double km = 0;
  bool complete = true;  // every run complete
  std::vector<Tally> abilities;          // Bench2Drive successes / routes, per AbilityTable() entry
  std::map<std::string, Tally> by_type;  // the same per scenario type ("": routes without an event)
  std::map<ChoicePoint, ModeCounts> choices;  // the modes taken at each choice point, over every record
};

// what both pages show: the entries ranked, the suites in the order first met, the scenario types met
struct Board {
  std::vector<Entry> entries;
  std::vector<std::string> suites;
  std::vector<std::string> types;  // sorted, "" (no event) last when some route has none
  size_t files = 0;
  bool any_incomplete = false;
  std::vector<ChoicePoint> choice_points;  // sorted: every choice point of any entry
  int reference = -1;                      // the entry the modes are compared with (-1: none)
  std::string reference_file;              // the file that named it
};

std::string F(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

std::string Html(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

// text in a markdown table cell: HTML as in Html(), markdown's own characters backslashed, one line
std::string Md(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '\\': case '`': case '*': case '_': case '[': case ']': case '|': case '~': case '#': case '!':
        out += '\\';
        out += c;
        break;
      default: out += static_cast<unsigned char>(c) < 0x20 ? ' ' : c;
    }
  }
  return out;
}

const char* kLegend[] = {"pedestrian", "vehicle", "layout", "red light", "stop sign"};
const char* kColors[] = {"#d62728", "#ff7f0e", "#8c564b", "#9467bd", "#1f77b4", "#17becf", "#2ca02c", "#7f7f7f"};

// "k of n routes" of an incomplete run
std::string Progress(const SuiteRun& r) {
  const size_t done = r.results.records.size();
  return std::to_string(done) + " of " + std::to_string(std::max<size_t>(r.results.total, done)) + " routes";
}

// each record's scenario types, in the order of results.records: the types of its events
// (roadschool.scenarios), or, for a file without them, its scenario_name when that is a type of
// Bench2Drive's table (a route without events has its route id there); duplicates once
std::vector<std::vector<std::string>> ScenarioTypesOf(const Results& results) {
  std::vector<std::vector<std::string>> out;
  for (const RouteRecord& r : results.records) {
    std::vector<std::string> types;
    for (const ScenarioRecord& sc : r.scenarios) {
      if (std::find(types.begin(), types.end(), sc.type) == types.end()) types.push_back(sc.type);
    }
    if (types.empty() && !AbilitiesOf(r.scenario_name).empty()) types.push_back(r.scenario_name);
    out.push_back(std::move(types));
  }
  return out;
}

// numpy's default percentile (linear between the two nearest ranks) of sorted values
double Percentile(const std::vector<double>& sorted, double q) {
  const double at = q * static_cast<double>(sorted.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(at));
  if (i + 1 >= sorted.size()) return sorted.back();
  return sorted[i] + (at - static_cast<double>(i)) * (sorted[i + 1] - sorted[i]);
}

// the percentile bootstrap of e->ds as it is computed: each resample draws every run's records with
// replacement (as many as it has, divided by the run's total routes, as its DS is) and averages the runs
void Bootstrap(Entry* e) {
  e->ds_lo = e->ds_hi = e->ds;
  size_t records = 0;
  for (const SuiteRun& r : e->runs) records += r.results.records.size();
  if (records == 0) return;
  Rng rng(kBootstrapSeed);
  std::vector<double> means(kResamples, 0.0);
  for (double& mean : means) {
    for (const SuiteRun& r : e->runs) {
      const std::vector<RouteRecord>& recs = r.results.records;
      const size_t n = recs.size(), total = std::max<size_t>(r.results.total, n);
      if (n == 0) continue;
      double sum = 0;
      for (size_t i = 0; i < n; ++i) sum += recs[rng.Index(n)].scores.composed;
      mean += sum / static_cast<double>(total) / static_cast<double>(e->runs.size());
    }
  }
  std::sort(means.begin(), means.end());
  e->ds_lo = Percentile(means, kLowerQuantile);
  e->ds_hi = Percentile(means, kUpperQuantile);
}

// Bench2Drive's per-ability and per-type successes over every record of the agent
void TallyAbilities(Entry* e) {
  e->abilities.assign(AbilityTable().size(), Tally{});
  for (const SuiteRun& r : e->runs) {
    for (size_t k = 0; k < r.results.records.size(); ++k) {
      const bool ok = Bench2DriveSuccess(r.results.records[k]);
      const std::vector<std::string>& types = r.types[k];
      for (size_t a = 0; a < AbilityTable().size(); ++a) {
        if (std::none_of(types.begin(), types.end(),
                         [&](const std::string& t) { return Tests(t, AbilityTable()[a]); })) {
          continue;
        }
        e->abilities[a].successes += ok;
        ++e->abilities[a].routes;
      }
      for (const std::string& t : types.empty() ? std::vector<std::string>{""} : types) {
        e->by_type[t].successes += ok;
        ++e->by_type[t].routes;
      }
    }
  }
}

// the modes taken at every choice point, over every record of the agent (repetitions pooled)
void TallyChoices(Entry* e) {
  for (const SuiteRun& r : e->runs) {
    for (const RouteRecord& rec : r.results.records) {
      for (size_t i = 0; i < rec.scenarios.size(); ++i) {
        const ScenarioRecord& sc = rec.scenarios[i];
        if (!sc.choice) continue;
        ModeCounts& m = e->choices[{rec.route_name, static_cast<int>(i), sc.type}];
        ++(sc.mode == "left"      ? m.left
           : sc.mode == "right"   ? m.right
           : sc.mode == "through" ? m.through
                                  : m.none);
        m.collided += sc.collided;
      }
    }
  }
}

// an agent's figures over its runs: scores averaged per run, infractions summed
void Aggregate(Entry* e) {
  int successes = 0, records = 0;
  for (const SuiteRun& r : e->runs) {
    e->ds += r.summary.driving_score / e->runs.size();
    e->rc += r.summary.route_completion / e->runs.size();
    e->ip += r.summary.infraction_penalty / e->runs.size();
    e->km += r.summary.km_driven;
    e->complete &= r.complete;
    for (const RouteRecord& rec : r.results.records) {
      successes += rec.success;
      ++records;
      for (const Event& ev : rec.events) {
        if (Rule(ev.type).kind == PenaltyKind::kFactor) e->infraction_counts[EventName(ev.type)] += 1;
      }
    }
  }
  double total = 0;
  for (const auto& [k, v] : e->infraction_counts) total += v;
  e->per_km = total / std::max(e->km, 0.001);
  e->success = records ? static_cast<double>(successes) / records : 0.0;
  Bootstrap(e);
  TallyAbilities(e);
  TallyChoices(e);
}

// the file --reference names among `files` (the same file, however written); InputError if none is
size_t ReferenceIndex(const std::vector<std::string>& files, const std::string& reference) {
  std::error_code ec;
  const fs::path want = fs::weakly_canonical(reference, ec);
  for (size_t i = 0; i < files.size(); ++i) {
    std::error_code ec2;
    if (files[i] == reference || (!ec && fs::weakly_canonical(files[i], ec2) == want && !ec2)) return i;
  }
  throw InputError("leaderboard: --reference " + reference +
                   ": not one of the results files given; give it among the files too");
}

// the entry whose modes the others' are compared with: --reference's agent, else the first file's
// whose agent is a teacher ("teacher", "teacher-plan", ...), else none
void ChooseReference(const std::vector<std::string>& files, const std::vector<std::string>& agents,
                     const std::string& reference, Board* b) {
  size_t file = files.size();
  if (!reference.empty()) {
    file = ReferenceIndex(files, reference);
  } else {
    for (size_t i = 0; i < files.size() && file == files.size(); ++i) {
      if (agents[i].rfind("teacher", 0) == 0) file = i;
    }
  }
  if (file == files.size()) return;
  b->reference_file = files[file];
  for (size_t i = 0; i < b->entries.size(); ++i) {
    if (b->entries[i].agent == agents[file]) b->reference = static_cast<int>(i);
  }
}

// reads every file (each validated by ReadResults), one entry per agent, ranked by driving score
Board LoadBoard(const std::vector<std::string>& files, const std::string& reference) {
  Board b;
  b.files = files.size();
  std::map<std::string, Entry> by_agent;
  std::vector<std::string> agents;  // per file
  for (const std::string& f : files) {
    SuiteRun run{"", f, ReadResults(f), {}, true, {}};
    run.suite = run.results.suite;
    run.summary = Summarize(run.results);
    run.types = ScenarioTypesOf(run.results);
    // a partial file (a run still going, killed, or one shard of several) is marked, not ranked as if whole
    run.complete = static_cast<int>(run.results.records.size()) >= run.results.total &&
                   run.results.entry_status != "Started";
    b.any_incomplete |= !run.complete;
    if (std::find(b.suites.begin(), b.suites.end(), run.suite) == b.suites.end()) b.suites.push_back(run.suite);
    Entry& e = by_agent[run.results.agent];
    e.agent = run.results.agent;
    agents.push_back(e.agent);
    e.runs.push_back(std::move(run));
  }
  bool untyped = false;
  for (auto& [agent, e] : by_agent) {
    Aggregate(&e);
    for (const auto& [type, tally] : e.by_type) {
      if (type.empty()) {
        untyped = true;
      } else if (std::find(b.types.begin(), b.types.end(), type) == b.types.end()) {
        b.types.push_back(type);
      }
    }
    for (const auto& [point, counts] : e.choices) b.choice_points.push_back(point);
    b.entries.push_back(std::move(e));
  }
  std::sort(b.choice_points.begin(), b.choice_points.end());
  b.choice_points.erase(std::unique(b.choice_points.begin(), b.choice_points.end()), b.choice_points.end());
  std::sort(b.types.begin(), b.types.end());
  if (untyped && !b.types.empty()) b.types.push_back("");
  std::sort(b.entries.begin(), b.entries.end(), [](const Entry& x, const Entry& y) {
    return x.ds != y.ds ? x.ds > y.ds : x.agent < y.agent;
  });
  ChooseReference(files, agents, reference, &b);
  return b;
}

const SuiteRun* RunOn(const Entry& e, const std::string& suite) {
  auto it = std::find_if(e.runs.begin(), e.runs.end(), [&](const SuiteRun& r) { return r.suite == suite; });
  return it == e.runs.end() ? nullptr : &*it;
}

// the notes under both tables: which files are partial
std::vector<std::string> IncompleteNotes(const Board& b) {
  std::vector<std::string> notes;
  for (const Entry& e : b.entries) {
    for (const SuiteRun& r : e.runs) {
      if (!r.complete) notes.push_back(e.agent + " on " + r.suite + " (" + r.file + "): " + Progress(r));
    }
  }
  return notes;
}

// the mean DS with its 95% interval: "75.90 [68.10, 83.00]"
std::string DsCell(const Entry& e) {
  return F("%.2f", e.ds) + " [" + F("%.2f", e.ds_lo) + ", " + F("%.2f", e.ds_hi) + "]";
}

// a success rate with its counts, "66.67% (2/3)", or "-" without routes
std::string RateCell(const Tally& t) {
  if (t.routes == 0) return "-";
  return F("%.2f%%", 100.0 * t.successes / t.routes) + " (" + std::to_string(t.successes) + "/" +
         std::to_string(t.routes) + ")";
}

// a table of plain text cells (escaped when written), for the ability and scenario-type tables
struct Grid {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  size_t text_columns = 1;  // the first columns hold names (left-aligned in HTML), the rest figures
};

// per agent, ranked: its success rate per ability and their mean over the abilities it has routes of
Grid AbilityGrid(const Board& b) {
  Grid g;
  g.header.push_back("agent");
  for (const AbilityTypes& a : AbilityTable()) g.header.push_back(a.ability);
  g.header.push_back("mean");
  for (const Entry& e : b.entries) {
    std::vector<std::string> row = {e.agent + (e.complete ? "" : " (incomplete)")};
    double sum = 0;
    int with_routes = 0;
    for (const Tally& t : e.abilities) {
      row.push_back(RateCell(t));
      if (t.routes == 0) continue;
      sum += 100.0 * t.successes / t.routes;
      ++with_routes;
    }
    row.push_back(with_routes ? F("%.2f%%", sum / with_routes) : "-");
    g.rows.push_back(std::move(row));
  }
  return g;
}

// per scenario type met (rows), per agent (columns): successes / routes
Grid TypeGrid(const Board& b) {
  Grid g;
  g.header = {"scenario type", "abilities"};
  g.text_columns = 2;
  for (const Entry& e : b.entries) g.header.push_back(e.agent);
  for (const std::string& type : b.types) {
    std::string abilities;
    for (const std::string& a : AbilitiesOf(type)) abilities += (abilities.empty() ? "" : ", ") + a;
    std::vector<std::string> row = {type.empty() ? "(no event)" : type, abilities.empty() ? "-" : abilities};
    for (const Entry& e : b.entries) {
      auto it = e.by_type.find(type);
      row.push_back(it == e.by_type.end()
                        ? "-"
                        : std::to_string(it->second.successes) + "/" + std::to_string(it->second.routes));
    }
    g.rows.push_back(std::move(row));
  }
  return g;
}

// the entries in the choice-point table's order: the reference first, then the ranking's
std::vector<const Entry*> ChoiceColumns(const Board& b) {
  std::vector<const Entry*> out;
  if (b.reference >= 0) out.push_back(&b.entries[static_cast<size_t>(b.reference)]);
  for (size_t i = 0; i < b.entries.size(); ++i) {
    if (static_cast<int>(i) != b.reference) out.push_back(&b.entries[i]);
  }
  return out;
}

// per choice point (rows), per agent (columns: the modes taken, the collisions, and beside the
// reference's the distance of the modes to its); the last row, each agent's means over the points
Grid ChoiceGrid(const Board& b) {
  Grid g;
  g.header = {"route", "event", "type"};
  g.text_columns = 3;
  const Entry* ref = b.reference >= 0 ? &b.entries[static_cast<size_t>(b.reference)] : nullptr;
  const std::vector<const Entry*> columns = ChoiceColumns(b);
  for (const Entry* e : columns) {
    g.header.push_back(e->agent + " left/right/through/none");
    g.header.push_back(e->agent + " collided");
    if (ref && e != ref) g.header.push_back(e->agent + " TV");
  }
  struct Mean {
    double collided = 0, tv = 0;
    int points = 0, tv_points = 0;
  };
  std::vector<Mean> means(columns.size());
  for (const ChoicePoint& p : b.choice_points) {
    std::vector<std::string> row = {p.route, std::to_string(p.event), p.type};
    auto counts_of = [&](const Entry& e) {
      auto it = e.choices.find(p);
      return it == e.choices.end() ? ModeCounts{} : it->second;
    };
    for (size_t k = 0; k < columns.size(); ++k) {
      const ModeCounts m = counts_of(*columns[k]);
      if (m.records() == 0) {
        row.insert(row.end(), {"-", "-"});
      } else {
        row.push_back(std::to_string(m.left) + "/" + std::to_string(m.right) + "/" +
                      std::to_string(m.through) + "/" + std::to_string(m.none));
        const double rate = static_cast<double>(m.collided) / m.records();
        row.push_back(F("%.2f%%", 100.0 * rate) + " (" + std::to_string(m.collided) + "/" +
                      std::to_string(m.records()) + ")");
        means[k].collided += rate;
        ++means[k].points;
      }
      if (!ref || columns[k] == ref) continue;
      const double tv = ModeDistance(m, counts_of(*ref));
      row.push_back(tv < 0 ? "-" : F("%.2f", tv));
      if (tv >= 0) means[k].tv += tv, ++means[k].tv_points;
    }
    g.rows.push_back(std::move(row));
  }
  std::vector<std::string> last = {"mean", "", ""};
  for (size_t k = 0; k < columns.size(); ++k) {
    last.push_back("");
    last.push_back(means[k].points ? F("%.2f%%", 100.0 * means[k].collided / means[k].points) : "-");
    if (ref && columns[k] != ref) {
      last.push_back(means[k].tv_points ? F("%.2f", means[k].tv / means[k].tv_points) : "-");
    }
  }
  g.rows.push_back(std::move(last));
  return g;
}

std::string ChoiceNote(const Board& b) {
  std::string note =
      "A choice point is an obstacle event that may be passed on either side (side: either). Per agent, the "
      "records at it (repetitions and files pooled) by the way taken: left/right/through/none (none: never "
      "passed); collided: the records in which the ego hit the event's actors; mean: over the choice points "
      "the agent has records of. ";
  if (b.reference < 0) {
    return note + "No reference agent (no teacher's file; give one with --reference FILE): no mode distance.";
  }
  return note +
         "TV: the total-variation distance of the agent's modes to the reference's, 0.5 * sum over "
         "{left, right, other} of |p(m) - p_ref(m)| (other: through or none); reference: " +
         b.entries[static_cast<size_t>(b.reference)].agent + " (" + b.reference_file + ").";
}

void MarkdownGrid(const Grid& g, std::ostream& md) {
  md << "|";
  for (const std::string& h : g.header) md << " " << Md(h) << " |";
  md << "\n|";
  for (size_t i = 0; i < g.header.size(); ++i) md << "---|";
  md << "\n";
  for (const auto& row : g.rows) {
    md << "|";
    for (const std::string& c : row) md << " " << Md(c) << " |";
    md << "\n";
  }
}

void HtmlGrid(const Grid& g, const std::string& id, std::ostream& h) {
  h << "<table id=\"" << id << "\"><tr>";
  for (size_t i = 0; i < g.header.size(); ++i) {
    h << (i < g.text_columns ? "<th class=\"l\">" : "<th>") << Html(g.header[i]) << "</th>";
  }
  h << "</tr>\n";
  for (const auto& row : g.rows) {
    h << "<tr>";
    for (size_t i = 0; i < row.size(); ++i) {
      h << (i < g.text_columns ? "<td class=\"l\">" : "<td>") << Html(row[i]) << "</td>";
    }
    h << "</tr>\n";
  }
  h << "</table>\n";
}

constexpr const char* kAbilityNote =
    "Bench2Drive's success (tools/ability_benchmark.py): status Completed or Perfect and no infraction "
    "but minimum speed. A route counts for an ability when one of its events' scenario types is in "
    "Bench2Drive's list for it; mean: over the abilities with routes.";

void MarkdownAbilities(const Board& b, std::ostream& md) {
  md << "\n### Success per ability (Bench2Drive)\n\n";
  MarkdownGrid(AbilityGrid(b), md);
  md << "\n" << kAbilityNote << "\n";
  if (b.types.empty()) return;
  md << "\n### Success per scenario type (successes/routes)\n\n";
  MarkdownGrid(TypeGrid(b), md);
}

void MarkdownChoices(const Board& b, std::ostream& md) {
  if (b.choice_points.empty()) return;
  md << "\n### Choice points (multi-modal)\n\n";
  MarkdownGrid(ChoiceGrid(b), md);
  md << "\n" << Md(ChoiceNote(b)) << "\n";
}

void HtmlChoices(const Board& b, std::ostream& h) {
  if (b.choice_points.empty()) return;
  h << "<h2>Choice points (multi-modal)</h2>\n";
  HtmlGrid(ChoiceGrid(b), "choice-points", h);
  h << "<p class=\"muted\">" << Html(ChoiceNote(b)) << "</p>\n";
}

void HtmlAbilities(const Board& b, std::ostream& h) {
  h << "<h2>Success per ability (Bench2Drive)</h2>\n";
  HtmlGrid(AbilityGrid(b), "abilities", h);
  h << "<p class=\"muted\">" << Html(kAbilityNote) << "</p>\n";
  if (b.types.empty()) return;
  h << "<h2>Success per scenario type (successes/routes)</h2>\n";
  HtmlGrid(TypeGrid(b), "scenario-types", h);
}

std::string IntervalNote() {
  return "DS [95% CI]: the mean driving score and its 95% percentile-bootstrap interval over routes (" +
         std::to_string(kResamples) + " resamples, seed " + std::to_string(kBootstrapSeed) + ").";
}

std::string MarkdownTable(const Board& b) {
  std::ostringstream md;
  md << "| rank | agent | DS [95% CI] | RC | IP | success | infractions/km |";
  for (const auto& s : b.suites) md << " DS " << Md(s) << " |";
  md << "\n|---|---|---|---|---|---|---|";
  for (size_t i = 0; i < b.suites.size(); ++i) md << "---|";
  md << "\n";
  for (size_t i = 0; i < b.entries.size(); ++i) {
    const Entry& e = b.entries[i];
    md << "| " << i + 1 << " | " << Md(e.agent) << (e.complete ? "" : " (incomplete)") << " | " << DsCell(e)
       << " | " << F("%.2f", e.rc) << " | " << F("%.3f", e.ip) << " | " << F("%.0f%%", 100 * e.success)
       << " | " << F("%.2f", e.per_km) << " |";
    for (const auto& s : b.suites) {
      const SuiteRun* r = RunOn(e, s);
      md << " " << (r ? F("%.2f", r->summary.driving_score) + (r->complete ? "" : "\\*") : std::string("-")) << " |";
    }
    md << "\n";
  }
  const std::vector<std::string> notes = IncompleteNotes(b);
  if (!notes.empty()) {
    md << "\n\\* incomplete: missing routes count 0, so the figure is not final:\n";
    for (const std::string& n : notes) md << "- " << Md(n) << "\n";
  }
  md << "\n" << IntervalNote() << "\n";
  MarkdownAbilities(b, md);
  MarkdownChoices(b, md);
  return md.str();
}

void HtmlRanking(const Board& b, std::ostream& h) {
  h << "<table id=\"ranking\"><tr><th>rank</th><th class=\"l\">agent</th><th>DS [95% "
       "CI]</th><th>RC</th><th>IP</th>"
       "<th>success</th><th>infractions/km</th>";
  for (const auto& s : b.suites) h << "<th>DS " << Html(s) << "</th>";
  h << "</tr>\n";
  for (size_t i = 0; i < b.entries.size(); ++i) {
    const Entry& e = b.entries[i];
    h << "<tr" << (e.complete ? "" : " class=\"incomplete\"") << "><td>" << i + 1 << "</td><td class=\"l\">"
      << Html(e.agent) << (e.complete ? "" : " <span class=\"muted\">(incomplete)</span>") << "</td><td>"
      << DsCell(e) << "</td><td>" << F("%.2f", e.rc) << "</td><td>" << F("%.3f", e.ip) << "</td><td>"
      << F("%.0f%%", 100 * e.success) << "</td><td>" << F("%.2f", e.per_km) << "</td>";
    for (const auto& s : b.suites) {
      const SuiteRun* r = RunOn(e, s);
      h << "<td>" << (r ? F("%.2f", r->summary.driving_score) + (r->complete ? "" : "*") : std::string("-"))
        << "</td>";
    }
    h << "</tr>\n";
  }
  h << "</table>\n<p class=\"muted\">" << IntervalNote() << "</p>\n";
  const std::vector<std::string> notes = IncompleteNotes(b);
  if (!notes.empty()) {
    h << "<p id=\"incomplete\" class=\"muted\">* incomplete: missing routes count 0, so the figure is not final:";
    for (const std::string& n : notes) h << "<br>" << Html(n);
    h << "</p>\n";
  }
}

constexpr int kBarH = 26, kLabelW = 260, kChartW = 520;

// chart 1: driving score bars (scores are validated in [0, 100] when read)
void HtmlScoreChart(const Board& b, std::ostream& h) {
  h << "<h2>Driving score</h2>\n<svg id=\"chart-ds\" width=\"" << kLabelW + kChartW + 60 << "\" height=\""
    << b.entries.size() * kBarH + 20 << "\" role=\"img\">\n";
  for (size_t i = 0; i < b.entries.size(); ++i) {
    const double w = kChartW * b.entries[i].ds / 100.0;
    const int y = static_cast<int>(i) * kBarH + 5;
    h << "<text x=\"" << kLabelW - 6 << "\" y=\"" << y + 16 << "\" text-anchor=\"end\" font-size=\"13\">"
      << Html(b.entries[i].agent.substr(0, 36)) << "</text><rect class=\"bar\" x=\"" << kLabelW << "\" y=\""
      << y << "\" width=\"" << F("%.1f", std::max(w, 1.0)) << "\" height=\"" << kBarH - 6
      << "\" fill=\"#1f77b4\"/>";
    // the 95% interval as a whisker across the bar's end
    const double lo = kLabelW + kChartW * b.entries[i].ds_lo / 100.0,
                 hi = kLabelW + kChartW * b.entries[i].ds_hi / 100.0;
    const int mid = y + (kBarH - 6) / 2;
    h << "<path class=\"ci\" d=\"M" << F("%.1f", lo) << " " << mid << "H" << F("%.1f", hi) << "M"
      << F("%.1f", lo) << " " << mid - 5 << "v10M" << F("%.1f", hi) << " " << mid - 5
      << "v10\" stroke=\"#222\" fill=\"none\"/>"
      << "<text x=\"" << F("%.1f", std::max(kLabelW + w, hi) + 4) << "\" y=\"" << y + 16
      << "\" font-size=\"12\">" << F("%.1f", b.entries[i].ds) << "</text>\n";
  }
  h << "</svg>\n";
}

// chart 2: infractions per km, stacked by type
void HtmlInfractionChart(const Board& b, std::ostream& h) {
  const std::vector<std::string> kinds = {"collisions_pedestrian", "collisions_vehicle", "collisions_layout",
                                          "red_light", "stop_infraction"};
  double max_km = 0.01;
  for (const Entry& e : b.entries) max_km = std::max(max_km, e.per_km);
  h << "<h2>Infractions per km</h2>\n<svg id=\"chart-infractions\" width=\"" << kLabelW + kChartW + 60
    << "\" height=\"" << b.entries.size() * kBarH + 40 << "\" role=\"img\">\n";
  for (size_t i = 0; i < b.entries.size(); ++i) {
    const Entry& e = b.entries[i];
    const int y = static_cast<int>(i) * kBarH + 5;
    h << "<text x=\"" << kLabelW - 6 << "\" y=\"" << y + 16 << "\" text-anchor=\"end\" font-size=\"13\">"
      << Html(e.agent.substr(0, 36)) << "</text>";
    double x = kLabelW;
    for (size_t k = 0; k < kinds.size(); ++k) {
      auto it = e.infraction_counts.find(kinds[k]);
      if (it == e.infraction_counts.end()) continue;
      const double w = kChartW * (it->second / std::max(e.km, 0.001)) / max_km;
      h << "<rect class=\"bar\" x=\"" << F("%.1f", x) << "\" y=\"" << y << "\" width=\"" << F("%.1f", w)
        << "\" height=\"" << kBarH - 6 << "\" fill=\"" << kColors[k] << "\"><title>" << kinds[k]
        << "</title></rect>";
      x += w;
    }
    h << "<text x=\"" << F("%.1f", x + 4) << "\" y=\"" << y + 16 << "\" font-size=\"12\">" << F("%.2f", e.per_km)
      << "</text>\n";
  }
  const int legend_y = static_cast<int>(b.entries.size()) * kBarH + 25;
  for (size_t k = 0; k < kinds.size(); ++k) {
    h << "<rect x=\"" << kLabelW + k * 105 << "\" y=\"" << legend_y - 10 << "\" width=\"10\" height=\"10\" fill=\""
      << kColors[k] << "\"/><text x=\"" << kLabelW + k * 105 + 14 << "\" y=\"" << legend_y
      << "\" font-size=\"11\">" << kLegend[k] << "</text>";
  }
  h << "\n</svg>\n";
}

// per-route details, with links to videos
void HtmlRouteDetails(const Board& b, const fs::path& out, std::ostream& h) {
  for (const Entry& e : b.entries) {
    for (const SuiteRun& r : e.runs) {
      h << "<h2>" << Html(e.agent) << " on " << Html(r.suite)
        << (r.complete ? "" : " <span class=\"muted\">(incomplete: " + Progress(r) + ")</span>")
        << "</h2>\n<table class=\"routes\"><tr>"
        << "<th class=\"l\">route</th><th class=\"l\">town</th><th class=\"l\">status</th><th>DS</th><th>RC</th>"
        << "<th>IP</th><th class=\"l\">infractions</th><th class=\"l\">video</th></tr>\n";
      for (const RouteRecord& rec : r.results.records) {
        std::map<std::string, int> counts;
        for (const Event& ev : rec.events) counts[EventName(ev.type)]++;
        std::string inf;
        for (const auto& [k, v] : counts) inf += (inf.empty() ? "" : ", ") + k + " &times;" + std::to_string(v);
        std::string video = "-";
        std::error_code ec;
        if (!rec.video.empty() && fs::exists(rec.video, ec)) {
          const std::string rel = fs::relative(fs::absolute(rec.video), fs::absolute(out), ec).string();
          video = "<a href=\"" + Html(rel) + "\">video</a>";
        }
        h << "<tr><td class=\"l\">" << Html(rec.route_name) << " rep" << rec.repetition << "</td><td class=\"l\">"
          << Html(rec.town) << "</td><td class=\"l\">" << Html(rec.status) << "</td><td>"
          << F("%.2f", rec.scores.composed) << "</td><td>" << F("%.2f", rec.scores.route) << "</td><td>"
          << F("%.3f", rec.scores.penalty) << "</td><td class=\"l\">" << (inf.empty() ? "-" : inf)
          << "</td><td class=\"l\">" << video << "</td></tr>\n";
      }
      h << "</table>\n";
    }
  }
}

std::string HtmlPage(const Board& b, const fs::path& out) {
  std::ostringstream h;
  h << "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>roadschool leaderboard</title>\n"
       "<style>body{font-family:sans-serif;margin:2em;max-width:1100px}table{border-collapse:collapse;margin:1em 0}"
       "th,td{border:1px solid #ccc;padding:4px 8px;text-align:right}th{background:#f0f0f0}"
       "td.l,th.l{text-align:left}h2{margin-top:2em}.muted{color:#777}tr.incomplete{color:#777}</style></head>"
       "<body>\n<h1>roadschool leaderboard</h1>\n<p class=\"muted\">Driving score = route completion &times; "
       "infraction penalty, with the CARLA Leaderboard's penalties. "
    << b.files << " results file(s).</p>\n";
  HtmlRanking(b, h);
  HtmlAbilities(b, h);
  HtmlChoices(b, h);
  HtmlScoreChart(b, h);
  HtmlInfractionChart(b, h);
  HtmlRouteDetails(b, out, h);
  h << "</body></html>\n";
  return h.str();
}

}  // namespace

const std::vector<std::string>& Abilities() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const AbilityTypes& a : AbilityTable()) n.push_back(a.ability);
    return n;
  }();
  return names;
}

std::vector<std::string> AbilitiesOf(const std::string& scenario_type) {
  std::vector<std::string> out;
  for (const AbilityTypes& a : AbilityTable()) {
    if (Tests(scenario_type, a)) out.push_back(a.ability);
  }
  return out;
}

bool Bench2DriveSuccess(const RouteRecord& record) {
  if (record.status != "Completed" && record.status != "Perfect") return false;
  return std::all_of(record.events.begin(), record.events.end(),
                     [](const Event& e) { return e.type == EventType::kMinSpeed; });
}

double ModeDistance(const ModeCounts& p, const ModeCounts& q) {
  if (p.records() == 0 || q.records() == 0) return -1.0;
  const double n = p.records(), m = q.records();
  return 0.5 * (std::abs(p.left / n - q.left / m) + std::abs(p.right / n - q.right / m) +
                std::abs((p.through + p.none) / n - (q.through + q.none) / m));
}

LeaderboardFiles WriteLeaderboard(const std::vector<std::string>& files, const std::string& out_dir,
                                  std::string* table, const std::string& reference) {
  if (files.empty()) throw InputError("leaderboard: give one or more results files (roadschool eval --out ...)");
  if (!reference.empty()) ReferenceIndex(files, reference);  // before any file is read
  const Board board = LoadBoard(files, reference);
  const std::string md = MarkdownTable(board);
  if (table) *table = md;
  const fs::path out(out_dir);
  LeaderboardFiles paths{(out / "leaderboard.md").string(), (out / "index.html").string()};
  WriteFileAtomic(paths.markdown, md);
  WriteFileAtomic(paths.html, HtmlPage(board, out));
  return paths;
}

}  // namespace roadschool::eval
