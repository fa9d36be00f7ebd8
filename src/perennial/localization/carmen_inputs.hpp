#pragma once
// A CARMEN 2D laser log (the Freiburg benchmark logs) as the inputs of a drive: each laser scan an
// occupancy vector (its beam end points, robot frame), the raw odometry between consecutive scans the
// prediction. No GPS and no truth: the drive needs --initial-pose, and the benchmark's relations are the
// metric (evaluate relations on trajectory.tum).
//
// Time. The drive runs in file order: that is the order the robot moved (on intel the path through the
// scans in file order is 508 m, through the same scans sorted by stamp 661 m). Intel has 631 scans
// stamped earlier than the scan before them; the stamps stay the scans' identity (the relations and the
// GMapping poses key on them), so the drive runs on a separate monotonic clock: the longest strictly
// increasing run of stamps (in file order) is kept as is and every other scan gets a time interpolated
// between its kept neighbours. The trajectory is then written with the log's own stamps, sorted by stamp
// (TUM readers and the relations lookup need time order; every scan keeps its own pose, so a relation
// on a late-stamped scan finds exactly that scan's pose).
#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string_view>
#include <vector>

#include "perennial/evaluation/statistics.hpp"
#include "perennial/filter/trajectory.hpp"
#include "perennial/localization/day_inputs.hpp"
#include "perennial/localization/drive.hpp"
#include "perennial/localization/localizer_options.hpp"
#include "perennial/mapping/carmen_log.hpp"
#include "perennial/matching/likelihood_field.hpp"

