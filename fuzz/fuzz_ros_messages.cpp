// ROS message bodies (ROS 1 and CDR): PointCloud2 (and its revolution), VelodyneScan, Odometry, Imu,
// NavSatFix, TFMessage. The first byte picks the type and serialization.
#include "fuzz_common.hpp"
#include "perennial/sensor/recording/point_cloud_revolution.hpp"
#include "perennial/sensor/recording/ros_messages.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace perennial::sensor;
  using namespace perennial::sensor::recording;
  if (size < 1) return 0;
  const Serialization s = (data[0] & 1) != 0 ? Serialization::kCdr : Serialization::kRos1;
  const std::span<const std::uint8_t> body(data + 1, size - 1);
  switch ((data[0] >> 1) % 6) {
    case 0:
      FUZZ_EXPECTED_ERRORS((void)point_cloud_revolution(decode_point_cloud2(body, s)));
      break;
    case 1:
      FUZZ_EXPECTED_ERRORS((void)decode_velodyne_scan(body, s));
      break;
    case 2:
      FUZZ_EXPECTED_ERRORS((void)decode_odometry(body, s));
      break;
    case 3:
      FUZZ_EXPECTED_ERRORS((void)decode_imu(body, s));
      break;
    case 4:
      FUZZ_EXPECTED_ERRORS((void)decode_nav_sat_fix(body, s));
      break;
    default:
      FUZZ_EXPECTED_ERRORS((void)decode_tf_message(body, s));
      break;
  }
  return 0;
}
