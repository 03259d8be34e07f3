// The approximate method (docs/model.md "The approximate method"): one knowledge state at a
// time, the team split into small interacting groups, each group planned exactly from that
// state on its own destinations. Polynomial in robots, destinations and checkpoints, so it
// serves teams of 100 robots, and usable at every n, so it can be measured against exact.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "hedge/belief_tree.h"
#include "hedge/mission.h"
#include "hedge/planner.h"
#include "hedge/scenario.h"
#include "hedge/stop_condition.h"

namespace hedge {

class ApproximatePolicy : public MissionPolicy {
 public:
  struct Options {
    // Robots per exactly planned group. The cost grows as (k+1)^max_group_size per group.
    int max_group_size = 2;
    // A remaining team of at most this many robots (or max_group_size) is planned whole: the
    // exact decision (a three-robot tree is still fast).
    int max_whole_team = 3;
    // Destinations a group gets beyond its members' no-failure assignment: the unassigned
    // ones it values most (the ones worth hedging toward).
    int max_spare_destinations = 2;
    // Also pair the robots by what hedging could gain (the chance that one fails and the other
    // survives, times what the survivor gains switching to the other's destination) and keep
    // whichever partition's group plans are worth more: about twice the planning, fewer losses on
    // teams with a few very risky robots.
    bool compare_pairings = true;
    // Teams of at most this many robots (beyond max_whole_team) also try groups of three,
    // formed as the pairs are: a third robot can hedge a pair's destinations (robots that
    // outnumber destinations, early finishes). A three-robot plan costs tens of times a pair's,
    // so large teams keep to pairs.
    int max_triple_team = 6;
    // Where the remaining mission's belief tree is small, every candidate decision (each
    // partition's orders, and reactive's) is scored by the exact value of "this decision now,
    // reactive afterwards" on that tree, and the best one is taken. That is a rollout of
    // reactive, so the policy is never worth less than reactive from such a state. The work
    // of one scoring is counted as tree nodes x robots x destinations (one assignment per
    // node); scoring runs when the candidates' total fits this budget (about a second on one
    // core), the search below when its scorings fit too. 0: partitions are compared by their
    // groups' values only.
    double max_rollout_work = 2e7;
    // Passes of the search that then changes one robot's order at a time (to heading for each
    // destination, or to its order in another candidate), kept when the score rises: about
    // robots x (destinations + candidates) scorings per pass. It finds the backups the groups
    // cannot see (a robot outside a group that should hedge toward its destination). 0: the
    // best candidate as it is.
    int rollout_passes = 1;
    // Where two or more checkpoints are left and the search changed the best candidate, the
    // two (the search's result and the best candidate before it) are compared by the exact
    // value of "this decision now, this policy at every later state": reactive afterwards
    // undervalues hedging at the later checkpoints, which the search can trade away. That
    // decides the later states too (remembered, so the plan reuses them): at most twice the
    // work per checkpoint left. false: the search's result as it is.
    bool compare_by_own_policy = true;
    // Group plans remembered, by the group's exact numbers (the planner is deterministic, so
    // memory never changes an order): states of one mission share most of their groups
    // (a death regroups only its neighbours). 0 remembers none.
    std::int64_t max_cached_group_plans = 100'000;
    // Decisions remembered, by the mission state (checkpoint, who is alive or finished where,
    // what is closed, the alive robots' positions bit for bit), at the states small enough to
    // be scored on their tree: compare_by_own_policy decides later states that the plan or a
    // trial then asks for again (the decision depends only on the state, so memory changes no
    // order). 0 remembers none.
    std::int64_t max_cached_decisions = 100'000;
    // Each group's exact plan. Default: one thread and no time limit, so that the same state
    // always gives the same orders (a time limit would make them depend on the machine).
    Planner::Options planner = GroupPlannerOptions();

    // Every problem, one per line, naming the field and value.
    bool IsValid(std::string* why) const;
    static Planner::Options GroupPlannerOptions();
  };

