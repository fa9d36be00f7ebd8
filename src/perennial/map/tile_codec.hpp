#pragma once
// How cell values are stored in PNG pixels (ROS map_server look, negate 0): free white, occupied black,
// unknown mid grey. pixel = 255 - round(2.55 v) is exactly invertible for v in 0..100.
#include <cmath>
#include <cstdint>

namespace perennial::map {

constexpr std::uint8_t occupancy_to_pixel(std::uint8_t v) {
  return static_cast<std::uint8_t>(255 - (v * 255 + 50) / 100);
}
constexpr std::uint8_t pixel_to_occupancy(std::uint8_t p) {
  return static_cast<std::uint8_t>(((255 - p) * 100 + 127) / 255);
}
/// Mask pixels: black (0) = fixed. Anything darker than mid grey counts as fixed, so hand-edited masks work.
constexpr std::uint8_t mask_to_pixel(std::uint8_t fixed) { return fixed ? 0 : 255; }
constexpr std::uint8_t pixel_to_mask(std::uint8_t p) { return p < 128 ? 1 : 0; }

}  // namespace perennial::map
