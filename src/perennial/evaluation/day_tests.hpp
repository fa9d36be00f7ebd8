#pragma once
// The small-sample tests a verdict over days stands on: a linear trend with its standard error, the
// 95 % interval of a mean (Student's t), and the two-sided sign test. Each says how many days it used, so a
// verdict can say when there are too few to decide.
#include <cstddef>
#include <span>

namespace perennial::evaluation {

/// Least-squares line y = a + slope * x.
struct Trend {
  std::size_t count = 0;
  double slope = 0.0;
  double slope_se = 0.0;  ///< standard error of the slope (0 with fewer than 3 points)
  /// Half-width of the slope's two-sided 95 % interval (t with count - 2 degrees of freedom; 0 if unknown).
  double slope_half_width_95 = 0.0;
};
[[nodiscard]] Trend fit_trend(std::span<const double> x, std::span<const double> y);

/// A mean with its two-sided 95 % interval (t with count - 1 degrees of freedom; half-width 0 if count < 2).
struct MeanInterval {
  std::size_t count = 0;
  double mean = 0.0;
  double half_width_95 = 0.0;
  [[nodiscard]] double lower() const { return mean - half_width_95; }
  [[nodiscard]] double upper() const { return mean + half_width_95; }
};
[[nodiscard]] MeanInterval mean_interval_95(std::span<const double> values);

/// Two-sided 95 % quantile of Student's t with `dof` degrees of freedom (dof >= 1).
[[nodiscard]] double student_t_95(std::size_t dof);

/// Two-sided sign test: with no difference, the number of days one side is lower is Binomial(n, 1/2); the
/// probability of a split at least as uneven as `lower` of `n` (1 when n == 0).
[[nodiscard]] double sign_test_p(std::size_t lower, std::size_t n);

/// Fewest days on which the two-sided sign test can reach p < 0.05 at all (6 of 6: p = 0.031).
inline constexpr std::size_t kSignTestMinDays = 6;

}  // namespace perennial::evaluation
