// VLP-16 pcap files: libpcap records, link layers, IPv4/UDP, the packet checks, timing and sweep assembly,
// the offset index, and the position packets of the same file.
#include "fuzz_common.hpp"
#include "perennial/sensor/velodyne/position_packet.hpp"
#include "perennial/sensor/velodyne/vlp16_pcap_index.hpp"
#include "perennial/sensor/velodyne/vlp16_pcap_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace perennial::sensor;
  const auto file = fuzz::input_file(data, size, ".pcap");
  FUZZ_EXPECTED_ERRORS((void)read_vlp16_pcap(file));
  FUZZ_EXPECTED_ERRORS({
    const Vlp16PcapIndex index(file);
    for (std::size_t k = 0; k < index.size(); ++k) (void)index.revolution(k);
  });
  FUZZ_EXPECTED_ERRORS((void)read_position_packets(file));
  return 0;
}
