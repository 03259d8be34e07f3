#include "model/leaf_rules.h"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <limits>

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

// The destination a robot takes from its column c of an assignment on max(psi, 0) (when
// robots may idle) or psi: none when unassigned or, idling allowed, when psi is negative there.
int AssignedDestination(bool may_idle, const Eigen::MatrixXd& psi, Eigen::Index r, int c,
                        const std::vector<int>& columns) {
  return c < 0 || (may_idle && psi(r, c) < 0.0) ? -1 : columns[c];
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
  // A partial assignment is a rectangular one on max(psi, 0) with the clipped pairs left
  // out: any partial assignment extends to a rectangular one that is at least as good.
  const Assignment assignment =
      MaxRewardAssignment(scenario.robots_may_idle ? Eigen::MatrixXd(psi.cwiseMax(0.0)) : psi);
  std::vector<int> destination(robots.size());
  for (Eigen::Index r = 0; r < psi.rows(); ++r) {
    destination[r] =
        AssignedDestination(scenario.robots_may_idle, psi, r, assignment.column_of_row[r], columns);
  }
  return destination;
}

void FinalAssignmentRule::Reset(const Scenario& scenario, const Eigen::MatrixXd& psi,
                                const std::vector<int>& columns) {
  may_idle_ = scenario.robots_may_idle;
  psi_ = psi;
  columns_ = columns;
  // Clipped at 0 when robots may idle, as BestAssignment's.
  assignment_.Reset(may_idle_ ? Eigen::MatrixXd(psi.cwiseMax(0.0)) : psi);
}

const std::vector<int>& FinalAssignmentRule::Of(std::uint32_t rows) {
  destination_.clear();
  if (psi_.cols() == 0) {
    destination_.assign(std::popcount(rows), -1);
    return destination_;
  }
  const Assignment& assignment = assignment_.Solve(rows);
  int t = 0;
  for (int r = 0; r < psi_.rows(); ++r) {
    if (!((rows >> r) & 1u)) continue;
    destination_.push_back(
        AssignedDestination(may_idle_, psi_, r, assignment.column_of_row[t++], columns_));
  }
  return destination_;
}

}  // namespace hedge::internal
