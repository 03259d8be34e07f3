// Deciding at execution time by planning the rest of the mission exactly: the remaining mission
// (hedge/mission.h) from the current state, planned with the exact Planner, its root's orders
// taken and mapped back. What `hedge next` does without --plan (method "exact").
#pragma once

#include "hedge/mission.h"
#include "hedge/planner.h"
#include "hedge/scenario.h"
#include "hedge/stop_condition.h"

namespace hedge {

// The root's orders of `scenario` planned with `options` (waypoints or finishes at decision
// node 0, or the leaf routes when the root is a leaf), in its own indices; expected_reward is
// the plan's, method "exact". Throws like Planner::Solve.
Orders PlanRootOrders(const Scenario& scenario, const Planner::Options& options,
                      const StopCondition& stop = {});

class ExactPolicy : public MissionPolicy {
 public:
  // Throws std::invalid_argument for invalid options or ScenarioError for an invalid scenario.
  ExactPolicy(Scenario scenario, Planner::Options options);
  explicit ExactPolicy(Scenario scenario) : ExactPolicy(std::move(scenario), Planner::Options{}) {}

  // Plans Remaining(scenario, state) from scratch (so the same state gives the same orders);
  // when nothing remains (nobody alive or nothing open) every order is kIdle, worth 0.
  Orders Next(const MissionState& state) const override;
  // As Next, the plan stopped at `stop` (the best found so far).
  Orders Next(const MissionState& state, const StopCondition& stop) const override;

 private:
  Scenario scenario_;
  Planner::Options options_;
};

}  // namespace hedge
