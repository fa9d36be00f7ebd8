// The day CSV recordings (wheel speeds, IMU, GPS, true poses), strict and skipping bad rows.
#include "fuzz_common.hpp"
#include "perennial/sensor/dataset/csv_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace perennial::sensor;
  const auto file = fuzz::input_file(data, size, ".csv");
  for (const bool skip : {false, true}) {
    CsvReadOptions o;
    o.skip_bad_rows = skip;
    FUZZ_EXPECTED_ERRORS((void)read_wheel_speeds_csv(file, o));
    FUZZ_EXPECTED_ERRORS((void)read_imu_csv(file, o));
    FUZZ_EXPECTED_ERRORS((void)read_gps_csv(file, o));
    FUZZ_EXPECTED_ERRORS((void)read_true_pose_csv(file, o));
  }
  return 0;
}
