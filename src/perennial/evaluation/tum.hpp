#pragma once
// TUM RGB-D trajectory format, one pose a line: `t x y z qx qy qz qw` (the format `evo` reads). Planar
// poses are written with z = 0 and the yaw as a rotation about z; reading keeps x, y and the yaw of the
// quaternion (its heading, even if it is tilted).
#include <filesystem>
#include <iosfwd>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "perennial/filter/timed_pose.hpp"

namespace perennial::evaluation {

/// Writes the poses (stamps with 9 decimals, positions with 6, quaternions with 9).
void write_tum(std::ostream& out, std::span<const filter::TimedPose> poses);
/// One pose as a line of a TUM file (with its newline), as write_tum() writes it.
std::string tum_line(const filter::TimedPose& pose);
/// Throws perennial::InputError when the file cannot be written.
void write_tum_file(const std::filesystem::path& path, std::span<const filter::TimedPose> poses);

/// Strict reader: '#' comments and blank lines are skipped; anything else must be 8 finite numbers with a
/// unit quaternion (|q| within 1e-3 of 1). Errors are perennial::InputError "<source>:<line>: ...". The rows
/// are returned in file order (build a filter::Trajectory with build_trajectory to sort them).
[[nodiscard]] std::vector<filter::TimedPose> read_tum(std::istream& in,
                                                      std::string_view source = "<tum stream>");
[[nodiscard]] std::vector<filter::TimedPose> read_tum_file(const std::filesystem::path& path);

}  // namespace perennial::evaluation
