#pragma once
// The region of `perennial map export --region`, checked before anything is allocated: finite, ordered,
// and at most kMaxExportCells cells (render_mosaic's bound), so a huge region is a clear OptionsError
// naming the memory it would need instead of an overflow or std::bad_alloc.
#include <fmt/format.h>

#include <cmath>

#include "perennial/core/error.hpp"
#include "perennial/map/map_summary.hpp"

namespace perennial::map {

inline constexpr double kMaxExportCells = 400e6;

/// The cells of [min, max] on the grid; throws OptionsError when the region is not finite, empty or larger
/// than kMaxExportCells cells (the message gives its size and the memory it would need).
[[nodiscard]] inline CellRect checked_export_region(const TileGrid& grid, Vec2 min, Vec2 max,
                                                    int downsample) {
  if (!std::isfinite(min.x) || !std::isfinite(min.y) || !std::isfinite(max.x) || !std::isfinite(max.y))
    throw OptionsError("--region: coordinates must be finite numbers");
  if (!(max.x > min.x) || !(max.y > min.y))
    throw OptionsError("--region: XMAX must exceed XMIN and YMAX YMIN");
  const double r = grid.resolution();
  const double w = std::ceil((max.x - min.x) / r), h = std::ceil((max.y - min.y) / r);
  const double cells = w * h;
  const double ds = std::max(1, downsample);
  // Accumulators (3 x 4 bytes) and the RGB image (3 bytes) per output pixel.
  const double bytes = std::ceil(w / ds) * std::ceil(h / ds) * 15.0;
  if (cells > kMaxExportCells || std::abs(min.x) / r > 1e15 || std::abs(min.y) / r > 1e15 ||
      std::abs(max.x) / r > 1e15 || std::abs(max.y) / r > 1e15)
    throw OptionsError(
        fmt::format("--region: {:.0f} x {:.0f} m is {:.3g} x {:.3g} cells ({:.3g} cells, about {:.3g} GB to "
                    "render); at most "
                    "{:.0f} million cells: give a smaller region",
                    max.x - min.x, max.y - min.y, w, h, cells, bytes / 1e9, kMaxExportCells / 1e6));
  return cell_rect_of_region(grid, min, max);
}

}  // namespace perennial::map
