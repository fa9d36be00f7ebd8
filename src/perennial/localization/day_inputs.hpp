#pragma once
// Everything a drive needs from a day folder, read and decoded once: odometry, the RTK filter, the truth,
// and the occupancy vector of every revolution. Several localizations of the same day (the experiment's
// cases) share one DayInputs instead of decoding the pcap again.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "perennial/core/occupancy_vector.hpp"
#include "perennial/filter/gps_odometry_fusion.hpp"
#include "perennial/filter/odometry.hpp"
#include "perennial/filter/trajectory.hpp"
#include "perennial/localization/localizer_options.hpp"

namespace perennial::localization {

struct DayInputs {
  std::filesystem::path directory;
  std::string name;  ///< the day folder's name
  std::vector<filter::OdometryStep> odometry;
  std::optional<filter::Trajectory> rtk;    ///< odometry + RTK-GPS filter (absent without GPS)
  std::optional<filter::Trajectory> truth;  ///< simulator truth, else the RTK filter
  std::string truth_source;                 ///< "simulator", "rtk_filter" or "none"
  double rtk_rms_vs_truth_m = -1.0;         ///< RTK filter against the simulator truth, -1 if unknown
  std::vector<OccupancyVector> scans;       ///< one per revolution inside the odometry, time-ordered
  std::size_t scans_time_backwards = 0;     ///< revolutions older than the previous one (dropped)
  std::size_t pcap_packets_skipped = 0;
  std::size_t pcap_gaps = 0;
  std::vector<std::string> warnings;
  double read_seconds = 0.0;    ///< recordings, odometry, RTK filter
  double decode_seconds = 0.0;  ///< pcap -> occupancy vectors
  /// The same two stages in CPU time of the process (what one core spends, whatever else the machine runs).
  double read_cpu_seconds = 0.0;
  double decode_cpu_seconds = 0.0;
  std::size_t lidar_returns = 0;  ///< returns in the pcap's sweeps
  std::size_t lidar_points = 0;   ///< of them made into points (see DecodeOptions::band_windows)
};

/// How the pcap is decoded (the result is the same either way; for benchmarks and cross-checks).
struct DecodeOptions {
  /// true: the decoder makes points only of returns that can reach the occupancy vector's height band
  /// (sensor::band_range_windows); false: of every return, as a generic pcap reader does.
  bool band_windows = true;
};

/// Reads and decodes a day folder. Throws InputError naming the file on unreadable input.
DayInputs load_day_inputs(const std::filesystem::path& day_dir, const LocalizerOptions& options,
                          const filter::GpsFusionOptions& ground_truth = {},
                          const DecodeOptions& decode = {});

}  // namespace perennial::localization
