// The comparison with the paper's findings (section VII), computed from the run's own numbers: each line
// states what the paper found, what this run measured, and a verdict only as strong as its days allow
// (too few days, or an interval that covers both answers, says the run cannot tell and why).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "perennial/evaluation/day_tests.hpp"
#include "perennial/experiment/experiment.hpp"

namespace perennial::experiment {
namespace {

namespace ev = perennial::evaluation;

/// A trend of the daily std needs at least this many tracked days to be told from noise.
constexpr std::size_t kMinTrendDays = 5;
/// Daily std slopes within this are "flat" [cm per day] (the paper's case 2 grew by 0.24-0.33).
constexpr double kFlatSlopeCm = 0.1;
/// Case 4 is "as good as" case 3 when the 95 % interval of its extra daily std stays under this [cm]: a
/// tenth of the paper's 5 cm std.
constexpr double kEquivalenceMarginCm = 0.5;
/// Days at which a case is full (the paper's failing days were the full ones).
constexpr double kFullOccupancy = 0.85;

std::string days_list(const std::vector<int>& d) {
  std::string s;
  for (int x : d) s += (s.empty() ? "" : ", ") + std::to_string(x);
  return s.empty() ? std::string("none") : s;
}

std::map<int, std::vector<const CaseDay*>> by_case(const std::vector<CaseDay>& rows) {
  std::map<int, std::vector<const CaseDay*>> m;
  for (const CaseDay& r : rows) m[r.case_id].push_back(&r);
  for (auto& [c, v] : m) std::sort(v.begin(), v.end(), [](auto* a, auto* b) { return a->day < b->day; });
  return m;
}

/// The daily std [cm] of the days the case tracked (not diverged), against the day.
ev::Trend std_trend(const std::vector<const CaseDay*>& rows, bool lateral) {
  std::vector<double> x, y;
  for (const CaseDay* r : rows)
    if (!r->summary.diverged) {
      x.push_back(r->day);
      y.push_back(100.0 * (lateral ? r->summary.lateral.std : r->summary.longitudinal.std));
    }
  return ev::fit_trend(x, y);
}

double first_std(const std::vector<const CaseDay*>& rows, bool lateral, bool last) {
  const CaseDay* pick = nullptr;
  for (const CaseDay* r : rows)
    if (!r->summary.diverged && (pick == nullptr || last)) pick = r;
  if (pick == nullptr) return 0.0;
  return 100.0 * (lateral ? pick->summary.lateral.std : pick->summary.longitudinal.std);
}

/// Day-by-day comparison of case b against case a on the days both tracked: b's daily std minus a's [cm].
struct Paired {
  std::vector<double> d_lat, d_lon;
  std::size_t lower_lat = 0, lower_lon = 0;  ///< days b's std is lower (ties count as lower)
  std::size_t diverged_a = 0, diverged_b = 0;
  double mean_a_lat = 0, mean_b_lat = 0, mean_a_lon = 0, mean_b_lon = 0;
};

Paired pair_days(const std::vector<const CaseDay*>& a_rows, const std::vector<const CaseDay*>& b_rows) {
  std::map<int, const CaseDay*> a_of;
  for (const CaseDay* r : a_rows) a_of[r->day] = r;
  Paired p;
  for (const CaseDay* r : b_rows) {
    const auto it = a_of.find(r->day);
    if (it == a_of.end()) continue;
    const auto& a = it->second->summary;
    const auto& b = r->summary;
    p.diverged_a += a.diverged;
    p.diverged_b += b.diverged;
    if (a.diverged || b.diverged) continue;
    p.d_lat.push_back(100.0 * (b.lateral.std - a.lateral.std));
    p.d_lon.push_back(100.0 * (b.longitudinal.std - a.longitudinal.std));
    p.lower_lat += b.lateral.std <= a.lateral.std;
    p.lower_lon += b.longitudinal.std <= a.longitudinal.std;
    p.mean_a_lat += 100.0 * a.lateral.std;
    p.mean_b_lat += 100.0 * b.lateral.std;
    p.mean_a_lon += 100.0 * a.longitudinal.std;
    p.mean_b_lon += 100.0 * b.longitudinal.std;
  }
  const double n = static_cast<double>(std::max<std::size_t>(p.d_lat.size(), 1));
  p.mean_a_lat /= n, p.mean_b_lat /= n, p.mean_a_lon /= n, p.mean_b_lon /= n;
  return p;
}

std::string case1_finding(const std::vector<const CaseDay*>& rows, double divergence_m) {
  std::vector<int> diverged_full, diverged_other, full_days, near;
  double fullest = 0.0, near_worst = 0.0;
  for (const CaseDay* r : rows) {
    const bool full = r->occupancy >= kFullOccupancy;
    fullest = std::max(fullest, r->occupancy);
    if (full) full_days.push_back(r->day);
    if (r->summary.diverged)
      (full ? diverged_full : diverged_other).push_back(r->day);
    else if (r->summary.max_abs_error_m >= 0.5 * divergence_m) {
      near.push_back(r->day);
      near_worst = std::max(near_worst, r->summary.max_abs_error_m);
    }
  }
  std::string verdict;
  if (full_days.empty())
    verdict = fmt::format(
        "Cannot tell: this run has no full day (occupancy >= {:.0f} %; the fullest was {:.0f} %).",
        100.0 * kFullOccupancy, 100.0 * fullest);
  else if (!diverged_full.empty() && diverged_other.empty())
    verdict = fmt::format("Reproduced on {} of the {} full day(s).", diverged_full.size(), full_days.size());
  else if (!diverged_full.empty())
    verdict = "Partly: it also diverged on emptier days.";
  else
    verdict = fmt::format("Not reproduced on the {} full day(s) of this run.", full_days.size());
  std::string close;
  if (!near.empty())
    close =
        fmt::format(" Not diverged but over half the {:.1f} m divergence line on days [{}] (worst {:.2f} m).",
                    divergence_m, days_list(near), near_worst);
  return fmt::format(
      "Case 1 (no update). Paper: fails (diverges) on full days, comparable to case 3 on emptier days. "
      "Here: diverged on full days [{}] of the full days [{}]; diverged on other days [{}].{} {}",
      days_list(diverged_full), days_list(full_days), days_list(diverged_other), close, verdict);
}

std::string trend_text(const ev::Trend& t) {
  return fmt::format("{:+.2f} +/- {:.2f} cm per day (95 %)", t.slope, t.slope_half_width_95);
}

std::string case2_finding(const std::vector<const CaseDay*>& rows) {
  const ev::Trend lat = std_trend(rows, true), lon = std_trend(rows, false);
  constexpr double kPaperLat = 0.33, kPaperLon = 0.24;
  std::string verdict;
  if (lat.count < kMinTrendDays)
    verdict = fmt::format("Cannot tell: a trend needs at least {} tracked days, this run has {}.",
                          kMinTrendDays, lat.count);
  else if (lat.slope - lat.slope_half_width_95 > 0.0 && lat.slope > kFlatSlopeCm)
    verdict = "The growth reproduced (at its own rate).";
  else if (lat.slope + lat.slope_half_width_95 < kPaperLat && lon.slope + lon.slope_half_width_95 < kPaperLon)
    verdict = "Not reproduced: the std grows less than the paper's rates on both axes (95 % bounds).";
  else
    verdict = "Cannot tell: the interval holds both no growth and the paper's rate.";
  return fmt::format(
      "Case 2 (update without mask). Paper: never lost, but the standard deviation grows from about 5 to 12 "
      "cm lateral (+0.33 cm per update) and 5 to 10 cm longitudinal (+0.24 cm). Here, over {} tracked days: "
      "lateral std {:.1f} -> {:.1f} cm, trend {}; longitudinal {:.1f} -> {:.1f} cm, trend {}. {}",
      lat.count, first_std(rows, true, false), first_std(rows, true, true), trend_text(lat),
      first_std(rows, false, false), first_std(rows, false, true), trend_text(lon), verdict);
}

std::string case3_finding(const std::vector<const CaseDay*>& rows) {
  const ev::Trend lat = std_trend(rows, true), lon = std_trend(rows, false);
  std::size_t diverged = 0;
  double mean_std = 0.0;
  for (const CaseDay* r : rows) {
    diverged += r->summary.diverged;
    mean_std += 100.0 * r->summary.lateral.std / static_cast<double>(rows.size());
  }
  const auto flat = [](const ev::Trend& t) {
    return std::abs(t.slope) + t.slope_half_width_95 <= kFlatSlopeCm;
  };
  const auto grows = [](const ev::Trend& t) { return t.slope - t.slope_half_width_95 > kFlatSlopeCm; };
  std::string verdict;
  if (lat.count < kMinTrendDays)
    verdict = fmt::format("Cannot tell: a trend needs at least {} tracked days, this run has {}.",
                          kMinTrendDays, lat.count);
  else if (grows(lat) || grows(lon))
    verdict = "Not flat: not reproduced.";
  else if (flat(lat) && flat(lon))
    verdict = diverged == 0 ? "Flat: reproduced (the level is this simulator's, not the paper's car)."
                            : "Flat (reproduced), but not free of divergence: see the diverged days.";
  else
    verdict = fmt::format(
        "Cannot tell: no growth found, but the interval reaches beyond +/-{:.1f} cm per day.", kFlatSlopeCm);
  return fmt::format(
      "Case 3 (update with the fixed mask). Paper: stable, standard deviation flat at 5-6 cm. Here, over {} "
      "tracked days: lateral std {:.1f} -> {:.1f} cm (mean {:.1f} cm), trend {}; longitudinal {:.1f} -> "
      "{:.1f} cm, trend {}; {} diverged day(s). {}",
      lat.count, first_std(rows, true, false), first_std(rows, true, true), mean_std, trend_text(lat),
      first_std(rows, false, false), first_std(rows, false, true), trend_text(lon), diverged, verdict);
}

std::string paired_text(const Paired& p, const char* b, const char* a) {
  const ev::MeanInterval lat = ev::mean_interval_95(p.d_lat), lon = ev::mean_interval_95(p.d_lon);
  const std::size_t n = p.d_lat.size();
  return fmt::format(
      "over {} days both tracked: mean lateral std {:.2f} cm against {:.2f} cm (case {} minus case {}: "
      "{:+.2f} "
      "+/- {:.2f} cm per day, 95 %), longitudinal {:.2f} against {:.2f} cm ({:+.2f} +/- {:.2f} cm); case {} "
      "as "
      "low or lower on {} of those days lateral (sign test p = {:.3f}), {} longitudinal (p = {:.3f}); "
      "diverged "
      "days {} against {}.",
      n, p.mean_b_lat, p.mean_a_lat, b, a, lat.mean, lat.half_width_95, p.mean_b_lon, p.mean_a_lon, lon.mean,
      lon.half_width_95, b, p.lower_lat, ev::sign_test_p(p.lower_lat, n), p.lower_lon,
      ev::sign_test_p(p.lower_lon, n), p.diverged_b, p.diverged_a);
}

/// Whether b is significantly higher (worse) / lower (better) than a on an axis by the sign test.
bool significantly(const Paired& p, bool lateral, bool higher) {
  const std::size_t n = p.d_lat.size(), lower = lateral ? p.lower_lat : p.lower_lon;
  if (ev::sign_test_p(lower, n) >= 0.05) return false;
  return higher ? 2 * lower < n : 2 * lower > n;
}

std::string case3_vs_2_finding(const std::vector<const CaseDay*>& c2, const std::vector<const CaseDay*>& c3) {
  const Paired p = pair_days(c2, c3);
  std::string verdict;
  if (p.d_lat.size() < ev::kSignTestMinDays)
    verdict =
        fmt::format("Cannot tell: the sign test needs at least {} days both tracked.", ev::kSignTestMinDays);
  else if (significantly(p, true, false) || significantly(p, false, false))
    verdict = significantly(p, true, true) || significantly(p, false, true)
                  ? "Mixed: lower on one axis, higher on the other."
                  : "The mask helps, as in the paper.";
  else if (significantly(p, true, true) || significantly(p, false, true))
    verdict = "The mask makes it worse here.";
  else
    verdict = "No significant difference: the mask neither helps nor harms measurably on these days.";
  return "Case 3 against case 2, " + paired_text(p, "3", "2") + " " + verdict;
}

std::string case4_finding(const std::vector<const CaseDay*>& c3, const std::vector<const CaseDay*>& c4) {
  const Paired p = pair_days(c3, c4);
  const ev::MeanInterval lat = ev::mean_interval_95(p.d_lat), lon = ev::mean_interval_95(p.d_lon);
  std::string mask;
  if (const CaseDay* last = c4.back(); last->mask_after)
    mask = fmt::format(
        " The learned mask after day {}: {} cells, precision {:.2f} ({:.2f} counting other static "
        "structures), recall {:.2f} of the observed fixed-structure outlines ({:.2f} within one cell).",
        last->day, last->mask_after->mask_cells, last->mask_after->precision(),
        last->mask_after->static_precision(), last->mask_after->recall(), last->mask_after->recall_near());
  std::string verdict;
  if (p.diverged_b > p.diverged_a)
    verdict = "Goal not met: case 4 diverged on more days than case 3.";
  else if (p.d_lat.size() < ev::kSignTestMinDays)
    verdict = fmt::format("Cannot tell: {} day(s) both tracked; the sign test needs at least {}.",
                          p.d_lat.size(), ev::kSignTestMinDays);
  else if (significantly(p, true, true) || significantly(p, false, true))
    verdict = "Goal not met: case 4 is worse than case 3.";
  else if (lat.upper() <= kEquivalenceMarginCm && lon.upper() <= kEquivalenceMarginCm)
    verdict = fmt::format(
        "Goal met: case 4 at most {:.1f} cm worse than case 3 per day (95 %) without the hand-drawn mask{}.",
        kEquivalenceMarginCm,
        significantly(p, true, false) || significantly(p, false, false) ? ", and significantly lower" : "");
  else
    verdict = fmt::format(
        "Cannot tell: no significant difference, but the 95 % interval reaches {:+.2f} cm, beyond the {:.1f} "
        "cm "
        "margin.",
        std::max(lat.upper(), lon.upper()), kEquivalenceMarginCm);
  return "Case 4 (update with the mask learned from the drives, no hand-drawn input; the paper's future "
         "work). "
         "Against case 3 " +
         paired_text(p, "4", "3") + mask + " " + verdict;
}

}  // namespace

std::vector<std::string> compare_with_paper(const std::vector<CaseDay>& rows, double divergence_m) {
  const auto cases = by_case(rows);
  std::vector<std::string> out;
  if (cases.count(1)) out.push_back(case1_finding(cases.at(1), divergence_m));
  if (cases.count(2)) out.push_back(case2_finding(cases.at(2)));
  if (cases.count(3)) out.push_back(case3_finding(cases.at(3)));
  if (cases.count(2) && cases.count(3)) out.push_back(case3_vs_2_finding(cases.at(2), cases.at(3)));
  if (cases.count(3) && cases.count(4)) out.push_back(case4_finding(cases.at(3), cases.at(4)));
  return out;
}

}  // namespace perennial::experiment
