#pragma once
// Plain `t x y theta` pose lists (Carmen-style corrected poses, e.g. the GMapping poses of the Freiburg
// benchmark in ../shared/data/carmen/*.gmapping_poses_rawts.txt).
#include <filesystem>
#include <iosfwd>
#include <string_view>
#include <vector>

#include "perennial/filter/timed_pose.hpp"

namespace perennial::evaluation {

/// Strict reader ('#' comments, 4 finite numbers a line); rows in file order.
[[nodiscard]] std::vector<filter::TimedPose> read_xyt_poses(std::istream& in,
                                                            std::string_view source = "<xyt stream>");
[[nodiscard]] std::vector<filter::TimedPose> read_xyt_poses_file(const std::filesystem::path& path);

}  // namespace perennial::evaluation
