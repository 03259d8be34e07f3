// The policy at execution time (include/hedge/mission.h): mission states and their problems,
// the remaining mission (a scenario whose plan values are the original's absolute-time
// rewards), and the plan lookup. Expected values come from docs/model.md's definitions: the
// remaining mission of a node, planned with the plan's own decisions transplanted onto its
// tree, must be worth exactly the plan's subtree (time and reward shift), and re-planned, at
// least that (principle of optimality).
#include "hedge/mission.h"

#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include <doctest/doctest.h>
#include <fmt/format.h>

#include "hedge/belief_tree.h"
#include "hedge/evaluate.h"
#include "hedge/exact_policy.h"
#include "hedge/planner.h"
#include "hedge/policy.h"

#include "test_support.h"

namespace {

using hedge::BeliefNode;
using hedge::BeliefTree;
using hedge::MissionState;
using hedge::OrderKind;
using hedge::Scenario;

hedge::Planner::Options FastOptions() {
  hedge::Planner::Options options;
  options.max_seconds = 0.0;
  return options;
}

// The plan's own decisions on the remaining mission's tree: each remaining node is the
// original node reached through the same survivors, and takes its waypoints and finish orders.
hedge::PolicyTree Transplant(const Scenario& original, const BeliefTree& tree,
                             const hedge::Policy& policy, int node,
                             const hedge::RemainingMission& remaining) {
  auto to_original = [&](hedge::RobotSet set) {
    hedge::RobotSet out = 0;
    for (std::size_t r = 0; r < remaining.robots.size(); ++r) {
      if (hedge::Contains(set, static_cast<int>(r)))
        out |= hedge::RobotSet{1} << remaining.robots[r];
    }
    return out;
  };
  std::function<int(const BeliefTree&, int)> original_of = [&](const BeliefTree& t, int id) {
    const BeliefNode& n = t.node(id);
    if (n.parent < 0) return node;
    const hedge::RobotSet survivors = n.alive | (n.finished & ~t.node(n.parent).finished);
    const int at = tree.ChildWithSurvivors(original_of(t, n.parent), to_original(survivors));
    REQUIRE(at >= 0);
    return at;
  };
  std::vector<int> remaining_of(original.num_destinations(), -1);
  for (std::size_t d = 0; d < remaining.destinations.size(); ++d) {
    remaining_of[remaining.destinations[d]] = static_cast<int>(d);
  }
  const auto rule = [&](const BeliefTree& partial, const BeliefNode& n) {
    std::vector<hedge::FinishOrder> orders;
    const int at = original_of(partial, n.id);
    for (std::size_t r = 0; r < remaining.robots.size(); ++r) {
      const int d = tree.FinishDestination(at, remaining.robots[r]);
      if (d >= 0) orders.push_back({static_cast<int>(r), remaining_of[d]});
    }
    return orders;
  };
  hedge::PolicyTree out;
  out.tree = BeliefTree::Build(remaining.scenario, {}, rule);
  out.policy.num_robots = remaining.scenario.num_robots();
  out.policy.waypoints.assign(
      static_cast<std::size_t>(out.tree.num_decision_nodes()) * out.policy.num_robots,
      Eigen::Vector2d::Zero());
  for (int id : out.tree.decision_nodes()) {
    const int at = original_of(out.tree, id);
    for (std::size_t r = 0; r < remaining.robots.size(); ++r) {
      out.policy.waypoint(out.tree.node(id).decision_index, static_cast<int>(r)) =
          policy.waypoint(tree.node(at).decision_index, remaining.robots[r]);
    }
  }
  return out;
}

}  // namespace

