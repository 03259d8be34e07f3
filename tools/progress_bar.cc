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

void ProgressBar::Draw(double fraction, std::string_view detail, std::string_view stage) {
  if (!enabled_) return;
  if (stage != stage_) {
    // The finished stage's line stays, redrawn as it last reported; the new one starts below.
    if (drawn_) {
      if (stale_) Print(requested_, requested_detail_);
      fmt::print(stderr, "\n");
    }
    stage_ = stage;
    shown_ = 0.0;
    drawn_ = false;
  }
  fraction = std::max(std::clamp(fraction, 0.0, 1.0), shown_);
  requested_ = fraction;
  requested_detail_ = detail;
  stale_ = true;
  // Ten redraws a second at most: a planner stage can report thousands of steps a second.
  const double elapsed = ElapsedSeconds();
  // A full bar is drawn at once, and only once.
  if (elapsed < 1.0 || (drawn_ && elapsed - last_draw_ < 0.1 && (fraction < 1.0 || shown_ >= 1.0)))
    return;
  last_draw_ = elapsed;
  shown_ = fraction;
  Print(fraction, detail);
  drawn_ = true;
  stale_ = false;
}

void ProgressBar::Print(double fraction, std::string_view detail) const {
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(fraction * kWidth);
  fmt::print(stderr, "\r{} [{}{}] {:3.0f}%  {}\033[K", label_, std::string(filled, '#'),
             std::string(kWidth - filled, '.'), 100.0 * fraction, detail);
  std::fflush(stderr);
}

std::function<bool(std::int64_t, std::int64_t)> ProgressBar::Callback() {
  if (!enabled_) return {};
  return [this](std::int64_t done, std::int64_t total) {
    if (first_total_ == 0) first_total_ = total_ = total;
    if (total > total_) {
      base_done_ = last_done_;
      ++raises_;
    }
    total_ = total;
    last_done_ = done;
    const std::int64_t stage_total = total - base_done_;
    const double fraction =
        stage_total > 0 ? static_cast<double>(done - base_done_) / static_cast<double>(stage_total)
                        : 1.0;
    Draw(fraction,
         raises_ == 0 ? fmt::format("{}/{} {}", done, total, unit_)
                      : fmt::format("{}/{} more {} (total now {}, was {})", done - base_done_,
                                    stage_total, unit_, total, first_total_),
         raises_ == 0 ? std::string() : fmt::format("raised {}", raises_));
    return true;
  };
}

}  // namespace hedge::cli
