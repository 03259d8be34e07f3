#include "planner/searches.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <vector>

#include "hedge/baselines.h"
#include "planner/alternation.h"
#include "planner/parallel.h"
#include "planner/starts.h"

namespace hedge::internal {

constexpr double kMinSubtreeGain = 1e-8;  // relative
// A pass (with its polish) that gained less than this, relative, ends the search. Each pass
// gains less than the one before (6 robots x 4 checkpoints: 0.113, 0.0053, 0.0012; 10 x 2:
// 0.246, 0.042, 0.0039), so what a pass after such a one could find is below it too, and a
// pass costs the whole search again (3 x 40: 5.9e-7 in the first pass, nothing in the second).
constexpr double kMinPassGain = 1e-6;  // relative
// Restarts times decision nodes above which the joint first-level search is skipped.
constexpr std::size_t kMaxJointWork = 2000;

namespace {

// Every robot in the scope heads straight for its target (finish orders stay as they are).
void HeadStraight(const Scenario& scenario, const BeliefTree& tree, const Scope& scope,
                  const std::vector<int>& target, Policy* policy) {
  for (int d : scope.decision_nodes) {
    const BeliefNode& below = tree.node(d);
    for (int i = 0; i < scenario.num_robots(); ++i) {
      if (!Contains(below.alive, i) || Contains(below.finishing, i)) continue;
      DestinationSet none = ~DestinationSet{0};  // heading only: finish orders stay as they are
      policy->waypoint(below.decision_index, i) =
          HeadFor(scenario, tree, below, i, PositionAt(scenario, tree, *policy, d, i), target[i],
                  &none)
              .waypoint;
    }
  }
}

// Adds the restarts' counts to *stats and *rounds; returns the best restart that beats `value`
// (lowest index on ties, so the result does not depend on the threads), or -1. Smaller gains
// than kMinSubtreeGain are the continuous solves' tolerance, not a better choice, and would only
// buy another pass.
int BestRestart(const std::vector<double>& values, const std::vector<SolveStats>& restart_stats,
                const std::vector<int>& restart_rounds, double value, SolveStats* stats,
                int* rounds) {
  int best = -1;
  for (std::size_t c = 0; c < values.size(); ++c) {
    stats->solves += restart_stats[c].solves;
    stats->iterations += restart_stats[c].iterations;
    stats->unconverged += restart_stats[c].unconverged;
    *rounds += restart_rounds[c];
    if (values[c] > value + kMinSubtreeGain * std::max(1.0, std::abs(value)) &&
        (best < 0 || values[c] > values[best])) {
      best = static_cast<int>(c);
    }
  }
  return best;
}

// A restart only needs to find which choices win; alternation without enumeration does that
// cheaply, and the final alternation over the whole tree polishes.
Planner::Options QuickRestartOptions(const Planner::Options& options) {
  Planner::Options quick = options;
  quick.max_enumerated_choices = 1;
  quick.max_alternations = std::min(options.max_alternations, 4);
  quick.function_tolerance = std::max(options.function_tolerance, 1e-9);
  quick.gradient_tolerance = std::max(options.gradient_tolerance, 1e-8);
  return quick;
}

}  // namespace

double SearchSubtrees(const Scenario& scenario, const Planner::Options& options, PolicyTree* pt,
                      double value, SolveStats* stats, int* rounds, ProgressReporter* progress) {
  const int n = scenario.num_robots();
  const BeliefTree& tree = pt->tree;
  std::vector<Eigen::Vector2d> positions(n, Eigen::Vector2d::Zero());
  const Planner::Options quick = QuickRestartOptions(options);
  const int threads = ThreadCount(options.num_threads);
  for (int pass = 0; pass < options.max_subtree_passes; ++pass) {
    const double pass_start = value;
    bool improved = false;
    if (progress) progress->Stage("subtrees", tree.num_decision_nodes());
    // One working copy of the plan per thread, made once a pass: a restart changes only its
    // scope's waypoints, which are kept as its result and then put back to the incumbent's.
    // A whole copy per candidate and node cost 3 robots x 40 checkpoints 9,520 copies of
    // 7,140 waypoints a pass (page faults and memmove).
    std::vector<Policy> work(std::max(1, std::min(threads, options.max_subtree_starts)),
                             pt->policy);
    for (int id : tree.decision_nodes()) {
      if (stats->OutOfTime()) return value;
      if (progress) progress->Step(value);
      const BeliefNode& node = tree.node(id);
      if (node.parent < 0 || node.probability <= 0.0) continue;
      for (int i = 0; i < n; ++i) {
        if (Contains(node.alive, i)) positions[i] = PositionAt(scenario, tree, pt->policy, id, i);
      }
      const Scope scope = ScopeOf(tree, id);
      // Outside the subtree nothing changes: the whole plan's value is the rest's plus the
      // subtree's, and only the subtree is evaluated again.
      const double rest = value - ScopeValue(scenario, tree, pt->policy, scope);
      const std::vector<std::vector<int>> targets = CandidateAssignments(
          scenario, node.alive, positions, tree.OpenDestinations(id), options.max_subtree_starts);
      const int count = static_cast<int>(targets.size());
      const std::vector<Eigen::Vector2d> incumbent = ScopeWaypoints(tree, pt->policy, scope);
      // Candidates restart from the same plan, in parallel (candidate c on thread c % used,
      // as ParallelFor runs them); the best one (lowest index on ties) is kept, so the result
      // does not depend on the number of threads.
      const int used = std::max(1, std::min({threads, count, static_cast<int>(work.size())}));
      std::vector<std::vector<Eigen::Vector2d>> results(count);
      std::vector<double> values(count, -INFINITY);
      std::vector<SolveStats> candidate_stats(count, SolveStats{.stop = stats->stop});
      std::vector<int> candidate_rounds(count, 0);
      ParallelFor(count, used, [&](int c) {
        if (candidate_stats[c].OutOfTime()) return;
        Policy& candidate = work[c % used];
        HeadStraight(scenario, tree, scope, targets[c], &candidate);
        // Heading straight may leave a finish order below out of reach; such a start is
        // made drivable first (Alternate keeps its start when nothing beats it).
        if (Repair(scenario, tree, scope, &candidate)) {
          bool converged = false;
          values[c] =
              rest + Alternate(scenario, quick, &targets[c], tree, &candidate, &candidate_stats[c],
                               &candidate_rounds[c], &converged, scope);
          results[c] = ScopeWaypoints(tree, candidate, scope);
        }
        SetScopeWaypoints(tree, incumbent, scope, &candidate);
      });
      const int best = BestRestart(values, candidate_stats, candidate_rounds, value, stats, rounds);
      if (best >= 0) {
        value = values[best];
        SetScopeWaypoints(tree, results[best], scope, &pt->policy);
        for (Policy& copy : work) SetScopeWaypoints(tree, results[best], scope, &copy);
        improved = true;
      }
    }
    if (!improved) break;
    bool converged = false;
    value = Alternate(scenario, options, nullptr, tree, &pt->policy, stats, rounds, &converged,
                      ScopeOf(tree, 0));
    if (!(value > pass_start + kMinPassGain * std::max(1.0, std::abs(pass_start)))) break;
  }
  return value;
}

double SearchFirstLevelJointly(const Scenario& scenario, const Planner::Options& options,
                               PolicyTree* pt, double value, SolveStats* stats, int* rounds) {
  const int n = scenario.num_robots();
  const BeliefTree& tree = pt->tree;
  const Scope whole = ScopeOf(tree, 0);
  // (first-level node, its candidate assignment) pairs, each a restart of the whole tree.
  std::vector<std::pair<int, std::vector<int>>> restarts;
  std::vector<Eigen::Vector2d> positions(n, Eigen::Vector2d::Zero());
  // The root's children: its decision nodes, and (one checkpoint) its final outcomes, whose
  // assignment likewise only wins with the root's waypoints moved for it.
  const BeliefNode& root = tree.node(0);
  auto first_level = [&](const BeliefNode& node) {
    return node.probability > 0.0 &&
           (node.kind == NodeKind::kDecision || node.kind == NodeKind::kFinal);
  };
  // The budget check first, from the count alone: making every child's assignments costs
  // more than the search itself when it is skipped (12 robots x 1 checkpoint: 4,096 outcomes).
  std::size_t planned = 0;
  for (int id = root.first_child; id < root.first_child + root.num_children; ++id) {
    const BeliefNode& node = tree.node(id);
    if (!first_level(node)) continue;
    planned += static_cast<std::size_t>(CountCandidateAssignments(
        Count(node.alive), std::popcount(tree.OpenDestinations(id)), options.max_subtree_starts));
  }
  if (planned * tree.decision_nodes().size() > kMaxJointWork) return value;
  for (int id = root.first_child; id < root.first_child + root.num_children; ++id) {
    const BeliefNode& node = tree.node(id);
    if (!first_level(node)) continue;
    if (stats->OutOfTime()) return value;
    for (int i = 0; i < n; ++i) {
      if (Contains(node.alive, i)) positions[i] = PositionAt(scenario, tree, pt->policy, id, i);
    }
    for (std::vector<int>& target :
         CandidateAssignments(scenario, node.alive, positions, tree.OpenDestinations(id),
                              options.max_subtree_starts)) {
      restarts.emplace_back(id, std::move(target));
    }
  }
  // Each restart alternates the whole tree: bounded by restarts x decision nodes, so that it
  // stays a fraction of the subtree search (four robots at k = 4 would need 44 restarts of
  // 200 decision nodes; their subtree search still runs).
  if (restarts.size() * tree.decision_nodes().size() > kMaxJointWork) return value;
  std::vector<Policy> candidates(restarts.size(), pt->policy);
  std::vector<double> values(restarts.size(), -INFINITY);
  std::vector<SolveStats> candidate_stats(restarts.size(), SolveStats{.stop = stats->stop});
  std::vector<int> candidate_rounds(restarts.size(), 0);
  // A restart only has to show which choices win: it alternates without enumerating the lone
  // survivors' choices, for a few rounds, to a looser tolerance (as the subtree search does),
  // and the winner is polished with the full options. With every restart fully alternated, 8
  // robots x 1 checkpoint took 115,328 continuous solves, nearly all of them here.
  const Planner::Options quick = QuickRestartOptions(options);
  ParallelFor(static_cast<int>(restarts.size()), ThreadCount(options.num_threads), [&](int c) {
    if (candidate_stats[c].OutOfTime()) return;
    const Scope below = ScopeOf(tree, restarts[c].first);
    HeadStraight(scenario, tree, below, restarts[c].second, &candidates[c]);
    if (!Repair(scenario, tree, below, &candidates[c])) return;
    bool converged = false;
    values[c] = Alternate(scenario, quick, &restarts[c].second, tree, &candidates[c],
                          &candidate_stats[c], &candidate_rounds[c], &converged, whole,
                          /*search_lone=*/false, &below.outcomes);
  });
  // Quick values are a little short of the polished ones: the plan's own value is compared
  // after polishing.
  const int best = BestRestart(values, candidate_stats, candidate_rounds,
                               std::numeric_limits<double>::lowest(), stats, rounds);
  if (best < 0 || stats->OutOfTime()) return value;
  Policy polished = std::move(candidates[best]);
  bool converged = false;
  const double polished_value =
      Alternate(scenario, options, nullptr, tree, &polished, stats, rounds, &converged, whole);
  if (!(polished_value > value + kMinSubtreeGain * std::max(1.0, std::abs(value)))) return value;
  pt->policy = std::move(polished);
  return polished_value;
}

}  // namespace hedge::internal
