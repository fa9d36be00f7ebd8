#pragma once
// Errors for bad input: the message says what is wrong and where (file, line, packet, time).
#include <stdexcept>
#include <string>

namespace perennial {

/// Bad input data (a corrupt tile, a truncated pcap, a NaN, a timestamp going backwards, ...).
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Invalid options or arguments given by the user.
class OptionsError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

}  // namespace perennial
