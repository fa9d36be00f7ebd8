#include "perennial/io/png_image.hpp"

#include <fmt/format.h>
#include <png.h>

#include <cstring>
#include <string>

#include "perennial/core/error.hpp"
#include "perennial/io/atomic_file.hpp"
#include "perennial/io/regular_file.hpp"

namespace perennial::io {

namespace {

// After png_image_begin_read_*: the size is checked before the pixels are allocated (a 1 kB PNG may claim
// 65535 x 65535 pixels).
GrayImage finish_gray(png_image& image, std::string_view name, int max_side) {
  if (image.width == 0 || image.height == 0 || image.width > static_cast<png_uint_32>(max_side) ||
      image.height > static_cast<png_uint_32>(max_side)) {
    png_image_free(&image);
    throw InputError(fmt::format("{}: PNG of {} x {} pixels: the limit is {} x {}", name, image.width,
                                 image.height, max_side, max_side));
  }
  image.format = PNG_FORMAT_GRAY;
  GrayImage out;
  out.width = static_cast<int>(image.width);
  out.height = static_cast<int>(image.height);
  out.pixels.resize(PNG_IMAGE_SIZE(image));
  if (png_image_finish_read(&image, nullptr, out.pixels.data(), 0, nullptr) == 0) {
    const std::string message = image.message;
    png_image_free(&image);
    throw InputError(fmt::format("{}: corrupt or truncated PNG ({})", name, message));
  }
  return out;
}

}  // namespace

GrayImage read_gray_png(const std::filesystem::path& path, int max_side) {
  require_regular_file(path, "PNG image");
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  if (png_image_begin_read_from_file(&image, path.c_str()) == 0)
    throw InputError(fmt::format("{}: not a readable PNG ({})", path.string(), image.message));
  return finish_gray(image, path.string(), max_side);
}

GrayImage decode_gray_png(std::span<const unsigned char> bytes, std::string_view name, int max_side) {
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  if (png_image_begin_read_from_memory(&image, bytes.data(), bytes.size()) == 0)
    throw InputError(fmt::format("{}: not a readable PNG ({})", name, image.message));
  return finish_gray(image, name, max_side);
}

namespace {

std::vector<unsigned char> encode(const void* pixels, int width, int height, png_uint_32 format) {
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  image.width = static_cast<png_uint_32>(width);
  image.height = static_cast<png_uint_32>(height);
  image.format = format;
  // One pass into a buffer of libpng's bound for the worst case (asking for the size first compresses the
  // image twice: a tenth of a drive's CPU went to encoding evicted tiles).
  png_alloc_size_t size = PNG_IMAGE_PNG_SIZE_MAX(image);
  std::vector<unsigned char> bytes(size);
  if (png_image_write_to_memory(&image, bytes.data(), &size, 0, pixels, 0, nullptr) == 0)
    throw std::runtime_error(fmt::format("PNG encoding failed: {}", image.message));
  bytes.resize(size);
  return bytes;
}

}  // namespace

std::vector<unsigned char> encode_gray_png(const GrayImage& image) {
  return encode(image.pixels.data(), image.width, image.height, PNG_FORMAT_GRAY);
}

void write_gray_png(const std::filesystem::path& path, const GrayImage& image) {
  write_file_atomically(path, encode_gray_png(image));
}

void write_rgb_png(const std::filesystem::path& path, const RgbImage& image) {
  write_file_atomically(path, encode(image.pixels.data(), image.width, image.height, PNG_FORMAT_RGB));
}

}  // namespace perennial::io
