#include "perennial/localization/scan_consistency.hpp"

#include <algorithm>
#include <cmath>

#include "perennial/core/error.hpp"

namespace perennial::localization {

ScanFootprint::ScanFootprint(const ScanConsistencyOptions& options) : options_(options) {
  if (!(options.cell_m > 0.0) || !(options.max_range_m > options.cell_m) || options.tolerance_cells < 0)
    throw OptionsError("scan consistency: need cell_m > 0, max_range_m > cell_m, tolerance_cells >= 0");
  half_ = static_cast<int>(std::ceil(options.max_range_m / options.cell_m)) + options.tolerance_cells;
  const auto side = static_cast<std::size_t>(2 * half_ + 1);
  cells_.assign(side * side, 0);
}

void ScanFootprint::clear() {
  for (const std::uint32_t i : marked_) cells_[i] = 0;
  marked_.clear();
}

void ScanFootprint::assign(const std::vector<Point2f>& points_car) {
  clear();
  const auto side = static_cast<std::size_t>(2 * half_ + 1);
  const double inv = 1.0 / options_.cell_m;
  const int t = options_.tolerance_cells;
  for (const Point2f& p : points_car) {
    const int cx = static_cast<int>(std::floor(p.x * inv + 0.5)),
              cy = static_cast<int>(std::floor(p.y * inv + 0.5));
    if (std::abs(cx) > half_ - t || std::abs(cy) > half_ - t) continue;
    for (int v = cy - t; v <= cy + t; ++v)
      for (int u = cx - t; u <= cx + t; ++u) {
        const auto i = static_cast<std::uint32_t>(static_cast<std::size_t>(v + half_) * side +
                                                  static_cast<std::size_t>(u + half_));
        if (cells_[i] == 0) {
          cells_[i] = 1;
          marked_.push_back(i);
        }
      }
  }
}

double ScanFootprint::overlap(const std::vector<Point2f>& points_car, const Pose2& later_in_earlier) const {
  if (marked_.empty()) return 0.0;
  const int side = 2 * half_ + 1;
  const double inv = 1.0 / options_.cell_m;
  const double c = std::cos(later_in_earlier.yaw), s = std::sin(later_in_earlier.yaw);
  const double reach2 = options_.max_range_m * options_.max_range_m;
  std::size_t inside = 0, on = 0;
  for (const Point2f& p : points_car) {
    const double x = later_in_earlier.x + c * p.x - s * p.y, y = later_in_earlier.y + s * p.x + c * p.y;
    if (x * x + y * y > reach2) continue;  // beyond what the earlier scan could hold
    ++inside;
    const int cx = static_cast<int>(std::floor(x * inv + 0.5)),
              cy = static_cast<int>(std::floor(y * inv + 0.5));
    on += cells_[static_cast<std::size_t>(cy + half_) * static_cast<std::size_t>(side) +
                 static_cast<std::size_t>(cx + half_)];
  }
  return inside == 0 ? 0.0 : static_cast<double>(on) / static_cast<double>(inside);
}

}  // namespace perennial::localization
