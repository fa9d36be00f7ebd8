// Runs the built `perennial pcap export` on a pcap written here and checks the PCDs and the summary.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "perennial/sensor/velodyne/pcd_io.hpp"
#include "perennial/sensor/velodyne/vlp16_pcap_writer.hpp"

namespace perennial::sensor {
namespace {

struct CommandResult {
  int status = -1;
  std::string output;
};

CommandResult run(const std::string& command) {
  CommandResult r;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return r;
  char buffer[512];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) r.output += buffer;
  const int status = ::pclose(pipe);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

class VelodyneCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(PERENNIAL_CLI_PATH)) GTEST_SKIP() << "CLI not built: " << PERENNIAL_CLI_PATH;
    dir_ = std::filesystem::temp_directory_path() / ("perennial_cli_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    // 2.2 revolutions at 10 Hz from 180 to 976 deg: partial, whole, partial.
    Vlp16PcapWriter writer(dir_ / "in.pcap");
    const double step = 360.0 * 10.0 * 55.296e-6;
    for (int s = 0; s < 4000; ++s) {
      std::array<float, 16> r{};
      r.fill(12.0f);
      std::array<std::uint8_t, 16> in{};
      in.fill(42);
      writer.add_firing_sequence(1700000000.0 + s * 55.296e-6, std::fmod(180.0 + step * s, 360.0), r, in);
    }
  }
  void TearDown() override {
    if (!dir_.empty()) std::filesystem::remove_all(dir_);
  }
  std::filesystem::path dir_;
};

TEST_F(VelodyneCli, ExportWritesOnePcdPerRevolutionAndASummary) {
  const auto out = dir_ / "pcd";
  const CommandResult r = run(std::string(PERENNIAL_CLI_PATH) + " pcap export " + (dir_ / "in.pcap").string() + " --out " +
                    out.string() + " --return strongest");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("revolutions: 3 written (1 complete of 3 read)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("points: " + std::to_string(4000 * 16)), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("0 skipped"), std::string::npos) << r.output;
  ASSERT_TRUE(std::filesystem::exists(out / "revolution_000002.pcd"));
  const PcdCloud whole = read_pcd(out / "revolution_000001.pcd");
  EXPECT_NEAR(static_cast<double>(whole.size()) / 16.0, 1808.5, 1.0);
  for (std::size_t i = 0; i < whole.size(); i += 97) {
    const double x = whole.field("x")[i], y = whole.field("y")[i], z = whole.field("z")[i];
    EXPECT_NEAR(std::sqrt(x * x + y * y + z * z), 12.0, 0.001);
    EXPECT_EQ(whole.field("intensity")[i], 42.0);
    EXPECT_GE(whole.field("time")[i], 1700000000.0);
  }
}

TEST_F(VelodyneCli, CompleteOnlyAndErrors) {
  const auto out = dir_ / "complete";
  CommandResult r = run(std::string(PERENNIAL_CLI_PATH) + " pcap export " + (dir_ / "in.pcap").string() + " --out " +
              out.string() + " --complete-only");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_FALSE(std::filesystem::exists(out / "revolution_000000.pcd"));
  EXPECT_TRUE(std::filesystem::exists(out / "revolution_000001.pcd"));
  // A strongest-return recording cannot give dual returns: a one-line error, exit code 2.
  r = run(std::string(PERENNIAL_CLI_PATH) + " pcap export " + (dir_ / "in.pcap").string() + " --out " +
          out.string() + " --return dual");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("packet 1: recorded in return mode 0x37"), std::string::npos) << r.output;
  r = run(std::string(PERENNIAL_CLI_PATH) + " pcap export " + (dir_ / "in.pcap").string() + " --out " +
          out.string() + " --return sideways");
  EXPECT_NE(r.status, 0);
}

}  // namespace
}  // namespace perennial::sensor
