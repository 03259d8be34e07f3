// hedge/io/failure_times.h and Simulator::Replay: failure times given instead of sampled.
#include "hedge/io/failure_times.h"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "hedge/baselines.h"
#include "hedge/planner.h"
#include "hedge/policy.h"
#include "hedge/simulate.h"

#include "test_support.h"

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The error's problems joined, for CHECKs on their text.
std::string ErrorOf(const std::string& csv, const hedge::Scenario& s) {
  try {
    hedge::ParseFailureTimes(csv, s, "f.csv");
  } catch (const hedge::FailureTimesError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("ParseFailureTimes: rows in any order, empty and inf survive, spaces and CRLF allowed") {
  const hedge::Scenario s = hedge::test::FinisherAndBackup();
  const auto times = hedge::ParseFailureTimes(
      "trial,robot,time\r\n1,r2,inf\r\n0,r1, 4.5\n0,r2,\n1,r1,0.25\n\n", s);
  REQUIRE(times.size() == 2);
  CHECK(times[0] == std::vector<double>{4.5, kInf});
  CHECK(times[1] == std::vector<double>{0.25, kInf});
  // The writer's text reads back to the same bits.
  const std::vector<std::vector<double>> odd = {{0.1 + 0.2, kInf}, {1e-300, 3.0}};
  CHECK(hedge::ParseFailureTimes(hedge::FailureTimesCsv(s, odd), s) == odd);
}

TEST_CASE("ParseFailureTimes: each malformed file is refused naming the line and the value") {
  const hedge::Scenario s = hedge::test::FinisherAndBackup();
  CHECK(ErrorOf("", s) == "f.csv: empty: expected the header 'trial,robot,time'");
  CHECK(ErrorOf("trial,robot\n0,r1\n", s) ==
        "f.csv:1: header 'trial,robot': must be 'trial,robot,time'");
  CHECK(ErrorOf("trial,robot,time\n", s) == "f.csv: no trials: expected rows after the header");
  CHECK(ErrorOf("trial,robot,time\n0,r1,1\n0,r9,2\n", s) ==
        "f.csv:3: robot = 'r9': the scenario has no robot of that name");
  CHECK(ErrorOf("trial,robot,time\n0,r1,-1\n0,r2,1\n", s) ==
        "f.csv:2: time = -1: must be > 0 (empty or inf: survives)");
  CHECK(ErrorOf("trial,robot,time\n0,r1,nan\n0,r2,1\n", s) ==
        "f.csv:2: time = nan: must be > 0 (empty or inf: survives)");
  CHECK(ErrorOf("trial,robot,time\n0,r1,0\n0,r2,1\n", s) ==
        "f.csv:2: time = 0: must be > 0 (empty or inf: survives)");
  CHECK(ErrorOf("trial,robot,time\n0,r1,soon\n0,r2,1\n", s) ==
        "f.csv:2: time = 'soon': must be a number, empty or inf (survives)");
  CHECK(ErrorOf("trial,robot,time\nx,r1,1\n0,r2,1\n", s) ==
        "f.csv:2: trial = 'x': must be a whole number >= 0");
  CHECK(ErrorOf("trial,robot,time\n0,r1,1,2\n", s) ==
        "f.csv:2: '0,r1,1,2': 4 fields, expected 3 (trial,robot,time)");
  CHECK(ErrorOf("trial,robot,time\n0,r1,1\n0,r2,1\n0,r1,3\n", s) ==
        "f.csv:4: trial 0, robot r1: a second row (the first is line 2)");
  CHECK(ErrorOf("trial,robot,time\n0,r1,1\n0,r2,1\n1,r1,2\n", s) ==
        "f.csv: trial 1 has no row for robot r2");
  CHECK(ErrorOf("trial,robot,time\n0,r1,1\n0,r2,1\n2,r1,2\n2,r2,2\n", s) ==
        "f.csv: trial 1 is missing: trials must be numbered 0, 1, ... without gaps (next trial "
        "found: 2)");
  CHECK(ErrorOf("trial,robot,time\n1,r1,1\n1,r2,1\n", s).starts_with("f.csv: trial 0 is missing"));
  // Every problem of the file at once, one per line.
  CHECK(ErrorOf("trial,robot,time\n0,r1,-1\n0,r7,1\n", s) ==
        "f.csv:2: time = -1: must be > 0 (empty or inf: survives)\n"
        "f.csv:3: robot = 'r7': the scenario has no robot of that name");
  CHECK_THROWS_AS(hedge::ReadFailureTimesFile("/nonexistent/f.csv", s), hedge::FailureTimesError);
}

TEST_CASE("Simulator::Replay: hand-chosen failure times give docs/model.md's rewards") {
  const hedge::Scenario s = hedge::test::FinisherAndBackup();
  const hedge::PolicyTree pt = hedge::test::HeadForD1(s);
  const hedge::Simulator simulator(s, pt.tree, pt.policy);
  // By hand (docs/model.md, Reward): r1 completes d1 at t = 3 for 10 - 3 = 7, counted iff it is
  // alive at tau_1 = 5. If not, r2 (the lone survivor at tau_1) completes d1 at t = sqrt(73)
  // for 10 - sqrt(73), reported at tau_2 = 10: counted iff r2 is alive at 10.
  const double backup = 10.0 - std::sqrt(73.0);
  const auto times = hedge::ParseFailureTimes(
      "trial,robot,time\n"
      "0,r1,\n0,r2,\n"      // both survive: 7
      "1,r1,4\n1,r2,inf\n"  // r1 dies before reporting; r2 completes: backup
      "2,r1,4\n2,r2,9\n"    // r2 dies at 9, before reporting at 10: 0
      "3,r1,4\n3,r2,3\n"    // both dead by tau_1: 0
      "4,r1,6\n4,r2,2\n",   // r1 reported at 5, then died: 7
      s);
  const std::vector<double> by_hand = {7.0, backup, 0.0, 0.0, 7.0};
  hedge::Simulator::Options options;
  options.running_average_points = 5;
  const hedge::SimulationSummary summary = simulator.Replay(times, options);
  CHECK(summary.trials == 5);
  CHECK(summary.seed == 0);
  double mean = 0.0;
  for (double r : by_hand) mean += r / 5.0;
  CHECK(summary.mean == doctest::Approx(mean).epsilon(1e-14));
  double squares = 0.0;
  for (double r : by_hand) squares += (r - mean) * (r - mean);
  CHECK(summary.standard_deviation == doctest::Approx(std::sqrt(squares / 4.0)).epsilon(1e-12));
  CHECK(summary.standard_error ==
        doctest::Approx(std::sqrt(squares / 4.0) / std::sqrt(5.0)).epsilon(1e-12));
  // Exactly min(points, trials) log-spaced points (docs/cli.md, --running-average): five points
  // over five trials are every trial, 1 to 5.
  REQUIRE(summary.running_average.size() == 5);
  CHECK(summary.running_average[1].trial == 2);
  CHECK(summary.running_average[1].mean == doctest::Approx((7.0 + backup) / 2.0));
  CHECK(summary.running_average.back().mean == summary.mean);
  // A wrong-sized trial is refused, not read out of bounds.
  CHECK_THROWS_AS(simulator.Replay(std::vector<std::vector<double>>{{1.0}}, options),
                  std::invalid_argument);
}

TEST_CASE("Simulator::Replay: a plan's sampled failure times replay to its sampled mean") {
  for (const std::string file : {"thesis_exp3.yaml", "early_finish.yaml"}) {
    CAPTURE(file);
    const hedge::Scenario s = hedge::test::LoadShipped(file);
    const hedge::Plan plan = hedge::Planner().Solve(s);
    for (const hedge::PolicyTree& pt :
         {hedge::PolicyTree{plan.tree, plan.policy}, hedge::ReactivePolicy(s)}) {
      const hedge::Simulator simulator(s, pt.tree, pt.policy);
      constexpr int kTrials = 5000;
      std::vector<std::vector<double>> times;
      double sum = 0.0;
      for (int t = 0; t < kTrials; ++t) {
        times.push_back(simulator.FailureTimes(11, t));
        sum += simulator.Reward(times.back());
      }
      const auto replayed = simulator.Replay(times, {});
      CHECK(replayed.mean == sum / kTrials);
      // The same trials sampled: the failure times are the draws' (up to rounding at a
      // threshold, which 5,000 trials do not meet).
      hedge::Simulator::Options options;
      options.trials = kTrials;
      options.seed = 11;
      options.num_threads = 1;
      CHECK(simulator.Run(options).mean == doctest::Approx(replayed.mean).epsilon(1e-12));
    }
  }
}
