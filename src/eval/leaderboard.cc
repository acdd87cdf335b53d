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
};

struct Entry {
  std::string agent;
  std::vector<SuiteRun> runs;
  double ds = 0, rc = 0, ip = 0, success = 0, per_km = 0;
  std::map<std::string, double> infraction_counts;  // by type, over all runs
  double km = 0;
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

const char* kLegend[] = {"pedestrian", "vehicle", "layout", "red light", "stop sign"};
const char* kColors[] = {"#d62728", "#ff7f0e", "#8c564b", "#9467bd", "#1f77b4", "#17becf", "#2ca02c", "#7f7f7f"};

}  // namespace

LeaderboardFiles WriteLeaderboard(const std::vector<std::string>& files, const std::string& out_dir,
                                  std::string* table) {
  if (files.empty()) throw InputError("leaderboard: give one or more results files (roadschool eval --out ...)");
  // entries: one per agent, over the suites it ran
  std::map<std::string, Entry> by_agent;
  std::vector<std::string> suites;
  for (const std::string& f : files) {
    SuiteRun run{"", f, ReadResults(f), {}};
    run.suite = run.results.suite;
    run.summary = Summarize(run.results);
    if (std::find(suites.begin(), suites.end(), run.suite) == suites.end()) suites.push_back(run.suite);
    Entry& e = by_agent[run.results.agent];
    e.agent = run.results.agent;
    e.runs.push_back(std::move(run));
  }
  std::vector<Entry> entries;
  for (auto& [agent, e] : by_agent) {
    int successes = 0, records = 0;
    for (const SuiteRun& r : e.runs) {
      e.ds += r.summary.driving_score / e.runs.size();
      e.rc += r.summary.route_completion / e.runs.size();
      e.ip += r.summary.infraction_penalty / e.runs.size();
      e.km += r.summary.km_driven;
      for (const RouteRecord& rec : r.results.records) {
        successes += rec.success;
        ++records;
        for (const Event& ev : rec.events) {
          if (Rule(ev.type).kind == PenaltyKind::kFactor) e.infraction_counts[EventName(ev.type)] += 1;
        }
      }
    }
    double total = 0;
    for (const auto& [k, v] : e.infraction_counts) total += v;
    e.per_km = total / std::max(e.km, 0.001);
    e.success = records ? static_cast<double>(successes) / records : 0.0;
    entries.push_back(e);
  }
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return a.ds != b.ds ? a.ds > b.ds : a.agent < b.agent;
  });

  // markdown
  std::ostringstream md;
  md << "| rank | agent | DS | RC | IP | success | infractions/km |";
  for (const auto& s : suites) md << " DS " << s << " |";
  md << "\n|---|---|---|---|---|---|---|";
  for (size_t i = 0; i < suites.size(); ++i) md << "---|";
  md << "\n";
  for (size_t i = 0; i < entries.size(); ++i) {
    const Entry& e = entries[i];
    md << "| " << i + 1 << " | " << e.agent << " | " << F("%.2f", e.ds) << " | " << F("%.2f", e.rc) << " | "
       << F("%.3f", e.ip) << " | " << F("%.0f%%", 100 * e.success) << " | " << F("%.2f", e.per_km) << " |";
    for (const auto& s : suites) {
      auto it = std::find_if(e.runs.begin(), e.runs.end(), [&](const SuiteRun& r) { return r.suite == s; });
      md << " " << (it == e.runs.end() ? std::string("-") : F("%.2f", it->summary.driving_score)) << " |";
    }
    md << "\n";
  }
  if (table) *table = md.str();

  // html: the table, a bar chart of driving scores, stacked infractions per km, route details
  std::vector<std::string> kinds = {"collisions_pedestrian", "collisions_vehicle", "collisions_layout",
                                    "red_light", "stop_infraction"};
  std::ostringstream h;
  h << "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>roadschool leaderboard</title>\n"
       "<style>body{font-family:sans-serif;margin:2em;max-width:1100px}table{border-collapse:collapse;margin:1em 0}"
       "th,td{border:1px solid #ccc;padding:4px 8px;text-align:right}th{background:#f0f0f0}"
       "td.l,th.l{text-align:left}h2{margin-top:2em}.muted{color:#777}</style></head><body>\n"
       "<h1>roadschool leaderboard</h1>\n<p class=\"muted\">Driving score = route completion &times; infraction "
       "penalty, with the CARLA Leaderboard's penalties. "
    << files.size() << " results file(s).</p>\n";
  h << "<table id=\"ranking\"><tr><th>rank</th><th class=\"l\">agent</th><th>DS</th><th>RC</th><th>IP</th>"
       "<th>success</th><th>infractions/km</th>";
  for (const auto& s : suites) h << "<th>DS " << Html(s) << "</th>";
  h << "</tr>\n";
  for (size_t i = 0; i < entries.size(); ++i) {
    const Entry& e = entries[i];
    h << "<tr><td>" << i + 1 << "</td><td class=\"l\">" << Html(e.agent) << "</td><td>" << F("%.2f", e.ds)
      << "</td><td>" << F("%.2f", e.rc) << "</td><td>" << F("%.3f", e.ip) << "</td><td>"
      << F("%.0f%%", 100 * e.success) << "</td><td>" << F("%.2f", e.per_km) << "</td>";
    for (const auto& s : suites) {
      auto it = std::find_if(e.runs.begin(), e.runs.end(), [&](const SuiteRun& r) { return r.suite == s; });
      h << "<td>" << (it == e.runs.end() ? std::string("-") : F("%.2f", it->summary.driving_score)) << "</td>";
    }
    h << "</tr>\n";
  }
  h << "</table>\n";

  // chart 1: driving score bars
  const int bar_h = 26, label_w = 260, chart_w = 520;
  h << "<h2>Driving score</h2>\n<svg id=\"chart-ds\" width=\"" << label_w + chart_w + 60 << "\" height=\""
    << entries.size() * bar_h + 20 << "\" role=\"img\">\n";
  for (size_t i = 0; i < entries.size(); ++i) {
    const double w = chart_w * entries[i].ds / 100.0;
    const int y = static_cast<int>(i) * bar_h + 5;
    h << "<text x=\"" << label_w - 6 << "\" y=\"" << y + 16 << "\" text-anchor=\"end\" font-size=\"13\">"
      << Html(entries[i].agent.substr(0, 36)) << "</text><rect class=\"bar\" x=\"" << label_w << "\" y=\"" << y
      << "\" width=\"" << F("%.1f", std::max(w, 1.0)) << "\" height=\"" << bar_h - 6
      << "\" fill=\"#1f77b4\"/><text x=\"" << label_w + w + 4 << "\" y=\"" << y + 16 << "\" font-size=\"12\">"
      << F("%.1f", entries[i].ds) << "</text>\n";
  }
  h << "</svg>\n";

  // chart 2: infractions per km, stacked by type
  double max_km = 0.01;
  for (const Entry& e : entries) max_km = std::max(max_km, e.per_km);
  h << "<h2>Infractions per km</h2>\n<svg id=\"chart-infractions\" width=\"" << label_w + chart_w + 60
    << "\" height=\"" << entries.size() * bar_h + 40 << "\" role=\"img\">\n";
  for (size_t i = 0; i < entries.size(); ++i) {
    const Entry& e = entries[i];
    const int y = static_cast<int>(i) * bar_h + 5;
    h << "<text x=\"" << label_w - 6 << "\" y=\"" << y + 16 << "\" text-anchor=\"end\" font-size=\"13\">"
      << Html(e.agent.substr(0, 36)) << "</text>";
    double x = label_w;
    for (size_t k = 0; k < kinds.size(); ++k) {
      auto it = e.infraction_counts.find(kinds[k]);
      if (it == e.infraction_counts.end()) continue;
      const double w = chart_w * (it->second / std::max(e.km, 0.001)) / max_km;
      h << "<rect class=\"bar\" x=\"" << F("%.1f", x) << "\" y=\"" << y << "\" width=\"" << F("%.1f", w)
        << "\" height=\"" << bar_h - 6 << "\" fill=\"" << kColors[k] << "\"><title>" << kinds[k]
        << "</title></rect>";
      x += w;
    }
    h << "<text x=\"" << x + 4 << "\" y=\"" << y + 16 << "\" font-size=\"12\">" << F("%.2f", e.per_km)
      << "</text>\n";
  }
  const int legend_y = static_cast<int>(entries.size()) * bar_h + 25;
  for (size_t k = 0; k < kinds.size(); ++k) {
    h << "<rect x=\"" << label_w + k * 105 << "\" y=\"" << legend_y - 10 << "\" width=\"10\" height=\"10\" fill=\""
      << kColors[k] << "\"/><text x=\"" << label_w + k * 105 + 14 << "\" y=\"" << legend_y
      << "\" font-size=\"11\">" << kLegend[k] << "</text>";
  }
  h << "\n</svg>\n";

  // per-route details, with links to videos
  const fs::path out(out_dir);
  for (const Entry& e : entries) {
    for (const SuiteRun& r : e.runs) {
      h << "<h2>" << Html(e.agent) << " on " << Html(r.suite) << "</h2>\n<table class=\"routes\"><tr>"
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
  h << "</body></html>\n";

  LeaderboardFiles paths{(out / "leaderboard.md").string(), (out / "index.html").string()};
  WriteFileAtomic(paths.markdown, md.str());
  WriteFileAtomic(paths.html, h.str());
  return paths;
}

}  // namespace roadschool::eval
