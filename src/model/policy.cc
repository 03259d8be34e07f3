#include "hedge/policy.h"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>

#include <fmt/format.h>

#include "model/policy_rules.h"

namespace hedge {

Eigen::Vector2d PositionAt(const Scenario& scenario, const BeliefTree& tree, const Policy& policy,
                           int node, int robot) {
  const int parent = tree.node(node).parent;
  if (parent < 0) return scenario.robots[robot].start;
  return policy.waypoint(tree.node(parent).decision_index, robot);
}

double ReachRadius(const Scenario& scenario, const BeliefTree& tree, int node, int robot) {
  const int j = tree.node(node).checkpoint;
  return scenario.robots[robot].speed *
         (scenario.CheckpointTime(j + 1) - scenario.CheckpointTime(j));
}

bool PolicyFits(const Scenario& scenario, const BeliefTree& tree, const Policy& policy,
                std::string* why) {
  auto fail = [why](std::string message) {
    if (why != nullptr) *why = std::move(message);
    return false;
  };
  const int n = scenario.num_robots();
  const int m = scenario.num_destinations();
  if (tree.num_robots() != n || tree.num_destinations() != m) {
    return fail(
        fmt::format("the tree has {} robots and {} destinations; the scenario has {} and {}",
                    tree.num_robots(), tree.num_destinations(), n, m));
  }
  const int k = scenario.num_checkpoints();
  for (const BeliefNode& node : tree.nodes()) {
    if (node.checkpoint < 0 || node.checkpoint > k ||
        (node.kind == NodeKind::kDecision && node.checkpoint >= k)) {
      return fail(
          fmt::format("tree node {} is at checkpoint {}, but the scenario has {} checkpoints",
                      node.id, node.checkpoint, k));
    }
  }
  const std::size_t num_waypoints = static_cast<std::size_t>(tree.num_decision_nodes()) * n;
  if (policy.num_robots != n || policy.waypoints.size() != num_waypoints) {
    return fail(fmt::format(
        "policy.num_robots = {} with {} waypoints; the tree needs {} robots and {} waypoints",
        policy.num_robots, policy.waypoints.size(), n, num_waypoints));
  }
  if (policy.routes.empty()) return true;
  const auto& outcomes = tree.outcome_nodes();
  if (policy.routes.size() != outcomes.size() * n) {
    return fail(fmt::format("policy.routes has {} entries; the tree needs 0 or {}",
                            policy.routes.size(), outcomes.size() * n));
  }
  for (std::size_t o = 0; o < outcomes.size(); ++o) {
    const BeliefNode& node = tree.node(outcomes[o]);
    const DestinationSet open = tree.OpenDestinations(node.id);
    DestinationSet used = 0;
    for (int i = 0; i < n; ++i) {
      const int d = policy.routes[o * n + i];
      if (d == -1) continue;
      if (!Contains(node.alive, i) || d < 0 || d >= m || !Contains(open, d) || Contains(used, d)) {
        return fail(fmt::format(
            "policy.routes[{}] = {} at outcome node {}: must be -1, or for an alive robot a "
            "destination open there and taken by one robot only",
            o * n + i, d, node.id));
      }
      used |= DestinationSet{1} << d;
    }
  }
  return true;
}

double DrivingSlack(const Policy& policy) {
  double scale = 1.0;
  for (const Eigen::Vector2d& w : policy.waypoints)
    scale = std::max(scale, w.cwiseAbs().maxCoeff());
  return std::max(1e-6, 1e-9 * scale);
}

bool IsDrivable(const Scenario& scenario, const BeliefTree& tree, const Policy& policy,
                std::string* why, double tolerance) {
  if (std::string mismatch; !PolicyFits(scenario, tree, policy, &mismatch)) {
    throw std::invalid_argument("IsDrivable: " + mismatch);
  }
  std::vector<std::string> problems;
  for (int id : tree.decision_nodes()) {
    const BeliefNode& node = tree.node(id);
    for (int i = 0; i < scenario.num_robots(); ++i) {
      if (!Contains(node.alive, i)) continue;
      const Eigen::Vector2d from = PositionAt(scenario, tree, policy, id, i);
      const int finish = tree.FinishDestination(id, i);
      const Eigen::Vector2d to = finish >= 0 ? scenario.destinations[finish].position
                                             : policy.waypoint(node.decision_index, i);
      const double step = (to - from).norm();
      const double radius = ReachRadius(scenario, tree, id, i);
      if (!(step <= radius + tolerance)) {
        problems.push_back(fmt::format(
            "node {}: robot {} {} {} away but can reach only {}", id, scenario.robots[i].name,
            finish >= 0 ? "is sent to finish at a destination" : "moves to a waypoint", step,
            radius));
      }
    }
  }
  if (why) *why = fmt::format("{}", fmt::join(problems, "\n"));
  return problems.empty();
}

namespace {

// One decision node of BuildPolicy and PolicyOnTree: the rule's moves from where the alive
// robots are (their parent's waypoints, already decided), checked against their reach and
// written into the policy; returns the node's finish orders.
std::vector<FinishOrder> DecideNode(const Scenario& scenario, const BeliefTree& tree,
                                    const BeliefNode& node, const MoveRule& rule,
                                    std::vector<Eigen::Vector2d>& positions,
                                    std::vector<Move>& moves, Policy& policy) {
  const int n = scenario.num_robots();
  for (int i = 0; i < n; ++i) {
    if (!Contains(node.alive, i)) continue;
    positions[i] = node.parent < 0 ? scenario.robots[i].start
                                   : policy.waypoint(tree.node(node.parent).decision_index, i);
  }
  std::fill(moves.begin(), moves.end(), Move{});
  rule(tree, node, positions, moves);
  policy.waypoints.resize(static_cast<std::size_t>(node.decision_index + 1) * n,
                          Eigen::Vector2d::Zero());
  std::vector<FinishOrder> orders;
  for (int i = 0; i < n; ++i) {
    if (!Contains(node.alive, i)) continue;
    const Move& move = moves[i];
    const double radius = ReachRadius(scenario, tree, node.id, i);
    const Eigen::Vector2d to = move.finish_destination >= 0
                                   ? scenario.destinations.at(move.finish_destination).position
                                   : move.waypoint;
    if (!((to - positions[i]).norm() <= radius + ReachTolerance(to, positions[i]))) {
      throw std::invalid_argument(
          fmt::format("BuildPolicy: at node {} robot {} is sent {} away but can reach only {}",
                      node.id, scenario.robots[i].name, (to - positions[i]).norm(), radius));
    }
    // A finisher's entry records its destination, so that positions below stay defined.
    policy.waypoint(node.decision_index, i) = to;
    if (move.finish_destination >= 0) orders.push_back({i, move.finish_destination});
  }
  return orders;
}

}  // namespace

namespace {

// BuildPolicy with the tree built by `build` (from the root or below a knowledge state).
template <typename BuildTree>
PolicyTree BuildPolicyWith(const Scenario& scenario, const MoveRule& rule, BuildTree&& build) {
  const int n = scenario.num_robots();
  Policy policy;
  policy.num_robots = n;
  std::vector<Eigen::Vector2d> positions(n, Eigen::Vector2d::Zero());
  std::vector<Move> moves(n);
  // The tree calls this at every decision node, parents first, so the positions at the node
  // (its parent's waypoints) are already decided.
  auto finish_rule = [&](const BeliefTree& partial, const BeliefNode& node) {
    return DecideNode(scenario, partial, node, rule, positions, moves, policy);
  };
  BeliefTree tree = build(finish_rule);
  policy.waypoints.resize(static_cast<std::size_t>(tree.num_decision_nodes()) * n,
                          Eigen::Vector2d::Zero());
  return {std::move(tree), std::move(policy)};
}

}  // namespace

PolicyTree BuildPolicy(const Scenario& scenario, const BeliefTree::Options& options,
                       const MoveRule& rule) {
  return BuildPolicyWith(scenario, rule, [&](const BeliefTree::FinishRule& finish_rule) {
    return BeliefTree::Build(scenario, options, finish_rule);
  });
}

namespace internal {

PolicyTree BuildPolicyBelow(const Scenario& scenario, const BeliefTree::Options& options,
                            const BeliefNode& state, const MoveRule& rule) {
  return BuildPolicyWith(scenario, rule, [&](const BeliefTree::FinishRule& finish_rule) {
    return BeliefTree::BuildBelow(scenario, options, state, finish_rule);
  });
}

bool PolicyOnTree(const Scenario& scenario, const BeliefTree& tree, const MoveRule& rule,
                  Policy* policy) {
  const int n = scenario.num_robots();
  *policy = Policy{};
  policy->num_robots = n;
  std::vector<Eigen::Vector2d> positions(n, Eigen::Vector2d::Zero());
  std::vector<Move> moves(n);
  // In decision_index order, as BeliefTree::Build calls a finish rule: parents first.
  for (int id : tree.decision_nodes()) {
    if (!DecideNode(scenario, tree, tree.node(id), rule, positions, moves, *policy).empty())
      return false;
  }
  policy->waypoints.resize(static_cast<std::size_t>(tree.num_decision_nodes()) * n,
                           Eigen::Vector2d::Zero());
  return true;
}

MoveRule StraightRule(const Scenario& scenario, std::vector<int> target) {
  const int n = scenario.num_robots();
  if (static_cast<int>(target.size()) != n) {
    throw std::invalid_argument(
        fmt::format("StraightPolicy: {} targets given for {} robots", target.size(), n));
  }
  return [&scenario, target = std::move(target), n](const BeliefTree& tree, const BeliefNode& node,
                                                    const std::vector<Eigen::Vector2d>& positions,
                                                    std::vector<Move>& moves) {
    DestinationSet taken = node.closed;
    for (int i = 0; i < n; ++i) {
      if (!Contains(node.alive, i)) continue;
      moves[i] = HeadFor(scenario, tree, node, i, positions[i], target[i], &taken);
    }
  };
}

}  // namespace internal

PolicyTree StraightPolicy(const Scenario& scenario, const std::vector<int>& target,
                          const BeliefTree::Options& options) {
  return BuildPolicy(scenario, options, internal::StraightRule(scenario, target));
}

Move HeadFor(const Scenario& scenario, const BeliefTree& tree, const BeliefNode& node, int robot,
             const Eigen::Vector2d& from, int destination, DestinationSet* taken) {
  Move move;
  move.waypoint = from;
  if (destination < 0) return move;
  const Eigen::Vector2d to = scenario.destinations.at(destination).position;
  const double radius = ReachRadius(scenario, tree, node.id, robot);
  const double distance = (to - from).norm();
  if (distance <= radius && !Contains(*taken, destination)) {
    move.finish_destination = destination;
    *taken |= DestinationSet{1} << destination;
    move.waypoint = to;
  } else {
    move.waypoint =
        distance <= radius ? to : Eigen::Vector2d(from + (to - from) * (radius / distance));
  }
  return move;
}

}  // namespace hedge
