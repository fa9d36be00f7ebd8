#pragma once
// Chi-square distribution helpers for innovation gating and consistency (NEES/NIS) checks.

namespace perennial::filter {

/// P(X <= x) for X ~ chi-square with `dof` degrees of freedom (regularised lower incomplete gamma).
[[nodiscard]] double chi_square_cdf(double x, int dof);

/// The x with chi_square_cdf(x, dof) == probability; probability in (0, 1), dof >= 1.
/// Throws perennial::OptionsError otherwise. Accurate to ~1e-9 relative (bisection on the CDF).
[[nodiscard]] double chi_square_quantile(double probability, int dof);

}  // namespace perennial::filter
