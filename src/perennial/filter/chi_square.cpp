#include "perennial/filter/chi_square.hpp"

#include <fmt/format.h>

#include <cmath>

#include "perennial/core/error.hpp"

namespace perennial::filter {
namespace {

// Regularised lower incomplete gamma P(a, x): series for x < a + 1, continued fraction otherwise
// (the classic split, both converge fast on their side).
double lower_gamma_regularized(double a, double x) {
  if (x <= 0.0) return 0.0;
  const double log_prefix = a * std::log(x) - x - std::lgamma(a);
  if (x < a + 1.0) {
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < 10000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < std::abs(sum) * 1e-15) break;
    }
    return sum * std::exp(log_prefix);
  }
  // Lentz's continued fraction for the upper part Q(a, x).
  constexpr double kTiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / kTiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 10000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < 1e-15) break;
  }
  return 1.0 - std::exp(log_prefix) * h;
}

}  // namespace

double chi_square_cdf(double x, int dof) {
  if (dof < 1) throw OptionsError(fmt::format("chi-square: degrees of freedom must be >= 1, got {}", dof));
  return lower_gamma_regularized(0.5 * dof, 0.5 * x);
}

double chi_square_quantile(double probability, int dof) {
  if (!(probability > 0.0 && probability < 1.0))
    throw OptionsError(
        fmt::format("chi-square quantile: probability must be in (0, 1), got {}", probability));
  if (dof < 1) throw OptionsError(fmt::format("chi-square: degrees of freedom must be >= 1, got {}", dof));
  double lo = 0.0, hi = static_cast<double>(dof) + 10.0;
  while (chi_square_cdf(hi, dof) < probability) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (chi_square_cdf(mid, dof) < probability ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace perennial::filter