TEST_CASE("OrderKind: names round-trip and an unknown one is named") {
  for (OrderKind kind :
       {OrderKind::kWaypoint, OrderKind::kFinish, OrderKind::kDestination, OrderKind::kIdle}) {
    CHECK(hedge::ParseOrderKind(hedge::ToString(kind)) == kind);
  }
  CHECK(hedge::ToString(OrderKind::kFinish) == "finish");
  CHECK_THROWS_WITH_AS(hedge::ParseOrderKind("wait"),
                       "unknown order kind 'wait' (expected waypoint, finish, destination or idle)",
                       std::invalid_argument);
}

TEST_CASE("MissionState::IsValid: every bad field is named with its value") {
  const Scenario s = hedge::test::LoadShipped("three_robots.yaml");
  const MissionState start = hedge::InitialState(s);
  std::string why;
  CHECK(start.IsValid(s, &why));
  CHECK(start.alive == std::vector<int>{0, 1, 2});
  CHECK(start.positions[1] == s.robots[1].start);

  MissionState bad = start;
  bad.checkpoint = 3;
  bad.alive = {0, 5};
  bad.finished = {{0, 1}};
  bad.positions[0] = Eigen::Vector2d(NAN, 1.0);
  CHECK_FALSE(bad.IsValid(s, &why));
  CHECK(why.find("checkpoint = 3: must be from 0 to 2") != std::string::npos);
  CHECK(why.find("alive[1] = 5: not a robot index") != std::string::npos);
  CHECK(why.find("finished[0].robot = 0 (r1): both alive and finished") != std::string::npos);
  CHECK(why.find("finished[0].destination = 1 (centre): finished there but not in closed") !=
        std::string::npos);
  CHECK(why.find("positions[0] (r1) = (nan, 1): must be finite") != std::string::npos);

  bad = start;
  bad.alive = {1, 0};
  bad.closed = {7};
  bad.positions.pop_back();
  CHECK_FALSE(bad.IsValid(s, &why));
  CHECK(why.find("alive: must be strictly ascending") != std::string::npos);
  CHECK(why.find("closed[0] = 7: not a destination index") != std::string::npos);
  CHECK(why.find("positions: 2 given, the scenario has 3 robots") != std::string::npos);

  bad = start;
  bad.alive = {2};
  bad.finished = {{0, 1}, {1, 1}};
  bad.closed = {1};
  CHECK_FALSE(bad.IsValid(s, &why));
  CHECK(why.find("finished[1].destination = 1 (centre): also finished by r1") != std::string::npos);
  // Remaining refuses it with every problem.
  CHECK_THROWS_WITH_AS(hedge::Remaining(s, bad), doctest::Contains("also finished by r1"),
                       hedge::ScenarioError);
}

TEST_CASE("Remaining: at the start it is the scenario itself") {
  const Scenario s = hedge::test::LoadShipped("thesis_exp3.yaml");
  const hedge::RemainingMission rest = hedge::Remaining(s, hedge::InitialState(s));
  CHECK(rest.scenario.name == "thesis-experiment-3@0");
  CHECK(rest.scenario.checkpoints == s.checkpoints);
  CHECK(rest.scenario.time_cost == s.time_cost);
  REQUIRE(rest.scenario.num_destinations() == 2);
  CHECK(rest.scenario.destinations[0].reward == 10.0);
  CHECK(rest.scenario.destinations[1].reward == 15.0);
  CHECK(rest.scenario.robots[1].start == s.robots[1].start);
  CHECK(rest.robots == std::vector<int>{0, 1});
  CHECK(rest.destinations == std::vector<int>{0, 1});
  CHECK(rest.time_offset == 0.0);
  // The same plan value: planning it is planning the scenario.
  const double plan = hedge::Planner().Solve(s).evaluation.expected_reward;
  CHECK(hedge::Planner().Solve(rest.scenario).evaluation.expected_reward ==
        doctest::Approx(plan).epsilon(1e-12));
}

