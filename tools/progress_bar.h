// A progress bar on stderr for the long subcommands (simulate, compare, schedule): drawn only
// when stderr is a terminal and only once the run has taken a second, so short runs and pipes
// see nothing.
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>

#include <fmt/format.h>
#include <unistd.h>

namespace hedge::cli {

class ProgressBar {
 public:
  // `unit` names what is counted ("trials", "plans").
  explicit ProgressBar(std::string label, std::string unit = "trials")
      : label_(std::move(label)), unit_(std::move(unit)), enabled_(::isatty(STDERR_FILENO) == 1),
        start_(std::chrono::steady_clock::now()) {}
  ~ProgressBar() {
    if (drawn_) fmt::print(stderr, "\r\033[K");
  }
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  // (done, total) -> keep going; empty when the bar is disabled.
  std::function<bool(std::int64_t, std::int64_t)> Callback() {
    if (!enabled_) return {};
    return [this](std::int64_t done, std::int64_t total) {
      const double elapsed =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
      if (elapsed < 1.0) return true;
      constexpr int kWidth = 30;
      const double fraction = total > 0 ? static_cast<double>(done) / static_cast<double>(total) : 0.0;
      const int filled = static_cast<int>(fraction * kWidth);
      fmt::print(stderr, "\r{} [{}{}] {:3.0f}%  {}/{} {}", label_, std::string(filled, '#'),
                 std::string(kWidth - filled, '.'), 100.0 * fraction, done, total, unit_);
      std::fflush(stderr);
      drawn_ = true;
      return true;
    };
  }

 private:
  std::string label_;
  std::string unit_;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace hedge::cli
