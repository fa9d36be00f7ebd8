#pragma once
// The RUN folder of a drive written as the drive goes: each scan's rows appended to temp files beside
// trajectory.tum and errors.csv, renamed into place with summary.yaml only at the end, so the rows are
// not held in memory and a failed drive leaves no half outputs (the temp files are removed).
#include <filesystem>
#include <memory>
#include <string>

#include "perennial/io/atomic_file.hpp"
#include "perennial/localization/drive.hpp"

namespace perennial::localization {

/// errors.csv's header (its score column named by the score's kind) and one scan's row.
std::string errors_csv_header(const std::string& score_kind);
std::string errors_csv_row(const ScanRecord& r);
/// summary.yaml into `out_dir`, atomically.
void write_summary_yaml(const std::filesystem::path& out_dir, const DriveSummary& summary);

class DriveOutputWriter final : public RecordSink {
 public:
  /// Creates `out_dir` if needed (removed again if the drive fails and it is left empty) and the temp
  /// files. Throws std::runtime_error naming the file when it cannot.
  DriveOutputWriter(const std::filesystem::path& out_dir, const std::string& score_kind);
  ~DriveOutputWriter() override;
  DriveOutputWriter(const DriveOutputWriter&) = delete;
  DriveOutputWriter& operator=(const DriveOutputWriter&) = delete;

  void add(const ScanRecord& r) override;
  /// Puts trajectory.tum and errors.csv in place and writes summary.yaml.
  void commit(const DriveSummary& summary);
  [[nodiscard]] std::size_t rows() const { return rows_; }

 private:
  std::filesystem::path out_dir_;
  bool created_dir_ = false;
  std::unique_ptr<io::AtomicFileWriter> tum_, csv_;
  std::string line_;  // reused
  std::size_t rows_ = 0;
  bool committed_ = false;
};

}  // namespace perennial::localization
