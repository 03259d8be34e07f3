// Planner::ProgressCallback behind a lock: the starts and restarts run on several threads, and
// the callback (a progress bar, Python) sees one call at a time.
#pragma once

#include <mutex>
#include <string_view>

#include "hedge/planner.h"

namespace hedge::internal {

class ProgressReporter {
 public:
  // `callback` may be null or empty: then every call is a no-op.
  explicit ProgressReporter(const Planner::ProgressCallback* callback)
      : callback_(callback && *callback ? callback : nullptr) {}

  // A new stage with `total` steps (0 when unknown).
  void Stage(std::string_view stage, int total) {
    if (!callback_) return;
    std::lock_guard lock(mutex_);
    progress_.stage = stage;
    progress_.done = 0;
    progress_.total = total;
    (*callback_)(progress_);
  }
  // One step of the stage done, with the value it reached (kept if it is the best so far).
  void Step(double value) {
    if (!callback_) return;
    std::lock_guard lock(mutex_);
    ++progress_.done;
    if (value > progress_.best_expected_reward) progress_.best_expected_reward = value;
    (*callback_)(progress_);
  }

 private:
  const Planner::ProgressCallback* callback_;
  std::mutex mutex_;
  Planner::Progress progress_;
};

}  // namespace hedge::internal
