#pragma once
// Point Cloud Data (PCL .pcd, v0.7) files: a reader for ascii and binary clouds (any fields) and a
// binary writer for revolutions. binary_compressed is not supported.
#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "perennial/sensor/velodyne/lidar_point.hpp"

namespace perennial::sensor {

/// A cloud read field by field; every value widened to double (exact for the 8-32 bit types used).
struct PcdCloud {
  std::size_t width = 0, height = 0;
  std::vector<std::string> field_names;                 ///< in file order; count > 1 fields give name_0, name_1, ...
  std::map<std::string, std::vector<double>> columns;   ///< one value per point per field
  [[nodiscard]] std::size_t size() const { return width * height; }
  /// The column of a field; throws perennial::InputError when the cloud has no such field.
  [[nodiscard]] const std::vector<double>& field(const std::string& name) const;
};

/// Throws perennial::InputError naming the file (and the line or point) on any problem.
PcdCloud read_pcd(const std::filesystem::path& file);

/// Writes a revolution as a binary PCD: x y z intensity (FLOAT, sensor frame, m), ring (UINT16, 0 = lowest
/// beam), time (DOUBLE, absolute UNIX s). Throws perennial::InputError when the file cannot be written.
void write_revolution_pcd(const std::filesystem::path& file, const LidarRevolution& revolution);

}  // namespace perennial::sensor
