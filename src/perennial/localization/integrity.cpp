#include "perennial/localization/integrity.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <vector>

#include "perennial/core/error.hpp"

namespace perennial::localization {

const char* to_string(IntegrityState state) {
  switch (state) {
    case IntegrityState::kTracking:
      return "tracking";
    case IntegrityState::kMapOutOfDate:
      return "map_out_of_date";
    case IntegrityState::kLost:
      return "lost";
  }
  return "?";
}

void IntegrityOptions::validate() const {
  if (lost_after < 1 || lost_window < lost_after)
    throw OptionsError("integrity: need 1 <= lost_after <= lost_window");
  if (baseline_window < baseline_min || baseline_min < 1)
    throw OptionsError("integrity: need 1 <= baseline_min <= baseline_window");
  if (!(index_drop_ratio > 0.0 && index_drop_ratio < 1.0) ||
      !(fixed_drop_ratio > 0.0 && fixed_drop_ratio < 1.0) ||
      !(overlap_drop_ratio > 0.0 && overlap_drop_ratio < 1.0))
    throw OptionsError("integrity: drop ratios must be in (0, 1)");
  if (!(gps_gate_m > 0.0) || !(gps_gate_sigmas > 0.0)) throw OptionsError("integrity: GPS gate must be > 0");
}

IntegrityMonitor::IntegrityMonitor(IntegrityOptions options) : options_(options) { options_.validate(); }

namespace {

std::optional<double> median_of(const std::deque<double>& values, std::size_t min_count) {
  if (values.size() < min_count) return std::nullopt;
  std::vector<double> v(values.begin(), values.end());
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

std::optional<double> IntegrityMonitor::baseline_index() const {
  return median_of(index_history_, options_.baseline_min);
}
std::optional<double> IntegrityMonitor::baseline_fixed_share() const {
  return median_of(fixed_history_, options_.baseline_min);
}
std::optional<double> IntegrityMonitor::baseline_overlap() const {
  return median_of(overlap_history_, options_.baseline_min);
}

IntegrityAssessment IntegrityMonitor::assess(const MatchEvidence& e) {
  IntegrityAssessment a;
  if (!options_.enabled) {
    a.good = e.above_threshold && !e.gate_refused;
    return a;
  }
  const auto index_level = baseline_index();
  const auto fixed_level = baseline_fixed_share();
  const bool mask_usable = fixed_level && *fixed_level >= options_.min_fixed_share;
  const bool map_disagrees =
      !e.above_threshold || (index_level && e.index < options_.index_drop_ratio * *index_level);
  // The share on fixed cells varies with the place (a corner with one post vs a building's side), so it
  // only condemns a pose together with an index under the threshold, never on its own.
  const bool mask_disagrees = mask_usable && e.fixed_share < options_.fixed_drop_ratio * *fixed_level;
  const bool gps_disagrees =
      e.gps_distance_m &&
      *e.gps_distance_m > std::max(options_.gps_gate_m, options_.gps_gate_sigmas * e.gps_sigma_m);

  const auto overlap_level = baseline_overlap();
  const bool scans_disagree =
      e.scan_overlap && overlap_level && *e.scan_overlap < options_.overlap_drop_ratio * *overlap_level;

  std::vector<std::string> why;
  if (gps_disagrees) why.push_back(fmt::format("GPS fix {:.1f} m from the estimate", *e.gps_distance_m));
  if (e.gate_refused) why.push_back("the filter's innovation gate refused the match");
  if (!e.above_threshold && mask_disagrees)
    why.push_back(fmt::format("index {:.2f} and fixed-structure share {:.3f} (usual {:.3f}) both dropped",
                              e.index, e.fixed_share, *fixed_level));
  if (scans_disagree)
    why.push_back(
        fmt::format("scan overlap {:.2f} with the previous match (usual {:.2f}): the matches imply a "
                    "motion the scans do not show",
                    *e.scan_overlap, *overlap_level));
  a.suspicious = !why.empty();
  a.good = !a.suspicious && !map_disagrees;

  recent_suspicious_.push_back(a.suspicious);
  if (recent_suspicious_.size() > options_.lost_window) recent_suspicious_.pop_front();
  suspicious_recent_ =
      static_cast<std::size_t>(std::count(recent_suspicious_.begin(), recent_suspicious_.end(), true));
  if (a.suspicious)
    a.reason = fmt::format("{} ({} of the last {} matches suspicious)", fmt::join(why, "; "),
                           suspicious_recent_, recent_suspicious_.size());
  if (state_ != IntegrityState::kLost) {
    if (suspicious_recent_ >= options_.lost_after) {
      state_ = IntegrityState::kLost;
      lost_reason_ = a.reason;
    } else if (map_disagrees && !a.suspicious) {
      // The fixed structures (or, without a mask, nothing) contradict the pose: the map is what changed.
      state_ = IntegrityState::kMapOutOfDate;
      a.reason = mask_usable ? "index low but the fixed structures agree: the map is out of date"
                             : "index low, no fixed structures here to tell a changed map from a wrong pose";
    } else if (!a.suspicious) {
      state_ = IntegrityState::kTracking;
    }
  }
  a.state = state_;
  if (state_ == IntegrityState::kLost) a.reason = lost_reason_;
  if (a.good) {
    index_history_.push_back(e.index);
    fixed_history_.push_back(e.fixed_share);
    if (index_history_.size() > options_.baseline_window) index_history_.pop_front();
    if (fixed_history_.size() > options_.baseline_window) fixed_history_.pop_front();
    if (e.scan_overlap) {
      overlap_history_.push_back(*e.scan_overlap);
      if (overlap_history_.size() > options_.baseline_window) overlap_history_.pop_front();
    }
  }
  return a;
}

void IntegrityMonitor::recovered() {
  state_ = IntegrityState::kTracking;
  suspicious_recent_ = 0;
  recent_suspicious_.clear();
  lost_reason_.clear();
}

void IntegrityMonitor::declare_lost(const std::string& reason) {
  state_ = IntegrityState::kLost;
  lost_reason_ = reason;
}

}  // namespace perennial::localization
