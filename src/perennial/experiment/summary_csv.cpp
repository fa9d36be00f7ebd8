#include <fmt/format.h>

#include "perennial/experiment/experiment.hpp"
#include "perennial/io/atomic_file.hpp"

namespace perennial::experiment {

void write_summary_csv(const std::filesystem::path& file, const std::vector<CaseDay>& rows) {
  std::string csv =
      "case,day,occupancy,n_scans,n_matched,lat_min_m,lat_max_m,lat_mean_m,lat_std_m,lon_min_m,lon_max_m,lon_"
      "mean_m,"
      "lon_std_m,max_abs_m,diverged,n_match_attempts,n_rejected,map_updates,yaw_std_deg,seconds,real_time_"
      "factor,mask_cells,mask_precision,mask_static_precision,mask_recall,mask_recall_near\n";
  for (const CaseDay& r : rows) {
    const auto& s = r.summary;
    csv += fmt::format(
        "{},{},{:.4f},{},{},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{},{},{},{},{:.3f}"
        ",{:.2f},{:.1f},",
        r.case_id, r.day, r.occupancy, s.scans, s.counters.accepted, s.lateral.min, s.lateral.max,
        s.lateral.mean, s.lateral.std, s.longitudinal.min, s.longitudinal.max, s.longitudinal.mean,
        s.longitudinal.std, s.max_abs_error_m, s.diverged ? 1 : 0, s.counters.matches,
        s.counters.matches - s.counters.accepted, s.counters.map_updates, s.yaw_deg.std, s.processing_s,
        s.real_time_factor);
    // Extras: the mask the drive used (cases 3 and 4), empty without one.
    csv += r.mask ? fmt::format("{},{:.4f},{:.4f},{:.4f},{:.4f}\n", r.mask->mask_cells, r.mask->precision(),
                                r.mask->static_precision(), r.mask->recall(), r.mask->recall_near())
                  : std::string(",,,,\n");
  }
  io::write_file_atomically(file, csv);
}

}  // namespace perennial::experiment
