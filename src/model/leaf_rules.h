// The model's leaf rules (docs/model.md, "Motion and decisions" and "Reward"): a robot driving
// straight to a destination, the lone survivor's choice and the final assignment. The ONE
// production copy, used by the evaluator, the simulator, the baselines and (through the
// evaluator's choices) the planner. tests/oracles/reference_rules.h is an independent second
// copy that checks this one.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "hedge/assignment.h"
#include "hedge/belief_tree.h"
#include "hedge/scenario.h"

namespace hedge::internal {

// One robot driving straight from `from` (where it is at tau_j) to a destination.
struct Drive {
  double arrival = 0.0;
  // psi = M_d - c * arrival.
  double reward = 0.0;
  // The checkpoint at which the finish is reported: the first tau_r >= arrival with r > j (the
  // order came after the exchange at tau_j), or tau_k when the robot arrives after it (nobody
  // fails after tau_k); 0 when k = 0.
  int report = 0;
  // Chance that the robot, alive at tau_j, is alive at `report`.
  double report_probability = 1.0;
  // d psi / d from (zero at the destination itself, a valid supergradient).
  Eigen::Vector2d d_reward_d_from = Eigen::Vector2d::Zero();
  // What the drive is expected to count: report_probability * reward.
  double ExpectedReward() const { return report_probability * reward; }
};
Drive DriveTo(const Scenario& scenario, int robot, int j, const Eigen::Vector2d& from, int d);

// The report checkpoint of a finish at `arrival` for a robot whose route was fixed at tau_j.
int ReportCheckpoint(const Scenario& scenario, int j, double arrival);
// Chance that `robot`, alive at tau_j, is alive at the checkpoint where it reports a finish at
// time `arrival`.
double ReportProbability(const Scenario& scenario, int robot, int j, double arrival);

// Lone survivor: the open destination maximising the expected counted reward, the first on
// ties; -1 when nothing is open, or, with scenario.robots_may_idle, when every open
// destination's expected counted reward is negative (the robot idles).
int BestLoneDestination(const Scenario& scenario, int robot, int j, const Eigen::Vector2d& from,
                        DestinationSet open);

// Final assignment: robots[r] at positions[r] (at tau_j) take distinct open destinations
// maximising the total psi (rewards count in full: nobody fails after tau_k; the baselines also
// use it before tau_k "as if nobody will fail"). Rectangular (min(#robots, #open) pairs), or,
// with scenario.robots_may_idle, partial: a pair with negative psi is left out. Returns the
// destination of each listed robot, -1 for one left without.
std::vector<int> BestAssignment(const Scenario& scenario, int j, const std::vector<int>& robots,
                                const std::vector<Eigen::Vector2d>& positions, DestinationSet open);
// The same with the open destinations listed (ascending): for scenarios past 64 destinations,
// which the bit masks cannot hold (the approximate method's remaining missions).
std::vector<int> BestAssignment(const Scenario& scenario, int j, const std::vector<int>& robots,
                                const std::vector<Eigen::Vector2d>& positions,
                                const std::vector<int>& open);
int BestLoneDestination(const Scenario& scenario, int robot, int j, const Eigen::Vector2d& from,
                        const std::vector<int>& open);

// The final assignment's rule from the rewards already computed, for the outcomes of one
// decision node: psi(r, c) is DriveTo(...).reward of its r-th robot (of those that may survive
// the interval) to destination columns[c], and each outcome's survivors are a subset of them.
// Subsets that start with the same robots share their work (RowSubsetAssignment): with one
// checkpoint, the root's 2^n outcomes cost 2^n - 2 row additions of the assignment solver.
class FinalAssignmentRule {
 public:
  // Copies psi (at most 32 rows) and the columns; storage is kept for the next node.
  void Reset(const Scenario& scenario, const Eigen::MatrixXd& psi, const std::vector<int>& columns);
  // The destination of each robot in `rows` (bit r: the r-th robot), in order: BestAssignment's
  // for those robots. -1 for one left without. Valid until the next call.
  const std::vector<int>& Of(std::uint32_t rows);

 private:
  bool may_idle_ = false;
  Eigen::MatrixXd psi_;
  std::vector<int> columns_;
  RowSubsetAssignment assignment_;
  std::vector<int> destination_;
};

}  // namespace hedge::internal
