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

  // For computations that report (done, total); empty when stderr is not a terminal. When the
  // total grows (a later stage adds work: the sweep's bisections), the finished line stays and
  // a new one counts the added work, saying what the total now is: no bar ever moves back.
  std::function<bool(std::int64_t, std::int64_t)> Callback();
  // Draws `fraction` filled with `detail` after it, once a second has passed, at most ten times
  // a second (and always when fraction reaches 1). The bar never moves back within a stage: a
  // smaller fraction is drawn as the largest so far. A new `stage` (planner stages restart at 0)
  // keeps the finished stage's line and starts a new one below it.
  void Draw(double fraction, std::string_view detail, std::string_view stage = {});
  bool enabled() const { return enabled_; }
  double ElapsedSeconds() const;

 private:
  void Print(double fraction, std::string_view detail) const;

  std::string label_;
  std::string unit_;
  bool enabled_;
  bool drawn_ = false;
  double last_draw_ = 0.0;  // seconds after start_
  double shown_ = 0.0;      // the largest fraction drawn in this stage
  std::string stage_;
  double requested_ = 0.0;  // the stage's last report, drawn or not
  std::string requested_detail_;
  bool stale_ = false;  // the last report was not drawn (ten redraws a second at most)
  // Callback's stages: the work counted before the total last grew, and how often it grew.
  std::int64_t total_ = 0;
  std::int64_t first_total_ = 0;
  std::int64_t last_done_ = 0;
  std::int64_t base_done_ = 0;
  int raises_ = 0;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace hedge::cli
