// Scenario families that benchmarks and tests share, so that a test "as in BM_PlanManyRobots"
// plans the benchmark's own scenarios (header-only, no test or benchmark framework).
#pragma once

#include <string>

#include <fmt/format.h>

#include "hedge/scenario.h"

namespace hedge::bench {

// n robots spread along y = 12 above n destinations on y = 0, k checkpoints in (0, 6].
inline Scenario ManyRobots(int n, int k) {
  Scenario s;
  // fmt, not "r" + std::to_string: GCC 12 warns (-Wrestrict) on that inlined insert, wrongly.
  s.name = fmt::format("n{}-k{}", n, k);
  for (int j = 1; j <= k; ++j) s.checkpoints.push_back(6.0 * j / k);
  for (int i = 0; i < n; ++i) {
    s.robots.push_back({fmt::format("r{}", i + 1), {7.0 * i, 12.0}, 1.0, 0.05 + 0.03 * i});
    s.destinations.push_back({fmt::format("d{}", i + 1), {9.0 * i - 4.0, 0.0}, 10.0 + 2.5 * i});
  }
  return s;
}

}  // namespace hedge::bench
