// perennial pcap export: VLP-16 recording -> one binary PCD per revolution.
// perennial pcap positions: the position packets of a recording (GPS fixes, PPS state) as CSV.
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <string>

#include "command_registry.hpp"
#include "perennial/core/error.hpp"
#include "perennial/sensor/velodyne/pcd_io.hpp"
#include "perennial/sensor/velodyne/position_packet.hpp"
#include "perennial/sensor/velodyne/vlp16_pcap_reader.hpp"

namespace {

using namespace perennial::sensor;

struct PcapExportArgs {
  std::string pcap;
  std::string out_dir;
  std::string calibration;
  std::string returns = "all";
  std::string time_source = "sensor";
  double cut_angle_deg = 0.0;
  double min_range_m = 0.3;
  double max_range_m = 130.0;
  bool strict = false;
  bool complete_only = false;
};

void run_export(const PcapExportArgs& a) {
  static const std::map<std::string, ReturnSelection> kReturns = {{"all", ReturnSelection::kAll},
                                                                  {"strongest", ReturnSelection::kStrongest},
                                                                  {"last", ReturnSelection::kLast},
                                                                  {"dual", ReturnSelection::kDual}};
  Vlp16PcapOptions options;
  options.decoder.returns = kReturns.at(a.returns);
  if (!a.calibration.empty()) options.decoder.calibration = Vlp16Calibration::load_yaml(a.calibration);
  options.decoder.min_range_m = a.min_range_m;
  options.decoder.max_range_m = a.max_range_m;
  options.cut_angle_deg = a.cut_angle_deg;
  options.strict = a.strict;
  options.time_source = a.time_source == "recorder" ? TimeSource::kRecorder : TimeSource::kSensor;

  std::error_code ec;
  std::filesystem::create_directories(a.out_dir, ec);
  if (ec)
    throw perennial::InputError(
        fmt::format("{}: cannot create output directory: {}", a.out_dir, ec.message()));

  Vlp16PcapReader reader(a.pcap, options);
  std::size_t written = 0, complete = 0, points = 0;
  while (auto rev = reader.next()) {
    complete += rev->complete;
    if (a.complete_only && !rev->complete) continue;
    const auto file = std::filesystem::path(a.out_dir) / fmt::format("revolution_{:06d}.pcd", rev->index);
    write_revolution_pcd(file, *rev);
    ++written;
    points += rev->points.size();
  }
  const Vlp16PcapStats& s = reader.stats();
  std::cout
      << fmt::format("revolutions: {} written ({} complete of {} read)\n", written, complete, s.revolutions)
      << fmt::format("points: {}\n", points)
      << fmt::format(
             "packets: {} records, {} decoded, {} skipped (wrong size {}, other model {}, malformed {}, "
             "time backwards {}), {} on other ports, {} not UDP\n",
             s.records, s.data_packets, s.skipped(), s.wrong_size, s.other_model, s.malformed,
             s.time_backwards, s.other_port, s.non_udp)
      << fmt::format("gaps: {}\n", s.gaps) << fmt::format("output: {}\n", a.out_dir);
}

struct PcapPositionsArgs {
  std::string pcap;
  int port = vlp16_position::kPort;
};

std::string csv_quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string optional_number(const std::optional<double>& v, int decimals) {
  return v ? fmt::format("{:.{}f}", *v, decimals) : std::string();
}

std::string date_text(const RmcSentence& r) {
  return r.date ? fmt::format("{:04d}-{:02d}-{:02d}", r.date->year, r.date->month, r.date->day)
                : std::string();
}

std::string time_text(const RmcSentence& r) {
  if (!r.utc_time_s) return {};
  const long long cs = std::llround(*r.utc_time_s * 100.0);  // centiseconds, as the sentences have them
  return fmt::format("{:02d}:{:02d}:{:02d}.{:02d}", cs / 360000, cs / 6000 % 60, cs / 100 % 60, cs % 100);
}

// CSV of every position packet on stdout; the summary on stderr, so the CSV can be redirected.
void run_positions(const PcapPositionsArgs& a) {
  const std::vector<PositionPacket> packets =
      read_position_packets(a.pcap, static_cast<std::uint16_t>(a.port));
  std::cout << "record,record_time,sensor_time,pps,date,utc_time,status,latitude_deg,longitude_deg,speed_mps,"
               "course_deg,problem\n";
  std::size_t rmc = 0, valid = 0;
  const PositionPacket* first_fix = nullptr;
  const PositionPacket* first_problem = nullptr;
  for (const PositionPacket& p : packets) {
    std::string line = fmt::format("{},{:.6f},", p.record, p.record_time_s);
    if (p.payload_size == vlp16_position::kPacketSize)
      line +=
          fmt::format("{:.6f},{}", vlp16_packet_time(p.us_past_hour, p.record_time_s), describe_pps(p.pps));
    else
      line += ",";
    if (p.rmc) {
      const RmcSentence& r = *p.rmc;
      line += fmt::format(",{},{},{},{},{},{},{},", date_text(r), time_text(r), r.valid ? 'A' : 'V',
                          optional_number(r.latitude_deg, 9), optional_number(r.longitude_deg, 9),
                          optional_number(r.speed_mps, 4), optional_number(r.course_deg, 2));
      ++rmc;
      valid += r.valid;
      if (r.valid && first_fix == nullptr) first_fix = &p;
    } else {
      line += ",,,,,,,," + csv_quoted(p.problem);
      if (first_problem == nullptr) first_problem = &p;
    }
    std::cout << line << "\n";
  }
  std::cerr << fmt::format(
      "position packets: {} (UDP port {}), RMC sentences: {}, fixes valid: {}, problems: {}\n",
      packets.size(), a.port, rmc, valid, packets.size() - rmc);
  if (first_fix != nullptr) {
    const RmcSentence& r = *first_fix->rmc;
    std::cerr << fmt::format("first fix: {:.9f} {:.9f} at {} {} UTC (record {}, PPS {})\n", *r.latitude_deg,
                             *r.longitude_deg, date_text(r), time_text(r), first_fix->record,
                             describe_pps(first_fix->pps));
  }
  if (first_problem != nullptr)
    std::cerr << fmt::format("first problem: record {}: {}\n", first_problem->record, first_problem->problem);
}

const perennial::cli::RegisterCommand kRegisterPcap([](CLI::App& app) {
  CLI::App* pcap = app.add_subcommand("pcap", "Velodyne VLP-16 recordings (pcap)");
  pcap->require_subcommand(1);
  auto args = std::make_shared<PcapExportArgs>();
  CLI::App* exp =
      pcap->add_subcommand("export", "Write each revolution as a binary PCD (x y z intensity ring time)");
  exp->add_option("pcap", args->pcap, "VLP-16 pcap file")->required()->check(CLI::ExistingFile);
  exp->add_option("--out", args->out_dir, "Output directory (created)")->required();
  exp->add_option("--calibration", args->calibration,
                  "velodyne_pointcloud YAML calibration (default: factory VLP-16)")
      ->check(CLI::ExistingFile);
  exp->add_option("--return", args->returns, "Returns to keep")
      ->check(CLI::IsMember({"all", "strongest", "last", "dual"}))
      ->capture_default_str();
  exp->add_option("--cut-angle", args->cut_angle_deg, "Azimuth where revolutions start [deg]")
      ->check(CLI::Range(0.0, 359.999))
      ->capture_default_str();
  exp->add_option("--min-range", args->min_range_m, "Minimum range [m]")->capture_default_str();
  exp->add_option("--max-range", args->max_range_m, "Maximum range [m]")->capture_default_str();
  exp->add_option(
         "--time-source", args->time_source,
         "sensor: packet clock + record hour (GPS-synced sensor); recorder: aligned to the pcap clock")
      ->check(CLI::IsMember({"sensor", "recorder"}))
      ->capture_default_str();
  exp->add_flag("--strict", args->strict,
                "Fail on the first packet that is not VLP-16 data instead of skipping it");
  exp->add_flag("--complete-only", args->complete_only,
                "Skip the partial first/last revolutions and those with gaps");
  exp->callback([args] { run_export(*args); });

  auto positions = std::make_shared<PcapPositionsArgs>();
  CLI::App* pos = pcap->add_subcommand(
      "positions", "Print the position packets (GPS RMC fixes, PPS state) as CSV; a summary on stderr");
  pos->add_option("pcap", positions->pcap, "Velodyne pcap file")->required()->check(CLI::ExistingFile);
  pos->add_option("--port", positions->port, "UDP destination port of position packets")
      ->check(CLI::Range(1, 65535))
      ->capture_default_str();
  pos->callback([positions] { run_positions(*positions); });
});

}  // namespace
