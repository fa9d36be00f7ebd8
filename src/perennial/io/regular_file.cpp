#include "perennial/io/regular_file.hpp"

#include <fmt/format.h>

#include <system_error>

#include "perennial/core/error.hpp"

namespace perennial::io {
namespace {

const char* kind(std::filesystem::file_type t) {
  switch (t) {
    case std::filesystem::file_type::directory:
      return "a directory";
    case std::filesystem::file_type::fifo:
      return "a FIFO";
    case std::filesystem::file_type::character:
      return "a character device";
    case std::filesystem::file_type::block:
      return "a block device";
    case std::filesystem::file_type::socket:
      return "a socket";
    default:
      return "not a file";
  }
}

}  // namespace

void require_regular_file(const std::filesystem::path& path, std::string_view what) {
  std::error_code ec;
  const std::filesystem::file_status s = std::filesystem::status(path, ec);
  if (ec || s.type() == std::filesystem::file_type::not_found ||
      s.type() == std::filesystem::file_type::regular)
    return;
  throw InputError(fmt::format("{}: {} is not a regular file ({})", path.string(), what, kind(s.type())));
}

}  // namespace perennial::io
