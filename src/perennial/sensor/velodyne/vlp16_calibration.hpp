#pragma once
// Per-laser intrinsic calibration of a VLP-16, as in the ROS velodyne_pointcloud / nebula YAML files.
#include <array>
#include <cstdint>
#include <filesystem>

namespace perennial::sensor {

struct LaserCorrection {
  double vert_correction_rad = 0.0;   ///< elevation of the beam, positive up
  double rot_correction_rad = 0.0;    ///< azimuth offset, subtracted from the firing azimuth
  double dist_correction_m = 0.0;     ///< added to every measured distance
  double vert_offset_m = 0.0;         ///< vertical offset of the beam origin
  double horiz_offset_m = 0.0;        ///< horizontal offset of the beam origin
};

struct Vlp16Calibration {
  std::array<LaserCorrection, 16> lasers{};  ///< indexed by laser id (firing order)
  double distance_resolution_m = 0.002;

  /// Factory values: elevations -15,1,-13,...,15 deg, no offsets.
  static Vlp16Calibration factory_default();
  /// Reads the YAML format of velodyne_pointcloud (lasers: [{laser_id, vert_correction, rot_correction,
  /// dist_correction, vert_offset_correction, horiz_offset_correction, ...}], num_lasers,
  /// distance_resolution). Throws perennial::InputError naming the file on any problem.
  static Vlp16Calibration load_yaml(const std::filesystem::path& file);

  /// Ring of each laser id: its rank by elevation (0 = lowest), the usual "ring" of point clouds.
  [[nodiscard]] std::array<std::uint8_t, 16> rings() const;
};

}  // namespace perennial::sensor
