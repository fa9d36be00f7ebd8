#include "perennial/evaluation/day_tests.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace perennial::evaluation {

double student_t_95(std::size_t dof) {
  // Two-sided 97.5 % quantiles for 1..30 degrees of freedom; beyond, the normal's with a 1/dof correction.
  static constexpr std::array<double, 30> kT = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306,
                                                2.262,  2.228, 2.201, 2.179, 2.160, 2.145, 2.131, 2.120,
                                                2.110,  2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
                                                2.060,  2.056, 2.052, 2.048, 2.045, 2.042};
  if (dof == 0) return kT[0];
  if (dof <= kT.size()) return kT[dof - 1];
  return 1.960 + 2.4 / static_cast<double>(dof);
}

Trend fit_trend(std::span<const double> x, std::span<const double> y) {
  Trend t;
  t.count = std::min(x.size(), y.size());
  if (t.count < 2) return t;
  const double n = static_cast<double>(t.count);
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < t.count; ++i) mx += x[i] / n, my += y[i] / n;
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < t.count; ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  if (sxx <= 0) return t;
  t.slope = sxy / sxx;
  if (t.count < 3) return t;
  double rss = 0;
  for (std::size_t i = 0; i < t.count; ++i) {
    const double r = y[i] - (my + t.slope * (x[i] - mx));
    rss += r * r;
  }
  t.slope_se = std::sqrt(rss / (n - 2.0) / sxx);
  t.slope_half_width_95 = student_t_95(t.count - 2) * t.slope_se;
  return t;
}

MeanInterval mean_interval_95(std::span<const double> values) {
  MeanInterval m;
  m.count = values.size();
  if (values.empty()) return m;
  const double n = static_cast<double>(values.size());
  for (double v : values) m.mean += v / n;
  if (values.size() < 2) return m;
  double q = 0;
  for (double v : values) q += (v - m.mean) * (v - m.mean);
  m.half_width_95 = student_t_95(values.size() - 1) * std::sqrt(q / (n - 1.0) / n);
  return m;
}

double sign_test_p(std::size_t lower, std::size_t n) {
  if (n == 0) return 1.0;
  lower = std::min(lower, n);
  const std::size_t tail = std::min(lower, n - lower);
  const double nd = static_cast<double>(n);
  double p = 0.0;
  for (std::size_t i = 0; i <= tail; ++i) {
    const double id = static_cast<double>(i);
    p += std::exp(std::lgamma(nd + 1.0) - std::lgamma(id + 1.0) - std::lgamma(nd - id + 1.0) -
                  nd * std::log(2.0));
  }
  return std::min(1.0, 2.0 * p);
}

}  // namespace perennial::evaluation
