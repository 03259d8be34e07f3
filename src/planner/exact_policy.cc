#include "hedge/exact_policy.h"

#include <stdexcept>
#include <string>
#include <utility>

#include "model/scenario_rules.h"

namespace hedge {

Orders PlanRootOrders(const Scenario& scenario, const Planner::Options& options,
                      const StopCondition& stop) {
  Plan plan = Planner(options).Solve(scenario, stop);
  PlanPolicy::Options lookup;
  lookup.method = "exact";
  const PlanPolicy policy(std::move(plan.scenario), std::move(plan.tree), std::move(plan.policy),
                          lookup);
  return policy.OrdersAt(0);
}

ExactPolicy::ExactPolicy(Scenario scenario, Planner::Options options)
    : scenario_(std::move(scenario)), options_(std::move(options)) {
  internal::ThrowIfInvalid(scenario_);
  if (std::string why; !options_.IsValid(&why))
    throw std::invalid_argument("Planner::Options: " + why);
}

Orders ExactPolicy::Next(const MissionState& state) const { return Next(state, StopCondition{}); }

Orders ExactPolicy::Next(const MissionState& state, const StopCondition& stop) const {
  const RemainingMission remaining = Remaining(scenario_, state);
  Orders orders;
  orders.method = "exact";
  if (!remaining.Empty()) orders = PlanRootOrders(remaining.scenario, options_, stop);
  return ToOriginal(scenario_, remaining, orders);
}

}  // namespace hedge
