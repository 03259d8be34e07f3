#include "progress_bar.h"

#include <algorithm>
#include <cstdio>

#include <fmt/format.h>
#include <unistd.h>

namespace hedge::cli {

ProgressBar::ProgressBar(std::string label, std::string unit)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      enabled_(::isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()) {}

ProgressBar::~ProgressBar() {
  if (drawn_) fmt::print(stderr, "\r\033[K");
}

double ProgressBar::ElapsedSeconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void ProgressBar::Draw(double fraction, std::string_view detail) {
  if (!enabled_) return;
  // Ten redraws a second at most: a planner stage can report thousands of steps a second.
  const double elapsed = ElapsedSeconds();
  if (elapsed < 1.0 || (drawn_ && elapsed - last_draw_ < 0.1 && fraction < 1.0)) return;
  last_draw_ = elapsed;
  constexpr int kWidth = 30;
  fraction = std::clamp(fraction, 0.0, 1.0);
  const int filled = static_cast<int>(fraction * kWidth);
  fmt::print(stderr, "\r{} [{}{}] {:3.0f}%  {}\033[K", label_, std::string(filled, '#'),
             std::string(kWidth - filled, '.'), 100.0 * fraction, detail);
  std::fflush(stderr);
  drawn_ = true;
}

std::function<bool(std::int64_t, std::int64_t)> ProgressBar::Callback() {
  if (!enabled_) return {};
  return [this](std::int64_t done, std::int64_t total) {
    const double fraction =
        total > 0 ? static_cast<double>(done) / static_cast<double>(total) : 0.0;
    Draw(fraction, fmt::format("{}/{} {}", done, total, unit_));
    return true;
  };
}

}  // namespace hedge::cli
