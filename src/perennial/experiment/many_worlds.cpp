#include "perennial/experiment/many_worlds.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <map>

#include "perennial/core/error.hpp"
#include "perennial/evaluation/day_tests.hpp"
#include "perennial/io/atomic_file.hpp"
#include "perennial/simulation/world_io.hpp"

namespace perennial::experiment {
namespace fs = std::filesystem;

void ManyWorldsOptions::validate() const {
  if (worlds < 0) throw OptionsError("experiment: --worlds must be >= 0");
  if (worlds == 0 && !include_default) throw OptionsError("experiment: no world to run");
  if (experiment.world) throw OptionsError("experiment: --worlds generates its worlds; drop --world");
  if (!(goal_std_m > 0.0)) throw OptionsError("experiment: the goal std must be > 0");
  generator.validate();
  experiment.validate();
}

std::vector<WorldCaseRow> summarize_world(const std::string& world, const std::string& world_name,
                                          const std::vector<CaseDay>& rows, double goal_std_m) {
  std::map<int, std::vector<const CaseDay*>> by_case;
  for (const CaseDay& r : rows) by_case[r.case_id].push_back(&r);
  for (auto& [c, v] : by_case)
    std::sort(v.begin(), v.end(), [](const CaseDay* a, const CaseDay* b) { return a->day < b->day; });
  std::vector<WorldCaseRow> out;
  for (const auto& [c, days] : by_case) {
    WorldCaseRow row;
    row.world = world;
    row.world_name = world_name;
    row.case_id = c;
    bool within = true;
    for (const CaseDay* d : days) {
      row.diverged_days += d->summary.diverged ? 1 : 0;
      within = within && !d->summary.diverged;
      if (d->day < 2) continue;
      const double lat = d->summary.lateral.std, lon = d->summary.longitudinal.std;
      ++row.days;
      row.lat_mean += lat;
      row.lon_mean += lon;
      if (lat > row.lat_worst) row.lat_worst = lat, row.worst_lat_day = d->day;
      if (lon > row.lon_worst) row.lon_worst = lon, row.worst_lon_day = d->day;
      within = within && lat <= goal_std_m && lon <= goal_std_m;
    }
    if (row.days > 0) row.lat_mean /= row.days, row.lon_mean /= row.days;
    row.goal_met = (c == 3 || c == 4) && within && row.days > 0;
    const CaseDay& last = *days.back();
    const auto& mask = c == 4 && last.mask_after ? last.mask_after : last.mask;
    if (mask) {
      row.mask_precision = mask->precision();
      row.mask_static_precision = mask->static_precision();
      row.mask_recall = mask->recall();
      row.mask_cells = mask->mask_cells;
    }
    if (c == 4 && by_case.count(3)) {
      std::map<int, const CaseDay*> case3;
      for (const CaseDay* d : by_case.at(3)) case3[d->day] = d;
      row.lat_lower = row.lat_n = row.lon_lower = row.lon_n = 0;
      for (const CaseDay* d : days) {
        const auto it = case3.find(d->day);
        if (d->day < 2 || it == case3.end()) continue;
        const double dl = d->summary.lateral.std - it->second->summary.lateral.std;
        const double dn = d->summary.longitudinal.std - it->second->summary.longitudinal.std;
        if (dl != 0.0) ++row.lat_n, row.lat_lower += dl < 0.0 ? 1 : 0;
        if (dn != 0.0) ++row.lon_n, row.lon_lower += dn < 0.0 ? 1 : 0;
      }
      row.lat_p = evaluation::sign_test_p(static_cast<std::size_t>(row.lat_lower),
                                          static_cast<std::size_t>(row.lat_n));
      row.lon_p = evaluation::sign_test_p(static_cast<std::size_t>(row.lon_lower),
                                          static_cast<std::size_t>(row.lon_n));
    }
    out.push_back(row);
  }
  return out;
}

namespace {

std::string maybe(double v, const char* format_spec) {
  return v < 0.0 ? std::string() : fmt::format(fmt::runtime(format_spec), v);
}

}  // namespace

void write_many_worlds_csv(const fs::path& file, const std::vector<WorldCaseRow>& rows) {
  std::string csv =
      "world,world_name,case,days_after_1,lat_std_mean_m,lat_std_worst_m,worst_lat_day,lon_std_mean_m,"
      "lon_std_worst_m,worst_lon_day,diverged_days,mask_cells,mask_precision,mask_static_precision,"
      "mask_recall,c4_lat_lower_days,c4_lat_days,c4_lat_sign_p,c4_lon_lower_days,c4_lon_days,c4_lon_sign_p,"
      "goal_met,world_seconds\n";
  for (const WorldCaseRow& r : rows) {
    const bool c4 = r.lat_n >= 0;
    csv += fmt::format(
        "{},\"{}\",{},{},{:.4f},{:.4f},{},{:.4f},{:.4f},{},{},{},{},{},{},{},{},{},{},{},{},{},{:.0f}\n",
        r.world, r.world_name, r.case_id, r.days, r.lat_mean, r.lat_worst, r.worst_lat_day, r.lon_mean,
        r.lon_worst, r.worst_lon_day, r.diverged_days,
        r.mask_precision < 0.0 ? std::string() : std::to_string(r.mask_cells),
        maybe(r.mask_precision, "{:.4f}"), maybe(r.mask_static_precision, "{:.4f}"),
        maybe(r.mask_recall, "{:.4f}"), c4 ? std::to_string(r.lat_lower) : "",
        c4 ? std::to_string(r.lat_n) : "", maybe(r.lat_p, "{:.3f}"), c4 ? std::to_string(r.lon_lower) : "",
        c4 ? std::to_string(r.lon_n) : "", maybe(r.lon_p, "{:.3f}"),
        (r.case_id == 3 || r.case_id == 4) ? (r.goal_met ? "yes" : "no") : "", r.seconds);
  }
  io::write_file_atomically(file, csv);
}

std::string many_worlds_markdown(const std::vector<WorldCaseRow>& rows) {
  std::string md =
      "| world | case | lat std mean / worst (day) [cm] | lon std mean / worst (day) [cm] | diverged days | "
      "mask precision / recall | case 4 < case 3 (lat, lon; sign p) | goal (<= 3 cm, no divergence) |\n"
      "|---|---|---|---|---|---|---|---|\n";
  for (const WorldCaseRow& r : rows) {
    md += fmt::format("| {} | {} | {:.1f} / {:.1f} ({}) | {:.1f} / {:.1f} ({}) | {} | {} | {} | {} |\n",
                      r.world, r.case_id, 100.0 * r.lat_mean, 100.0 * r.lat_worst, r.worst_lat_day,
                      100.0 * r.lon_mean, 100.0 * r.lon_worst, r.worst_lon_day, r.diverged_days,
                      r.mask_precision < 0.0 ? std::string("-")
                      : r.mask_cells == 0    ? std::string("empty")
                                             : fmt::format("{:.2f} / {:.2f} ({} cells)", r.mask_precision,
                                                           r.mask_recall, r.mask_cells),
                      r.lat_n < 0 ? std::string("-")
                                  : fmt::format("{}/{}, {}/{}; p {:.2f}, {:.2f}", r.lat_lower, r.lat_n,
                                                r.lon_lower, r.lon_n, r.lat_p, r.lon_p),
                      (r.case_id == 3 || r.case_id == 4) ? (r.goal_met ? "met" : "**not met**") : "-");
  }
  return md;
}

ManyWorldsResult run_many_worlds(const ManyWorldsOptions& o) {
  o.validate();
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const auto log = [&](const std::string& line) {
    if (o.experiment.log) o.experiment.log(line);
  };
  struct Job {
    std::string label;
    std::optional<std::uint64_t> seed;  // none: the default lot
  };
  std::vector<Job> jobs;
  if (o.include_default) jobs.push_back({"default", std::nullopt});
  for (int k = 0; k < o.worlds; ++k) {
    const std::uint64_t s = o.first_world_seed + static_cast<std::uint64_t>(k);
    jobs.push_back({fmt::format("lot-{}", s), s});
  }
  const fs::path root = o.experiment.out;
  fs::create_directories(root);
  ManyWorldsResult result;
  result.csv = root / "many_worlds.csv";
  result.markdown = root / "many_worlds.md";
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    const Job& job = jobs[j];
    const auto tw = Clock::now();
    ExperimentOptions e = o.experiment;
    e.out = root / job.label;
    fs::create_directories(e.out);
    if (job.seed) {
      const fs::path file = e.out / "world.yaml";
      simulation::write_world_yaml(simulation::generate_world(*job.seed, o.generator), file);
      e.world = file;
    }
    const std::string prefix = fmt::format("[world {}/{} {}] ", j + 1, jobs.size(), job.label);
    e.log = [&](const std::string& line) { log(prefix + line); };
    const ExperimentResult r = run_experiment(e);
    std::vector<WorldCaseRow> rows = summarize_world(job.label, r.world_name, r.rows, o.goal_std_m);
    const double seconds = std::chrono::duration<double>(Clock::now() - tw).count();
    for (WorldCaseRow& row : rows) row.seconds = seconds;
    result.rows.insert(result.rows.end(), rows.begin(), rows.end());
    // The table so far, after every world: a long run can be read (or stopped) midway.
    write_many_worlds_csv(result.csv, result.rows);
    io::write_file_atomically(result.markdown, many_worlds_markdown(result.rows));
    const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
    log(fmt::format("{}done in {:.0f} s ({} spaces, {} structures) [{:.0f} s, ~{:.0f} s left]", prefix,
                    seconds, r.world_spaces, r.world_structures, elapsed,
                    elapsed / static_cast<double>(j + 1) * static_cast<double>(jobs.size() - j - 1)));
  }
  result.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return result;
}

}  // namespace perennial::experiment