TEST_CASE("Remaining: the dead, the finished and the closed are gone; rewards shift by -c tau_j") {
  Scenario s = hedge::test::LoadShipped("three_robots.yaml");
  s.time_cost = 0.5;
  s.checkpoints = {3.0, 6.0, 8.5};
  s.robots_may_idle = true;
  MissionState state = hedge::InitialState(s);
  state.checkpoint = 1;  // tau_1 = 3
  state.alive = {2};     // r1 finished at west, r2 dead
  state.finished = {{0, 0}};
  state.closed = {0};
  state.positions[2] = Eigen::Vector2d(9.0, 8.0);
  const hedge::RemainingMission rest = hedge::Remaining(s, state);
  CHECK(rest.scenario.name == "three-robots@3");
  CHECK(rest.robots == std::vector<int>{2});
  CHECK(rest.destinations == std::vector<int>{1, 2});
  CHECK(rest.time_offset == 3.0);
  CHECK(rest.checkpoint_offset == 1);
  REQUIRE(rest.scenario.num_robots() == 1);
  CHECK(rest.scenario.robots[0].name == "r3");
  CHECK(rest.scenario.robots[0].start == Eigen::Vector2d(9.0, 8.0));
  CHECK(rest.scenario.robots[0].failure_rate == s.robots[2].failure_rate);
  CHECK(rest.scenario.robots[0].speed == s.robots[2].speed);
  REQUIRE(rest.scenario.num_destinations() == 2);
  CHECK(rest.scenario.destinations[0].name == "centre");
  CHECK(rest.scenario.destinations[0].reward == doctest::Approx(20.0 - 0.5 * 3.0));
  CHECK(rest.scenario.destinations[1].reward == doctest::Approx(12.0 - 0.5 * 3.0));
  REQUIRE(rest.scenario.checkpoints.size() == 2);
  CHECK(rest.scenario.checkpoints[0] == doctest::Approx(3.0));
  CHECK(rest.scenario.checkpoints[1] == doctest::Approx(5.5));
  CHECK(rest.scenario.robots_may_idle);
  std::string why;
  CHECK(rest.scenario.IsValid(&why));
  CHECK(!rest.Empty());

  // At the last checkpoint nothing is left to checkpoint; with nobody alive nothing remains.
  state.checkpoint = 3;
  CHECK(hedge::Remaining(s, state).scenario.checkpoints.empty());
  state.alive.clear();
  CHECK(hedge::Remaining(s, state).Empty());
}

TEST_CASE("ToOriginal: indices, checkpoint and time map back") {
  const Scenario s = hedge::test::LoadShipped("three_robots.yaml");
  MissionState state = hedge::InitialState(s);
  state.checkpoint = 1;
  state.alive = {0, 2};
  state.finished = {{1, 1}};
  state.closed = {1};
  const hedge::RemainingMission rest = hedge::Remaining(s, state);
  hedge::Orders local;
  local.expected_reward = 4.5;
  local.method = "exact";
  local.orders.resize(2);
  local.orders[0] = {OrderKind::kWaypoint, Eigen::Vector2d(1.0, 2.0), -1};
  local.orders[1] = {OrderKind::kFinish, Eigen::Vector2d::Zero(), 1};  // remaining d1 = east
  const hedge::Orders back = hedge::ToOriginal(s, rest, local);
  CHECK(back.checkpoint == 1);
  CHECK(back.time == 3.0);
  CHECK(back.expected_reward == 4.5);
  CHECK(back.method == "exact");
  REQUIRE(back.orders.size() == 3);
  CHECK(back.orders[0].kind == OrderKind::kWaypoint);
  CHECK(back.orders[0].position == Eigen::Vector2d(1.0, 2.0));
  CHECK(back.orders[1].kind == OrderKind::kIdle);
  CHECK(back.orders[2].kind == OrderKind::kFinish);
  CHECK(back.orders[2].destination == 2);
}

