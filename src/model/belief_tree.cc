#include "hedge/belief_tree.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include <fmt/format.h>

#include "enum_names.h"
#include "model/scenario_rules.h"

namespace hedge {
namespace {

constexpr std::int64_t kSaturated = std::numeric_limits<std::int64_t>::max();

std::int64_t SaturatingAdd(std::int64_t a, std::int64_t b) {
  return a > kSaturated - b ? kSaturated : a + b;
}

std::int64_t SaturatingMul(std::int64_t a, std::int64_t b) {
  if (a == 0 || b == 0) return 0;
  return a > kSaturated / b ? kSaturated : a * b;
}

NodeKind KindOf(int alive_count, int checkpoint, int num_checkpoints) {
  if (alive_count == 0) return NodeKind::kNoSurvivor;
  if (alive_count == 1) return NodeKind::kLoneSurvivor;
  return checkpoint == num_checkpoints ? NodeKind::kFinal : NodeKind::kDecision;
}

}  // namespace

int Count(RobotSet set) { return std::popcount(set); }

namespace {
constexpr internal::EnumNames<NodeKind, 5> kNodeKindNames = {{
    {NodeKind::kDecision, "decision"},
    {NodeKind::kLoneSurvivor, "lone_survivor"},
    {NodeKind::kFinal, "final"},
    {NodeKind::kNoSurvivor, "no_survivor"},
    {NodeKind::kNoOpenDestination, "no_open_destination"},
}};
static_assert(internal::IsCompleteTable(kNodeKindNames));
}  // namespace

std::string_view ToString(NodeKind kind) { return internal::NameOf(kNodeKindNames, kind); }

NodeKind ParseNodeKind(std::string_view text) {
  return internal::ParseName(kNodeKindNames, "node kind", text);
}

namespace {

// "1 checkpoint", "3 checkpoints" (a tree too large has at least 2 robots, so only this plural
// varies).
std::string Checkpoints(int count) {
  return fmt::format("{} checkpoint{}", count, count == 1 ? "" : "s");
}

}  // namespace

bool BeliefTree::Options::IsValid(int num_robots, int num_checkpoints, std::string* why) const {
  auto fail = [why](std::string message) {
    if (why != nullptr) *why = std::move(message);
    return false;
  };
  if (num_robots > kMaxTreeRobots) {
    return fail(fmt::format(
        "belief tree too large: {} robots, more than the {} an exact belief tree holds (its "
        "robot sets are bit masks); plan with --method approximate",
        num_robots, kMaxTreeRobots));
  }
  const TreeSize size = EstimateTreeSize(num_robots, num_checkpoints);
  // Named with how far past the limit the tree is, so that one can tell a nudge of the limit
  // from a hopeless case.
  if (size.decision_nodes > max_decision_nodes) {
    return fail(fmt::format(
        "belief tree too large: {} robots and {} give {} decision nodes, more than the limit "
        "of {} by {}",
        num_robots, Checkpoints(num_checkpoints), size.decision_nodes, max_decision_nodes,
        size.decision_nodes - max_decision_nodes));
  }
  if (size.nodes > max_nodes) {
    return fail(fmt::format(
        "belief tree too large: {} robots and {} give {} nodes, more than the limit of {} by {}",
        num_robots, Checkpoints(num_checkpoints), size.nodes, max_nodes, size.nodes - max_nodes));
  }
  return true;
}

TreeSize EstimateTreeSize(int num_robots, int num_checkpoints) {
  // size[j][s]: nodes (and decision nodes) in the subtree of a node at tau_j with s alive.
  // Every alive robot independently survives or dies, so a decision node with s alive has
  // C(s, t) children with t alive.
  std::vector<std::vector<std::int64_t>> binom(num_robots + 1,
                                               std::vector<std::int64_t>(num_robots + 1, 0));
  for (int s = 0; s <= num_robots; ++s) {
    binom[s][0] = 1;
    for (int t = 1; t <= s; ++t) binom[s][t] = SaturatingAdd(binom[s - 1][t - 1], binom[s - 1][t]);
  }
  std::vector<TreeSize> below(num_robots + 1);  // subtree sizes at the next checkpoint
  for (int s = 0; s <= num_robots; ++s) below[s] = {1, 0};
  for (int j = num_checkpoints - 1; j >= 0; --j) {
    std::vector<TreeSize> here(num_robots + 1);
    for (int s = 0; s <= num_robots; ++s) {
      here[s] = {1, 0};
      if (s < 2) continue;
      here[s].decision_nodes = 1;
      for (int t = 0; t <= s; ++t) {
        here[s].nodes = SaturatingAdd(here[s].nodes, SaturatingMul(binom[s][t], below[t].nodes));
        here[s].decision_nodes = SaturatingAdd(here[s].decision_nodes,
                                               SaturatingMul(binom[s][t], below[t].decision_nodes));
      }
    }
    below = std::move(here);
  }
  return below[num_robots];
}

BeliefTree BeliefTree::Build(const Scenario& scenario, const Options& options,
                             const FinishRule& finish_rule) {
  BeliefNode root;
  root.alive = FullSet(scenario.num_robots());
  return BuildFrom(scenario, options, root, finish_rule);
}

BeliefTree BeliefTree::BuildBelow(const Scenario& scenario, const Options& options,
                                  const BeliefNode& state, const FinishRule& finish_rule) {
  BeliefNode root;
  root.checkpoint = state.checkpoint;
  root.time = state.time;
  root.probability = state.probability;
  root.alive = state.alive;
  root.dead = state.dead;
  root.finished = state.finished;
  root.closed = state.closed;
  return BuildFrom(scenario, options, root, finish_rule);
}

BeliefTree BeliefTree::BuildFrom(const Scenario& scenario, const Options& options, BeliefNode root,
                                 const FinishRule& finish_rule) {
  internal::ThrowIfInvalid(scenario);
  const int n = scenario.num_robots();
  const int m = scenario.num_destinations();
  const int k = scenario.num_checkpoints();
  const TreeSize size = EstimateTreeSize(n, k);
  if (std::string why; !options.IsValid(n, k, &why)) throw std::length_error(why);
  if (m > kMaxTreeDestinations) {
    throw std::length_error(fmt::format(
        "belief tree too large: {} destinations, more than the {} an exact belief tree holds "
        "(its destination sets are bit masks); plan with --method approximate",
        m, kMaxTreeDestinations));
  }
  const DestinationSet all_destinations = FullSet<DestinationSet>(m);

  BeliefTree tree;
  tree.num_robots_ = n;
  tree.num_destinations_ = m;
  tree.num_checkpoints_ = k;
  if (!finish_rule && root.checkpoint == 0) {
    tree.nodes_.reserve(static_cast<std::size_t>(size.nodes));
  }
  // A node with survivors but nothing left open is a leaf: nobody can earn anything more.
  auto add = [&](BeliefNode node) {
    node.id = static_cast<int>(tree.nodes_.size());
    const int alive = Count(node.alive);
    node.kind = KindOf(alive, node.checkpoint, k);
    if (node.kind == NodeKind::kDecision && (node.closed & all_destinations) == all_destinations) {
      node.kind = NodeKind::kNoOpenDestination;
    }
    if (node.kind == NodeKind::kDecision) {
      node.decision_index = static_cast<int>(tree.decision_nodes_.size());
      tree.decision_nodes_.push_back(node.id);
      tree.finish_destination_.resize(tree.finish_destination_.size() + n, -1);
    } else if (node.kind != NodeKind::kNoSurvivor) {
      tree.outcome_nodes_.push_back(node.id);
    }
    tree.nodes_.push_back(node);
  };
  add(root);

  // Breadth-first, so that children are contiguous and every parent precedes its children.
  std::vector<double> survive(n);
  for (std::size_t id = 0; id < tree.nodes_.size(); ++id) {
    if (tree.nodes_[id].kind != NodeKind::kDecision) continue;
    if (finish_rule)
      tree.ApplyFinishOrders(static_cast<int>(id), finish_rule(tree, tree.nodes_[id]));
    const BeliefNode parent = tree.nodes_[id];
    const int j = parent.checkpoint + 1;
    for (int i = 0; i < n; ++i) survive[i] = scenario.SurvivalProbability(i, j - 1, j);
    tree.nodes_[id].first_child = static_cast<int>(tree.nodes_.size());
    // Survivor sets from "everyone survives" down to "nobody does": every submask of alive.
    for (RobotSet survivors = parent.alive;; survivors = (survivors - 1) & parent.alive) {
      BeliefNode child;
      child.parent = parent.id;
      child.checkpoint = j;
      child.time = scenario.CheckpointTime(j);
      tree.SetOrderedFields(parent, survivors, &child);
      child.dead = parent.dead | (parent.alive & ~survivors);
      child.probability = parent.probability;
      for (int i = 0; i < n; ++i) {
        if (Contains(parent.alive, i))
          child.probability *= Contains(survivors, i) ? survive[i] : 1.0 - survive[i];
      }
      add(child);
      ++tree.nodes_[id].num_children;
      if (survivors == 0) break;
    }
  }
  return tree;
}

void BeliefTree::ApplyFinishOrders(int id, const std::vector<FinishOrder>& orders) {
  BeliefNode& node = nodes_[id];
  DestinationSet taken = 0;
  for (const FinishOrder& order : orders) {
    if (order.robot < 0 || order.robot >= num_robots_ || !Contains(node.alive, order.robot) ||
        Contains(node.finishing, order.robot)) {
      throw std::invalid_argument(
          fmt::format("finish order at node {}: robot {} is not alive there or has two orders", id,
                      order.robot));
    }
    if (order.destination < 0 || order.destination >= num_destinations_ ||
        Contains(node.closed | taken, order.destination)) {
      throw std::invalid_argument(fmt::format(
          "finish order at node {}: destination {} is not open there or has two finishers", id,
          order.destination));
    }
    node.finishing |= RobotSet{1} << order.robot;
    taken |= DestinationSet{1} << order.destination;
    finish_destination_[static_cast<std::size_t>(node.decision_index) * num_robots_ + order.robot] =
        order.destination;
  }
}

void BeliefTree::SetOrderedFields(const BeliefNode& parent, RobotSet survivors,
                                  BeliefNode* child) const {
  child->alive = survivors & ~parent.finishing;
  child->finished = parent.finished | (survivors & parent.finishing);
  child->closed = parent.closed;
  for (int i = 0; i < num_robots_; ++i) {
    if (Contains(survivors & parent.finishing, i))
      child->closed |= DestinationSet{1} << FinishDestination(parent.id, i);
  }
}

void BeliefTree::SetLastFinishOrders(int id, const std::vector<FinishOrder>& orders) {
  if (id < 0 || id >= num_nodes() || nodes_[id].kind != NodeKind::kDecision ||
      nodes_[id].checkpoint != num_checkpoints_ - 1) {
    throw std::invalid_argument(fmt::format(
        "SetLastFinishOrders: node {} is not a decision node of the last interval", id));
  }
  BeliefNode& parent = nodes_[id];
  const auto entries = finish_destination_.begin() +
                       static_cast<std::ptrdiff_t>(parent.decision_index) * num_robots_;
  const std::vector<int> old_entries(entries, entries + num_robots_);
  const RobotSet old_finishing = parent.finishing;
  parent.finishing = 0;
  std::fill(entries, entries + num_robots_, -1);
  try {
    ApplyFinishOrders(id, orders);
  } catch (...) {
    parent.finishing = old_finishing;
    std::copy(old_entries.begin(), old_entries.end(), entries);
    throw;
  }
  // The children as Build makes them: their survivor sets do not depend on the orders.
  const int first = parent.first_child, last = parent.first_child + parent.num_children;
  for (int c = first; c < last; ++c) {
    BeliefNode& child = nodes_[c];
    SetOrderedFields(parent, child.alive | (child.finished & ~parent.finished), &child);
    child.kind = KindOf(Count(child.alive), child.checkpoint, num_checkpoints_);
  }
  const auto begin = std::lower_bound(outcome_nodes_.begin(), outcome_nodes_.end(), first);
  const auto end = std::lower_bound(begin, outcome_nodes_.end(), last);
  std::vector<int> outcomes;
  for (int c = first; c < last; ++c) {
    if (nodes_[c].kind != NodeKind::kNoSurvivor) outcomes.push_back(c);
  }
  const auto at = outcome_nodes_.erase(begin, end);
  outcome_nodes_.insert(at, outcomes.begin(), outcomes.end());
}

int BeliefTree::FinishedDestination(int node, int robot) const {
  if (!Contains(nodes_[node].finished, robot)) return -1;
  for (int at = nodes_[node].parent; at >= 0; at = nodes_[at].parent) {
    if (Contains(nodes_[at].finishing, robot)) return FinishDestination(at, robot);
  }
  return -1;
}

int BeliefTree::FinishDestination(int node, int robot) const {
  const int w = nodes_[node].decision_index;
  if (w < 0) return -1;
  return finish_destination_[static_cast<std::size_t>(w) * num_robots_ + robot];
}

int BeliefTree::ChildWithSurvivors(int node, RobotSet survivors) const {
  const BeliefNode& parent = nodes_[node];
  if (parent.kind != NodeKind::kDecision || (survivors & ~parent.alive) != 0) return -1;
  for (int c = parent.first_child; c < parent.first_child + parent.num_children; ++c) {
    if ((nodes_[c].alive | (nodes_[c].finished & ~parent.finished)) == survivors) return c;
  }
  return -1;
}

DestinationSet BeliefTree::OpenDestinations(int node) const {
  return FullSet<DestinationSet>(num_destinations_) & ~nodes_[node].closed;
}

}  // namespace hedge
