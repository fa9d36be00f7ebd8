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
  if (by_case.count(3) && by_case.count(4)) {
    // Case 4 against case 3 day by day (the same days, the same scans): the mean difference of the
    // standard deviations against its standard error says whether the learned mask does as well.
    std::map<int, const CaseDay*> c3;
    for (const CaseDay* r : by_case[3]) c3[r->day] = r;
    std::vector<double> d_lat, d_lon;
    double m3 = 0, m4 = 0, n3 = 0, n4 = 0;
    std::size_t div3 = 0, div4 = 0, better = 0;
    for (const CaseDay* r : by_case[4]) {
      const auto it = c3.find(r->day);
      if (it == c3.end()) continue;
      const auto& a = it->second->summary;
      const auto& b = r->summary;
      div3 += a.diverged;
      div4 += b.diverged;
      if (a.diverged || b.diverged) continue;
      d_lat.push_back(100.0 * (b.lateral.std - a.lateral.std));
      d_lon.push_back(100.0 * (b.longitudinal.std - a.longitudinal.std));
      m3 += 100.0 * a.lateral.std;
      m4 += 100.0 * b.lateral.std;
      n3 += 100.0 * a.longitudinal.std;
      n4 += 100.0 * b.longitudinal.std;
      better += b.lateral.std <= a.lateral.std;
    }
    const auto mean_se = [](const std::vector<double>& v) {
      double m = 0, q = 0;
      for (double x : v) m += x / static_cast<double>(v.size());
      for (double x : v) q += (x - m) * (x - m);
      const double se = v.size() > 1
                            ? std::sqrt(q / static_cast<double>(v.size() - 1) / static_cast<double>(v.size()))
                            : 0.0;
      return std::pair{m, se};
    };
    const double k = static_cast<double>(std::max<std::size_t>(d_lat.size(), 1));
    const auto [dl, sel] = mean_se(d_lat);
    const auto [dn, sen] = mean_se(d_lon);
    // The verdict by a sign test on the days (robust to one bad day, which a mean is not): with no
    // difference, the number of days case 4 is lower is Binomial(n, 1/2); two-sided p < 0.05 decides.
    const auto sign_test = [](std::size_t lower, std::size_t n) {
      double p = 0.0;
      const std::size_t tail = std::min(lower, n - lower);
      const double nd = static_cast<double>(n);
      for (std::size_t i = 0; i <= tail; ++i) {
        const double id = static_cast<double>(i);
        p += std::exp(std::lgamma(nd + 1.0) - std::lgamma(id + 1.0) - std::lgamma(nd - id + 1.0) -
                      nd * std::log(2.0));
      }
      return std::min(1.0, 2.0 * p);
    };
    std::size_t better_lon = 0;
    for (std::size_t i = 0; i < d_lon.size(); ++i) better_lon += d_lon[i] <= 0.0;
    const double p_lat = d_lat.empty() ? 1.0 : sign_test(better, d_lat.size());
    const double p_lon = d_lon.empty() ? 1.0 : sign_test(better_lon, d_lon.size());
    const auto verdict = [](double p, std::size_t lower, std::size_t n) {
      if (p >= 0.05) return "no significant difference";
      return 2 * lower > n ? "case 4 lower" : "case 4 higher";
    };
    std::string mask;
    if (const CaseDay* last = by_case[4].back(); last->mask_after)
      mask = fmt::format(
          " The learned mask after day {}: {} cells, precision {:.2f} ({:.2f} counting other static "
          "structures), recall {:.2f} of the observed fixed-structure outlines ({:.2f} within one cell).",
          last->day, last->mask_after->mask_cells, last->mask_after->precision(),
          last->mask_after->static_precision(), last->mask_after->recall(), last->mask_after->recall_near());
    const bool as_good = div4 <= div3 && !(p_lat < 0.05 && 2 * better < d_lat.size()) &&
                         !(p_lon < 0.05 && 2 * better_lon < d_lon.size());
    out.push_back(fmt::format(
        "Case 4 (update with the mask learned from the drives, no hand-drawn input; the paper's future "
        "work). "
        "Against case 3 over {} days both tracked: mean lateral std {:.2f} cm against {:.2f} cm (difference "
        "{:+.2f} +/- {:.2f} cm per day), longitudinal {:.2f} against {:.2f} cm ({:+.2f} +/- {:.2f} cm); case "
        "4 "
        "as low or lower on {} of those days lateral (sign test p = {:.3f}: {}), {} longitudinal (p = "
        "{:.3f}: "
        "{}); diverged days {} against {}.{} {}",
        d_lat.size(), m4 / k, m3 / k, dl, sel, n4 / k, n3 / k, dn, sen, better, p_lat,
        verdict(p_lat, better, d_lat.size()), better_lon, p_lon, verdict(p_lon, better_lon, d_lon.size()),
        div4, div3, mask,
        as_good ? "Goal met: case 4 at least as good as case 3 without the hand-drawn mask."
                : "Goal not met: case 4 is worse than case 3."));
  }
  return out;
}

}  // namespace perennial::experiment
