// Recordings of other Velodyne models: a pcap holding no VLP-16 data is a one-line error naming the file
// and the model found; a VLP-16 recording with a few foreign packets reads as without them, with a count.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "perennial/core/error.hpp"
#include "perennial/sensor/velodyne/udp_pcap_writer.hpp"
#include "perennial/sensor/velodyne/vlp16_packet_encoder.hpp"
#include "perennial/sensor/velodyne/vlp16_pcap_index.hpp"
#include "perennial/sensor/velodyne/vlp16_pcap_reader.hpp"

namespace perennial::sensor {
namespace {

std::filesystem::path temp_path(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("perennial_models_" + std::to_string(::getpid()) + "_" + name);
}

constexpr double kT0 = 1700000000.0;

double spin_time(int k) { return kT0 + k * 24 * vlp16::kSequencePeriod_s; }

// Packet k of a steady 10 Hz spin, with the given product id.
Vlp16Payload spin_packet(int k, std::uint8_t product_id = vlp16::kFactoryVlp16) {
  std::array<FiringSequence, 24> seq{};
  for (int s = 0; s < 24; ++s) {
    seq[s].azimuth_deg = std::fmod(0.199 * (24 * k + s), 360.0);
    seq[s].range_m.fill(static_cast<float>(4.0 + 0.01 * s));
  }
  const auto us = static_cast<std::uint32_t>(std::llround(std::fmod(spin_time(k), 3600.0) * 1e6));
  Vlp16Payload p = encode_vlp16_packet(seq, us);
  p[vlp16::kFactoryOffset] = product_id;
  return p;
}

// Message of the InputError that reading `file` throws, or "" when it reads fine.
std::string read_error(const std::filesystem::path& file, const Vlp16PcapOptions& options = {}) {
  try {
    read_vlp16_pcap(file, options);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(VelodyneModels, ProductIdsAreNamed) {
  EXPECT_EQ(vlp16::model_name(0x21), "HDL-32E");
  EXPECT_EQ(vlp16::model_name(0x22), "VLP-16");
  EXPECT_EQ(vlp16::model_name(0x24), "Puck Hi-Res");
  EXPECT_EQ(vlp16::model_name(0x28), "VLP-32C");
  EXPECT_EQ(vlp16::model_name(0x31), "Velarray");
  EXPECT_EQ(vlp16::model_name(0xA1), "VLS-128");
  EXPECT_EQ(vlp16::model_name(0x63), "VLS-128");  // the id the VLP-16 manual's table gives it
  EXPECT_EQ(vlp16::model_name(0x00), "");
  EXPECT_EQ(vlp16::model_name(0x7F), "");
}

TEST(VelodyneModels, AnHdl32RecordingIsRefusedNamingTheModel) {
  const auto file = temp_path("hdl32.pcap");
  {
    UdpPcapWriter w(file);
    for (int k = 0; k < 1200; ++k) w.write(spin_time(k), spin_packet(k, 0x21));
  }
  const std::string expected =
      file.string() +
      ": 1200 data packets of a Velodyne HDL-32E (factory byte 0x21): perennial decodes VLP-16 "
      "packets only";
  EXPECT_EQ(read_error(file), expected);
  // The streaming reader gives no revolution and throws at the end; so does the index.
  Vlp16PcapReader reader(file);
  EXPECT_THROW((void)reader.next(), InputError);
  EXPECT_EQ(reader.stats().other_model, 1200u);
  EXPECT_EQ(reader.stats().other_models.at(0x21), 1200u);
  try {
    const Vlp16PcapIndex index(file);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), expected);
  }
  // Strict: the first packet already, with the model named.
  Vlp16PcapOptions strict;
  strict.strict = true;
  EXPECT_EQ(read_error(file, strict),
            file.string() + ": packet 1: factory byte 0x21 is a Velodyne HDL-32E, not a VLP-16 (0x22)");
  std::filesystem::remove(file);
}

TEST(VelodyneModels, SeveralModelsAndUnknownIdsAreAllListed) {
  const auto file = temp_path("mixed.pcap");
  {
    UdpPcapWriter w(file);
    for (int k = 0; k < 10; ++k) w.write(spin_time(k), spin_packet(k, k < 7 ? 0x28 : (k < 9 ? 0xA1 : 0x7F)));
  }
  EXPECT_EQ(read_error(file),
            file.string() +
                ": 7 data packets of a Velodyne VLP-32C (factory byte 0x28), 2 data packets "
                "of a Velodyne VLS-128 (factory byte 0xa1), 1 data packet of an unknown model "
                "(factory byte 0x7f): perennial decodes VLP-16 packets only");
  std::filesystem::remove(file);
}

TEST(VelodyneModels, AVlp16RecordingWithAFewForeignPacketsReadsAsWithoutThem) {
  const auto clean = temp_path("clean.pcap"), mixed = temp_path("foreign.pcap");
  {
    UdpPcapWriter a(clean), b(mixed);
    for (int k = 0; k < 300; ++k) {
      a.write(spin_time(k), spin_packet(k));
      b.write(spin_time(k), spin_packet(k));
      if (k % 100 == 50) b.write(spin_time(k) + 1e-4, spin_packet(k, k == 150 ? 0x28 : 0x21));
    }
  }
  Vlp16PcapStats clean_stats, stats;
  const auto expected = read_vlp16_pcap(clean, {}, &clean_stats);
  const auto revs = read_vlp16_pcap(mixed, {}, &stats);
  EXPECT_EQ(stats.other_model, 3u);
  EXPECT_EQ(stats.skipped(), 3u);
  EXPECT_EQ(stats.other_models.size(), 2u);
  EXPECT_EQ(stats.other_models.at(0x21), 2u);
  EXPECT_EQ(stats.other_models.at(0x28), 1u);
  EXPECT_EQ(stats.data_packets, clean_stats.data_packets);
  EXPECT_EQ(stats.gaps, 0u);
  ASSERT_EQ(revs.size(), expected.size());
  ASSERT_GE(revs.size(), 2u);
  for (std::size_t i = 0; i < revs.size(); ++i) {
    ASSERT_EQ(revs[i].points.size(), expected[i].points.size()) << i;
    EXPECT_EQ(revs[i].start_time, expected[i].start_time) << i;
    EXPECT_EQ(revs[i].complete, expected[i].complete) << i;
    for (std::size_t j = 0; j < revs[i].points.size(); ++j)
      ASSERT_TRUE(revs[i].points[j].x == expected[i].points[j].x &&
                  revs[i].points[j].time == expected[i].points[j].time);
  }
  std::filesystem::remove(clean);
  std::filesystem::remove(mixed);
}

TEST(VelodyneModels, ARecordingWithoutDataPacketsSaysWhatItHolds) {
  const auto file = temp_path("nodata.pcap");
  UdpEndpoints position;
  position.src_port = position.dst_port = 8308;
  {
    UdpPcapWriter w(file);
    for (int k = 0; k < 4; ++k) w.write(spin_time(k), std::vector<std::uint8_t>(512, 0), position);
  }
  EXPECT_EQ(read_error(file), file.string() +
                                  ": no VLP-16 data: no UDP datagram to port 2368 in its 4 records (4 UDP to "
                                  "other ports, 0 not IPv4/UDP)");
  {
    UdpPcapWriter w(file);  // another lidar's datagrams on the VLP-16 port
    for (int k = 0; k < 3; ++k) w.write(spin_time(k), std::vector<std::uint8_t>(1080, 0));
  }
  EXPECT_EQ(read_error(file), file.string() +
                                  ": none of the 3 UDP datagrams on port 2368 is a VLP-16 data packet (3 not "
                                  "1206 bytes, 0 malformed)");
  { UdpPcapWriter w(file); }
  EXPECT_EQ(read_error(file), file.string() + ": the capture holds no packets");
  std::filesystem::remove(file);
}

TEST(VelodyneModels, TheCliFailsWithOneLine) {
  if (!std::filesystem::exists(PERENNIAL_CLI_PATH)) GTEST_SKIP() << "CLI not built: " << PERENNIAL_CLI_PATH;
  const auto file = temp_path("cli_hdl32.pcap");
  {
    UdpPcapWriter w(file);
    for (int k = 0; k < 20; ++k) w.write(spin_time(k), spin_packet(k, 0x21));
  }
  const auto out = temp_path("cli_out");
  const std::string command =
      std::string(PERENNIAL_CLI_PATH) + " pcap export " + file.string() + " --out " + out.string() + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string output;
  char buffer[512];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) output += buffer;
  const int status = ::pclose(pipe);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2) << output;
  // The first skipped packet is logged as it comes; the error is the last line.
  const std::string error = "perennial: error: " + file.string() +
                            ": 20 data packets of a Velodyne HDL-32E (factory byte 0x21): perennial decodes "
                            "VLP-16 packets only\n";
  ASSERT_GE(output.size(), error.size()) << output;
  EXPECT_EQ(output.substr(output.size() - error.size()), error) << output;
  std::filesystem::remove(file);
  std::filesystem::remove_all(out);
}

}  // namespace
}  // namespace perennial::sensor
