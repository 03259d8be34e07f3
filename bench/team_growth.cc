// The data of the README's mission figure (docs/mission_growth.png): issue 19's field trial
// (bench/field_trial.h) with 3 checkpoints as the team grows, each policy's expected reward and
// the clairvoyant bound. Small teams (up to --max-exact robots) are scored exactly: the exact
// plan, the approximate plan (its decision at every node of the exact tree) and the reactive
// and fixed baselines, all by the exact evaluator. Larger teams, where no tree can be listed,
// by the online Monte Carlo on common failure times (approximate, reactive, fixed), with the
// standard error of the mean. One CSV row per (robots, policy):
//   nice -n 10 build/bench/team_growth > docs/mission_growth.csv
//   /usr/bin/python3 bench/approximate_study.py --growth docs/mission_growth.csv
//       --figure docs/mission_growth.png   (one command)
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "hedge/approximate.h"
#include "hedge/baselines.h"
#include "hedge/bound.h"
#include "hedge/evaluate.h"
#include "hedge/online_baselines.h"
#include "hedge/online_simulate.h"
#include "hedge/planner.h"

#include "field_trial.h"

namespace {

void Row(int n, const char* policy, double value, double se, const hedge::Bound& bound) {
  fmt::print("{},{},{:.10g},{:.6g},{:.10g},{:.6g},{}\n", n, policy, value, se, bound.value,
             bound.standard_error, bound.method);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  int max_exact = 6;
  std::vector<int> large = {8, 12, 20, 30, 50};
  std::int64_t trials = 400;
  int threads = 2;
  for (int a = 1; a + 1 < argc; a += 2) {
    const std::string flag = argv[a];
    if (flag == "--max-exact")
      max_exact = std::atoi(argv[a + 1]);
    else if (flag == "--trials")
      trials = std::atoll(argv[a + 1]);
    else if (flag == "--threads")
      threads = std::atoi(argv[a + 1]);
    else {
      fmt::print(stderr, "usage: team_growth [--max-exact N] [--trials T] [--threads H]\n");
      return 2;
    }
  }
  const int k = 3;
  fmt::print(
      "robots,policy,expected_reward,standard_error,bound,bound_standard_error,bound_method\n");
  for (int n = 2; n <= max_exact; ++n) {
    const hedge::Scenario s = hedge::bench::FieldTrial(n, k);
    const hedge::Bound bound = hedge::UpperBound(s);
    hedge::Planner::Options exact;
    exact.num_threads = threads;
    exact.max_seconds = 0.0;
    Row(n, "exact", hedge::Planner(exact).Solve(s).evaluation.expected_reward, 0.0, bound);
    Row(n, "approximate", hedge::ApproximatePlan(s).evaluation.expected_reward, 0.0, bound);
    const hedge::PolicyTree reactive = hedge::ReactivePolicy(s);
    Row(n, "reactive", hedge::Evaluate(s, reactive.tree, reactive.policy).expected_reward, 0.0,
        bound);
    const hedge::PolicyTree fixed = hedge::FixedPolicy(s);
    Row(n, "fixed", hedge::Evaluate(s, fixed.tree, fixed.policy).expected_reward, 0.0, bound);
  }
  for (int n : large) {
    const hedge::Scenario s = hedge::bench::FieldTrial(n, k);
    const hedge::Bound bound = hedge::UpperBound(s);
    const hedge::ApproximatePolicy approximate(s);
    const hedge::ReactiveMissionPolicy reactive(s);
    const hedge::FixedMissionPolicy fixed(s);
    const std::vector<double> zero(static_cast<std::size_t>(trials), 0.0);
    const auto row = [&](const char* name, const hedge::MissionPolicy& policy) {
      const std::vector<double> r =
          hedge::OnlineSimulator(s, policy).Rewards(1, 0, trials, threads);
      const hedge::PairedDifference d = hedge::Paired(r, zero);
      Row(n, name, d.mean, d.standard_error, bound);
    };
    row("approximate", approximate);
    row("reactive", reactive);
    row("fixed", fixed);
  }
  return 0;
}
