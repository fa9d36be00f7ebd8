#pragma once
// A fresh temporary map folder per test, removed afterwards.
#include <filesystem>
#include <random>
#include <string>

#include <gtest/gtest.h>

namespace perennial::testing {

inline std::filesystem::path fresh_temp_dir(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::filesystem::path dir = std::filesystem::temp_directory_path() /
                              ("perennial_" + name + "_" + info->test_suite_name() + "_" + info->name() + "_" +
                               std::to_string(std::random_device{}()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string& name) : path(fresh_temp_dir(name)) {}
  ~TempDir() { std::filesystem::remove_all(path); }
};

}  // namespace perennial::testing
