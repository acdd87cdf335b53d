#include "roadschool/eval/leaderboard.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include "roadschool/eval/results.h"

namespace roadschool::eval {
namespace {

namespace fs = std::filesystem;

struct SuiteRun {
  std::string suite, file;
  Results results;
  Summary summary;
  bool complete = true;  // every route of the run has its record (and the file says Finished or Crashed)
};

struct Entry {
  std::string agent;
  std::vector<SuiteRun> runs;
  double ds = 0, rc = 0, ip = 0, success = 0, per_km = 0;
  std::map<std::string, double> infraction_counts;  // by type, over all runs
  double km = 0;
  bool complete = true;  // every run complete
};

// what both pages show: the entries ranked, the suites in the order first met
struct Board {
  std::vector<Entry> entries;
  std::vector<std::string> suites;
  size_t files = 0;
  bool any_incomplete = false;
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
}

// reads every file (each validated by ReadResults), one entry per agent, ranked by driving score
Board LoadBoard(const std::vector<std::string>& files) {
  Board b;
  b.files = files.size();
  std::map<std::string, Entry> by_agent;
  for (const std::string& f : files) {
    SuiteRun run{"", f, ReadResults(f), {}};
    run.suite = run.results.suite;
    run.summary = Summarize(run.results);
    // a partial file (a run still going, killed, or one shard of several) is marked, not ranked as if whole
    run.complete = static_cast<int>(run.results.records.size()) >= run.results.total &&
                   run.results.entry_status != "Started";
    b.any_incomplete |= !run.complete;
    if (std::find(b.suites.begin(), b.suites.end(), run.suite) == b.suites.end()) b.suites.push_back(run.suite);
    Entry& e = by_agent[run.results.agent];
    e.agent = run.results.agent;
    e.runs.push_back(std::move(run));
  }
  for (auto& [agent, e] : by_agent) {
    Aggregate(&e);
    b.entries.push_back(std::move(e));
  }
  std::sort(b.entries.begin(), b.entries.end(), [](const Entry& x, const Entry& y) {
    return x.ds != y.ds ? x.ds > y.ds : x.agent < y.agent;
  });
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

std::string MarkdownTable(const Board& b) {
  std::ostringstream md;
  md << "| rank | agent | DS | RC | IP | success | infractions/km |";
  for (const auto& s : b.suites) md << " DS " << Md(s) << " |";
  md << "\n|---|---|---|---|---|---|---|";
  for (size_t i = 0; i < b.suites.size(); ++i) md << "---|";
  md << "\n";
  for (size_t i = 0; i < b.entries.size(); ++i) {
    const Entry& e = b.entries[i];
    md << "| " << i + 1 << " | " << Md(e.agent) << (e.complete ? "" : " (incomplete)") << " | " << F("%.2f", e.ds)
       << " | " << F("%.2f", e.rc) << " | " << F("%.3f", e.ip) << " | " << F("%.0f%%", 100 * e.success) << " | "
       << F("%.2f", e.per_km) << " |";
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
  return md.str();
}

void HtmlRanking(const Board& b, std::ostream& h) {
  h << "<table id=\"ranking\"><tr><th>rank</th><th class=\"l\">agent</th><th>DS</th><th>RC</th><th>IP</th>"
       "<th>success</th><th>infractions/km</th>";
  for (const auto& s : b.suites) h << "<th>DS " << Html(s) << "</th>";
  h << "</tr>\n";
  for (size_t i = 0; i < b.entries.size(); ++i) {
    const Entry& e = b.entries[i];
    h << "<tr" << (e.complete ? "" : " class=\"incomplete\"") << "><td>" << i + 1 << "</td><td class=\"l\">"
      << Html(e.agent) << (e.complete ? "" : " <span class=\"muted\">(incomplete)</span>") << "</td><td>"
      << F("%.2f", e.ds) << "</td><td>" << F("%.2f", e.rc) << "</td><td>" << F("%.3f", e.ip) << "</td><td>"
      << F("%.0f%%", 100 * e.success) << "</td><td>" << F("%.2f", e.per_km) << "</td>";
    for (const auto& s : b.suites) {
      const SuiteRun* r = RunOn(e, s);
      h << "<td>" << (r ? F("%.2f", r->summary.driving_score) + (r->complete ? "" : "*") : std::string("-"))
        << "</td>";
    }
    h << "</tr>\n";
  }
  h << "</table>\n";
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
      << Html(b.entries[i].agent.substr(0, 36)) << "</text><rect class=\"bar\" x=\"" << kLabelW << "\" y=\"" << y
      << "\" width=\"" << F("%.1f", std::max(w, 1.0)) << "\" height=\"" << kBarH - 6
      << "\" fill=\"#1f77b4\"/><text x=\"" << F("%.1f", kLabelW + w + 4) << "\" y=\"" << y + 16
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
  HtmlScoreChart(b, h);
  HtmlInfractionChart(b, h);
  HtmlRouteDetails(b, out, h);
  h << "</body></html>\n";
  return h.str();
}

}  // namespace

LeaderboardFiles WriteLeaderboard(const std::vector<std::string>& files, const std::string& out_dir,
                                  std::string* table) {
  if (files.empty()) throw InputError("leaderboard: give one or more results files (roadschool eval --out ...)");
  const Board board = LoadBoard(files);
  const std::string md = MarkdownTable(board);
  if (table) *table = md;
  const fs::path out(out_dir);
  LeaderboardFiles paths{(out / "leaderboard.md").string(), (out / "index.html").string()};
  WriteFileAtomic(paths.markdown, md);
  WriteFileAtomic(paths.html, HtmlPage(board, out));
  return paths;
}

}  // namespace roadschool::eval
