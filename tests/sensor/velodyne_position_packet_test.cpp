// Velodyne position packets: the RMC sentence parser, packets made here, and the 57 position packets of a
// real VLP-16 recording with a GPS receiver (/work/shared/data/velodyne/mrpt_vlp16_gps.pcap).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "perennial/core/error.hpp"
#include "perennial/sensor/velodyne/position_packet.hpp"
#include "perennial/sensor/velodyne/udp_pcap_writer.hpp"
#include "perennial/sensor/velodyne/vlp16_packet.hpp"
#include "perennial/sensor/velodyne/vlp16_pcap_reader.hpp"

namespace perennial::sensor {
namespace {

// The sentence of every position packet of the real recording.
constexpr const char* kRealSentence =
    "$GPRMC,081802.00,A,3649.7478558,N,00224.4542928,W,0.034,212.5,210116,0.0,E,A*2E";

std::string problem_of(const std::string& sentence) {
  std::string problem;
  EXPECT_FALSE(parse_rmc(sentence, &problem)) << sentence;
  return problem;
}

std::vector<std::uint8_t> position_payload(std::uint32_t us, std::uint8_t pps, const std::string& nmea) {
  std::vector<std::uint8_t> p(vlp16_position::kPacketSize, 0);
  vlp16::write_u32(p.data() + vlp16_position::kTimestampOffset, us);
  p[vlp16_position::kPpsOffset] = pps;
  std::memcpy(p.data() + vlp16_position::kNmeaOffset, nmea.data(), std::min<std::size_t>(nmea.size(), 306));
  return p;
}

TEST(VelodynePositionPacket, ParsesAnRmcSentence) {
  std::string problem = "unchanged";
  const auto r = parse_rmc(std::string(kRealSentence) + "\r\n", &problem);
  ASSERT_TRUE(r) << problem;
  EXPECT_EQ(r->talker, "GP");
  EXPECT_TRUE(r->valid);
  ASSERT_TRUE(r->utc_time_s);
  EXPECT_DOUBLE_EQ(*r->utc_time_s, 8 * 3600 + 18 * 60 + 2.0);
  EXPECT_DOUBLE_EQ(*r->latitude_deg, 36.0 + 49.7478558 / 60.0);
  EXPECT_DOUBLE_EQ(*r->longitude_deg, -(2.0 + 24.4542928 / 60.0));
  EXPECT_NEAR(*r->speed_mps, 0.034 * 1852.0 / 3600.0, 1e-12);
  EXPECT_DOUBLE_EQ(*r->course_deg, 212.5);
  ASSERT_TRUE(r->date);
  EXPECT_EQ(r->date->year, 2016);
  EXPECT_EQ(r->date->month, 1);
  EXPECT_EQ(r->date->day, 21);
  EXPECT_DOUBLE_EQ(*r->magnetic_variation_deg, 0.0);
  EXPECT_EQ(r->mode, 'A');
  EXPECT_DOUBLE_EQ(*r->unix_time(), 1453364282.0);  // 2016-01-21T08:18:02Z
  // A multi-constellation receiver, southern and eastern hemispheres, an older sentence without the mode.
  const auto gn = parse_rmc("$GNRMC,235959.50,A,3351.1234,S,15112.5678,E,10.0,,311299,,*20");
  ASSERT_TRUE(gn);
  EXPECT_EQ(gn->talker, "GN");
  EXPECT_DOUBLE_EQ(*gn->latitude_deg, -(33.0 + 51.1234 / 60.0));
  EXPECT_DOUBLE_EQ(*gn->longitude_deg, 151.0 + 12.5678 / 60.0);
  EXPECT_FALSE(gn->course_deg);
  EXPECT_EQ(gn->date->year, 1999);
  EXPECT_EQ(gn->mode, 0);
  EXPECT_DOUBLE_EQ(*gn->unix_time(), 946684799.5);
  // A receiver without a fix: status V, empty fields.
  const auto none = parse_rmc("$GPRMC,,V,,,,,,,,,,N*53");
  ASSERT_TRUE(none);
  EXPECT_FALSE(none->valid);
  EXPECT_FALSE(none->utc_time_s || none->latitude_deg || none->longitude_deg || none->date);
  EXPECT_FALSE(none->unix_time());
}

TEST(VelodynePositionPacket, BadSentencesAreReported) {
  std::string bad_sum = kRealSentence;
  bad_sum.back() = 'F';
  EXPECT_EQ(problem_of(bad_sum), "checksum mismatch: the sentence says 2F, its characters give 2E");
  std::string changed = kRealSentence;
  changed[20] = '8';  // a digit of the latitude
  EXPECT_NE(problem_of(changed).find("checksum mismatch"), std::string::npos);
  EXPECT_EQ(problem_of(std::string(kRealSentence).substr(0, 40)), "truncated sentence: no '*' checksum");
  EXPECT_EQ(problem_of(std::string(kRealSentence).substr(0, std::strlen(kRealSentence) - 1)),
            "checksum '2' is not two hex digits");
  EXPECT_EQ(problem_of("$GPGGA,081802.00,3649.7478558,N,00224.4542928,W,1,08,0.9,545.4,M,46.9,M,,*7B"),
            "not an RMC sentence: $GPGGA");
  EXPECT_EQ(problem_of("GPRMC,081802.00,A"), "not an NMEA sentence (no leading '$')");
  EXPECT_EQ(problem_of(""), "not an NMEA sentence (no leading '$')");
  EXPECT_EQ(problem_of("$GPRMC,081802.00,A,3649.7478558,N*7B"), "truncated RMC sentence: 5 fields of 10");
  EXPECT_EQ(problem_of("$GPRMC,081802.00,A,3679.7478558,N,00224.4542928,W,0.034,212.5,210116,0.0,E,A*2D"),
            "bad latitude field '3679.7478558'");  // 79 minutes
  EXPECT_EQ(problem_of("$GPRMC,081802.00,A,3649.7478558,X,00224.4542928,W,0.034,212.5,210116,0.0,E,A*38"),
            "bad latitude field '3649.7478558'");
  EXPECT_EQ(problem_of("$GPRMC,251802.00,A,3649.7478558,N,00224.4542928,W,0.034,212.5,210116,0.0,E,A*21"),
            "bad time field '251802.00'");
  EXPECT_EQ(problem_of("$GPRMC,081802.00,A,3649.7478558,N,00224.4542928,W,0.034,212.5,211316,0.0,E,A*2D"),
            "bad date field '211316'");
  EXPECT_EQ(problem_of("$GPRMC,081802.00,A,,,,,0.034,212.5,210116,0.0,E,A*0B"),
            "status A (valid) without a position");
}

TEST(VelodynePositionPacket, DecodesPacketsAndReportsBadOnes) {
  const auto good =
      decode_position_packet(position_payload(1082342001u, 2, std::string(kRealSentence) + "\r\n"));
  EXPECT_EQ(good.payload_size, 512u);
  EXPECT_EQ(good.us_past_hour, 1082342001u);
  EXPECT_EQ(good.pps, 2);
  EXPECT_STREQ(describe_pps(good.pps), "locked");
  EXPECT_EQ(good.nmea, kRealSentence);
  ASSERT_TRUE(good.rmc) << good.problem;
  EXPECT_EQ(good.problem, "");
  const auto empty = decode_position_packet(position_payload(5, 0, ""));  // no GPS wired to the sensor
  EXPECT_FALSE(empty.rmc);
  EXPECT_EQ(empty.problem, "no NMEA sentence (the sensor has received none)");
  EXPECT_STREQ(describe_pps(empty.pps), "absent");
  EXPECT_STREQ(describe_pps(9), "unknown");
  const auto cut = decode_position_packet(position_payload(5, 1, std::string(kRealSentence).substr(0, 30)));
  EXPECT_EQ(cut.problem, "truncated sentence: no '*' checksum");
  const std::vector<std::uint8_t> short_payload(200, 0x24);
  const auto wrong = decode_position_packet(short_payload);
  EXPECT_EQ(wrong.payload_size, 200u);
  EXPECT_EQ(wrong.problem, "payload is 200 bytes, not 512 (not a position packet)");
  // 306 bytes of sentence without a NUL: read to the end of the packet, no overrun.
  const auto full = decode_position_packet(position_payload(5, 1, std::string(400, 'A')));
  EXPECT_EQ(full.nmea.size(), 306u);
  EXPECT_FALSE(full.rmc);
}

TEST(VelodynePositionPacket, ReadsThePositionPacketsOfAPcap) {
  const auto file =
      std::filesystem::temp_directory_path() / ("perennial_position_" + std::to_string(::getpid()) + ".pcap");
  {
    UdpPcapWriter w(file);
    UdpEndpoints position;
    position.src_port = position.dst_port = vlp16_position::kPort;
    w.write(100.0, std::vector<std::uint8_t>(1206, 0));  // a data-port datagram: not read here
    w.write(100.5, position_payload(1, 2, kRealSentence), position);
    w.write(101.5, position_payload(2, 2, std::string(kRealSentence).substr(0, 50)), position);
    w.write(102.5, std::vector<std::uint8_t>(100, 0), position);
  }
  const std::vector<PositionPacket> p = read_position_packets(file);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0].record, 2u);
  EXPECT_DOUBLE_EQ(p[0].record_time_s, 100.5);
  EXPECT_TRUE(p[0].rmc);
  EXPECT_FALSE(p[1].rmc);
  EXPECT_EQ(p[1].problem, "truncated sentence: no '*' checksum");
  EXPECT_EQ(p[2].problem, "payload is 100 bytes, not 512 (not a position packet)");
  EXPECT_TRUE(read_position_packets(file, 9999).empty());
  std::filesystem::remove(file);
  EXPECT_THROW(read_position_packets(file), InputError);
}

