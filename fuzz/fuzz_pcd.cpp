// PCD point clouds (ascii and binary headers, fields, sizes, counts) and the VLP-16 calibration YAML.
#include "fuzz_common.hpp"
#include "perennial/sensor/velodyne/pcd_io.hpp"
#include "perennial/sensor/velodyne/vlp16_calibration.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace perennial::sensor;
  if (size < 1) return 0;
  if (data[0] == '#' || data[0] == 'V' || data[0] == 'F') {  // a PCD starts with a comment or VERSION/FIELDS
    const auto file = fuzz::input_file(data, size, ".pcd");
    FUZZ_EXPECTED_ERRORS((void)read_pcd(file));
  } else {
    const auto file = fuzz::input_file(data, size, "_calibration.yaml");
    FUZZ_EXPECTED_ERRORS((void)Vlp16Calibration::load_yaml(file));
  }
  return 0;
}
