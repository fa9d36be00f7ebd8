// Real VLP-16 packets in a ROS 2 bag (rosbag2 sqlite3, velodyne_msgs/VelodyneScan, CDR): the same packets
// as the pcap of velodyne_real_data_test, so the bag's revolutions must be the pcap's, point for point, and
// its last whole sweep the 14 831 points of the independent decoder's reference cloud.
#include <gtest/gtest.h>

#include <filesystem>

#include "perennial/sensor/recording/message_log.hpp"
#include "perennial/sensor/recording/ros_messages.hpp"
#include "perennial/sensor/velodyne/pcd_io.hpp"
#include "perennial/sensor/velodyne/vlp16_packet_stream.hpp"
#include "perennial/sensor/velodyne/vlp16_pcap_reader.hpp"

namespace perennial::sensor::recording {
namespace {

const std::filesystem::path kData(PERENNIAL_SHARED_DATA_DIR);

Vlp16PcapOptions reference_options() {
  Vlp16PcapOptions options;
  options.decoder.calibration = Vlp16Calibration::load_yaml(kData / "velodyne" / "VLP16_calibration.yaml");
  options.decoder.min_range_m = 0.3;
  options.decoder.returns = ReturnSelection::kDual;
  options.decoder.azimuth_max_deg = 359.0;
  return options;
}

TEST(NebulaBag, DecodesToThePcapsRevolutionsAndTheReferenceCloud) {
  const auto bag = kData / "rosbag2" / "nebula_vlp16";
  for (const auto& f : {bag / "metadata.yaml", kData / "velodyne" / "vlp16_nebula_4scans.pcap",
                        kData / "velodyne" / "vlp16_1673400472138016708.pcd"})
    if (!std::filesystem::exists(f)) GTEST_SKIP() << "real data missing: " << f;
  const auto log = open_message_log(bag);
  ASSERT_EQ(log->topics().size(), 1u);
  EXPECT_EQ(log->topics()[0].name, "/velodyne_packets");
  EXPECT_EQ(log->topics()[0].type, "velodyne_msgs/VelodyneScan");
  EXPECT_EQ(log->topics()[0].count, 4u);

  // The pcap reader's time source is the sensor clock; the stream's the same (it switches to the receive
  // stamps only when the sensor clock is off them, and the bag's stamps are the recorder's).
  Vlp16PcapOptions options = reference_options();
  options.time_source = TimeSource::kRecorder;
  Vlp16PacketStream stream("nebula", options);
  std::vector<LidarRevolution> from_bag;
  std::size_t packets = 0;
  log->read({}, [&](const Message& m) {
    for (const VelodynePacket& p : decode_velodyne_scan(m.data, m.topic->serialization).packets) {
      stream.add(p.data, p.stamp.seconds(), ++packets, from_bag);
    }
  });
  stream.finish(from_bag);
  EXPECT_EQ(packets, 603u);
  EXPECT_EQ(stream.stats().data_packets, 603u);
  EXPECT_EQ(stream.stats().skipped(), 0u);

  const auto from_pcap = read_vlp16_pcap(kData / "velodyne" / "vlp16_nebula_4scans.pcap", options);
  ASSERT_EQ(from_bag.size(), from_pcap.size());
  ASSERT_EQ(from_bag.size(), 5u);
  for (std::size_t k = 0; k < from_bag.size(); ++k) {
    ASSERT_EQ(from_bag[k].points.size(), from_pcap[k].points.size()) << k;
    EXPECT_EQ(from_bag[k].complete, from_pcap[k].complete) << k;
    // The recorder offsets differ by the bag's and the pcap's receive stamps of the first packet.
    const double offset = from_bag[k].start_time - from_pcap[k].start_time;
    EXPECT_LT(std::abs(offset), 0.01) << k;
    for (std::size_t i = 0; i < from_bag[k].points.size(); ++i) {
      const LidarPoint &a = from_bag[k].points[i], &b = from_pcap[k].points[i];
      ASSERT_EQ(a.x, b.x);
      ASSERT_EQ(a.y, b.y);
      ASSERT_EQ(a.z, b.z);
      ASSERT_EQ(a.ring, b.ring);
      ASSERT_NEAR(a.time - b.time, offset, 1e-6);
    }
  }
  // The last whole sweep: the reference cloud's 14 831 points plus the 8 of the last sequence past 359 deg
  // that nebula drops (velodyne_real_data_test explains them).
  const PcdCloud ref = read_pcd(kData / "velodyne" / "vlp16_1673400472138016708.pcd");
  ASSERT_EQ(ref.size(), 14831u);
  EXPECT_TRUE(from_bag[3].complete);
  EXPECT_EQ(from_bag[3].points.size(), ref.size() + 8);
}

}  // namespace
}  // namespace perennial::sensor::recording
