// Scenario: the planning problem of docs/model.md as plain value types and their value rules.
// Files: hedge/io/scenario_file.h.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hedge/failure_rate.h"
#include "hedge/frame.h"

namespace hedge {

struct Robot {
  std::string name;
  Eigen::Vector2d start = Eigen::Vector2d::Zero();
  double speed = 1.0;
  // Failure rate per unit time, constant (a number) or a schedule over absolute time; 0 means
  // the robot never fails.
  FailureRate failure_rate = 0.0;
};

struct Destination {
  std::string name;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  double reward = 0.0;
};

struct Scenario {
  std::string name;
  // How positions are written in files and outputs; inside hedge they are plane points (for a
  // geodetic frame: metres east and north of its origin).
  Frame frame;
  // phi(t) = time_cost * t.
  double time_cost = 1.0;
  // tau_1 < ... < tau_k; tau_0 = 0 is implicit.
  std::vector<double> checkpoints;
  std::vector<Robot> robots;
  std::vector<Destination> destinations;
  // False (the thesis): every robot that can still complete a task completes one. True: a robot
  // may be left idle (earning 0) even while destinations are open (docs/model.md, "Option:
  // robots may idle").
  bool robots_may_idle = false;

  int num_robots() const { return static_cast<int>(robots.size()); }
  int num_destinations() const { return static_cast<int>(destinations.size()); }
  // k, the number of checkpoints.
  int num_checkpoints() const { return static_cast<int>(checkpoints.size()); }
  // tau_j, with tau_0 = 0.
  double CheckpointTime(int j) const { return j == 0 ? 0.0 : checkpoints.at(j - 1); }
  // Probability that `robot`, alive at tau_from, is alive at tau_to: exp(-integral of its rate
  // over (tau_from, tau_to]) (memoryless given the time).
  double SurvivalProbability(int robot, int from, int to) const;

  // True if the scenario obeys docs/model.md's value rules. If not, *why (unless null) gets
  // every problem, one per line, each naming the field and the offending value
  // ("robots[1].failure_rate = -0.2: must be >= 0"), so that a file can be fixed in one go.
  bool IsValid(std::string* why) const;
};

// Thrown for an invalid scenario (by the loaders: malformed file, unknown or missing keys,
// invalid values; by the planner: invalid values) with every problem found; what() joins them
// one per line.
class ScenarioError : public std::runtime_error {
 public:
  explicit ScenarioError(std::vector<std::string> problems);
  const std::vector<std::string>& problems() const { return problems_; }

 private:
  std::vector<std::string> problems_;
};

// Failure rate from "survives `time` with probability `probability`": -ln(p) / t.
double FailureRateFromSurvival(double probability, double time);

}  // namespace hedge
