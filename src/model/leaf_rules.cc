#include "model/leaf_rules.h"

#include <algorithm>
#include <limits>

#include "hedge/assignment.h"

namespace hedge::internal {

int ReportCheckpoint(const Scenario& scenario, int j, double arrival) {
  // The first checkpoint at or after the arrival (checkpoints are sorted) and after the
  // decision at tau_j that ordered the drive (its news was exchanged before the order: a robot
  // already standing on its destination at tau_j < tau_k reports at tau_{j+1}); tau_k when the
  // arrival comes after the last one.
  const auto& tau = scenario.checkpoints;
  const int k = scenario.num_checkpoints();
  const int first =
      static_cast<int>(std::lower_bound(tau.begin(), tau.end(), arrival) - tau.begin()) + 1;
  return std::clamp(first, std::min(j + 1, k), k);
}

double ReportProbability(const Scenario& scenario, int robot, int j, double arrival) {
  return scenario.SurvivalProbability(robot, j, ReportCheckpoint(scenario, j, arrival));
}

Drive DriveTo(const Scenario& scenario, int robot, int j, const Eigen::Vector2d& from, int d) {
  const Robot& r = scenario.robots[robot];
  const Destination& destination = scenario.destinations[d];
  const Eigen::Vector2d delta = from - destination.position;
  const double distance = delta.norm();
  Drive drive;
  drive.arrival = scenario.CheckpointTime(j) + distance / r.speed;
  drive.reward = destination.reward - scenario.time_cost * drive.arrival;
  drive.report = ReportCheckpoint(scenario, j, drive.arrival);
  drive.report_probability = scenario.SurvivalProbability(robot, j, drive.report);
  if (distance > 0.0) drive.d_reward_d_from = -scenario.time_cost / r.speed * delta / distance;
  return drive;
}

namespace {

// The lone survivor's choice over the destinations `for_each_open` visits (ascending).
template <typename ForEachOpen>
int BestLone(const Scenario& scenario, int robot, int j, const Eigen::Vector2d& from,
             ForEachOpen for_each_open) {
  int best = -1;
  double best_value = -std::numeric_limits<double>::infinity();
  for_each_open([&](int d) {
    const double value = DriveTo(scenario, robot, j, from, d).ExpectedReward();
    if (best < 0 || value > best_value) {
      best = d;
      best_value = value;
    }
  });
  // Idling earns 0: better only than a negative expectation.
  if (scenario.robots_may_idle && best >= 0 && best_value < 0.0) return -1;
  return best;
}

}  // namespace

int BestLoneDestination(const Scenario& scenario, int robot, int j, const Eigen::Vector2d& from,
                        DestinationSet open) {
  // No list is built: the evaluator calls this in its hot loop.
  return BestLone(scenario, robot, j, from, [&](auto visit) {
    for (int d = 0; d < scenario.num_destinations(); ++d) {
      if (Contains(open, d)) visit(d);
    }
  });
}

int BestLoneDestination(const Scenario& scenario, int robot, int j, const Eigen::Vector2d& from,
                        const std::vector<int>& open) {
  return BestLone(scenario, robot, j, from, [&](auto visit) {
    for (int d : open) visit(d);
  });
}

std::vector<int> BestAssignment(const Scenario& scenario, int j, const std::vector<int>& robots,
                                const std::vector<Eigen::Vector2d>& positions,
                                DestinationSet open) {
  std::vector<int> columns;
  for (int d = 0; d < scenario.num_destinations(); ++d) {
    if (Contains(open, d)) columns.push_back(d);
  }
  return BestAssignment(scenario, j, robots, positions, columns);
}

std::vector<int> BestAssignment(const Scenario& scenario, int j, const std::vector<int>& robots,
                                const std::vector<Eigen::Vector2d>& positions,
                                const std::vector<int>& columns) {
  if (robots.empty() || columns.empty()) return std::vector<int>(robots.size(), -1);
  Eigen::MatrixXd psi(static_cast<Eigen::Index>(robots.size()),
                      static_cast<Eigen::Index>(columns.size()));
  for (std::size_t r = 0; r < robots.size(); ++r) {
    for (std::size_t c = 0; c < columns.size(); ++c) {
      psi(r, c) = DriveTo(scenario, robots[r], j, positions[r], columns[c]).reward;
    }
  }
  return AssignmentFromRewards(scenario, psi, columns);
}

std::vector<int> AssignmentFromRewards(const Scenario& scenario, const Eigen::MatrixXd& psi,
                                       const std::vector<int>& columns) {
  std::vector<int> destination(psi.rows(), -1);
  if (psi.rows() == 0 || psi.cols() == 0) return destination;
  // A partial assignment is a rectangular one on max(psi, 0) with the clipped pairs left
  // out: any partial assignment extends to a rectangular one that is at least as good.
  const Assignment assignment =
      MaxRewardAssignment(scenario.robots_may_idle ? Eigen::MatrixXd(psi.cwiseMax(0.0)) : psi);
  for (Eigen::Index r = 0; r < psi.rows(); ++r) {
    const int c = assignment.column_of_row[r];
    if (c < 0 || (scenario.robots_may_idle && psi(r, c) < 0.0)) continue;
    destination[r] = columns[c];
  }
  return destination;
}

}  // namespace hedge::internal
