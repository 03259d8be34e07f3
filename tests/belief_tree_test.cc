#include "hedge/belief_tree.h"

#include <cmath>
#include <stdexcept>

#include <doctest/doctest.h>

#include "test_support.h"

namespace {

hedge::Scenario MakeScenario(int robots, std::vector<double> checkpoints) {
  hedge::Scenario s;
  s.checkpoints = std::move(checkpoints);
  for (int i = 0; i < robots; ++i) {
    s.robots.push_back({"r" + std::to_string(i + 1), {10.0 * i, 20.0}, 1.0, 0.1 * (i + 1)});
  }
  s.destinations.push_back({"d1", {0.0, 0.0}, 10.0});
  s.destinations.push_back({"d2", {10.0, 0.0}, 15.0});
  return s;
}

}  // namespace

TEST_CASE("BeliefTree: two robots give a chain of k decision nodes") {
  for (int k = 1; k <= 6; ++k) {
    std::vector<double> tau;
    for (int j = 1; j <= k; ++j) tau.push_back(j);
    const hedge::BeliefTree tree = hedge::BeliefTree::Build(MakeScenario(2, tau));
    CHECK(tree.num_decision_nodes() == k);
    // Each decision node has 4 children; all but the both-alive one are leaves.
    CHECK(tree.num_nodes() == 1 + 4 * k);
    for (int id : tree.decision_nodes()) CHECK(hedge::Count(tree.node(id).alive) == 2);
  }
}

TEST_CASE("BeliefTree: three robots and two checkpoints, counted by hand") {
  const hedge::BeliefTree tree = hedge::BeliefTree::Build(MakeScenario(3, {1.0, 2.0}));
  // Root, plus the 3 pairs and the triple alive at tau_1.
  CHECK(tree.num_decision_nodes() == 5);
  // Root + 8 children; the triple has 8 children, each pair 4.
  CHECK(tree.num_nodes() == 1 + 8 + 8 + 3 * 4);
  const hedge::TreeSize size = hedge::EstimateTreeSize(3, 2);
  CHECK(size.nodes == tree.num_nodes());
  CHECK(size.decision_nodes == tree.num_decision_nodes());
}

TEST_CASE("BeliefTree: the size estimate matches the built tree") {
  for (int n = 1; n <= 5; ++n) {
    for (int k = 0; k <= 4; ++k) {
      std::vector<double> tau;
      for (int j = 1; j <= k; ++j) tau.push_back(0.5 * j);
      const hedge::BeliefTree tree = hedge::BeliefTree::Build(MakeScenario(n, tau));
      const hedge::TreeSize size = hedge::EstimateTreeSize(n, k);
      CAPTURE(n);
      CAPTURE(k);
      CHECK(size.nodes == tree.num_nodes());
      CHECK(size.decision_nodes == tree.num_decision_nodes());
    }
  }
}

TEST_CASE("BeliefTree: children's probabilities are memoryless products and sum to the parent's") {
  const hedge::Scenario s = MakeScenario(3, {1.0, 2.5, 4.0});
  const hedge::BeliefTree tree = hedge::BeliefTree::Build(s);
  double leaves = 0.0;
  for (const hedge::BeliefNode& node : tree.nodes()) {
    if (node.kind != hedge::NodeKind::kDecision) {
      leaves += node.probability;
      continue;
    }
    double children = 0.0;
    for (int c = node.first_child; c < node.first_child + node.num_children; ++c) {
      const hedge::BeliefNode& child = tree.node(c);
      CHECK(child.parent == node.id);
      CHECK(child.checkpoint == node.checkpoint + 1);
      double expected = node.probability;
      const double dt = s.CheckpointTime(child.checkpoint) - s.CheckpointTime(node.checkpoint);
      for (int i = 0; i < 3; ++i) {
        if (!hedge::Contains(node.alive, i)) continue;
        const double p = std::exp(-s.robots[i].failure_rate.rate() * dt);
        expected *= hedge::Contains(child.alive, i) ? p : 1.0 - p;
      }
      CHECK(child.probability == doctest::Approx(expected).epsilon(1e-14));
      CHECK((child.alive | child.dead) == (node.alive | node.dead));
      children += child.probability;
    }
    CHECK(children == doctest::Approx(node.probability).epsilon(1e-14));
  }
  CHECK(leaves == doctest::Approx(1.0).epsilon(1e-14));
}

TEST_CASE("BeliefTree: kinds of the degenerate trees") {
  CHECK(hedge::BeliefTree::Build(MakeScenario(1, {1.0})).node(0).kind ==
        hedge::NodeKind::kLoneSurvivor);
  const hedge::BeliefTree no_checkpoints = hedge::BeliefTree::Build(MakeScenario(3, {}));
  CHECK(no_checkpoints.num_nodes() == 1);
  CHECK(no_checkpoints.node(0).kind == hedge::NodeKind::kFinal);
  CHECK(no_checkpoints.outcome_nodes() == std::vector<int>{0});
}

