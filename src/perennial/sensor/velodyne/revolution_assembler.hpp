#pragma once
// Groups decoded points into revolutions: a new sweep starts when the firing azimuth crosses the cut
// angle. Cuts fall between whole firing sequences, so the 16 lasers of one firing stay together.
#include <vector>

#include "perennial/sensor/velodyne/lidar_point.hpp"
#include "perennial/sensor/velodyne/vlp16_decoder.hpp"

namespace perennial::sensor {

class RevolutionAssembler {
 public:
  /// cut_angle_deg: Velodyne azimuth where sweeps start, [0, 360) (0 = straight ahead, the usual choice;
  /// 180 puts the seam behind the car).
  explicit RevolutionAssembler(double cut_angle_deg = 0.0);

  /// Adds one packet's output of Vlp16Decoder::decode; finished sweeps are appended to `done`.
  void add(const std::vector<LidarPoint>& points, const std::vector<SequenceStart>& sequences,
           std::vector<LidarRevolution>& done);
  /// Data are missing from here on (a packet gap): the sweep in progress ends as incomplete.
  void interrupt(std::vector<LidarRevolution>& done);
  /// End of the recording: the sweep in progress ends as incomplete.
  void finish(std::vector<LidarRevolution>& done);

 private:
  void close(bool reached_cut, std::vector<LidarRevolution>& done);

  double cut_rad_;
  LidarRevolution current_;
  bool has_sequence_ = false;    // current_ holds at least one sequence
  bool started_at_cut_ = false;  // current_ began at the cut angle
  double previous_rel_ = 0.0;    // azimuth past the cut of the previous sequence [rad]
  std::size_t next_index_ = 0;
  std::size_t packets_ = 0;  // add() calls so far: the packet index of LidarRevolution::packets
};

}  // namespace perennial::sensor
