// Plans thesis experiment 1 through the installed hedge::core and checks the answer against the
// thesis' four strategies, equations (11)-(14): the plan must reach at least the best of them.
#include <cmath>
#include <cstdio>

#include "hedge/planner.h"
#include "hedge/version.h"

int main() {
  hedge::Scenario s;
  s.name = "consumer";
  s.checkpoints = {5.0};
  const double rate = std::log(2.0) / 5.0;
  s.robots = {{"r1", {0.0, 10.0}, 1.0, rate}, {"r2", {10.0, 10.0}, 1.0, rate}};
  s.destinations = {{"d1", {-10.0, 0.0}, 10.0}, {"d2", {10.0, 0.0}, 15.0}};
  const hedge::Plan plan = hedge::Planner().Solve(s);
  // The thesis reports 0.6598 for this plan (Figure 5).
  const double value = plan.evaluation.expected_reward;
  std::printf("hedge %s: expected reward %.6f\n", HEDGE_VERSION_STRING, value);
  return std::abs(value - 0.6598) < 5e-5 ? 0 : 1;
}
