// The large teams of issue 19's measurements, shared by the approximate-method and the
// online Monte Carlo benchmarks (docs/benchmarks.md).
#pragma once

#include <cmath>
#include <random>
#include <string>

#include <fmt/format.h>

#include "hedge/scenario.h"

namespace hedge::bench {

// Issue 19's field trial: n robots in a row above a row of n destinations, robot i and
// destination i near x = 4 i (jittered by up to 6 either way, so that neighbours compete),
// robots at y 14-22 and destinations at y -2..2, k checkpoints evenly spaced in (0, 12],
// speeds 0.8-1.2, each robot surviving the whole window with probability 0.4-0.95, rewards
// 10-30, c = 1. Seeded by n and k: the same team every run.
inline hedge::Scenario FieldTrial(int n, int k) {
  std::mt19937 rng(1000 * n + k);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  hedge::Scenario s;
  // fmt, not "r" + std::to_string: GCC 12 warns (-Wrestrict) on that inlined insert, wrongly.
  s.name = fmt::format("field-n{}-k{}", n, k);
  const double horizon = 12.0;
  for (int j = 1; j <= k; ++j) s.checkpoints.push_back(horizon * j / k);
  for (int i = 0; i < n; ++i) {
    const double rate = -std::log(uniform(0.4, 0.95)) / horizon;
    s.robots.push_back({fmt::format("r{}", i + 1),
                        {4.0 * i + uniform(-6, 6), uniform(14, 22)},
                        uniform(0.8, 1.2),
                        rate});
    s.destinations.push_back(
        {fmt::format("d{}", i + 1), {4.0 * i + uniform(-6, 6), uniform(-2, 2)}, uniform(10, 30)});
  }
  return s;
}

}  // namespace hedge::bench
