#include "perennial/localization/lidar_setup.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "perennial/core/car_body.hpp"

namespace perennial::localization {

LidarSetup lidar_setup(const LocalizerOptions& options, double lidar_max_range_m,
                       const sensor::VehicleGeometry& vehicle, const sensor::Extrinsics& T_car_lidar,
                       bool band_windows) {
  sensor::OccupancyVectorOptions ov = options.occupancy;
  ov.max_range_m = std::min({ov.max_range_m, lidar_max_range_m, options.max_point_range_m});
  if (ov.ego_max_x_m <= ov.ego_min_x_m) {  // drop returns from the car's own body (core/car_body.hpp)
    const CarBodyBox body =
        car_body_box(vehicle.length_m, vehicle.width_m, vehicle.rear_overhang_m, options.car_body_margin_m);
    ov.ego_min_x_m = body.min_x_m;
    ov.ego_max_x_m = body.max_x_m;
    ov.ego_half_width_m = body.half_width_m;
  }
  const Eigen::Isometry3d T = T_car_lidar.isometry();
  LidarSetup s{sensor::OccupancyVectorBuilder(ov, T), {}};
  // Only returns that can reach the height band become points (no levelling is applied here): the same
  // occupancy vectors from a fraction of the points (bench/localization_bench.cpp measures both ways).
  if (band_windows)
    s.pcap.decoder.laser_windows = sensor::band_range_windows(s.pcap.decoder.calibration, ov, T);
  return s;
}

void add_lidar_warnings(std::vector<std::string>& warnings, std::size_t gaps, std::size_t packets_skipped,
                        std::size_t sweeps_backwards) {
  if (gaps > 0) warnings.push_back(fmt::format("lidar: {} packet gaps (sweeps cut there)", gaps));
  if (packets_skipped > 0) warnings.push_back(fmt::format("lidar: {} packets skipped", packets_skipped));
  if (sweeps_backwards > 0)
    warnings.push_back(fmt::format("lidar: {} sweeps older than the previous one skipped", sweeps_backwards));
}

}  // namespace perennial::localization
