#pragma once
// Integrity of the localization (beyond the paper): is the estimate right, is the map out of date, or is
// the vehicle lost? The matching index alone cannot tell: on a full day most points fall on cars the map
// does not have, and the index of the right pose drops as low as that of a wrong one (docs/tuning.md).
// What separates the two cases:
//   - the fixed structures (mask cells: buildings, trunks, posts) do not move: at the right pose the share
//     of the scan on them stays what it was, at a wrong pose it collapses;
//   - the filter's innovation: matches that keep disagreeing with the prediction;
//   - a GPS fix, when there is one, far from the estimate;
//   - the scans themselves (scan_consistency.hpp): two consecutive matches imply a motion, and placed by it
//     the later scan must fall on the earlier one. A kidnapping along a row of the lot is invisible to the
//     map (the rows look alike every ~20 m) but not to this: the overlap falls well below its tracking
//     level (docs/tuning.md).
// Enough suspicious matches among the last few declare the vehicle lost (with the reason); the localizer
// then stops updating the map and searches wide until a match passes again.
#include <cstddef>
#include <deque>
#include <optional>
#include <string>

namespace perennial::localization {

enum class IntegrityState { kTracking, kMapOutOfDate, kLost };
const char* to_string(IntegrityState state);

struct IntegrityOptions {
  bool enabled = true;
  /// Suspicious matches among the last lost_window that declare the vehicle lost. A window rather than a
  /// strict run: during a kidnapping one match in a few can look fine by chance, and a single clean match
  /// must not reset the evidence.
  std::size_t lost_after = 4;
  std::size_t lost_window = 6;
  std::size_t baseline_window = 30;  ///< recent good matches whose median is the reference level
  std::size_t baseline_min = 8;      ///< good matches needed before the index/mask levels are used
  /// Index under this share of its recent median: the map no longer explains the scan (map out of date,
  /// or a wrong pose: the mask tells which).
  double index_drop_ratio = 0.5;
  /// Share of the scan on fixed cells under this share of its recent median: the fixed structures are not
  /// where the estimate puts them.
  double fixed_drop_ratio = 0.25;
  double min_fixed_share = 0.02;  ///< below this median the mask is too sparse here to judge
  /// A GPS fix farther than max(gps_gate_m, gps_gate_sigmas * its sigma) from the estimate is suspicious.
  double gps_gate_m = 1.0;
  double gps_gate_sigmas = 5.0;
  /// Scan overlap (scan_consistency.hpp) under this share of its recent median: the two matches imply a
  /// motion the scans do not show.
  double overlap_drop_ratio = 0.5;
  double overlap_max_gap_s = 2.0;  ///< matches farther apart in time are not compared
  void validate() const;
};

/// What one match says.
struct MatchEvidence {
  double index = 0.0;  ///< eq. 1 at the best pose
  bool above_threshold = false;
  bool gate_refused = false;             ///< the filter's innovation gate refused it
  double fixed_share = 0.0;              ///< share of the points on fixed-mask cells at the best pose
  std::optional<double> gps_distance_m;  ///< estimate to GPS fix distance, when a fix exists
  double gps_sigma_m = 0.0;
  /// Share of the scan on the previous match's scan, both placed by their matches (absent: no recent one).
  std::optional<double> scan_overlap;
};

struct IntegrityAssessment {
  IntegrityState state = IntegrityState::kTracking;
  bool suspicious = false;  ///< this match counts toward "lost"
  bool good = false;        ///< this match is a clean one (feeds the baselines)
  std::string reason;       ///< why suspicious / out of date (empty when tracking cleanly)
};

class IntegrityMonitor {
 public:
  explicit IntegrityMonitor(IntegrityOptions options = {});

  /// One match's evidence; returns the state after it. In the lost state the monitor stays lost until
  /// recovered() is called.
  IntegrityAssessment assess(const MatchEvidence& evidence);
  /// The localizer found itself again (a wide search passed): tracking, suspicion cleared.
  void recovered();
  /// Declares the vehicle lost now (e.g. the drive starts with no usable pose).
  void declare_lost(const std::string& reason);

  [[nodiscard]] IntegrityState state() const { return state_; }
  [[nodiscard]] const std::string& lost_reason() const { return lost_reason_; }
  [[nodiscard]] std::optional<double> baseline_index() const;
  [[nodiscard]] std::optional<double> baseline_fixed_share() const;
  [[nodiscard]] std::optional<double> baseline_overlap() const;
  [[nodiscard]] const IntegrityOptions& options() const { return options_; }

 private:
  IntegrityOptions options_;
  IntegrityState state_ = IntegrityState::kTracking;
  std::size_t suspicious_recent_ = 0;
  std::string lost_reason_;
  std::deque<double> index_history_, fixed_history_, overlap_history_;
  std::deque<bool> recent_suspicious_;  ///< the last lost_window assessments
};

}  // namespace perennial::localization