TEST_CASE(
    "PlanPolicy: the orders at every node of every shipped plan are the plan's, and the "
    "value its subtree's") {
  for (const std::string& file : hedge::test::ShippedScenarios()) {
    CAPTURE(file);
    const Scenario s = hedge::test::LoadShipped(file);
    const hedge::Plan plan = hedge::Planner(FastOptions()).Solve(s);
    const hedge::PlanPolicy lookup(s, plan.tree, plan.policy);
    CHECK(lookup.ValueFrom(0) == doctest::Approx(plan.evaluation.expected_reward).epsilon(1e-12));
    // Leaf routes, from the evaluator's outcomes.
    std::vector<std::vector<int>> route(plan.tree.num_nodes());
    for (const hedge::Outcome& o : plan.evaluation.outcomes) {
      route[o.node].assign(s.num_robots(), -1);
      for (const hedge::Route& r : o.routes) route[o.node][r.robot] = r.destination;
    }
    for (const BeliefNode& node : plan.tree.nodes()) {
      CAPTURE(node.id);
      const MissionState state = hedge::StateAt(s, plan.tree, plan.policy, node.id);
      const hedge::Orders orders = lookup.Next(state);
      CHECK(orders.checkpoint == node.checkpoint);
      CHECK(orders.time == s.CheckpointTime(node.checkpoint));
      CHECK(orders.method == "plan");
      // The same state, the same orders.
      const hedge::Orders again = lookup.Next(state);
      for (int r = 0; r < s.num_robots(); ++r) {
        CAPTURE(r);
        const hedge::Order& order = orders.orders[r];
        CHECK(again.orders[r].kind == order.kind);
        CHECK(again.orders[r].position == order.position);
        CHECK(again.orders[r].destination == order.destination);
        if (!hedge::Contains(node.alive, r)) {
          CHECK(order.kind == OrderKind::kIdle);
        } else if (node.kind == hedge::NodeKind::kDecision) {
          const int d = plan.tree.FinishDestination(node.id, r);
          if (d >= 0) {
            CHECK(order.kind == OrderKind::kFinish);
            CHECK(order.destination == d);
          } else {
            CHECK(order.kind == OrderKind::kWaypoint);
            CHECK(order.position == plan.policy.waypoint(node.decision_index, r));
          }
        } else if (!route[node.id].empty() && route[node.id][r] >= 0) {
          CHECK(order.kind == OrderKind::kDestination);
          CHECK(order.destination == route[node.id][r]);
        } else {
          CHECK(order.kind == OrderKind::kIdle);
        }
      }
      // Tower property: a decision node's value is its finishes' plus its children's, weighted
      // by the chance of each child given the node.
      if (node.kind == hedge::NodeKind::kDecision) {
        double expected = 0.0;
        for (const hedge::Outcome& f : plan.evaluation.finishes) {
          if (f.node == node.id) expected += f.contribution / node.probability;
        }
        for (int c = node.first_child; c < node.first_child + node.num_children; ++c) {
          expected += plan.tree.node(c).probability / node.probability * lookup.ValueFrom(c);
        }
        CHECK(orders.expected_reward == doctest::Approx(expected).epsilon(1e-12));
      }
    }
  }
}