namespace perennial::localization {

/// The velocities an ODOM message reports (`ODOM x y theta tv rv accel ipc_timestamp ...`).
struct CarmenVelocity {
  double stamp = 0.0;  ///< ipc timestamp [s] (the FLASER stamps' clock)
  double tv = 0.0;     ///< translational velocity [m/s], negative when reversing
  double rv = 0.0;     ///< rotational velocity [rad/s]
};

/// The tv/rv of every ODOM message of a log's text, file order (InputError "<source>:<line>: ..." on a
/// malformed ODOM line). Intel and aces log them as 0; fr079 logs them.
std::vector<CarmenVelocity> read_carmen_velocities(std::istream& in, std::string_view source);

struct CarmenInputs {
  DayInputs day;                   ///< scans and odometry on the drive clock; truth and RTK absent
  std::vector<double> log_stamps;  ///< the log's own stamp of day.scans[i] (ipc timestamp)
  std::size_t stamps_retimed = 0;  ///< scans whose drive time is not their stamp (out of order in the log)
  bool odometry_from_odom_messages = false;  ///< the laser messages carry no pose: ODOM interpolated
  std::size_t steps_reversed = 0;  ///< odometry steps signed backwards by the ODOM velocity (see below)
  mapping::CarmenReport report;
};

/// Reads a log and makes the drive inputs (InputError naming the file on bad input).
CarmenInputs load_carmen_inputs(const std::filesystem::path& log_file, const LocalizerOptions& options,
                                const mapping::CarmenReadOptions& read = {});
/// The same from a log already read (tests use an excerpt). `name` is the drive's name.
///
/// Reversing. fr079's logged odometry pose moves forward even while the robot reverses: of its 410 ODOM
/// messages with tv < -0.02 m/s, the pose advances along the heading in 392 and never moves back, while
/// the GMapping poses go backwards (e.g. t = 198.7-200.2 s after the first scan: 0.1 m per scan the wrong
/// way, 0.2 m of error per scan). That is what made fr079 diverge. So, when `velocities` holds non-zero
/// tv, each step's distance takes the sign of the mean tv of the ODOM messages stamped between its two
/// scans (the nearest message when none is), and keeps its own sign where |tv| < 0.01 m/s.
CarmenInputs carmen_inputs_from_log(const mapping::CarmenLog& log, const std::filesystem::path& source,
                                    const LocalizerOptions& options,
                                    const std::vector<CarmenVelocity>& velocities = {});

/// The drive-clock time of the scan stamped `log_stamp` (the first scan in file order within 1 ms of it,
/// else the first scan stamped after it). Throws InputError when no scan is at or after it.
double drive_time_of(const CarmenInputs& inputs, double log_stamp);

/// Puts the log's own stamps back on the records (drive clock -> ipc stamp) and sorts them by stamp
/// (stable), so that trajectory.tum is time-ordered and keyed like the relations.
void restore_log_stamps(const CarmenInputs& inputs, DriveResult& result);

/// Localizer options for an indoor 2D laser on `base`: every scan matched (a scan every 0.1-0.5 s, 5-20 cm
/// apart), no map update, points up to 20 m, the robots' odometry noise, no integrity monitor (it needs a
/// mask or GPS), a gate that never yields (carmen_inputs.cpp says why, with the measurements).
LocalizerOptions carmen_localizer_options(LocalizerOptions base = {});

/// The likelihood-field tracker of a CARMEN log (matching/likelihood_field.hpp instead of eq. 1): the
/// localizer's filter, odometry prediction and innovation gate (LocalizerOptions), every scan matched on a
/// field computed once per region, no map update.
struct CarmenLikelihoodOptions {
  /// sigma 0.05 m, result sigma floors 0.02 m / 0.005 rad (those of carmen_localizer_options). Measured on
  /// the three logs (0.05 m maps, relations): sigma 0.10 m gives intel 0.46 m, aces 0.36 m (with yields
  /// after one refusal and no score condition), sigma 0.05 m 0.067 / 0.040 m.
  matching::LikelihoodMatcherOptions matcher = [] {
    matching::LikelihoodMatcherOptions m;
    m.field.sigma_m = 0.05;
    m.min_sigma_xy_result_m = 0.02;
    m.min_sigma_yaw_result_rad = 0.005;
    return m;
  }();
  /// After this many consecutive matches refused by the gate, the gate yields once (the match is taken
  /// with the innovation added to its covariance) -- if the match fits well (yield_min_score). fr079's
  /// odometry turns 8-10 deg less than the robot in one scan (e.g. 169.0 s after the first scan): a gate
  /// that never yields refuses the right matches from there on and the estimate is lost (1.6 m).
  std::size_t gate_yield_after = 1;
  /// ... only when the match's mean field value is at least this: a weak fit is how a wrong match looks
  /// (intel near its end, scores 0.39-0.46). Measured on the three logs (relations, max distance to the
  /// GMapping poses): no condition, intel 0.067 +- 0.28 m, 2.3 m; 0.5, intel 0.30 m, 21 m; 0.6, intel
  /// 0.025 m, 0.17 m (aces 0.040, fr079 0.041, three seeds alike); 0.7, the same within 1 mm. fr079's
  /// yields are on fits of 0.6-0.87. The window is narrow on the low side: a new log may need its own.
  double yield_min_score = 0.6;
  /// The field covers the scan disc (max_point_range_m) plus this; rebuilt when the robot leaves it [m].
  double field_margin_m = 10.0;
  void validate() const;
};

/// Localizes `in` on the map in `map_dir` with the likelihood-field tracker from options.initial_pose
/// (required; scans before it skipped). The map is only read (options.localizer.update must be none).
/// The summary's stage times are "likelihood field" (distance transforms) and "matching".
DriveResult localize_carmen_likelihood(const CarmenInputs& in, const std::filesystem::path& map_dir,
                                       const DriveOptions& options, const CarmenLikelihoodOptions& lf = {});

/// The localized poses against reference poses of some scans (GMapping's, in the map's frame), at the
/// exact stamps: how far the estimate is from where the map was built, and whether it ever diverged.
struct ReferenceComparison {
  std::size_t compared = 0;
  evaluation::Summary position_m;
  evaluation::Summary yaw_deg;
  std::size_t over_divergence = 0;  ///< compared poses farther than divergence_m
};
ReferenceComparison compare_with_reference(const std::vector<ScanRecord>& records,
                                           const filter::Trajectory& reference, double divergence_m,
                                           double tolerance_s = 1e-3);

}  // namespace perennial::localization
