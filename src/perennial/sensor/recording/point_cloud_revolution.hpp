#pragma once
// Any spinning LiDAR's sweep as its ROS driver publishes it -- a sensor_msgs/PointCloud2 (Velodyne, Ouster,
// Hesai, Livox, ...) -- into a LidarRevolution: points in the sensor frame with absolute per-point time.
//
// Fields read (the first name present of each list; any of the 8 PointField types unless said):
//   x, y, z          required, float32 or float64
//   time             "time" (Velodyne: float32 s from the header stamp), "t" (Ouster: uint32 ns from it),
//                    "timestamp" (Hesai: float64 absolute s; Livox: float64 absolute ns), "offset_time"
//                    (Livox: uint32 ns from the stamp)
//   ring             "ring" (Velodyne, Hesai uint16; Ouster uint8 or uint16), "channel", "line" (Livox)
//   intensity        "reflectivity" (Ouster's calibrated one, preferred to its photon count), "intensity"
//                    (float32 0..255 or an integer); rounded and clamped to 0..255
// Points come in the cloud's order (row after row); no-returns are skipped: NaN or infinite coordinates (a
// cloud with is_dense false) or exactly (0, 0, 0) (Ouster's organized clouds mark no-returns so).
//
// The time field's unit and reference are decided once per cloud from the range [lo, hi] of its values
// (in the unit), with stamp the header stamp [s]. An integer field is in nanoseconds; a float field in
// seconds, unless none of these cases fits in seconds, then in nanoseconds (Livox's absolute float64 ns):
//   1. relative: |lo| and |hi| <= 10 s -- offsets from the stamp (which may be the sweep's start, end or
//      middle, so negative offsets are fine): time = stamp + value;
//   2. absolute: |lo - stamp| and |hi - stamp| <= 60 s -- the stamp's clock (room for a stamp taken at
//      reception and for a GPS or TAI offset of 18 or 37 s): time = value;
//   3. another clock: hi - lo <= 10 s -- an unsynchronized sensor's own clock: the sweep keeps its timing,
//      shifted so its earliest point is at the stamp;
//   otherwise the field is not used (time_note says why) and every point gets the stamp.
#include <cstddef>
#include <cstdint>
#include <string>

#include "perennial/sensor/recording/ros_messages.hpp"
#include "perennial/sensor/velodyne/lidar_point.hpp"

namespace perennial::sensor::recording {

/// How the per-point times of a cloud were read (see the rule above).
enum class PointTimeReference : std::uint8_t { kNone, kRelative, kAbsolute, kOtherClock };

struct PointCloudRevolution {
  /// The sweep: index as given, points with distance, azimuth (Velodyne convention: clockwise from +x,
  /// [0, 2 pi)), elevation, ring (= laser_id), intensity; start/end and first/last return times from the
  /// point times; returns = points; complete = true.
  LidarRevolution revolution;
  /// false: every point has the header stamp (no time field, or one that could not be used), so the motion
  /// during the sweep cannot be compensated. For a cloud without points: whether it has a time field.
  bool per_point_time = false;
  PointTimeReference time_reference = PointTimeReference::kNone;
  std::string time_field;          ///< the field the times came from, "" when none was used
  double time_unit_s = 0.0;        ///< 1 (seconds) or 1e-9 (nanoseconds); 0 when no field was used
  std::string time_note;           ///< why a time field present was not used; "" otherwise
  std::size_t skipped_points = 0;  ///< no-returns (and points whose time is NaN)
};

/// Throws perennial::InputError ("sensor_msgs/PointCloud2 at <stamp> (frame '<frame>'): ...") on a cloud
/// without x, y and z (listing the fields it has), with a field outside point_step or of an unknown type,
/// or with less data than height x width points need.
PointCloudRevolution point_cloud_revolution(const PointCloud2& cloud, std::size_t index = 0);

}  // namespace perennial::sensor::recording
