// Reading a recorded drive in each format perennial reads: a day folder (pcap + CSVs) and the same day
// written as a ROS 1 bag, an MCAP file with zstd chunks and one with lz4 chunks. Each is opened (its
// odometry, IMU and GNSS streams decoded) and its LiDAR read revolution by revolution, as the localizer
// reads it (band windows). Prints MB/s and scans/s, fastest of N runs, CPU time of the process.
//   recording_bench DAY_FOLDER [RUNS=3]
#include <fmt/format.h>

#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

#include "perennial/sensor/occupancy_vector_builder.hpp"
#include "perennial/sensor/recording/day_export.hpp"
#include "perennial/sensor/recording/drive_recording.hpp"
#include "perennial/sensor/recording/mcap.hpp"
#include "perennial/sensor/recording/message_log.hpp"

namespace {

namespace fs = std::filesystem;
namespace rec = perennial::sensor::recording;

double cpu_seconds() {
  timespec ts{};
  ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::uintmax_t size_of(const fs::path& p) {
  if (!fs::is_directory(p)) return fs::file_size(p);
  std::uintmax_t n = 0;
  for (const auto& e : fs::recursive_directory_iterator(p))
    if (e.is_regular_file() && e.path().extension() != ".bag" && e.path().extension() != ".mcap")
      n += e.file_size();
  return n;
}

/// Rewrites an MCAP with other chunk compression (message by message).
void recompress(const fs::path& from, const fs::path& to, rec::McapCompression c) {
  const auto in = rec::open_mcap(from);
  const auto out = rec::create_mcap(to, c);
  std::vector<std::size_t> ids;
  std::vector<std::string> names;
  for (const auto& t : in->topics()) {
    ids.push_back(out->add_topic({t.name, t.type}));
    names.push_back(t.name);
  }
  in->read({}, [&](const rec::Message& m) {
    const auto k = static_cast<std::size_t>(m.topic - in->topics().data());
    out->write(ids[k], m.stamp, m.data);
  });
  out->close();
}

struct Row {
  std::string format;
  double mb = 0.0;
  double open_s = 1e9, lidar_s = 1e9;
  std::size_t scans = 0, points = 0;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    fmt::print(stderr, "usage: recording_bench DAY_FOLDER [RUNS=3]\n");
    return 64;
  }
  const fs::path day(argv[1]);
  const int runs = argc > 2 ? std::stoi(argv[2]) : 3;
  const fs::path tmp = fs::temp_directory_path() / fmt::format("perennial_recording_bench_{}", ::getpid());
  fs::create_directories(tmp);
  rec::export_day_folder(day, tmp / "day.bag");
  rec::export_day_folder(day, tmp / "day.mcap");
  recompress(tmp / "day.mcap", tmp / "day_lz4.mcap", rec::McapCompression::kLz4);
  const std::vector<std::pair<std::string, fs::path>> inputs = {{"day folder (pcap + CSV)", day},
                                                                {"ROS 1 bag", tmp / "day.bag"},
                                                                {"MCAP, zstd chunks", tmp / "day.mcap"},
                                                                {"MCAP, lz4 chunks", tmp / "day_lz4.mcap"}};
  std::vector<Row> rows;
  for (const auto& [name, path] : inputs) {
    Row row;
    row.format = name;
    row.mb = static_cast<double>(size_of(path)) / 1e6;
    for (int r = 0; r < runs; ++r) {
      const double c0 = cpu_seconds();
      const rec::DriveRecording d = rec::open_drive_recording(path);
      const double c1 = cpu_seconds();
      perennial::sensor::Vlp16PcapOptions decode;
      perennial::sensor::OccupancyVectorOptions ov;
      decode.decoder.laser_windows =
          perennial::sensor::band_range_windows(decode.decoder.calibration, ov, d.T_car_lidar.isometry());
      std::size_t scans = 0, points = 0;
      d.read_revolutions(
          decode,
          [&](perennial::sensor::LidarRevolution&& rev) {
            ++scans;
            points += rev.points.size();
          },
          nullptr);
      const double c2 = cpu_seconds();
      row.open_s = std::min(row.open_s, c1 - c0);
      row.lidar_s = std::min(row.lidar_s, c2 - c1);
      row.scans = scans;
      row.points = points;
    }
    rows.push_back(row);
  }
  fs::remove_all(tmp);
  fmt::print("{} ({} runs, fastest; CPU time of one core)\n", day.string(), runs);
  fmt::print("| format | size MB | streams s | LiDAR s | total s | MB/s | scans/s | scans | points |\n");
  fmt::print("|---|---|---|---|---|---|---|---|---|\n");
  for (const Row& r : rows) {
    const double total = r.open_s + r.lidar_s;
    fmt::print("| {} | {:.1f} | {:.3f} | {:.3f} | {:.3f} | {:.0f} | {:.0f} | {} | {} |\n", r.format, r.mb,
               r.open_s, r.lidar_s, total, r.mb / total, static_cast<double>(r.scans) / total, r.scans,
               r.points);
  }
  return 0;
}
