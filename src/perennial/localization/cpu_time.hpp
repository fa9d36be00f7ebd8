#pragma once
// CPU time of the process (what the drive's stages cost one core, whatever else the machine runs).
#include <ctime>

namespace perennial::localization {

inline double process_cpu_seconds() {
  timespec ts{};
  ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace perennial::localization
