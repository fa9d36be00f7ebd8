#include "perennial/localization/localizer_options.hpp"

#include <fmt/format.h>

#include "perennial/core/error.hpp"

namespace perennial::localization {

const char* to_string(UpdateMode mode) {
  switch (mode) {
    case UpdateMode::kNone:
      return "none";
    case UpdateMode::kAll:
      return "all";
    case UpdateMode::kMasked:
      return "masked";
  }
  return "?";
}

UpdateMode parse_update_mode(const std::string& text) {
  if (text == "none") return UpdateMode::kNone;
  if (text == "all") return UpdateMode::kAll;
  if (text == "masked") return UpdateMode::kMasked;
  throw OptionsError(fmt::format("update mode '{}' is not one of none, all, masked", text));
}

void LocalizerOptions::validate() const {
  if (!(match_every_m > 0.0) || !(match_every_s > 0.0))
    throw OptionsError("match_every_m and match_every_s must be > 0");
  if (!(update_every_m > 0.0)) throw OptionsError("update_every_m must be > 0");
  if (!(max_point_range_m > 1.0)) throw OptionsError("max_point_range_m must be > 1 m");
  if (!(car_body_margin_m >= 0.0)) throw OptionsError("car_body_margin_m must be >= 0");
  if (alpha_masked < 0.0) throw OptionsError("alpha_masked must be >= 0");
  if (map_update.delta < 0 || map_update.delta > 100)
    throw OptionsError("map update delta must be in 0..100");
  matcher.validate();
  likelihood.validate();
  if (!(yield_min_score >= 0.0)) throw OptionsError("yield_min_score must be >= 0");
  if (!(submap_margin_m >= 0.0) || !(submap_reuse_m >= 0.0))
    throw OptionsError("submap_margin_m and submap_reuse_m must be >= 0");
  if (!(fault_margin >= 0.0) || !(fault_min_gap_m >= 0.0) || !(fault_min_gap_rad >= 0.0) ||
      !(fault_credit_s >= 0.0))
    throw OptionsError("fault_margin, fault_min_gap_m, fault_min_gap_rad and fault_credit_s must be >= 0");
  if (!(freeze_min_step_m > 0.0) || !(freeze_min_turn_rad > 0.0) || !(freeze_step_sigma_m >= 0.0) ||
      !(freeze_step_sigma_rad >= 0.0) || !(freeze_max_s > 0.0))
    throw OptionsError(
        "freeze_min_step_m, freeze_min_turn_rad and freeze_max_s must be > 0, freeze_step_sigma_m and "
        "freeze_step_sigma_rad >= 0");
  if (velocity_window_scans < 1) throw OptionsError("velocity_window_scans must be >= 1");
  if (!(max_odometry_gap_s > 0.0)) throw OptionsError("max_odometry_gap_s must be > 0");
  if (!(update_max_position_sigma_m > 0.0)) throw OptionsError("update_max_position_sigma_m must be > 0");
  integrity.validate();
  recovery.search.validate();
  if (!(recovery.attempt_every_s >= 0.0)) throw OptionsError("recovery attempt_every_s must be >= 0");
  if (recovery.radii_m.empty()) throw OptionsError("recovery radii must not be empty");
  for (double r : recovery.radii_m)
    if (!(r > 0.0)) throw OptionsError("recovery radii must be > 0");
  filter.validate();
  odometry.validate();
}

}  // namespace perennial::localization
