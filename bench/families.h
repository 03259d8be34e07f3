// Scenario families that benchmarks and tests share, so that a test "as in BM_PlanManyRobots"
// plans the benchmark's own scenarios (header-only, no test or benchmark framework).
#pragma once

#include <string>

#include "hedge/scenario.h"

namespace hedge::bench {

// n robots spread along y = 12 above n destinations on y = 0, k checkpoints in (0, 6].
inline Scenario ManyRobots(int n, int k) {
  Scenario s;
  s.name = "n" + std::to_string(n) + "-k" + std::to_string(k);
  for (int j = 1; j <= k; ++j) s.checkpoints.push_back(6.0 * j / k);
  for (int i = 0; i < n; ++i) {
    s.robots.push_back({"r" + std::to_string(i + 1), {7.0 * i, 12.0}, 1.0, 0.05 + 0.03 * i});
    s.destinations.push_back({"d" + std::to_string(i + 1), {9.0 * i - 4.0, 0.0}, 10.0 + 2.5 * i});
  }
  return s;
}

}  // namespace hedge::bench
