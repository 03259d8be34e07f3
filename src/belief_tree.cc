#include "hedge/belief_tree.h"

#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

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

std::string_view ToString(NodeKind kind) {
  switch (kind) {
    case NodeKind::kDecision: return "decision";
    case NodeKind::kLoneSurvivor: return "lone_survivor";
    case NodeKind::kFinal: return "final";
    case NodeKind::kNoSurvivor: return "no_survivor";
  }
  return "unknown";
}

NodeKind ParseNodeKind(std::string_view text) {
  for (NodeKind kind : {NodeKind::kDecision, NodeKind::kLoneSurvivor, NodeKind::kFinal,
                        NodeKind::kNoSurvivor}) {
    if (ToString(kind) == text) return kind;
  }
  throw std::invalid_argument(fmt::format("unknown node kind '{}'", text));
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
        here[s].decision_nodes = SaturatingAdd(
            here[s].decision_nodes, SaturatingMul(binom[s][t], below[t].decision_nodes));
      }
    }
    below = std::move(here);
  }
  return below[num_robots];
}

BeliefTree BeliefTree::Build(const Scenario& scenario, const Options& options) {
  if (auto problems = scenario.Validate(); !problems.empty()) {
    throw std::invalid_argument(fmt::format("invalid scenario: {}", problems.front()));
  }
  const int n = scenario.num_robots();
  const int k = scenario.num_checkpoints();
  const TreeSize size = EstimateTreeSize(n, k);
  if (size.decision_nodes > options.max_decision_nodes) {
    throw std::length_error(fmt::format(
        "belief tree too large: {} robots and {} checkpoints give {} decision nodes, "
        "more than the limit of {}",
        n, k, size.decision_nodes, options.max_decision_nodes));
  }

  BeliefTree tree;
  tree.num_robots_ = n;
  tree.nodes_.reserve(static_cast<std::size_t>(size.nodes));
  BeliefNode root;
  root.alive = n == 32 ? ~RobotSet{0} : (RobotSet{1} << n) - 1;
  root.kind = KindOf(n, 0, k);
  tree.nodes_.push_back(root);

  // Breadth-first, so that children are contiguous and every parent precedes its children.
  for (std::size_t id = 0; id < tree.nodes_.size(); ++id) {
    if (tree.nodes_[id].kind != NodeKind::kDecision) continue;
    const BeliefNode parent = tree.nodes_[id];
    const int j = parent.checkpoint + 1;
    std::vector<double> survive(n);
    for (int i = 0; i < n; ++i) survive[i] = scenario.SurvivalProbability(i, j - 1, j);
    tree.nodes_[id].first_child = static_cast<int>(tree.nodes_.size());
    // Survivor sets from "everyone survives" down to "nobody does": every submask of alive.
    for (RobotSet survivors = parent.alive;; survivors = (survivors - 1) & parent.alive) {
      BeliefNode child;
      child.id = static_cast<int>(tree.nodes_.size());
      child.parent = parent.id;
      child.checkpoint = j;
      child.time = scenario.CheckpointTime(j);
      child.alive = survivors;
      child.dead = parent.dead | (parent.alive & ~survivors);
      child.finished = parent.finished;
      child.probability = parent.probability;
      for (int i = 0; i < n; ++i) {
        if (Contains(parent.alive, i)) {
          child.probability *= Contains(survivors, i) ? survive[i] : 1.0 - survive[i];
        }
      }
      child.kind = KindOf(Count(survivors), j, k);
      tree.nodes_.push_back(child);
      ++tree.nodes_[id].num_children;
      if (survivors == 0) break;
    }
  }
  for (BeliefNode& node : tree.nodes_) {
    if (node.kind == NodeKind::kDecision) {
      node.decision_index = static_cast<int>(tree.decision_nodes_.size());
      tree.decision_nodes_.push_back(node.id);
    } else if (node.kind != NodeKind::kNoSurvivor) {
      tree.outcome_nodes_.push_back(node.id);
    }
  }
  return tree;
}

}  // namespace hedge
