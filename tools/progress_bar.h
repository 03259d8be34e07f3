// A progress bar on stderr for the long subcommands (plan, simulate, compare, schedule): drawn
// only when stderr is a terminal and only once the run has taken a second, so short runs and
// pipes see nothing.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

namespace hedge::cli {

class ProgressBar {
 public:
  // `unit` names what Callback counts ("trials").
  explicit ProgressBar(std::string label, std::string unit = "trials");
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  // For computations that report (done, total); empty when stderr is not a terminal.
  std::function<bool(std::int64_t, std::int64_t)> Callback();
  // Draws `fraction` filled with `detail` after it, once a second has passed.
  void Draw(double fraction, std::string_view detail);
  bool enabled() const { return enabled_; }
  double ElapsedSeconds() const;

 private:
  std::string label_;
  std::string unit_;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace hedge::cli
