#include "perennial/evaluation/xyt_poses.hpp"

#include <fmt/format.h>

#include <fstream>

#include "perennial/core/error.hpp"
#include "perennial/evaluation/text_rows.hpp"
#include "perennial/io/regular_file.hpp"

namespace perennial::evaluation {

std::vector<filter::TimedPose> read_xyt_poses(std::istream& in, std::string_view source) {
  std::vector<filter::TimedPose> poses;
  read_numeric_rows(in, source, 4, [&](std::span<const double> v, std::size_t) {
    poses.push_back({v[0], {v[1], v[2], normalize_angle(v[3])}});
  });
  return poses;
}

std::vector<filter::TimedPose> read_xyt_poses_file(const std::filesystem::path& path) {
  io::require_regular_file(path, "pose file");
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot open", path.string()));
  return read_xyt_poses(in, path.string());
}

}  // namespace perennial::evaluation