  // Throws ScenarioError for an invalid scenario, std::invalid_argument for bad options.
  ApproximatePolicy(Scenario scenario, Options options);
  explicit ApproximatePolicy(Scenario scenario) : ApproximatePolicy(std::move(scenario), {}) {}

  // The orders from `state` (method "approximate"); expected_reward is the chosen decision's
  // score (docs/model.md "The approximate method": the policy's exact value from the state,
  // the decision then reactive, or the groups' plan values), a value from below of what the
  // policy earns from here. Throws ScenarioError for a bad state.
  Orders Next(const MissionState& state) const override;
  // As Next, cut short once `stop` fires: then the best candidate scored so far (drivable orders;
  // the first partition's when none was scored), not remembered, so a later call still gets the
  // whole decision. Checked between group plans (which stop inside too) and between scorings
  // (each builds and values the remaining tree once).
  Orders Next(const MissionState& state, const StopCondition& stop) const override;

  // The groups Next formed at `state`, as original robot indices (for reports and tests).
  std::vector<std::vector<int>> Groups(const MissionState& state) const;

  const Scenario& scenario() const { return scenario_; }
  const Options& options() const { return options_; }
  // Exact group plans computed so far (those not answered from memory), for benchmarks.
  std::int64_t group_plans() const;

  struct GroupCache;  // shared by copies and threads (Next is const and thread-safe)

  // Next's decision at a state with two or more robots and checkpoints left, in the
  // remaining mission's indices (the memory's entry).
  struct Decision;

 private:
  Scenario scenario_;
  Options options_;
  std::shared_ptr<GroupCache> cache_;

  std::shared_ptr<const Decision> DecideAt(const MissionState& state,
                                           const RemainingMission& remaining,
                                           const StopCondition& stop) const;
};

// The full policy of the approximate method on the exact belief tree: the approximate
// decision at every decision node (the leaves follow docs/model.md's rules), scored exactly by
// the evaluator, in the planner's Plan format (summary.message says "approximate"). Throws
// like BeliefTree::Build (std::length_error past options.tree's limits) and ScenarioError.
// `stop` is checked between decision nodes: past it, the remaining decision nodes follow the
// reactive rule (ReactivePolicy's moves, one assignment each), so that the plan is whole, drivable
// and exactly valued, and summary.termination is kTimeLimit or kCancelled (the message says after
// how many of the decision nodes). A decision in progress is cut short too (Next with the stop).
Plan ApproximatePlan(const Scenario& scenario, const ApproximatePolicy::Options& options = {},
                     const BeliefTree::Options& tree_options = {}, const StopCondition& stop = {});

// The approximate decisions along the branch where every robot survives: the orders at
// tau_0, then at each later checkpoint from the state those orders lead to, until the routes
// are fixed (the last checkpoint, or fewer than two robots left unfinished). For teams whose
// tree is too large to list. `stop` is checked between checkpoints (the branch so far) and
// inside each decision (Next with the stop: the last one may be cut short).
std::vector<Orders> AllAliveBranch(const ApproximatePolicy& policy, const StopCondition& stop = {});

// How a command plans: --method exact|approximate|auto.
enum class PlanMethod { kExact, kApproximate, kAuto };
// "exact", "approximate", "auto".
std::string_view ToString(PlanMethod method);
// Inverse of ToString; throws std::invalid_argument naming the text.
PlanMethod ParsePlanMethod(std::string_view text);

struct MethodChoice {
  PlanMethod method = PlanMethod::kExact;  // kExact or kApproximate, never kAuto
  // Why, for stderr: "exact: 3 robots x 2 checkpoints fit the tree limits (...)".
  std::string reason;
};
// The one place where auto is decided (every command shares it): exact when the belief tree
// fits options.tree's limits and the exact planner's time estimate fits
// options.max_seconds (0 = no limit), otherwise approximate. An explicit method is
// returned as given (with its reason).
MethodChoice ChooseMethod(const Scenario& scenario, PlanMethod requested,
                          const Planner::Options& options);

}  // namespace hedge
