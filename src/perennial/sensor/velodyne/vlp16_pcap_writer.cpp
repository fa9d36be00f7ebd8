#include "perennial/sensor/velodyne/vlp16_pcap_writer.hpp"

#include <cmath>
#include <vector>

#include "perennial/sensor/velodyne/udp_pcap_writer.hpp"
#include "perennial/sensor/velodyne/vlp16_packet_encoder.hpp"

namespace perennial::sensor {

struct Vlp16PcapWriter::Impl {
  explicit Impl(const std::filesystem::path& file) : pcap(file) {}
  UdpPcapWriter pcap;
  std::vector<FiringSequence> pending;
  double first_stamp_s = 0.0;
  std::size_t packets = 0;

  void flush() {
    if (pending.empty()) return;
    // Integer microseconds so the packet's "past the hour" field and the pcap record time agree exactly.
    const auto us = std::llround(first_stamp_s * 1e6);
    const auto past_hour = static_cast<std::uint32_t>(us % 3'600'000'000LL);
    const Vlp16Payload payload = encode_vlp16_packet(pending, past_hour, ReturnMode::kStrongest);
    pcap.write(static_cast<double>(us) * 1e-6, payload);
    pending.clear();
    ++packets;
  }
};

Vlp16PcapWriter::Vlp16PcapWriter(const std::filesystem::path& file) : impl_(std::make_unique<Impl>(file)) {
  impl_->pending.reserve(vlp16::kSequencesPerPacket);
}

Vlp16PcapWriter::~Vlp16PcapWriter() {
  try {
    close();
  } catch (...) {  // a destructor must not throw; close() explicitly to see errors
  }
}

void Vlp16PcapWriter::add_firing_sequence(double stamp_s, double azimuth_deg, const std::array<float, 16>& range_m,
                                          const std::array<std::uint8_t, 16>& intensity) {
  if (impl_->pending.empty()) impl_->first_stamp_s = stamp_s;
  impl_->pending.push_back({azimuth_deg, range_m, intensity});
  if (impl_->pending.size() == vlp16::kSequencesPerPacket) impl_->flush();
}

void Vlp16PcapWriter::close() {
  impl_->flush();
  impl_->pcap.close();
}

std::size_t Vlp16PcapWriter::packets_written() const { return impl_->packets; }

}  // namespace perennial::sensor
