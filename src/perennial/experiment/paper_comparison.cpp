// The comparison with the paper's findings (section VII), computed from the run's own numbers: each line
// states what the paper found, what this run measured, and whether it reproduced.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "perennial/experiment/experiment.hpp"

namespace perennial::experiment {
namespace {

/// Least-squares slope of y over x.
double slope(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  if (x.size() < 2) return 0.0;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sx += x[i];
    sy += y[i];
    sxx += x[i] * x[i];
    sxy += x[i] * y[i];
  }
  const double den = n * sxx - sx * sx;
  return den != 0 ? (n * sxy - sx * sy) / den : 0.0;
}

}  // namespace

std::vector<std::string> compare_with_paper(const std::vector<CaseDay>& rows) {
  std::map<int, std::vector<const CaseDay*>> by_case;
  for (const CaseDay& r : rows) by_case[r.case_id].push_back(&r);
  std::vector<std::string> out;
  const auto days_list = [](const std::vector<int>& d) {
    std::string s;
    for (int x : d) s += (s.empty() ? "" : ", ") + std::to_string(x);
    return s.empty() ? std::string("none") : s;
  };
  if (by_case.count(1)) {
    std::vector<int> diverged_full, diverged_other, full_days;
    for (const CaseDay* r : by_case[1]) {
      const bool full = r->occupancy >= 0.85;
      if (full) full_days.push_back(r->day);
      if (r->summary.diverged) (full ? diverged_full : diverged_other).push_back(r->day);
    }
    const bool reproduced = !diverged_full.empty() && diverged_other.empty();
    out.push_back(fmt::format(
        "Case 1 (no update). Paper: fails (diverges) on full days, comparable to case 3 on emptier days. "
        "Here: diverged on full days [{}] of the full days [{}]; diverged on other days [{}]. {}",
        days_list(diverged_full), days_list(full_days), days_list(diverged_other),
        reproduced ? "Reproduced."
                   : (diverged_full.empty() ? "Not reproduced: case 1 never diverged on a full day."
                                            : "Partly: it also diverged on emptier days.")));
  }
  const auto std_trend = [&](int c, double& first, double& last, double& per_day, bool lateral) {
    std::vector<double> x, y;
    for (const CaseDay* r : by_case[c])
      if (!r->summary.diverged) {
        x.push_back(r->day);
        y.push_back(100.0 * (lateral ? r->summary.lateral.std : r->summary.longitudinal.std));
      }
    per_day = slope(x, y);
    first = y.empty() ? 0 : y.front();
    last = y.empty() ? 0 : y.back();
  };
  if (by_case.count(2)) {
    double f = 0, l = 0, k = 0, lf = 0, ll = 0, lk = 0;
    std_trend(2, f, l, k, true);
    std_trend(2, lf, ll, lk, false);
    const bool grows = k > 0.1;
    out.push_back(fmt::format(
        "Case 2 (update without mask). Paper: never lost, but the standard deviation grows from about 5 to "
        "12 cm "
        "lateral (+0.33 cm per update) and 5 to 10 cm longitudinal (+0.24 cm). Here: lateral std {:.1f} -> "
        "{:.1f} cm, "
        "trend {:+.2f} cm per day; longitudinal {:.1f} -> {:.1f} cm, trend {:+.2f} cm per day. {}",
        f, l, k, lf, ll, lk,
        grows ? "The growth reproduced (at its own rate)."
              : "Not reproduced: no steady growth of the standard deviation."));
  }
  if (by_case.count(3)) {
    double f = 0, l = 0, k = 0, lf = 0, ll = 0, lk = 0;
    std_trend(3, f, l, k, true);
    std_trend(3, lf, ll, lk, false);
    std::size_t diverged = 0;
    double mean_std = 0.0;
    for (const CaseDay* r : by_case[3]) {
      diverged += r->summary.diverged;
      mean_std += 100.0 * r->summary.lateral.std / static_cast<double>(by_case[3].size());
    }
    const bool flat = std::abs(k) <= 0.1;
    out.push_back(fmt::format(
        "Case 3 (update with the fixed mask). Paper: stable, standard deviation flat at 5-6 cm. Here: "
        "lateral std "
        "{:.1f} -> {:.1f} cm (mean {:.1f} cm), trend {:+.2f} cm per day; longitudinal {:.1f} -> {:.1f} cm, "
        "trend "
        "{:+.2f} cm per day; {} diverged day(s). {}",
        f, l, mean_std, k, lf, ll, lk, diverged,
        flat ? (diverged == 0 ? "Flat: reproduced (the level is this simulator's, not the paper's car)."
                              : "Flat (reproduced), but not free of divergence: see the diverged days.")
             : "Not flat: not reproduced."));
  }
  if (by_case.count(2) && by_case.count(3)) {
    double f2 = 0, l2 = 0, k2 = 0, f3 = 0, l3 = 0, k3 = 0;
    std_trend(2, f2, l2, k2, true);
    std_trend(3, f3, l3, k3, true);
    out.push_back(
        fmt::format("Case 3 against case 2 on the last day: lateral std {:.1f} cm against {:.1f} cm. {}", l3,
                    l2, l3 < l2 ? "The mask helps, as in the paper." : "The mask does not help here."));
  }
  return out;
}

}  // namespace perennial::experiment
