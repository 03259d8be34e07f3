// Failure-times files: the failure times of Monte Carlo trials, given instead of sampled, so
// that anyone can replay a simulation (`hedge simulate --failure-times FILE.csv`).
//
//   trial,robot,time
//   0,r1,3.25
//   0,r2,          <- empty or inf: survives the failure window
//   1,r1,inf
//   ...
//
// One row per trial and robot (robots by their scenario names), trials numbered 0, 1, ...,
// rows in any order.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "hedge/scenario.h"

namespace hedge {

// A failure-times file that cannot be used, with every problem found (at most 20), one per
// line, each naming the file, the line and the value: "f.csv:4: time = -1: must be > 0".
class FailureTimesError : public std::runtime_error {
 public:
  explicit FailureTimesError(std::vector<std::string> problems);
  const std::vector<std::string>& problems() const { return problems_; }

 private:
  std::vector<std::string> problems_;
};

// times[trial][robot]: robot `robot`'s failure time in trial `trial`, +infinity when it
// survives. Throws FailureTimesError for a bad header, an unknown robot, a time that is not a
// number > 0 (NaN, negative, text), a duplicate row, a trial lacking a robot, trial numbers
// that are not 0..T-1, or no trial at all. `source` names the input in messages.
std::vector<std::vector<double>> ParseFailureTimes(std::string_view csv, const Scenario& scenario,
                                                   std::string_view source = "<string>");

// ParseFailureTimes of the file at `path`; every message starts with the path.
std::vector<std::vector<double>> ReadFailureTimesFile(const std::string& path,
                                                      const Scenario& scenario);

// The CSV that ParseFailureTimes reads back to `times` (exact: 17 significant digits, "inf"
// for survivors).
std::string FailureTimesCsv(const Scenario& scenario,
                            const std::vector<std::vector<double>>& times);

}  // namespace hedge
