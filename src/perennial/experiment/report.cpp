// report/index.html: self-contained next to its images (figures by matplotlib, map crops copied in).
#include <fmt/format.h>

#include <cstdlib>
#include <map>

#include "perennial/core/error.hpp"
#include "perennial/experiment/experiment.hpp"
#include "perennial/io/atomic_file.hpp"

#ifndef PERENNIAL_SHARE_DIR
#define PERENNIAL_SHARE_DIR "share/perennial"
#endif

namespace perennial::experiment {
namespace fs = std::filesystem;
namespace {

std::string escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '&')
      o += "&amp;";
    else
      o += c;
  }
  return o;
}

fs::path plot_script() {
  if (const char* env = std::getenv("PERENNIAL_SHARE_DIR")) return fs::path(env) / "plot_experiment.py";
  return fs::path(PERENNIAL_SHARE_DIR) / "plot_experiment.py";
}

}  // namespace

fs::path write_report(const fs::path& out_dir, const ExperimentOptions& options,
                      const ExperimentResult& result) {
  const fs::path report = out_dir / "report";
  fs::create_directories(report / "maps");
  const fs::path script = plot_script();
  if (!fs::exists(script))
    throw InputError(fmt::format("{}: the plotting script is missing", script.string()));
  const std::string cmd = fmt::format("/usr/bin/python3 '{}' '{}' '{}'", script.string(),
                                      result.summary_csv.string(), report.string());
  if (std::system(cmd.c_str()) != 0)
    throw InputError(
        fmt::format("plotting failed ({}): is python3-matplotlib installed (scripts/install-deps.sh)?", cmd));

  std::map<int, std::vector<const CaseDay*>> by_case;
  for (const CaseDay& r : result.rows) by_case[r.case_id].push_back(&r);
  std::string h;
  h +=
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>perennial experiment</title>\n"
      "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}"
      "table{border-collapse:collapse;font-size:12px}td,th{border:1px solid #ccc;padding:2px "
      "6px;text-align:right}"
      "th{background:#eee}.gallery img{width:32%;margin:2px;border:1px solid #ccc}.bad{color:crimson}"
      "figure{margin:1em 0}figcaption{font-size:13px;color:#555}</style></head><body>\n";
  h += "<h1>Long-term localization in a changing parking lot: the cases over " +
       std::to_string(options.days) + " days</h1>\n<p>Simulated campaign (seed " +
       std::to_string(options.seed) +
       "), the map built on day 1, each case's map carried from day to day, as in the paper (section VI). "
       "Case 4 is not in the paper: the map is updated as in case 3, but the fixed mask is learned "
       "from the drives (empty on day 1, relearned after each day from case 4's own poses). "
       "Errors are against the simulator's true pose, in the true car frame (longitudinal along the heading, "
       "lateral "
       "to the left).</p>\n";
  h += "<h2>What reproduced</h2><ul>\n";
  for (const auto& f : result.findings) h += "<li>" + escape(f) + "</li>\n";
  h += "</ul>\n";
  for (const auto& [c, rows] : by_case) {
    h += fmt::format(
        "<figure><img src=\"case{}_errors.png\" alt=\"case {} errors\"><figcaption>Case {}: lateral and "
        "longitudinal error per day (mean ± std, min/max), as the paper's figures "
        "6-8.</figcaption></figure>\n",
        c, c, c);
  }
  h += "<figure><img src=\"std_comparison.png\" alt=\"standard deviations\"><figcaption>The standard "
       "deviations of the "
       "cases on one chart (the paper's figure 9).</figcaption></figure>\n";
  if (by_case.count(3) || by_case.count(4))
    h +=
        "<figure><img src=\"mask_quality.png\" alt=\"mask precision and recall\"><figcaption>The mask each "
        "drive used, against the simulator's true fixed structures: precision (share of its cells on a fixed "
        "structure) and recall (share of the observed outline cells of the fixed structures it holds). Case "
        "3 "
        "is drawn by hand (grown), case 4 learned.</figcaption></figure>\n";
  h += "<h2>The maps over the days</h2>\n";
  for (const auto& [c, rows] : by_case) {
    h += fmt::format("<h3>Case {}</h3><div class=\"gallery\">", c);
    std::vector<const CaseDay*> picks;
    if (!rows.empty()) {
      picks.push_back(rows.front());
      if (rows.size() > 2) picks.push_back(rows[rows.size() / 2]);
      if (rows.size() > 1) picks.push_back(rows.back());
    }
    for (const CaseDay* r : picks) {
      const std::string name = fmt::format("case{}_day{:02d}.png", c, r->day);
      fs::copy_file(r->map_png, report / "maps" / name, fs::copy_options::overwrite_existing);
      h += fmt::format("<img src=\"maps/{}\" alt=\"case {} after day {}\" title=\"case {} after day {}\">",
                       name, c, r->day, c, r->day);
    }
    h += "</div><p>After days ";
    for (const CaseDay* r : picks) h += std::to_string(r->day) + " ";
    h += "(occupied dark, free light, unknown grey" +
         std::string(c == 3 || c == 4 ? ", fixed mask red" : "") + ").</p>\n";
  }
  h += "<h2>Per day</h2><table><tr><th>case</th><th>day</th><th>occupancy</th><th>scans</th><th>matched</th>"
       "<th>lat mean</th><th>lat std</th><th>lat min</th><th>lat max</th><th>lon mean</th><th>lon std</th>"
       "<th>lon min</th><th>lon max</th><th>max |e|</th><th>diverged</th><th>mask cells</th><th>mask "
       "precision</th><th>mask recall</th></tr>\n";
  for (const CaseDay& r : result.rows) {
    const auto& s = r.summary;
    h += fmt::format(
        "<tr><td>{}</td><td>{}</td><td>{:.0f} %</td><td>{}</td><td>{}/{}</td><td>{:+.3f}</td><td>{:.3f}</td>"
        "<td>{:+.3f}</td><td>{:+.3f}</td><td>{:+.3f}</td><td>{:.3f}</td><td>{:+.3f}</td><td>{:+.3f}</td>"
        "<td>{:.3f}</td><td class=\"{}\">{}</td>{}</tr>\n",
        r.case_id, r.day, 100.0 * r.occupancy, s.scans, s.counters.accepted, s.counters.matches,
        s.lateral.mean, s.lateral.std, s.lateral.min, s.lateral.max, s.longitudinal.mean, s.longitudinal.std,
        s.longitudinal.min, s.longitudinal.max, s.max_abs_error_m, s.diverged ? "bad" : "",
        s.diverged ? "yes" : "no",
        r.mask ? fmt::format("<td>{}</td><td>{:.3f}</td><td>{:.3f}</td>", r.mask->mask_cells,
                             r.mask->precision(), r.mask->recall())
               : std::string("<td></td><td></td><td></td>"));
  }
  h += "</table><p>Errors in metres.</p>\n";
  const auto& L = options.localizer;
  h += "<h2>Settings</h2><table>\n";
  const auto row = [&](const std::string& k, const std::string& v) {
    h += "<tr><th>" + k + "</th><td>" + v + "</td></tr>\n";
  };
  row("days, seed", fmt::format("{}, {}", options.days, options.seed));
  row("day-1 map poses", options.map_poses == "truth"
                             ? "the simulator's true poses"
                             : "scan-to-scan chain relaxed onto RTK-GPS (section IV)");
  row("tiles, cells", "30 m, 0.10 m");
  row("height band", fmt::format("{:.2f} - {:.2f} m", L.occupancy.min_height_m, L.occupancy.max_height_m));
  row("matching",
      fmt::format("every {:.1f} m or {:.1f} s; {} random poses; threshold {:.2f}; alpha (case 3) {:.1f}",
                  L.match_every_m, L.match_every_s, L.matcher.num_poses, L.matcher.acceptance_threshold,
                  L.alpha_masked));
  row("map update", fmt::format("every {:.1f} m, delta {}", L.update_every_m, L.map_update.delta));
  row("points per match", fmt::format("up to {} within {:.0f} m", L.max_points, L.max_point_range_m));
  row("hand-drawn mask (case 3)",
      fmt::format("the world's fixed structures (GeoJSON), grown by {:.2f} m", options.mask_grow_m));
  const auto& S = options.stationarity;
  row("learned mask (case 4)",
      fmt::format(
          "fixed when observed (>= {} rays) on >= {} days, occupied (hits > {:.0f} % of the day's rays) "
          "on >= {:.0f} % of them and on the last; scans of accepted matches, every {:.1f} m, points "
          "within {:.0f} m",
          S.min_observations_per_day, S.min_days_observed, 100.0 * S.day_occupied_ratio,
          100.0 * S.min_occupied_day_share, S.every_m, S.max_range_m));
  h += "</table>\n<h2>Time taken</h2><table>\n";
  for (const auto& s : result.stages) row(s.stage, fmt::format("{:.1f} s", s.seconds));
  h += "</table>\n";
  // Marks the page once loaded with how many of its images decoded (read by the headless-browser test).
  h += "<script>window.addEventListener('load',()=>{const im=[...document.images];"
       "const ok=im.filter(i=>i.complete&&i.naturalWidth>0).length;"
       "document.body.dataset.imagesLoaded=ok+'/'+im.length;});</script>\n</body></html>\n";
  const fs::path index = report / "index.html";
  io::write_file_atomically(index, h);
  return index;
}

}  // namespace perennial::experiment
