// A ROS recording localized as it is read (RecordingStream): the outputs and the map of the recording read
// up front, with a few occupancy vectors made ahead of the drive at most, and a drive stopped early stops
// the reader.
#include "perennial/localization/recording_stream.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "../cli/simulated_truth_map.hpp"
#include "../map/test_map_dir.hpp"
#include "perennial/core/error.hpp"
#include "perennial/localization/drive.hpp"
#include "perennial/localization/drive_output_writer.hpp"
#include "perennial/map/tile_store.hpp"
#include "perennial/sensor/recording/day_export.hpp"

namespace perennial {
namespace {

namespace fs = std::filesystem;
namespace lz = localization;
namespace rec = sensor::recording;

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Recording {
  testing::TempDir dir{"recstream"};
  fs::path mcap = dir.path / "day-02.mcap";
  fs::path map = dir.path / "map";
  Recording() {
    testing::simulate_with_truth_map(dir.path, 2, 120, false);
    (void)rec::export_day_folder(dir.path / "sim" / "day-02", mcap);
  }
};

class CountQueued final : public lz::RecordSink {
 public:
  explicit CountQueued(const lz::RecordingStream& s) : stream_(s) {}
  void add(const lz::ScanRecord&) override {
    most = std::max(most, stream_.queued());
    if (++rows == stop_after) throw InputError("stopped");
  }
  std::size_t most = 0, rows = 0, stop_after = 0;

 private:
  const lz::RecordingStream& stream_;
};

TEST(RecordingStream, OutputsAndMapEqualTheRecordingReadUpFront) {
  if (std::getenv("PERENNIAL_SANITIZED")) GTEST_SKIP() << "simulates and localizes a day twice";
  Recording r;
  lz::DriveOptions o;
  o.localizer.update = lz::UpdateMode::kAll;
  const fs::path map_a = r.dir.path / "map_a", map_b = r.dir.path / "map_b";
  fs::copy(r.map, map_a, fs::copy_options::recursive);
  fs::copy(r.map, map_b, fs::copy_options::recursive);
  const rec::DriveRecording recording = rec::open_drive_recording(r.mcap);
  const lz::DayInputs in = lz::load_drive_inputs(recording, o.localizer, o.ground_truth);
  const lz::DriveResult a = lz::localize_day(in, map_a, o);
  lz::write_drive_outputs(r.dir.path / "run_a", a);
  const lz::DriveSummary b = lz::run_drive(recording, map_b, r.dir.path / "run_b", o);
  ASSERT_GT(a.records.size(), 50u);
  for (const char* f : {"trajectory.tum", "errors.csv"})
    EXPECT_EQ(read_text(r.dir.path / "run_a" / f), read_text(r.dir.path / "run_b" / f)) << f;
  EXPECT_EQ(b.warnings, a.summary.warnings);
  EXPECT_EQ(b.lateral.std, a.summary.lateral.std);
  EXPECT_EQ(b.counters.map_updates, a.summary.counters.map_updates);
  for (const auto& e : fs::recursive_directory_iterator(map_a)) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), map_a);
    if (rel.parent_path().filename() == "generations" && rel.extension() == ".yaml") continue;
    EXPECT_EQ(read_text(e.path()), read_text(map_b / rel)) << rel;
  }
}

TEST(RecordingStream, MakesAFewScansAheadAndStopsWithTheDrive) {
  if (std::getenv("PERENNIAL_SANITIZED")) GTEST_SKIP() << "simulates a day";
  Recording r;
  lz::DriveOptions o;
  const rec::DriveRecording recording = rec::open_drive_recording(r.mcap);
  map::TileStore store = map::TileStore::open(r.map);
  {
    lz::RecordingStream stream(recording, o.localizer, o.ground_truth);
    CountQueued sink(stream);
    const lz::DriveSummary s = lz::localize(stream, store, o, sink);
    EXPECT_GT(sink.rows, 200u);
    EXPECT_EQ(s.scans, sink.rows);
    EXPECT_LE(sink.most, lz::RecordingStream::kAhead);
  }
  {  // the drive fails early: the reader, blocked a few scans ahead, is stopped and joined
    lz::RecordingStream stream(recording, o.localizer, o.ground_truth);
    CountQueued sink(stream);
    sink.stop_after = 20;
    EXPECT_THROW((void)lz::localize(stream, store, o, sink), InputError);
  }
}

}  // namespace
}  // namespace perennial