TEST_CASE(
    "Remaining: the plan's decisions on the remaining mission are worth its subtree, and "
    "re-planning is worth at least that") {
  std::mt19937 rng(19);
  std::vector<Scenario> scenarios;
  for (const std::string& file : hedge::test::ShippedScenarios()) {
    scenarios.push_back(hedge::test::LoadShipped(file));
  }
  for (int i = 0; i < 3; ++i)
    scenarios.push_back(hedge::test::RandomScenarioWithRate(rng, 3, 3, 2, 0.15));
  // Idling allowed, with a destination not worth driving to and one within reach early.
  Scenario idle = hedge::test::RandomScenarioWithRate(rng, 3, 3, 3, 0.2);
  idle.robots_may_idle = true;
  idle.destinations[0].reward = -5.0;
  idle.destinations[1].position = idle.robots[1].start + Eigen::Vector2d(0.5, -0.5);
  scenarios.push_back(idle);
  for (const Scenario& s : scenarios) {
    CAPTURE(hedge::test::Describe(s));
    const hedge::Plan plan = hedge::Planner(FastOptions()).Solve(s);
    const hedge::PlanPolicy lookup(s, plan.tree, plan.policy);
    for (const BeliefNode& node : plan.tree.nodes()) {
      if (node.alive == 0 || node.probability == 0.0) continue;
      CAPTURE(node.id);
      const MissionState state = hedge::StateAt(s, plan.tree, plan.policy, node.id);
      const hedge::RemainingMission rest = hedge::Remaining(s, state);
      if (rest.Empty()) {
        CHECK(lookup.ValueFrom(node.id) == 0.0);
        continue;
      }
      const double subtree = lookup.ValueFrom(node.id);
      const hedge::PolicyTree same = Transplant(s, plan.tree, plan.policy, node.id, rest);
      const double transplanted =
          hedge::Evaluate(rest.scenario, same.tree, same.policy).expected_reward;
      CHECK(transplanted == doctest::Approx(subtree).epsilon(1e-9));
      // Only the decision nodes' subtrees need a solve (the leaves' rules are closed-form).
      if (node.kind != hedge::NodeKind::kDecision) continue;
      // Through the policy `hedge next` uses without a plan: the remaining mission planned
      // exactly, its root's orders mapped back.
      const hedge::Orders replanned = hedge::ExactPolicy(s, FastOptions()).Next(state);
      CHECK(replanned.method == "exact");
      CHECK(replanned.checkpoint == node.checkpoint);
      CHECK(replanned.expected_reward >= subtree - 1e-9 * (1.0 + std::abs(subtree)));
      for (int r = 0; r < s.num_robots(); ++r) {
        if (!hedge::Contains(node.alive, r)) {
          CHECK(replanned.orders[r].kind == OrderKind::kIdle);
        } else if (!s.robots_may_idle) {
          CHECK(replanned.orders[r].kind != OrderKind::kIdle);
        }
      }
    }
  }
}

TEST_CASE("PlanPolicy: refuses a state the plan cannot reach, naming what differs") {
  const Scenario s = hedge::test::LoadShipped("three_robots.yaml");
  const hedge::Plan plan = hedge::Planner(FastOptions()).Solve(s);
  const hedge::PlanPolicy lookup(s, plan.tree, plan.policy);

  // r2 finished at centre at tau_1: the plan sends nobody to finish before tau_2.
  MissionState state = hedge::InitialState(s);
  state.checkpoint = 1;
  state.alive = {0, 2};
  state.finished = {{1, 1}};
  state.closed = {1};
  CHECK_THROWS_WITH_AS(lookup.Next(state),
                       doctest::Contains("r2: finished at centre in the state, "),
                       hedge::ScenarioError);
  state.finished.clear();
  CHECK_THROWS_WITH_AS(lookup.Next(state),
                       doctest::Contains("centre: closed in the state, open in the plan"),
                       hedge::ScenarioError);

  // Everyone alive at tau_1, but r1 far from the plan's waypoint.
  state = hedge::StateAt(s, plan.tree, plan.policy, plan.tree.ChildWithSurvivors(0, 0b111));
  const Eigen::Vector2d planned = state.positions[0];
  state.positions[0] += Eigen::Vector2d(0.5, 0.0);
  const std::string message =
      fmt::format("position of r1 = ({}, {}): the plan has ({}, {}) at checkpoint 1",
                  planned.x() + 0.5, planned.y(), planned.x(), planned.y());
  CHECK_THROWS_WITH_AS(lookup.Next(state), doctest::Contains(message.c_str()),
                       hedge::ScenarioError);
  // Not compared, it takes the plan's.
  std::vector<bool> compare = {false, true, true};
  CHECK(lookup.NodeOf(state, &compare) == plan.tree.ChildWithSurvivors(0, 0b111));
  // Within the tolerance, accepted.
  state.positions[0] = planned + Eigen::Vector2d(1e-8, 0.0);
  CHECK(lookup.NodeOf(state) == plan.tree.ChildWithSurvivors(0, 0b111));

  // An invalid state is refused as invalid.
  state.checkpoint = 5;
  CHECK_THROWS_WITH_AS(lookup.Next(state), doctest::Contains("checkpoint = 5"),
                       hedge::ScenarioError);
}

