#pragma once
// 8-bit grayscale PNG images (map tiles, masks, mosaics) through libpng's simplified API.
#include <cstdint>
#include <filesystem>
#include <span>
#include <string_view>
#include <vector>

namespace perennial::io {

struct GrayImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;  ///< row-major, row 0 at the top of the picture
};

/// Largest width or height read_gray_png accepts by default (a 16384 x 16384 image is 256 MiB of gray).
constexpr int kMaxPngSide = 16384;
/// Reads any PNG as 8-bit gray. Throws InputError naming the file when it is missing, not a regular file,
/// truncated or corrupt, or when its header claims a width or height over `max_side` (checked before any
/// pixel is allocated; a caller that knows the size to expect, e.g. a tile's, passes it).
GrayImage read_gray_png(const std::filesystem::path& path, int max_side = kMaxPngSide);
/// The same from PNG bytes in memory; `name` names them in errors.
GrayImage decode_gray_png(std::span<const unsigned char> bytes, std::string_view name,
                          int max_side = kMaxPngSide);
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
