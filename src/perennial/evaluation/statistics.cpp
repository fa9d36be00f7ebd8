#include "perennial/evaluation/statistics.hpp"

#include <algorithm>
#include <cmath>

namespace perennial::evaluation {

Summary summarize(std::span<const double> values, Deviation deviation) {
  Summary s;
  s.count = values.size();
  if (values.empty()) return s;
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  s.min = *lo;
  s.max = *hi;
  double sum = 0.0, sum_squares = 0.0;
  for (const double v : values) {
    sum += v;
    sum_squares += v * v;
  }
  const double n = static_cast<double>(values.size());
  s.mean = sum / n;
  s.rms = std::sqrt(sum_squares / n);
  double centred = 0.0;
  for (const double v : values) centred += (v - s.mean) * (v - s.mean);
  const double divisor = deviation == Deviation::kSample ? n - 1.0 : n;
  s.std = divisor > 0.0 ? std::sqrt(centred / divisor) : 0.0;
  return s;
}

}  // namespace perennial::evaluation
