#include "perennial/evaluation/series_summary.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace perennial::evaluation {

SeriesSummary::~SeriesSummary() {
  if (file_ != nullptr) std::fclose(file_);
}

void SeriesSummary::add(double v) {
  // The same comparisons as std::minmax_element (the first smallest, the last largest: -0 and 0 differ in
  // print) and the same order of summation as summarize().
  if (count_ == 0) {
    min_ = max_ = v;
  } else {
    if (v < min_) min_ = v;
    if (!(v < max_)) max_ = v;
  }
  ++count_;
  sum_ += v;
  sum_squares_ += v * v;
  block_.push_back(v);
  if (block_.size() >= kBlock && !no_file_) spill();
}

void SeriesSummary::spill() {
  if (file_ == nullptr) file_ = std::tmpfile();
  if (file_ == nullptr || std::fwrite(block_.data(), sizeof(double), block_.size(), file_) != block_.size()) {
    no_file_ = true;  // a full or missing /tmp: memory then, as summarize() would have needed anyway
    return;
  }
  spilled_ += block_.size();
  block_.clear();
}

Summary SeriesSummary::summarize(Deviation deviation) const {
  Summary s;
  s.count = count_;
  if (count_ == 0) return s;
  s.min = min_;
  s.max = max_;
  const double n = static_cast<double>(count_);
  s.mean = sum_ / n;
  s.rms = std::sqrt(sum_squares_ / n);
  double centred = 0.0;
  if (spilled_ > 0) {
    if (std::fflush(file_) != 0 || std::fseek(file_, 0, SEEK_SET) != 0)
      throw std::runtime_error("error statistics: cannot read back their temporary file");
    std::vector<double> chunk(kBlock);
    for (std::size_t done = 0; done < spilled_;) {
      const std::size_t want = std::min(kBlock, spilled_ - done);
      if (std::fread(chunk.data(), sizeof(double), want, file_) != want)
        throw std::runtime_error("error statistics: their temporary file is shorter than written");
      for (std::size_t i = 0; i < want; ++i) centred += (chunk[i] - s.mean) * (chunk[i] - s.mean);
      done += want;
    }
    std::fseek(file_, 0, SEEK_END);  // further add()s append
  }
  for (const double v : block_) centred += (v - s.mean) * (v - s.mean);
  const double divisor = deviation == Deviation::kSample ? n - 1.0 : n;
  s.std = divisor > 0.0 ? std::sqrt(centred / divisor) : 0.0;
  return s;
}

}  // namespace perennial::evaluation