TEST_CASE("BeliefTree: refuses a tree over the limit, naming the size and the limit") {
  hedge::BeliefTree::Options options;
  options.max_decision_nodes = 4;
  CHECK_THROWS_WITH_AS(hedge::BeliefTree::Build(MakeScenario(3, {1.0, 2.0}), options),
                       doctest::Contains("5 decision nodes, more than the limit of 4"),
                       std::length_error);
}

TEST_CASE("BeliefTree: the size estimate saturates instead of overflowing") {
  const hedge::TreeSize size = hedge::EstimateTreeSize(32, 200);
  CHECK(size.decision_nodes == std::numeric_limits<std::int64_t>::max());
}

TEST_CASE("BeliefTree: refuses a tree with too many nodes in all, naming them") {
  // 3 robots, 2 checkpoints: 29 nodes (counted by hand above), 5 of them decisions.
  hedge::BeliefTree::Options options;
  options.max_nodes = 28;
  CHECK_THROWS_WITH_AS(hedge::BeliefTree::Build(MakeScenario(3, {1.0, 2.0}), options),
                       doctest::Contains("give 29 nodes, more than the limit of 28"),
                       std::length_error);
  options.max_nodes = 29;
  CHECK(hedge::BeliefTree::Build(MakeScenario(3, {1.0, 2.0}), options).num_nodes() == 29);
}

namespace {

// Every field of every node, the orders and the outcome list: what SetLastFinishOrders must
// reproduce of Build.
void CheckSameTree(const hedge::BeliefTree& a, const hedge::BeliefTree& b) {
  REQUIRE(a.num_nodes() == b.num_nodes());
  CHECK(a.outcome_nodes() == b.outcome_nodes());
  CHECK(a.decision_nodes() == b.decision_nodes());
  for (int id = 0; id < a.num_nodes(); ++id) {
    CAPTURE(id);
    const hedge::BeliefNode &x = a.node(id), &y = b.node(id);
    CHECK(x.parent == y.parent);
    CHECK(x.first_child == y.first_child);
    hedge::test::CheckSameKnowledgeState(x, y);
    for (int i = 0; i < a.num_robots(); ++i) {
      CHECK(a.FinishDestination(id, i) == b.FinishDestination(id, i));
      CHECK(a.FinishedDestination(id, i) == b.FinishedDestination(id, i));
    }
  }
}

}  // namespace

TEST_CASE("BeliefTree: finish orders changed in place at the last interval are Build's") {
  // 3 robots, 2 checkpoints: node 1 is "everyone alive at tau_1", node 2 "robots 1 and 2 (of 0-2)".
  const hedge::Scenario s = MakeScenario(3, {1.0, 2.0});
  auto orders_at = [](int node) -> std::vector<hedge::FinishOrder> {
    if (node == 1) return {{0, 0}, {2, 1}};
    if (node == 2) return {{1, 1}};
    return {};
  };
  const hedge::BeliefTree built = hedge::BeliefTree::Build(
      s, {},
      [&](const hedge::BeliefTree&, const hedge::BeliefNode& node) { return orders_at(node.id); });
  REQUIRE(built.node(1).checkpoint == 1);
  REQUIRE(built.node(2).alive == 0b110u);
  const hedge::BeliefTree plain = hedge::BeliefTree::Build(s);
  hedge::BeliefTree tree = plain;
  tree.SetLastFinishOrders(1, orders_at(1));
  tree.SetLastFinishOrders(2, orders_at(2));
  CheckSameTree(tree, built);
  // Back to no orders: the tree without a rule. A finisher dying before it reports leaves its
  // destination open, so some children keep survivors and others lose them both ways.
  tree.SetLastFinishOrders(1, {});
  tree.SetLastFinishOrders(2, {});
  CheckSameTree(tree, plain);

  // Refused, leaving the tree as it was: the root (not the last interval), a leaf, a robot
  // given two orders, a dead robot, a destination given twice.
  tree = built;
  CHECK_THROWS_WITH_AS(tree.SetLastFinishOrders(0, {}),
                       doctest::Contains("node 0 is not a decision node of the last interval"),
                       std::invalid_argument);
  CHECK_THROWS_AS(tree.SetLastFinishOrders(tree.node(1).first_child, {}), std::invalid_argument);
  CHECK_THROWS_AS(tree.SetLastFinishOrders(1, {{0, 0}, {0, 1}}), std::invalid_argument);
  CHECK_THROWS_AS(tree.SetLastFinishOrders(2, {{0, 0}}), std::invalid_argument);
  CHECK_THROWS_AS(tree.SetLastFinishOrders(1, {{0, 1}, {1, 1}}), std::invalid_argument);
  CheckSameTree(tree, built);
}