TEST_CASE(
    "PlanPolicy: one knowledge state after deaths at different times is told apart by "
    "the positions") {
  const Scenario s = hedge::test::LoadShipped("three_robots.yaml");
  const hedge::Plan plan = hedge::Planner(FastOptions()).Solve(s);
  const hedge::PlanPolicy lookup(s, plan.tree, plan.policy);
  // At tau_2 with r1 and r3 alive: r2 died before tau_1, or between tau_1 and tau_2.
  std::vector<int> nodes;
  for (const BeliefNode& node : plan.tree.nodes()) {
    if (node.checkpoint == 2 && node.alive == 0b101) nodes.push_back(node.id);
  }
  REQUIRE(nodes.size() == 2);
  for (int id : nodes) {
    CHECK(lookup.NodeOf(hedge::StateAt(s, plan.tree, plan.policy, id)) == id);
  }
}

TEST_CASE("PlanPolicy: a lone survivor keeps the route fixed at an earlier checkpoint") {
  const Scenario s = hedge::test::LoadShipped("thesis_exp3.yaml");
  const hedge::Plan plan = hedge::Planner(FastOptions()).Solve(s);
  const hedge::PlanPolicy lookup(s, plan.tree, plan.policy);
  // r2 died before tau_1 = 3: r1's route is fixed there.
  const int leaf = plan.tree.ChildWithSurvivors(0, 0b01);
  REQUIRE(plan.tree.node(leaf).kind == hedge::NodeKind::kLoneSurvivor);
  const hedge::Orders at_leaf = lookup.Next(hedge::StateAt(s, plan.tree, plan.policy, leaf));
  REQUIRE(at_leaf.orders[0].kind == OrderKind::kDestination);
  const int d = at_leaf.orders[0].destination;
  // At tau_2 = 6 it has driven 3 time units along the straight line (speed 1).
  const Eigen::Vector2d from = plan.policy.waypoint(0, 0);
  const Eigen::Vector2d to = s.destinations[d].position;
  const double distance = (to - from).norm();
  REQUIRE(distance > 3.0);  // still driving at tau_2
  MissionState state = hedge::StateAt(s, plan.tree, plan.policy, leaf);
  state.checkpoint = 2;
  state.positions[0] = from + (to - from) * (3.0 / distance);
  const hedge::Orders later = lookup.Next(state);
  CHECK(later.orders[0].kind == OrderKind::kDestination);
  CHECK(later.orders[0].destination == d);
  CHECK(later.orders[1].kind == OrderKind::kIdle);
  // It arrives after tau_k = 6 and reports then (nobody fails after tau_k): M_d - c * arrival.
  const double arrival = 3.0 + distance / s.robots[0].speed;
  CHECK(later.expected_reward ==
        doctest::Approx(s.destinations[d].reward - s.time_cost * arrival).epsilon(1e-12));
  // Elsewhere than on its route, refused.
  state.positions[0] = from;
  CHECK_THROWS_WITH_AS(lookup.Next(state), doctest::Contains("position of r1 = "),
                       hedge::ScenarioError);
  // Nobody alive, or nothing open: nothing to do, whatever the history.
  state.alive.clear();
  const hedge::Orders none = lookup.Next(state);
  CHECK(none.expected_reward == 0.0);
  CHECK(none.orders[0].kind == OrderKind::kIdle);
}
