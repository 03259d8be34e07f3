#include "hedge/online_baselines.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "model/leaf_rules.h"
#include "model/scenario_rules.h"

namespace hedge {
namespace {

std::vector<int> OpenDestinations(const Scenario& scenario, const MissionState& state) {
  std::vector<int> open;
  for (int d = 0; d < scenario.num_destinations(); ++d) {
    if (!std::binary_search(state.closed.begin(), state.closed.end(), d)) open.push_back(d);
  }
  return open;
}

// The orders when every alive robot heads for target[r] (per robot; -1: none): final routes
// where docs/model.md fixes them (tau_k, a lone survivor, nothing open), else HeadFor's moves
// (hedge/policy.h): a finish when the robot gets there before the next checkpoint and nobody
// has it yet, else full speed toward it.
Orders HeadForTargets(const Scenario& scenario, const MissionState& state,
                      const std::vector<int>& target, std::string method, std::size_t num_open) {
  const int j = state.checkpoint;
  Orders orders;
  orders.checkpoint = j;
  orders.time = scenario.CheckpointTime(j);
  orders.expected_reward = std::numeric_limits<double>::quiet_NaN();
  orders.method = std::move(method);
  orders.orders.assign(scenario.num_robots(), Order{});
  const bool final = j == scenario.num_checkpoints() || state.alive.size() == 1 || num_open == 0;
  std::vector<char> taken(scenario.num_destinations(), 0);
  for (int d : state.closed) taken[d] = 1;
  for (int r : state.alive) {
    Order& order = orders.orders[r];
    const int d = target[r];
    const Eigen::Vector2d& from = state.positions[r];
    if (final) {
      if (d >= 0) order = {OrderKind::kDestination, Eigen::Vector2d::Zero(), d};
      continue;
    }
    order.kind = OrderKind::kWaypoint;
    order.position = from;
    if (d < 0) continue;
    const Eigen::Vector2d to = scenario.destinations[d].position;
    const double radius =
        scenario.robots[r].speed * (scenario.CheckpointTime(j + 1) - scenario.CheckpointTime(j));
    const double distance = (to - from).norm();
    if (distance <= radius && !taken[d]) {
      taken[d] = 1;
      order = {OrderKind::kFinish, Eigen::Vector2d::Zero(), d};
    } else {
      order.position =
          distance <= radius ? to : Eigen::Vector2d(from + (to - from) * (radius / distance));
    }
  }
  return orders;
}

// BestAssignment of `robots` (at their state positions) to `open`, into target (per robot).
void Assign(const Scenario& scenario, const MissionState& state, const std::vector<int>& robots,
            const std::vector<int>& open, std::vector<int>& target) {
  std::vector<Eigen::Vector2d> at;
  for (int r : robots) at.push_back(state.positions[r]);
  const std::vector<int> destination =
      internal::BestAssignment(scenario, state.checkpoint, robots, at, open);
  for (std::size_t i = 0; i < robots.size(); ++i) target[robots[i]] = destination[i];
}

void CheckState(const Scenario& scenario, const MissionState& state) {
  if (std::string why; !state.IsValid(scenario, &why)) throw ScenarioError({why});
}

}  // namespace

ReactiveMissionPolicy::ReactiveMissionPolicy(Scenario scenario) : scenario_(std::move(scenario)) {
  internal::ThrowIfInvalid(scenario_);
}

Orders ReactiveMissionPolicy::Next(const MissionState& state) const {
  CheckState(scenario_, state);
  const std::vector<int> open = OpenDestinations(scenario_, state);
  std::vector<int> target(scenario_.num_robots(), -1);
  Assign(scenario_, state, state.alive, open, target);
  return HeadForTargets(scenario_, state, target, "reactive", open.size());
}

FixedMissionPolicy::FixedMissionPolicy(Scenario scenario) : scenario_(std::move(scenario)) {
  internal::ThrowIfInvalid(scenario_);
  std::vector<int> robots;
  std::vector<Eigen::Vector2d> starts;
  std::vector<int> all;
  for (int i = 0; i < scenario_.num_robots(); ++i) {
    robots.push_back(i);
    starts.push_back(scenario_.robots[i].start);
  }
  for (int d = 0; d < scenario_.num_destinations(); ++d) all.push_back(d);
  initial_ = internal::BestAssignment(scenario_, 0, robots, starts, all);
}

Orders FixedMissionPolicy::Next(const MissionState& state) const {
  CheckState(scenario_, state);
  const std::vector<int> open = OpenDestinations(scenario_, state);
  std::vector<int> target(scenario_.num_robots(), -1);
  if (state.alive.size() == 1) {
    const int r = state.alive.front();
    target[r] =
        internal::BestLoneDestination(scenario_, r, state.checkpoint, state.positions[r], open);
  } else {
    std::vector<char> is_open(scenario_.num_destinations(), 0);
    for (int d : open) is_open[d] = 1;
    std::vector<int> unassigned;
    for (int r : state.alive) {
      if (initial_[r] >= 0 && is_open[initial_[r]]) {
        target[r] = initial_[r];
        is_open[initial_[r]] = 0;
      } else {
        unassigned.push_back(r);
      }
    }
    // At the last checkpoint every robot that can complete a task completes one
    // (docs/model.md); before it the robots without one wait where they are.
    if (state.checkpoint == scenario_.num_checkpoints()) {
      std::vector<int> left;
      for (int d : open) {
        if (is_open[d]) left.push_back(d);
      }
      Assign(scenario_, state, unassigned, left, target);
    }
  }
  return HeadForTargets(scenario_, state, target, "fixed", open.size());
}

std::unique_ptr<MissionPolicy> MakeOnlineBaseline(const Scenario& scenario,
                                                  const Baseline& baseline) {
  switch (baseline.kind) {
    case BaselineKind::kReactive:
      return std::make_unique<ReactiveMissionPolicy>(scenario);
    case BaselineKind::kFixed:
      return std::make_unique<FixedMissionPolicy>(scenario);
    default:
      throw std::invalid_argument(fmt::format(
          "policy '{}' has no online form (it needs a belief tree): use reactive or fixed",
          BaselineName(scenario, baseline)));
  }
}

}  // namespace hedge
