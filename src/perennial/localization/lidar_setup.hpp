#pragma once
// How a drive's revolutions become occupancy vectors: the builder (height band, range, the car's own body
// dropped) and the pcap decoding that makes points only of returns that can reach the band. Shared by the
// day read up front (day_inputs.cpp) and the day streamed (day_stream.cpp).
#include <cstddef>
#include <string>
#include <vector>

#include "perennial/localization/localizer_options.hpp"
#include "perennial/sensor/dataset/day_dataset.hpp"
#include "perennial/sensor/occupancy_vector_builder.hpp"
#include "perennial/sensor/velodyne/vlp16_pcap_reader.hpp"

namespace perennial::localization {

struct LidarSetup {
  sensor::OccupancyVectorBuilder builder;
  sensor::Vlp16PcapOptions pcap;
};

/// band_windows: see DecodeOptions::band_windows.
LidarSetup lidar_setup(const LocalizerOptions& options, double lidar_max_range_m,
                       const sensor::VehicleGeometry& vehicle, const sensor::Extrinsics& T_car_lidar,
                       bool band_windows);

/// The warnings of a drive's LiDAR reading (packet gaps, packets skipped, sweeps out of time order), in
/// the order every reader gives them.
void add_lidar_warnings(std::vector<std::string>& warnings, std::size_t gaps, std::size_t packets_skipped,
                        std::size_t sweeps_backwards);

}  // namespace perennial::localization
