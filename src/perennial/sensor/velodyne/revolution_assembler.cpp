#include "perennial/sensor/velodyne/revolution_assembler.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "perennial/core/error.hpp"

namespace perennial::sensor {

RevolutionAssembler::RevolutionAssembler(double cut_angle_deg)
    : cut_rad_(cut_angle_deg * std::numbers::pi / 180.0) {
  if (!(cut_angle_deg >= 0.0 && cut_angle_deg < 360.0))
    throw OptionsError("revolution cut angle must be in [0, 360) deg");
}

void RevolutionAssembler::add(const std::vector<LidarPoint>& points,
                              const std::vector<SequenceStart>& sequences,
                              std::vector<LidarRevolution>& done) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  // Points are copied in one range per sweep piece (not per sequence): a packet holds 24 sequences and
  // wraps at most once.
  std::size_t piece_begin = sequences.empty() ? points.size() : sequences.front().first_point;
  for (std::size_t s = 0; s < sequences.size(); ++s) {
    double rel = sequences[s].azimuth_rad - cut_rad_;
    if (rel < 0.0) rel += kTwoPi;
    if (rel >= kTwoPi || rel < 0.0) rel = std::fmod(rel + kTwoPi, kTwoPi);
    // A wrap is a jump back by most of a turn; small backward jitter is not a new sweep.
    if (has_sequence_ && rel < previous_rel_ - std::numbers::pi) {
      current_.points.insert(current_.points.end(), points.begin() + piece_begin,
                             points.begin() + sequences[s].first_point);
      piece_begin = sequences[s].first_point;
      current_.packets.end_packet = packets_;
      current_.packets.end_sequence = static_cast<std::uint32_t>(s);
      close(true, done);
    }
    if (!has_sequence_) {
      current_.start_time = sequences[s].time;
      current_.packets.first_packet = packets_;
      current_.packets.first_sequence = static_cast<std::uint32_t>(s);
    }
    current_.end_time = sequences[s].time;
    if (const SequenceStart& q = sequences[s]; q.returns > 0) {
      if (current_.returns == 0) {
        current_.first_return_time = q.first_return_time;
        current_.last_return_time = q.last_return_time;
      } else {  // min and max, not first and last: packets a little out of order still give the extent
        current_.first_return_time = std::min(current_.first_return_time, q.first_return_time);
        current_.last_return_time = std::max(current_.last_return_time, q.last_return_time);
      }
      current_.returns += q.returns;
    }
    has_sequence_ = true;
    previous_rel_ = rel;
  }
  current_.points.insert(current_.points.end(), points.begin() + piece_begin, points.end());
  ++packets_;
}

void RevolutionAssembler::interrupt(std::vector<LidarRevolution>& done) {
  if (has_sequence_) {
    current_.packets.end_packet = packets_;  // the sweep ends with the last packet added
    current_.packets.end_sequence = 0;
    close(false, done);
  }
  started_at_cut_ = false;
}

void RevolutionAssembler::finish(std::vector<LidarRevolution>& done) { interrupt(done); }

void RevolutionAssembler::close(bool reached_cut, std::vector<LidarRevolution>& done) {
  current_.index = next_index_++;
  current_.complete = started_at_cut_ && reached_cut;
  const std::size_t reserve = current_.points.size();
  done.push_back(std::move(current_));
  current_ = {};
  current_.points.reserve(reserve);
  has_sequence_ = false;
  started_at_cut_ = reached_cut;
}

}  // namespace perennial::sensor
