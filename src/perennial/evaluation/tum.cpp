#include "perennial/evaluation/tum.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <ostream>

#include "perennial/core/error.hpp"
#include "perennial/evaluation/text_rows.hpp"
#include "perennial/io/regular_file.hpp"

namespace perennial::evaluation {

std::string tum_line(const filter::TimedPose& p) {
  const double half = 0.5 * p.pose.yaw;
  return fmt::format("{:.9f} {:.6f} {:.6f} 0 0 0 {:.9f} {:.9f}\n", p.stamp, p.pose.x, p.pose.y,
                     std::sin(half), std::cos(half));
}

void write_tum(std::ostream& out, std::span<const filter::TimedPose> poses) {
  for (const filter::TimedPose& p : poses) out << tum_line(p);
}

void write_tum_file(const std::filesystem::path& path, std::span<const filter::TimedPose> poses) {
  std::ofstream out(path);
  if (!out) throw InputError(fmt::format("{}: cannot open for writing", path.string()));
  write_tum(out, poses);
  out.flush();
  if (!out) throw InputError(fmt::format("{}: write failed", path.string()));
}

std::vector<filter::TimedPose> read_tum(std::istream& in, std::string_view source) {
  std::vector<filter::TimedPose> poses;
  read_numeric_rows(in, source, 8, [&](std::span<const double> v, std::size_t line) {
    const double qx = v[4], qy = v[5], qz = v[6], qw = v[7];
    const double norm = std::sqrt(qx * qx + qy * qy + qz * qz + qw * qw);
    if (std::abs(norm - 1.0) > 1e-3)
      throw InputError(located_message(source, line, fmt::format("quaternion norm is {}, not 1", norm)));
    // Heading of the rotated x axis (ZYX yaw), valid for any tilt.
    const double yaw = std::atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz));
    poses.push_back({v[0], {v[1], v[2], normalize_angle(yaw)}});
  });
  return poses;
}

std::vector<filter::TimedPose> read_tum_file(const std::filesystem::path& path) {
  io::require_regular_file(path, "TUM trajectory");
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot open", path.string()));
  return read_tum(in, path.string());
}

}  // namespace perennial::evaluation