class VelodynePositionRealData : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(file_)) GTEST_SKIP() << "real VLP-16 GPS recording missing: " << file_;
  }
  const std::filesystem::path file_ =
      std::filesystem::path(PERENNIAL_SHARED_DATA_DIR) / "velodyne" / "mrpt_vlp16_gps.pcap";
};

TEST_F(VelodynePositionRealData, DecodesAll57PositionPackets) {
  const std::vector<PositionPacket> p = read_position_packets(file_);
  ASSERT_EQ(p.size(), 57u);
  for (const PositionPacket& q : p) {
    ASSERT_TRUE(q.rmc) << q.record << ": " << q.problem;
    EXPECT_EQ(q.pps, static_cast<std::uint8_t>(PpsStatus::kLocked)) << q.record;
    EXPECT_EQ(q.nmea, kRealSentence) << q.record;  // the sensor standing still repeats its last sentence
    EXPECT_TRUE(q.rmc->valid);
  }
  // Values read from the file (tcpdump, hexdump at payload offsets 198 and 206).
  EXPECT_EQ(p.front().record, 2u);
  EXPECT_EQ(p.front().us_past_hour, 1082342001u);  // 18:02.342001 past the hour
  EXPECT_NEAR(p.front().record_time_s, 1453364282.709121, 1e-6);
  EXPECT_EQ(p.back().record, 347u);
  EXPECT_EQ(p.back().us_past_hour, 1082726090u);
  const RmcSentence& r = *p.front().rmc;
  EXPECT_NEAR(*r.latitude_deg, 36.829130930, 1e-9);
  EXPECT_NEAR(*r.longitude_deg, -2.407571547, 1e-9);
  EXPECT_NEAR(*r.speed_mps, 0.0174911, 1e-7);
  EXPECT_DOUBLE_EQ(*r.course_deg, 212.5);
  EXPECT_DOUBLE_EQ(*r.unix_time(), 1453364282.0);
  // The sensor clock follows the GPS: its time (with the record's hour) is the fix's second, 0.34 s on.
  const double sensor = vlp16_packet_time(p.front().us_past_hour, p.front().record_time_s);
  EXPECT_NEAR(sensor - *r.unix_time(), 0.342001, 1e-6);
  // The data packets read as before around them.
  Vlp16PcapStats stats;
  read_vlp16_pcap(file_, {}, &stats);
  EXPECT_EQ(stats.data_packets, 293u);
  EXPECT_EQ(stats.other_port, 57u);
  EXPECT_EQ(stats.skipped(), 0u);
}

}  // namespace
}  // namespace perennial::sensor
