// One UDP payload as a VLP-16 data packet (decoder checks and decoding) and as a position packet (NMEA).
#include <vector>

#include "fuzz_common.hpp"
#include "perennial/sensor/velodyne/position_packet.hpp"
#include "perennial/sensor/velodyne/vlp16_decoder.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace perennial::sensor;
  static const Vlp16Decoder decoder{};
  const std::span<const std::uint8_t> payload(data, size);
  if (decoder.check(payload) == PacketStatus::kOk) {
    std::vector<LidarPoint> points;
    std::vector<SequenceStart> sequences;
    decoder.decode(payload, 1.7e9, points, &sequences);
  }
  FUZZ_EXPECTED_ERRORS((void)decode_position_packet(payload));
  FUZZ_EXPECTED_ERRORS((void)parse_rmc(std::string_view(reinterpret_cast<const char*>(data), size)));
  return 0;
}
