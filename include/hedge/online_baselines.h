// The comparison strategies reactive and fixed (docs/model.md "Comparison strategies") as
// MissionPolicies: decided at each state from what the team knows, so they run at any team
// size (no belief tree), in the OnlineSimulator. On small teams they give the orders of the
// tree baselines (hedge/baselines.h) at every node, so both simulate to the same numbers.
#pragma once

#include <memory>
#include <vector>

#include "hedge/baselines.h"
#include "hedge/mission.h"
#include "hedge/scenario.h"

namespace hedge {

// At every state the alive robots take the optimal assignment from where they stand as if
// nobody could fail, and drive straight for it (finishing when they get there in time).
class ReactiveMissionPolicy : public MissionPolicy {
 public:
  // Throws ScenarioError (every problem) for an invalid scenario.
  explicit ReactiveMissionPolicy(Scenario scenario);
  using MissionPolicy::Next;
  // expected_reward is NaN: the strategy does not estimate its own value.
  Orders Next(const MissionState& state) const override;

 private:
  Scenario scenario_;
};

// The optimal assignment from the starts, never revised; a lone survivor takes its best
// destination, and at the last checkpoint the robots without an open initial destination share
// what is left (FixedPolicy's rule).
class FixedMissionPolicy : public MissionPolicy {
 public:
  explicit FixedMissionPolicy(Scenario scenario);
  using MissionPolicy::Next;
  Orders Next(const MissionState& state) const override;

 private:
  Scenario scenario_;
  std::vector<int> initial_;  // per robot, -1: none
};

// reactive or fixed by its Baseline; throws std::invalid_argument naming the others, which
// need a belief tree.
std::unique_ptr<MissionPolicy> MakeOnlineBaseline(const Scenario& scenario,
                                                  const Baseline& baseline);

}  // namespace hedge
