#pragma once
// The motion of a CARMEN log's robot from scan to scan, one function for whoever drives through a log
// (localize: localization/carmen_inputs.hpp; build-map: build_map.hpp).
//
// Time. The drive runs in file order: that is the order the robot moved (on intel the path through the
// scans in file order is 508 m, through the same scans sorted by stamp 661 m). Intel has 631 scans
// stamped earlier than the scan before them; the stamps stay the scans' identity (the relations and the
// GMapping poses key on them), so the drive runs on a separate monotonic clock: the longest strictly
// increasing run of stamps (in file order) is kept as is and every other scan gets a time interpolated
// between its kept neighbours (1 ms apart before the first and after the last kept one).
//
// Reversing. fr079's logged odometry pose moves forward even while the robot reverses: of its 410 ODOM
// messages with tv < -0.02 m/s, the pose advances along the heading in 392 and never moves back, while
// the GMapping poses go backwards (e.g. t = 198.7-200.2 s after the first scan: 0.1 m per scan the wrong
// way, 0.2 m of error per scan). That is what made fr079 diverge. So, when the ODOM messages hold non-zero
// tv, each step's distance takes the sign of the mean tv of the ODOM messages stamped between its two
// scans (the nearest message when none is), and keeps its own sign where |tv| < 0.01 m/s.
#include <cstddef>
#include <string>
#include <vector>

#include "perennial/core/pose2.hpp"
#include "perennial/filter/odometry.hpp"
#include "perennial/mapping/carmen_log.hpp"

namespace perennial::mapping {

struct CarmenMotion {
  std::vector<double> clock;       ///< drive-clock time of log.scans[i] (strictly increasing)
  std::size_t stamps_retimed = 0;  ///< scans whose drive time is not their stamp (out of order in the log)
  /// T_odom_robot at each scan: the pose its laser message carries, or (odometry_from_odom_messages) the
  /// ODOM messages interpolated at its stamp; with the reversed steps driven backwards.
  std::vector<Pose2> odometry;
  /// Scan i to scan i + 1 on the drive clock, as the filter's (ds, dyaw), ds signed by the direction.
  std::vector<filter::OdometryStep> steps;
  std::size_t steps_reversed = 0;  ///< steps signed backwards (or forwards) by the ODOM velocity
  bool odometry_from_odom_messages = false;
};

/// The motion of `log` (InputError naming `source` when it has fewer than two scans, or no odometry and
/// `require_odometry`; without odometry every pose is the origin, as the laser messages then say).
CarmenMotion carmen_motion(const CarmenLog& log, const std::string& source, bool require_odometry = true);

/// Index of the scan whose drive-clock time is `t` exactly (motion.clock is sorted), or npos.
std::size_t scan_at_drive_time(const CarmenMotion& motion, double t);

}  // namespace perennial::mapping
