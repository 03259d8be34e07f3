#include "hedge/baselines.h"

#include <bit>
#include <functional>
#include <stdexcept>

#include <fmt/format.h>

#include "hedge/assignment.h"
#include "enum_names.h"
#include "model/leaf_rules.h"
#include "model/policy_rules.h"
#include "model/scenario_rules.h"

namespace hedge {
namespace {

// Where each alive robot is headed in one knowledge state: target[i] is robot i's destination
// (-1: none). Called at decision nodes (the robots head for it) and at outcomes (their routes).
using TargetRule =
    std::function<void(const BeliefNode& node, DestinationSet open,
                       const std::vector<Eigen::Vector2d>& positions, std::vector<int>& target)>;

// The optimal assignment of `robots` (all alive, at `positions` indexed by robot) to `open`,
// as if nobody will fail, written into target.
void AssignReactively(const Scenario& scenario, int j, RobotSet robots, DestinationSet open,
                      const std::vector<Eigen::Vector2d>& positions, std::vector<int>& target) {
  std::vector<int> rows;
  std::vector<Eigen::Vector2d> at;
  for (int i = 0; i < scenario.num_robots(); ++i) {
    if (!Contains(robots, i)) continue;
    rows.push_back(i);
    at.push_back(positions[i]);
  }
  const std::vector<int> destination = internal::BestAssignment(scenario, j, rows, at, open);
  for (std::size_t r = 0; r < rows.size(); ++r) target[rows[r]] = destination[r];
}

// Throws StoppedError naming the baseline when `stop` says so.
void ThrowIfStopped(const StopCondition& stop, std::string_view name) {
  if (const StopCondition::Reason reason = stop.Check(); reason != StopCondition::Reason::kNone) {
    throw StoppedError(
        fmt::format("the {} baseline was stopped ({}) before its end", name, ToString(reason)),
        reason);
  }
}

// The moves of a target rule at decision nodes: each alive robot heads for its target. `stop`
// is checked at every node (named `name` when it throws).
MoveRule MovesOf(const Scenario& scenario, TargetRule rule, const StopCondition& stop = {},
                 std::string_view name = {}) {
  const int n = scenario.num_robots();
  return [&scenario, rule = std::move(rule), n, target = std::vector<int>(n, -1), stop, name](
             const BeliefTree& tree, const BeliefNode& node,
             const std::vector<Eigen::Vector2d>& positions, std::vector<Move>& moves) mutable {
    ThrowIfStopped(stop, name);
    std::fill(target.begin(), target.end(), -1);
    rule(node, tree.OpenDestinations(node.id), positions, target);
    DestinationSet taken = node.closed;
    for (int i = 0; i < n; ++i) {
      if (Contains(node.alive, i)) {
        moves[i] = HeadFor(scenario, tree, node, i, positions[i], target[i], &taken);
      }
    }
  };
}

TargetRule ReactiveTargets(const Scenario& scenario) {
  return [&scenario](const BeliefNode& node, DestinationSet open,
                     const std::vector<Eigen::Vector2d>& positions, std::vector<int>& target) {
    AssignReactively(scenario, node.checkpoint, node.alive, open, positions, target);
  };
}

// Checked every this many leaves: each is one assignment (a 65,537-node tree's leaves took
// 0.3 s), so a stop is seen within a millisecond.
constexpr std::size_t kLeavesPerStopCheck = 64;

PolicyTree BuildWithRule(const Scenario& scenario, const BeliefTree::Options& options,
                         const TargetRule& rule, const StopCondition& stop, std::string_view name) {
  const int n = scenario.num_robots();
  std::vector<int> target(n, -1);
  PolicyTree result = BuildPolicy(scenario, options, MovesOf(scenario, rule, stop, name));
  // The leaves: the same rule from where the robots are, as explicit routes.
  const BeliefTree& tree = result.tree;
  Policy& policy = result.policy;
  policy.routes.assign(tree.outcome_nodes().size() * n, -1);
  std::vector<Eigen::Vector2d> positions(n, Eigen::Vector2d::Zero());
  for (std::size_t o = 0; o < tree.outcome_nodes().size(); ++o) {
    if (o % kLeavesPerStopCheck == 0) ThrowIfStopped(stop, name);
    const BeliefNode& node = tree.node(tree.outcome_nodes()[o]);
    for (int i = 0; i < n; ++i) {
      if (Contains(node.alive, i)) positions[i] = PositionAt(scenario, tree, policy, node.id, i);
    }
    std::fill(target.begin(), target.end(), -1);
    const DestinationSet open = tree.OpenDestinations(node.id);
    rule(node, open, positions, target);
    DestinationSet used = 0;
    for (int i = 0; i < n; ++i) {
      if (!Contains(node.alive, i) || target[i] < 0) continue;
      // A rule never sends two robots to one destination or one to a closed one; guard the
      // routes' contract all the same.
      if (!Contains(open, target[i]) || Contains(used, target[i])) continue;
      used |= DestinationSet{1} << target[i];
      policy.routes[o * n + i] = target[i];
    }
  }
  return result;
}

}  // namespace

namespace {
constexpr internal::EnumNames<BaselineKind, 4> kBaselineKindNames = {{
    {BaselineKind::kReactive, "reactive"},
    {BaselineKind::kFixed, "fixed"},
    {BaselineKind::kToward, "toward"},
    {BaselineKind::kCommitted, "committed"},
}};
static_assert(internal::IsCompleteTable(kBaselineKindNames));
}  // namespace

std::string_view ToString(BaselineKind kind) { return internal::NameOf(kBaselineKindNames, kind); }

BaselineKind ParseBaselineKind(std::string_view text) {
  return internal::ParseName(kBaselineKindNames, "baseline kind", text);
}

namespace {
bool HasPair(BaselineKind kind) {
  return kind == BaselineKind::kToward || kind == BaselineKind::kCommitted;
}
}  // namespace

std::string BaselineName(const Scenario& scenario, const Baseline& baseline) {
  if (!HasPair(baseline.kind)) return std::string(ToString(baseline.kind));
  return fmt::format("{}:{}={}", ToString(baseline.kind), scenario.robots.at(baseline.robot).name,
                     scenario.destinations.at(baseline.destination).name);
}

// The one parser of baseline names: every message is complete, so callers only say where the
// text came from.
Baseline ParseBaseline(const Scenario& scenario, std::string_view text) {
  const std::size_t colon = text.find(':');
  const std::string_view kind_text = text.substr(0, colon);
  Baseline baseline;
  if (kind_text == "straight") {
    baseline.kind = BaselineKind::kCommitted;
    baseline.deprecation =
        fmt::format("'{}': 'straight' is deprecated; it is now called 'committed'", text);
  } else {
    try {
      baseline.kind = ParseBaselineKind(kind_text);
    } catch (const std::invalid_argument&) {
      throw std::invalid_argument(
          fmt::format("unknown policy '{}' (expected {})", text, kBaselineSyntax));
    }
  }
  if (!HasPair(baseline.kind)) {
    if (colon != std::string_view::npos) {
      throw std::invalid_argument(
          fmt::format("policy '{}' takes no argument (expected {})", text, kBaselineSyntax));
    }
    return baseline;
  }
  const std::string_view argument =
      colon == std::string_view::npos ? std::string_view{} : text.substr(colon + 1);
  const std::size_t equals = argument.find('=');
  if (equals == std::string_view::npos || equals == 0 || equals + 1 == argument.size()) {
    throw std::invalid_argument(
        fmt::format("policy '{}' needs ROBOT=DESTINATION, as in {}:{}={}", text, kind_text,
                    scenario.robots.empty() ? "r1" : scenario.robots.front().name,
                    scenario.destinations.empty() ? "d1" : scenario.destinations.front().name));
  }
  const std::string_view robot = argument.substr(0, equals);
  const std::string_view destination = argument.substr(equals + 1);
  for (int i = 0; i < scenario.num_robots(); ++i) {
    if (scenario.robots[i].name == robot) baseline.robot = i;
  }
  for (int d = 0; d < scenario.num_destinations(); ++d) {
    if (scenario.destinations[d].name == destination) baseline.destination = d;
  }
  if (baseline.robot < 0) throw std::invalid_argument(fmt::format("no robot named '{}'", robot));
  if (baseline.destination < 0) {
    throw std::invalid_argument(fmt::format("no destination named '{}'", destination));
  }
  return baseline;
}

std::vector<Baseline> StandardBaselines(const Scenario& scenario, int max_pairs) {
  std::vector<Baseline> baselines = {{.kind = BaselineKind::kReactive},
                                     {.kind = BaselineKind::kFixed}};
  if (scenario.num_robots() * scenario.num_destinations() <= max_pairs) {
    for (BaselineKind kind : {BaselineKind::kToward, BaselineKind::kCommitted}) {
      for (int i = 0; i < scenario.num_robots(); ++i) {
        for (int d = 0; d < scenario.num_destinations(); ++d)
          baselines.push_back({.kind = kind, .robot = i, .destination = d});
      }
    }
  }
  return baselines;
}

PolicyTree ReactivePolicy(const Scenario& scenario, const BeliefTree::Options& options,
                          const StopCondition& stop) {
  return BuildWithRule(scenario, options, ReactiveTargets(scenario), stop, "reactive");
}

MoveRule internal::ReactiveRule(const Scenario& scenario) {
  return MovesOf(scenario, ReactiveTargets(scenario));
}

PolicyTree FixedPolicy(const Scenario& scenario, const BeliefTree::Options& options,
                       const StopCondition& stop) {
  internal::ThrowIfInvalid(scenario);
  const int n = scenario.num_robots();
  std::vector<Eigen::Vector2d> starts;
  std::vector<int> robots;
  for (int i = 0; i < n; ++i) {
    robots.push_back(i);
    starts.push_back(scenario.robots[i].start);
  }
  const DestinationSet all = FullSet<DestinationSet>(scenario.num_destinations());
  // With robots_may_idle the leaf rule's assignment is partial (docs/model.md, "Option: robots
  // may idle"): a robot whose every task pays less than idling gets none and waits.
  const std::vector<int> initial = internal::BestAssignment(scenario, 0, robots, starts, all);
  return BuildWithRule(
      scenario, options,
      [&](const BeliefNode& node, DestinationSet open,
          const std::vector<Eigen::Vector2d>& positions, std::vector<int>& target) {
        if (node.kind == NodeKind::kLoneSurvivor) {
          const int i = std::countr_zero(node.alive);
          target[i] =
              internal::BestLoneDestination(scenario, i, node.checkpoint, positions[i], open);
          return;
        }
        RobotSet unassigned = 0;
        DestinationSet left = open;
        for (int i = 0; i < n; ++i) {
          if (!Contains(node.alive, i)) continue;
          if (initial[i] >= 0 && Contains(open, initial[i])) {
            target[i] = initial[i];
            left &= ~(DestinationSet{1} << initial[i]);
          } else {
            unassigned |= RobotSet{1} << i;
          }
        }
        // At the final assignment every robot that can complete a task completes one
        // (docs/model.md), so the robots without a destination of their own share what is left;
        // before it they wait where they are.
        if (node.kind == NodeKind::kFinal) {
          AssignReactively(scenario, node.checkpoint, unassigned, left, positions, target);
        }
      },
      stop, "fixed");
}

PolicyTree CommittedPolicy(const Scenario& scenario, int robot, int destination,
                           const BeliefTree::Options& options, const StopCondition& stop) {
  if (robot < 0 || robot >= scenario.num_robots() || destination < 0 ||
      destination >= scenario.num_destinations()) {
    throw std::invalid_argument(
        fmt::format("CommittedPolicy: robot = {}, destination = {}: need 0 <= robot < {} and "
                    "0 <= destination < {}",
                    robot, destination, scenario.num_robots(), scenario.num_destinations()));
  }
  const DestinationSet mine = DestinationSet{1} << destination;
  return BuildWithRule(
      scenario, options,
      [&](const BeliefNode& node, DestinationSet open,
          const std::vector<Eigen::Vector2d>& positions, std::vector<int>& target) {
        // Only the committed robot can close its destination, so while it is alive the
        // destination is open; the fallback keeps the rule total all the same.
        if (Contains(node.alive, robot) && (open & mine) != 0) {
          target[robot] = destination;
          AssignReactively(scenario, node.checkpoint, node.alive & ~(RobotSet{1} << robot),
                           open & ~mine, positions, target);
        } else {
          AssignReactively(scenario, node.checkpoint, node.alive, open, positions, target);
        }
      },
      stop, "committed");
}

PolicyTree BuildBaseline(const Scenario& scenario, const Baseline& baseline,
                         const BeliefTree::Options& options, const PolicyTree* plan,
                         const StopCondition& stop) {
  switch (baseline.kind) {
    case BaselineKind::kReactive:
      return ReactivePolicy(scenario, options, stop);
    case BaselineKind::kFixed:
      return FixedPolicy(scenario, options, stop);
    case BaselineKind::kToward: {
      TowardOptions toward;
      toward.extra_start = plan;
      toward.stop = stop;
      return TowardPolicy(scenario, baseline.robot, baseline.destination, options, toward);
    }
    case BaselineKind::kCommitted:
      return CommittedPolicy(scenario, baseline.robot, baseline.destination, options, stop);
  }
  throw std::invalid_argument("BuildBaseline: unknown baseline kind");
}

}  // namespace hedge
