#pragma once
// Shared by the fuzz targets: the input as a file (for parsers that take a path) and the exceptions that are
// a parser's documented answer to bad input. Anything else escaping (std::out_of_range, a YAML or JSON
// exception, a crash, a leak, a hang) is a finding.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "perennial/core/error.hpp"

namespace fuzz {

/// Writes the input to a per-process file in /dev/shm (or /tmp) named with `suffix` and returns its path.
inline std::filesystem::path input_file(const std::uint8_t* data, std::size_t size,
                                        const std::string& suffix) {
  static const std::filesystem::path dir = std::filesystem::exists("/dev/shm") ? "/dev/shm" : "/tmp";
  const std::filesystem::path p = dir / ("perennial_fuzz_" + std::to_string(::getpid()) + suffix);
  std::ofstream(p, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return p;
}

}  // namespace fuzz

/// Runs `body`, accepting perennial's input and option errors.
#define FUZZ_EXPECTED_ERRORS(body)           \
  try {                                      \
    body;                                    \
  } catch (const perennial::InputError&) {   \
  } catch (const perennial::OptionsError&) { \
  }
