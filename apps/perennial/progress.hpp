#pragma once
// A one-line progress bar on a terminal (nothing when stderr is not a terminal, e.g. in CI logs).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>

namespace perennial::cli {

class Progress {
 public:
  explicit Progress(std::string label) : label_(std::move(label)), start_(std::chrono::steady_clock::now()) {}
  ~Progress() { done(); }
  void update(double fraction) {
    if (!::isatty(2)) return;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double left = fraction > 0.01 ? elapsed * (1.0 - fraction) / fraction : 0.0;
    const int width = 30, filled = static_cast<int>(fraction * width);
    std::fprintf(stderr, "\r%s [%s%s] %3.0f%%  %.0f s left ", label_.c_str(),
                 std::string(static_cast<std::size_t>(filled), '#').c_str(),
                 std::string(static_cast<std::size_t>(width - filled), ' ').c_str(), fraction * 100.0, left);
    shown_ = true;
  }
  void done() {
    if (shown_) std::fprintf(stderr, "\r\033[K");
    shown_ = false;
  }

 private:
  std::string label_;
  std::chrono::steady_clock::time_point start_;
  bool shown_ = false;
};

}  // namespace perennial::cli
