#pragma once
// Summary statistics of an error series, as in the paper's plots (min, max, mean, standard deviation).
#include <cstddef>
#include <span>

namespace perennial::evaluation {

enum class Deviation {
  kPopulation,  ///< divide by n: the spread of the series itself (the paper's per-dataset std, evo's std)
  kSample,      ///< divide by n - 1: unbiased estimate of the variance of the underlying distribution
};

struct Summary {
  std::size_t count = 0;
  double min = 0.0;
  double max = 0.0;
  double mean = 0.0;
  double std =
      0.0;  ///< standard deviation of the kind asked for (0 when count < 2 for kSample, or count == 0)
  double rms = 0.0;  ///< sqrt(mean of squares)
};

/// Summary of the values (all zero for an empty series). Population std by default. Two-pass (mean first)
/// so large offsets, e.g. UNIX timestamps, do not lose precision.
[[nodiscard]] Summary summarize(std::span<const double> values, Deviation deviation = Deviation::kPopulation);

}  // namespace perennial::evaluation
