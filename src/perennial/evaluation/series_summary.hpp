#pragma once
// summarize() of a series seen one value at a time, equal to it bit for bit, in memory that does not grow
// with the series: min, max, sum and sum of squares as the values come, the values themselves spilled to
// an unnamed temporary file for the second (centred) pass of the standard deviation.
#include <cstddef>
#include <cstdio>
#include <vector>

#include "perennial/evaluation/statistics.hpp"

namespace perennial::evaluation {

class SeriesSummary {
 public:
  SeriesSummary() = default;
  ~SeriesSummary();
  SeriesSummary(const SeriesSummary&) = delete;
  SeriesSummary& operator=(const SeriesSummary&) = delete;

  void add(double v);
  [[nodiscard]] std::size_t count() const { return count_; }
  /// What summarize() gives for the values added so far, in their order (reads the spilled ones back).
  /// Throws std::runtime_error when the temporary file cannot be read back.
  [[nodiscard]] Summary summarize(Deviation deviation = Deviation::kPopulation) const;
  /// Values held in memory now (at most kBlock while the temporary file works; all of them if it cannot
  /// be made).
  [[nodiscard]] std::size_t values_in_memory() const { return block_.size(); }

  static constexpr std::size_t kBlock = 4096;

 private:
  void spill();

  std::size_t count_ = 0;
  double min_ = 0.0, max_ = 0.0, sum_ = 0.0, sum_squares_ = 0.0;
  std::vector<double> block_;  // not yet spilled
  std::size_t spilled_ = 0;    // values in the file
  std::FILE* file_ = nullptr;  // created on the first full block
  bool no_file_ = false;       // std::tmpfile() failed: keep the values in memory
};

}  // namespace perennial::evaluation
