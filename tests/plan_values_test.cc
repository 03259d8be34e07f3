// Behaviour kept through the restructure (issue 14) and the search changes since: plans of the
// shipped scenarios and of a fixed random sample (tests/data/plan_sample/: two robots with
// k = 1-16, half of them able to finish early; three and four robots) must have the expected
// rewards, and simulate to the Monte Carlo means, that hedge had before its house was rebuilt.
// The values are the output of `hedge plan FILE --json` ("expected_reward") and `hedge simulate
// FILE --trials 20000 --seed 7 --json` ("mean") at commit b94646c (end of session 2, before
// src/planner.cc was split and the leaf rules merged), printed with %.17g: a second
// implementation, not this one.
#include <algorithm>
#include <cmath>
#include <string>

#include <doctest/doctest.h>

#include "hedge/io/scenario_file.h"
#include "hedge/planner.h"
#include "hedge/simulate.h"

namespace {

struct Stored {
  const char* file;  // relative to the source tree
  double expected_reward;
  double simulated_mean;  // 20,000 trials, seed 7
  // The scenario is its own mirror image (x -> -x swaps its robots and its destinations): the
  // mirrored plan is as good, and which of the two a search reaches depends on rounding, so
  // its simulated mean is checked against the stored one within Monte Carlo error only.
  bool mirror_tie = false;
};

constexpr Stored kStored[] = {
    {"scenarios/early_finish.yaml", 9.4448548015877574, 9.4393564565929875},
    {"scenarios/four_robots.yaml", 2.2524598211336064, 2.2417538592865935},
    {"scenarios/more_destinations_than_robots.yaml", 4, 4.0278},
    {"scenarios/more_robots_than_destinations.yaml", 21.606118245243234, 21.599004621705909, true},
    {"scenarios/thesis_exp1.yaml", 0.65983005625052549, 0.68671531116647544},
    {"scenarios/thesis_exp2.yaml", 1.0000805634395638, 1.0148908031103614},
    {"scenarios/thesis_exp3.yaml", 0.35789529582071755, 0.37870172793131568},
    {"scenarios/thesis_fig14.yaml", 0.4858717346341368, 0.50631368434308799},
    {"scenarios/three_robots.yaml", 2.911926310956432, 2.9201900623454486},
    {"tests/data/plan_sample/sample_00.yaml", 3.8164934897524709, 3.8276455290862441},
    {"tests/data/plan_sample/sample_01.yaml", -0.073693647172646926, -0.075363546049154628},
    {"tests/data/plan_sample/sample_02.yaml", 4.0174920482147414, 3.9254870119141967},
    {"tests/data/plan_sample/sample_03.yaml", 0.33930614910628765, 0.31543719714916751},
    {"tests/data/plan_sample/sample_04.yaml", 3.7952134454796393, 3.7938730901602877},
    {"tests/data/plan_sample/sample_05.yaml", -1.6875807605707913, -1.7711034277154929},
    {"tests/data/plan_sample/sample_06.yaml", 21.84648148087873, 21.922549078649688},
    {"tests/data/plan_sample/sample_07.yaml", 10.372765001979189, 10.461011889183657},
    {"tests/data/plan_sample/sample_08.yaml", 14.68335463082647, 14.695711348140986},
    {"tests/data/plan_sample/sample_09.yaml", -7.0735068566860315, -7.1902182564579284},
    {"tests/data/plan_sample/sample_10.yaml", 20.352036311386946, 20.345648101926002},
    {"tests/data/plan_sample/sample_11.yaml", -14.70798351005055, -14.617814849018933},
    {"tests/data/plan_sample/sample_12.yaml", 11.506093395491549, 11.483673124994388},
    {"tests/data/plan_sample/sample_13.yaml", -12.931871587041783, -12.858842272942521},
    {"tests/data/plan_sample/sample_14.yaml", 28.472316462819037, 28.566175972136421},
};

}  // namespace

TEST_CASE("plan values: every sampled plan has the expected reward and simulated mean of b94646c") {
  for (const Stored& stored : kStored) {
    CAPTURE(stored.file);
    const hedge::Scenario scenario =
        hedge::LoadScenarioFile(std::string(HEDGE_SOURCE_DIR) + "/" + stored.file);
    // b94646c solved with L-BFGS only; teams now use the interior-point solve by default (the
    // next test).
    hedge::Planner::Options lbfgs;
    lbfgs.interior_point = false;
    const hedge::Plan plan = hedge::Planner(lbfgs).Solve(scenario);
    // The solves stop at a relative change of 1e-14; the two implementations agreed to 2e-15.
    const double scale = std::max(1.0, std::abs(stored.expected_reward));
    CHECK(std::abs(plan.evaluation.expected_reward - stored.expected_reward) <= 1e-12 * scale);
    hedge::Simulator::Options options;
    options.trials = 20000;
    options.seed = 7;
    const hedge::Simulator::Summary run =
        hedge::Simulator(scenario, plan.tree, plan.policy).Run(options);
    // The same failure times (seed 7) on the same waypoints give the same rewards; only the
    // waypoints' last digits may differ.
    if (stored.mirror_tie) {
      CHECK(std::abs(run.mean - stored.simulated_mean) <= 4.0 * run.standard_error);
    } else {
      CHECK(std::abs(run.mean - stored.simulated_mean) <=
            1e-9 * std::max(1.0, std::abs(stored.simulated_mean)));
    }
  }
}

TEST_CASE("plan values: with the interior-point solve, no sampled plan is below b94646c's") {
  // Options::interior_point reaches other plans than L-BFGS alone (docs/benchmarks.md), so the
  // stored values are a floor here, not a match; the gap tolerance (1e-12 of the terms' size)
  // allows a shortfall of that order. Each plan's exact value is checked against its own
  // simulation, whose waypoints are no longer b94646c's.
  hedge::Planner::Options planner;
  planner.interior_point = true;
  for (const Stored& stored : kStored) {
    CAPTURE(stored.file);
    const hedge::Scenario scenario =
        hedge::LoadScenarioFile(std::string(HEDGE_SOURCE_DIR) + "/" + stored.file);
    const hedge::Plan plan = hedge::Planner(planner).Solve(scenario);
    const double scale = std::max(1.0, std::abs(stored.expected_reward));
    CHECK(plan.evaluation.expected_reward >= stored.expected_reward - 1e-10 * scale);
    CHECK(plan.summary.options.interior_point == true);
    hedge::Simulator::Options options;
    options.trials = 20000;
    options.seed = 7;
    const hedge::Simulator::Summary run =
        hedge::Simulator(scenario, plan.tree, plan.policy).Run(options);
    CHECK(std::abs(run.mean - plan.evaluation.expected_reward) <= 4.0 * run.standard_error + 1e-12);
  }
}
