#pragma once
// A day folder as a DriveRecording without its CSV streams read (streams empty): its calibration,
// vehicle and pcap, the revolutions read from the pcap on request. open_drive_recording() adds the
// streams; build-map reads them as the drive goes instead (mapping/day_map_inputs.hpp).
#include <filesystem>

#include "perennial/sensor/dataset/day_dataset.hpp"
#include "perennial/sensor/recording/drive_recording.hpp"

namespace perennial::sensor::recording {

DriveRecording day_folder_recording(const std::filesystem::path& dir, const DayDataset& day);

}  // namespace perennial::sensor::recording
