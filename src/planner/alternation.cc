#include "planner/alternation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include "hedge/baselines.h"
#include "model/policy_rules.h"

namespace hedge::internal {

std::vector<std::vector<int>> LoneOutcomesOf(const BeliefTree& tree, const Scope& scope) {
  std::vector<std::vector<int>> lone(tree.num_robots());
  const auto& outcomes = tree.outcome_nodes();
  for (const int o : scope.outcomes) {
    const BeliefNode& node = tree.node(outcomes[o]);
    if (node.parent >= 0 && node.kind == NodeKind::kLoneSurvivor &&
        tree.OpenDestinations(node.id) != 0) {
      for (int i = 0; i < tree.num_robots(); ++i) {
        if (Contains(node.alive, i)) lone[i].push_back(o);
      }
    }
  }
  return lone;
}

std::vector<RobotScope> RobotScopesOf(const Scenario& scenario, const BeliefTree& tree,
                                      const Policy& policy, const Scope& scope) {
  std::vector<std::vector<int>> lone = LoneOutcomesOf(tree, scope);
  std::vector<RobotScope> robots(scenario.num_robots());
  for (int i = 0; i < scenario.num_robots(); ++i) {
    robots[i].free = FreeWaypointsOf(scenario, tree, policy, {i}, scope);
    robots[i].lone = std::move(lone[i]);
  }
  return robots;
}

namespace {

// A bounded search over one robot's lone-survivor choices (instead of every combination):
// the given choices, every "d_a before checkpoint j, d_b from it on" pattern (uniform ones
// included), then single changes from the best until none helps. Lone outcomes near in time
// see the robot near the same place, so their best choices come in runs; the single changes
// catch what breaks a run. At most m + J m (m - 1) + 2 L (m - 1) solves for L lone outcomes
// at J checkpoints and m destinations (the exhaustive search needs m^L).
void SearchLoneChoices(const Scenario& scenario, const BeliefTree& tree,
                       const Planner::Options& options, int robot, const Scope& scope,
                       const FreeWaypoints& free, const std::vector<int>& lone,
                       const std::vector<std::vector<int>>& open, Choices* choices, Policy* policy,
                       SolveStats* stats) {
  const int n = scenario.num_robots();
  const int m = scenario.num_destinations();
  std::vector<int> given(lone.size()), when(lone.size());
  std::vector<int> checkpoints;
  for (std::size_t l = 0; l < lone.size(); ++l) {
    given[l] = choices->destination[lone[l] * n + robot];
    when[l] = tree.node(tree.outcome_nodes()[lone[l]]).checkpoint;
    checkpoints.push_back(when[l]);
  }
  std::sort(checkpoints.begin(), checkpoints.end());
  checkpoints.erase(std::unique(checkpoints.begin(), checkpoints.end()), checkpoints.end());
  auto is_open = [&](std::size_t l, int d) {
    return std::find(open[l].begin(), open[l].end(), d) != open[l].end();
  };
  std::vector<std::vector<int>> patterns = {given};
  for (int a = 0; a < m; ++a) {
    for (int b = 0; b < m; ++b) {
      // a == b: the uniform pattern, once.
      for (std::size_t j = 0; j < (a == b ? 1 : checkpoints.size()); ++j) {
        std::vector<int> pattern(lone.size());
        for (std::size_t l = 0; l < lone.size(); ++l) {
          const int d = a != b && when[l] < checkpoints[j] ? a : b;
          pattern[l] = is_open(l, d) ? d : given[l];
        }
        if (std::find(patterns.begin(), patterns.end(), pattern) == patterns.end()) {
          patterns.push_back(std::move(pattern));
        }
      }
    }
  }
  const Policy start = *policy;
  Choices trial = *choices;
  // Patterns are compared by screening solves; the best one is solved fully at the end.
  const Planner::Options screening = ScreeningOptions(options);
  auto solve = [&](const std::vector<int>& pattern, const Policy& from, Policy* out,
                   const Planner::Options& with) {
    for (std::size_t l = 0; l < lone.size(); ++l)
      trial.destination[lone[l] * n + robot] = pattern[l];
    *out = from;
    return SolveFixedChoices(scenario, tree, with, trial, free, scope, out, stats);
  };
  double best_value = -INFINITY;
  std::vector<int> best = given;
  Policy best_policy = start, candidate;
  for (const std::vector<int>& pattern : patterns) {
    if (stats->OutOfTime()) break;
    const double value = solve(pattern, start, &candidate, screening);
    if (value > best_value) {
      best_value = value;
      best = pattern;
      best_policy = candidate;
    }
  }
  for (int pass = 0; pass < 2; ++pass) {
    bool improved = false;
    for (std::size_t l = 0; l < lone.size() && !stats->OutOfTime(); ++l) {
      for (const int d : open[l]) {
        if (d == best[l]) continue;
        std::vector<int> pattern = best;
        pattern[l] = d;
        const double value = solve(pattern, best_policy, &candidate, screening);
        if (value > best_value + 1e-12 * std::max(1.0, std::abs(best_value))) {
          best_value = value;
          best = std::move(pattern);
          best_policy = candidate;
          improved = true;
        }
      }
    }
    if (!improved) break;
  }
  if (!stats->OutOfTime()) solve(best, best_policy, &best_policy, options);
  for (std::size_t l = 0; l < lone.size(); ++l) choices->destination[lone[l] * n + robot] = best[l];
  *policy = std::move(best_policy);
}

}  // namespace

Planner::Options ScreeningOptions(const Planner::Options& options) {
  constexpr double kScreeningTolerance = 1e-10;
  constexpr int kScreeningIterations = 100;
  Planner::Options screening = options;
  screening.max_enumerated_choices = 1;
  screening.function_tolerance = std::max(options.function_tolerance, kScreeningTolerance);
  screening.max_lbfgs_iterations = std::min(options.max_lbfgs_iterations, kScreeningIterations);
  return screening;
}

void ImproveRobot(const Scenario& scenario, const BeliefTree& tree, const Planner::Options& options,
                  int robot, const RobotScope& mine, const Scope& scope, Choices* choices,
                  Policy* policy, SolveStats* stats, bool search_lone) {
  const int n = scenario.num_robots();
  const FreeWaypoints& free = mine.free;
  if (free.index.empty()) return;
  const std::vector<int>& lone = mine.lone;
  // Each lone outcome's choices: its open destinations.
  std::vector<std::vector<int>> open(lone.size());
  std::int64_t combinations = 1;
  for (std::size_t l = 0; l < lone.size(); ++l) {
    const DestinationSet set = tree.OpenDestinations(tree.outcome_nodes()[lone[l]]);
    for (int d = 0; d < scenario.num_destinations(); ++d) {
      if (Contains(set, d)) open[l].push_back(d);
    }
    if (scenario.robots_may_idle) open[l].push_back(-1);  // idling is a choice too
    if (combinations <= options.max_enumerated_choices) {
      combinations *= static_cast<std::int64_t>(open[l].size());
    }
  }
  if (combinations > options.max_enumerated_choices) {
    if (search_lone && !lone.empty() &&
        static_cast<int>(lone.size()) <= options.max_lone_search_outcomes) {
      SearchLoneChoices(scenario, tree, options, robot, scope, free, lone, open, choices, policy,
                        stats);
    } else {
      SolveFixedChoices(scenario, tree, options, *choices, free, scope, policy, stats);
    }
    return;
  }
  // Only this robot's free waypoints and its lone outcomes' choices change: those are saved
  // and restored, not the whole policy and choices (the subtree search calls this in scopes
  // far smaller than the tree; whole copies made 8 robots x 2 checkpoints mostly memmove).
  std::vector<Eigen::Vector2d> start_x(free.index.size());
  for (std::size_t v = 0; v < free.index.size(); ++v) start_x[v] = policy->waypoints[free.index[v]];
  std::vector<int> given(lone.size());
  for (std::size_t l = 0; l < lone.size(); ++l)
    given[l] = choices->destination[lone[l] * n + robot];
  auto set_lone = [&](const std::vector<int>& picks) {
    for (std::size_t l = 0; l < lone.size(); ++l)
      choices->destination[lone[l] * n + robot] = picks[l];
  };
  auto set_x = [&](const std::vector<Eigen::Vector2d>& x) {
    for (std::size_t v = 0; v < free.index.size(); ++v) policy->waypoints[free.index[v]] = x[v];
  };
  // Every combination starts from the same waypoints, so only its lone outcomes' terms differ:
  // the rest (with one checkpoint, 2^(n-1) outcomes against one lone one) is built once.
  set_lone(std::vector<int>(lone.size(), -1));
  const std::vector<Term> shared = TermsOf(scenario, tree, *policy, *choices, free, scope);
  const Scope lone_scope{.decision_nodes = {}, .outcomes = lone};  // no finish terms again
  double best_value = -INFINITY;
  std::vector<int> best_pick = given, pick(lone.size());
  std::vector<Eigen::Vector2d> best_x = start_x;
  std::vector<int> digit(lone.size(), 0);
  for (std::int64_t c = 0; c < combinations && !stats->OutOfTime(); ++c) {
    for (std::size_t l = 0; l < lone.size(); ++l) pick[l] = open[l][digit[l]];
    set_lone(pick);
    set_x(start_x);
    std::vector<Term> terms = shared;
    for (const Term& term : TermsOf(scenario, tree, *policy, *choices, free, lone_scope))
      terms.push_back(term);
    const double value = SolveTerms(options, free, std::move(terms), policy, stats);
    if (value > best_value) {
      best_value = value;
      best_pick = pick;
      for (std::size_t v = 0; v < free.index.size(); ++v)
        best_x[v] = policy->waypoints[free.index[v]];
    }
    for (std::size_t l = 0; l < lone.size() && ++digit[l] == static_cast<int>(open[l].size());
         ++l) {
      digit[l] = 0;
    }
  }
  set_x(best_x);
  set_lone(best_pick);
}

namespace {

// A key's entry for a non-root node: who is alive, and who finished in the interval to it.
RobotSet KeyEntry(const BeliefTree& tree, const BeliefNode& child) {
  return child.alive | (child.finished & ~tree.node(child.parent).finished);
}

}  // namespace

std::vector<RobotSet> KeyOf(const BeliefTree& tree, int node) {
  std::vector<RobotSet> key;
  for (int id = node; tree.node(id).parent >= 0; id = tree.node(id).parent)
    key.push_back(KeyEntry(tree, tree.node(id)));
  std::reverse(key.begin(), key.end());
  return key;
}

std::vector<FinishOrder> OrdersAt(const BeliefTree& tree, int node) {
  std::vector<FinishOrder> orders;
  for (int i = 0; i < tree.num_robots(); ++i) {
    if (Contains(tree.node(node).finishing, i))
      orders.push_back({i, tree.FinishDestination(node, i)});
  }
  return orders;
}

OrdersByKey OrdersOf(const BeliefTree& tree) {
  OrdersByKey orders;
  for (int id : tree.decision_nodes()) {
    if (tree.node(id).finishing != 0) orders[KeyOf(tree, id)] = OrdersAt(tree, id);
  }
  return orders;
}

bool Repair(const Scenario& scenario, const BeliefTree& tree, const Scope& scope, Policy* policy) {
  const int n = scenario.num_robots();
  struct Disc {
    Eigen::Vector2d center;
    double radius;
  };
  std::vector<Disc> discs;
  for (int id : scope.decision_nodes) {
    const BeliefNode& node = tree.node(id);
    for (int i = 0; i < n; ++i) {
      if (!Contains(node.alive, i) || Contains(node.finishing, i)) continue;
      discs = {{PositionAt(scenario, tree, *policy, id, i), ReachRadius(scenario, tree, id, i)}};
      for (int c = node.first_child; c < node.first_child + node.num_children; ++c) {
        if (tree.node(c).kind == NodeKind::kDecision && Contains(tree.node(c).finishing, i)) {
          discs.push_back({scenario.destinations[tree.FinishDestination(c, i)].position,
                           ReachRadius(scenario, tree, c, i)});
        }
      }
      Eigen::Vector2d& w = policy->waypoint(node.decision_index, i);
      for (int sweep = 0; sweep < 200; ++sweep) {
        bool inside = true;
        for (const Disc& disc : discs) {
          const Eigen::Vector2d delta = w - disc.center;
          const double distance = delta.norm();
          // Within rounding counts as inside: a projection lands there, not always on or
          // inside the circle, and would otherwise be repeated every sweep.
          if (distance > disc.radius + ReachTolerance(w, disc.center)) {
            inside = false;
            w = disc.center + delta * (disc.radius / distance);
          }
        }
        if (inside) break;
      }
      for (const Disc& disc : discs) {
        if ((w - disc.center).norm() > disc.radius + ReachTolerance(w, disc.center)) return false;
      }
    }
  }
  return true;
}

void CarriedMoves(const Scenario& scenario, const BeliefTree& tree, const BeliefNode& node,
                  const std::vector<Eigen::Vector2d>& positions,
                  const std::vector<Eigen::Vector2d>& targets,
                  const std::vector<FinishOrder>* wanted, std::vector<Move>& moves) {
  DestinationSet taken = node.closed;
  for (int i = 0; i < tree.num_robots(); ++i) {
    if (!Contains(node.alive, i)) continue;
    const double radius = ReachRadius(scenario, tree, node.id, i);
    const Eigen::Vector2d step = targets[i] - positions[i];
    moves[i].waypoint = step.norm() <= radius
                            ? targets[i]
                            : Eigen::Vector2d(positions[i] + step * (radius / step.norm()));
    if (!wanted) continue;
    for (const FinishOrder& order : *wanted) {
      if (order.robot != i || Contains(taken, order.destination)) continue;
      if ((scenario.destinations[order.destination].position - positions[i]).norm() <= radius) {
        moves[i].finish_destination = order.destination;
        taken |= DestinationSet{1} << order.destination;
      }
    }
  }
}

void SetLastOrders(const Scenario& scenario, int id, const std::vector<FinishOrder>& wanted,
                   PolicyTree* pt) {
  const int n = scenario.num_robots();
  const BeliefNode& node = pt->tree.node(id);
  std::vector<Eigen::Vector2d> positions(n, Eigen::Vector2d::Zero()), targets(positions);
  for (int i = 0; i < n; ++i) {
    if (!Contains(node.alive, i)) continue;
    positions[i] = PositionAt(scenario, pt->tree, pt->policy, id, i);
    targets[i] = pt->policy.waypoint(node.decision_index, i);
  }
  std::vector<Move> moves(n);
  CarriedMoves(scenario, pt->tree, node, positions, targets, &wanted, moves);
  std::vector<FinishOrder> orders;
  for (int i = 0; i < n; ++i) {
    if (Contains(node.alive, i) && moves[i].finish_destination >= 0)
      orders.push_back({i, moves[i].finish_destination});
  }
  pt->tree.SetLastFinishOrders(id, orders);
  // As BuildPolicy records them: a finisher's entry is its destination.
  for (int i = 0; i < n; ++i) {
    if (!Contains(node.alive, i)) continue;
    pt->policy.waypoint(node.decision_index, i) =
        moves[i].finish_destination >= 0
            ? scenario.destinations[moves[i].finish_destination].position
            : moves[i].waypoint;
  }
}

namespace {

// Rebuild's work, for the whole tree (root 0) or below decision node `root` of `from`.
PolicyTree RebuildFrom(const Scenario& scenario, const Planner::Options& options,
                       const PolicyTree& from, const OrdersByKey& orders, int root) {
  // The old tree's node with the same key as each new decision node (-1: none), found from the
  // parent's counterpart, since parents are decided first: keys of whole paths, built and
  // compared at every node, made this quadratic in the depth (k = 1,024 two robots: a tenth of
  // the plan). Below a node, only its subtree's nodes and orders are looked at, so that a
  // subtree's rebuild costs in proportion to it.
  const Scope old_scope = root == 0 ? Scope{} : ScopeOf(from.tree, root);
  const std::vector<int>& old_decisions =
      root == 0 ? from.tree.decision_nodes() : old_scope.decision_nodes;
  std::unordered_map<std::uint64_t, int> old_children;  // (old parent, key entry) -> old child
  old_children.reserve(old_decisions.size());
  for (int id : old_decisions) {
    const BeliefNode& node = from.tree.node(id);
    if (id == root || node.parent < 0) continue;
    old_children.emplace(
        std::uint64_t{static_cast<std::uint32_t>(node.parent)} << 32 | KeyEntry(from.tree, node),
        id);
  }
  // By new node: its old counterpart and its key's trie node (-1: none).
  const std::size_t size = root == 0 ? from.tree.num_nodes() : 4 * old_decisions.size() + 1;
  std::vector<int> counterpart(size, -1), trie_at(size, -1);
  // The wanted orders' keys (after the root's) as a trie, walked like the counterparts: KeyOf
  // and a map lookup at every node were most of a rebuild, and the finish-order search
  // rebuilds once a trial.
  std::unordered_map<std::uint64_t, int> trie_children;  // (trie node, key entry) -> trie node
  std::vector<const std::vector<FinishOrder>*> trie_orders = {nullptr};  // 0: the root's key
  const std::vector<RobotSet> prefix = root == 0 ? std::vector<RobotSet>{} : KeyOf(from.tree, root);
  // Keys that extend `prefix` follow it in the map's (lexicographic) order.
  for (auto it = orders.lower_bound(prefix);
       it != orders.end() && it->first.size() >= prefix.size() &&
       std::equal(prefix.begin(), prefix.end(), it->first.begin());
       ++it) {
    int at = 0;
    for (auto entry = it->first.begin() + static_cast<std::ptrdiff_t>(prefix.size());
         entry != it->first.end(); ++entry) {
      const auto [child, added] =
          trie_children.try_emplace(std::uint64_t{static_cast<std::uint32_t>(at)} << 32 | *entry,
                                    static_cast<int>(trie_orders.size()));
      if (added) trie_orders.push_back(nullptr);
      at = child->second;
    }
    trie_orders[at] = &it->second;
  }
  std::vector<Eigen::Vector2d> targets(scenario.num_robots());
  const MoveRule rule = [&](const BeliefTree& tree, const BeliefNode& node,
                            const std::vector<Eigen::Vector2d>& positions,
                            std::vector<Move>& moves) {
    if (node.id >= static_cast<int>(counterpart.size())) {
      counterpart.resize(2 * node.id + 1, -1);
      trie_at.resize(2 * node.id + 1, -1);
    }
    int old = -1;  // the roots: `root`, or the old root if it is a decision node
    if (node.parent < 0) old = root > 0 || from.tree.node(0).decision_index >= 0 ? root : -1;
    int at = node.parent < 0 ? 0 : -1;
    if (node.parent >= 0) {
      const std::uint64_t entry = KeyEntry(tree, node);
      if (counterpart[node.parent] >= 0) {
        const auto child = old_children.find(
            std::uint64_t{static_cast<std::uint32_t>(counterpart[node.parent])} << 32 | entry);
        if (child != old_children.end()) old = child->second;
      }
      if (trie_at[node.parent] >= 0) {
        const auto child = trie_children.find(
            std::uint64_t{static_cast<std::uint32_t>(trie_at[node.parent])} << 32 | entry);
        if (child != trie_children.end()) at = child->second;
      }
    }
    counterpart[node.id] = old;
    trie_at[node.id] = at;
    const std::vector<FinishOrder>* wanted = at >= 0 ? trie_orders[at] : nullptr;
    for (int i = 0; i < tree.num_robots(); ++i) {
      targets[i] = old >= 0 && Contains(from.tree.node(old).alive, i)
                       ? from.policy.waypoint(from.tree.node(old).decision_index, i)
                       : positions[i];
    }
    CarriedMoves(scenario, tree, node, positions, targets, wanted, moves);
  };
  return root == 0 ? BuildPolicy(scenario, options.tree, rule)
                   : BuildPolicyBelow(scenario, options.tree, from.tree.node(root), rule);
}

}  // namespace

PolicyTree Rebuild(const Scenario& scenario, const Planner::Options& options,
                   const PolicyTree& from, const OrdersByKey& orders) {
  return RebuildFrom(scenario, options, from, orders, 0);
}

PolicyTree RebuildBelow(const Scenario& scenario_below, const Planner::Options& options,
                        const PolicyTree& from, const OrdersByKey& orders, int node) {
  return RebuildFrom(scenario_below, options, from, orders, node);
}

Scenario ScenarioBelow(const Scenario& scenario, const PolicyTree& pt, int node) {
  Scenario below = scenario;
  for (int i = 0; i < scenario.num_robots(); ++i) {
    if (Contains(pt.tree.node(node).alive, i))
      below.robots[i].start = PositionAt(scenario, pt.tree, pt.policy, node, i);
  }
  return below;
}

std::vector<Eigen::Vector2d> ScopeWaypoints(const BeliefTree& tree, const Policy& policy,
                                            const Scope& scope) {
  std::vector<Eigen::Vector2d> saved;
  saved.reserve(scope.decision_nodes.size() * policy.num_robots);
  for (const int id : scope.decision_nodes) {
    for (int i = 0; i < policy.num_robots; ++i)
      saved.push_back(policy.waypoint(tree.node(id).decision_index, i));
  }
  return saved;
}

void SetScopeWaypoints(const BeliefTree& tree, const std::vector<Eigen::Vector2d>& saved,
                       const Scope& scope, Policy* policy) {
  std::size_t next = 0;
  for (const int id : scope.decision_nodes) {
    for (int i = 0; i < policy->num_robots; ++i)
      policy->waypoint(tree.node(id).decision_index, i) = saved[next++];
  }
}

namespace {

// Whether two sets of choices agree at the scope's outcomes (the only ones a call reads).
bool SameScopeChoices(const Choices& a, const Choices& b, const Scope& scope, int n) {
  for (const int o : scope.outcomes) {
    const auto at = a.destination.begin() + static_cast<std::ptrdiff_t>(o) * n;
    if (!std::equal(at, at + n, b.destination.begin() + static_cast<std::ptrdiff_t>(o) * n))
      return false;
  }
  return true;
}

// The first round's choices at the final outcomes: each survivor takes its destination in
// `held` (one per robot, -1 for none) wherever those destinations are all open.
void HoldAssignment(const BeliefTree& tree, const Scope& scope, const std::vector<int>& held,
                    const std::vector<int>* held_outcomes, Choices* choices) {
  const int n = tree.num_robots();
  const auto& outcomes = tree.outcome_nodes();
  for (const int o : held_outcomes ? *held_outcomes : scope.outcomes) {
    const BeliefNode& node = tree.node(outcomes[o]);
    if (node.kind != NodeKind::kFinal) continue;
    bool usable = true;  // the held destinations must be open and given to survivors only
    for (int i = 0; i < n; ++i) {
      if (Contains(node.alive, i) && held[i] >= 0)
        usable = usable && !Contains(node.closed, held[i]);
    }
    if (!usable) continue;
    for (int i = 0; i < n; ++i) {
      if (Contains(node.alive, i)) choices->destination[o * n + i] = held[i];
    }
  }
}

// Whether the next round would solve this round's problems again: `choices` (derived after
// the round) the same as `used`, and the same report chances as at the positions each robot's
// solve started from (`before`, put back for the moment). The reports, a pass over the whole
// scope, are only compared when the choices are the same.
bool SameProblems(const Scenario& scenario, const BeliefTree& tree, const Choices& choices,
                  const Scope& scope, const Choices& used,
                  const std::vector<Eigen::Vector2d>& before, Policy* policy,
                  std::array<std::vector<double>, 2>* reports) {
  if (!SameScopeChoices(choices, used, scope, scenario.num_robots())) return false;
  const std::vector<Eigen::Vector2d> after = ScopeWaypoints(tree, *policy, scope);
  SetScopeWaypoints(tree, before, scope, policy);
  ReportsOf(scenario, tree, *policy, choices, scope, &(*reports)[0]);
  SetScopeWaypoints(tree, after, scope, policy);
  ReportsOf(scenario, tree, *policy, choices, scope, &(*reports)[1]);
  return (*reports)[0] == (*reports)[1];
}

// The storage of Alternate's choices: the whole tree's, of which a call reads and writes its
// scope's only. Kept per thread (moved out, so a nested call would get its own): allocating and
// clearing 590,490 of them (10 robots x 2 checkpoints) for each of 1,013 first-level subtrees
// took a tenth of the plan.
struct AlternationChoices {
  Choices choices;  // as the round uses them
  Choices derived;  // as the evaluator derives them after the round
};

}  // namespace

double Alternate(const Scenario& scenario, const Planner::Options& options,
                 const std::vector<int>* held, const BeliefTree& tree, Policy* policy,
                 SolveStats* stats, int* rounds, bool* converged, const Scope& scope,
                 bool search_lone, const std::vector<int>* held_outcomes) {
  const int n = scenario.num_robots();
  thread_local AlternationChoices kept;
  AlternationChoices storage = std::move(kept);
  Choices& choices = storage.choices;
  EvaluateRequest derive;
  derive.chosen = &choices;
  derive.only_decision_nodes = &scope.decision_nodes;
  derive.only_outcomes = &scope.outcomes;
  double value = EvaluatePolicy(scenario, tree, *policy, derive);
  // Holding an assignment in the first round may lose value; the start itself is kept if
  // nothing beats it.
  const std::vector<Eigen::Vector2d> start = ScopeWaypoints(tree, *policy, scope);
  const double start_value = value;
  if (held) HoldAssignment(tree, scope, *held, held_outcomes, &choices);
  *converged = false;
  EvaluateRequest derive_after = derive;
  derive_after.chosen = &storage.derived;
  Choices given;  // the round's choices before its solves, kept while the lone search runs
  std::array<std::vector<double>, 2> reports;  // SameProblems' storage, kept between rounds
  const std::vector<RobotScope> robot_scopes = RobotScopesOf(scenario, tree, *policy, scope);
  for (int round = 0; round < options.max_alternations && !stats->OutOfTime(); ++round) {
    ++*rounds;
    const std::vector<Eigen::Vector2d> before = ScopeWaypoints(tree, *policy, scope);
    const int unconverged_before = stats->unconverged;
    if (search_lone) given = choices;
    for (int i = 0; i < n && !stats->OutOfTime(); ++i) {
      ImproveRobot(scenario, tree, options, i, robot_scopes[i], scope, &choices, policy, stats,
                   search_lone);
    }
    // Stopped during the round: the policy `value` was evaluated at is kept, without the passes
    // over the tree that judging the round's moves takes (tens of ms at 10^5 nodes).
    if (stats->OutOfTime()) {
      SetScopeWaypoints(tree, before, scope, policy);
      break;
    }
    // `choices` are now as used (enumeration may have changed them). The lone search costs
    // hundreds of solves a round; once it keeps every choice the round derived, the later
    // rounds' small moves are what plain alternation re-derives.
    if (search_lone && SameScopeChoices(choices, given, scope, n)) search_lone = false;
    if (!Repair(scenario, tree, scope, policy)) {
      SetScopeWaypoints(tree, before, scope, policy);  // keep the drivable policy
      *converged = true;
      break;
    }
    const double improved = EvaluatePolicy(scenario, tree, *policy, derive_after);
    // Only a fixed point if the solves reached their optima (a solve cut short would go on
    // from where it stopped) and the next round's problems are this round's.
    const bool same_problems =
        stats->unconverged == unconverged_before &&
        SameProblems(scenario, tree, storage.derived, scope, choices, before, policy, &reports);
    if (improved < value && !held) {
      SetScopeWaypoints(tree, before, scope, policy);  // the choices are not needed any more
      *converged = true;
      break;
    }
    std::swap(choices, storage.derived);  // the next round uses what this one derived
    const bool stalled = improved <= value + 1e-12 * std::max(1.0, std::abs(value));
    value = improved;
    if ((round > 0 && stalled) || same_problems) {
      *converged = true;
      break;
    }
    held = nullptr;
  }
  // `value` is always the current policy's: every exit above either evaluated it last or
  // restored the policy it had evaluated.
  constexpr std::size_t kKeptChoices = std::size_t{1} << 21;  // 8 MB each
  if (choices.destination.size() <= kKeptChoices) kept = std::move(storage);
  if (value < start_value) {
    SetScopeWaypoints(tree, start, scope, policy);
    return start_value;
  }
  return value;
}

}  // namespace hedge::internal
