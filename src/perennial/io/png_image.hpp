#pragma once
// 8-bit grayscale PNG images (map tiles, masks, mosaics) through libpng's simplified API.
#include <cstdint>
#include <filesystem>
#include <vector>

namespace perennial::io {

struct GrayImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;  ///< row-major, row 0 at the top of the picture
};

/// Reads any PNG as 8-bit gray. Throws InputError naming the file when it is missing, truncated or corrupt.
GrayImage read_gray_png(const std::filesystem::path& path);
/// Encodes to PNG bytes in memory (so the caller can write them atomically).
std::vector<unsigned char> encode_gray_png(const GrayImage& image);
/// Encodes and writes atomically.
void write_gray_png(const std::filesystem::path& path, const GrayImage& image);

/// RGB variant for overlays (mask in colour over the occupancy mosaic).
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;  ///< row-major RGB triplets
};
void write_rgb_png(const std::filesystem::path& path, const RgbImage& image);

}  // namespace perennial::io
