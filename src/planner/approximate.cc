// The approximate method (docs/model.md "The approximate method"): at one mission state, the
// remaining team is split into small interacting groups by the no-failure assignment, each
// group is planned exactly on its own destinations, and the groups' root orders are the
// team's. Deciding again at every checkpoint (receding horizon) lets later states regroup.
#include "hedge/approximate.h"

#include <fmt/format.h>

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numeric>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "enum_names.h"
#include "hedge/assignment.h"
#include "hedge/evaluate.h"
#include "model/leaf_rules.h"

namespace hedge {
namespace {

constexpr internal::EnumNames<PlanMethod, 3> kPlanMethodNames = {{
    {PlanMethod::kExact, "exact"},
    {PlanMethod::kApproximate, "approximate"},
    {PlanMethod::kAuto, "auto"},
}};
static_assert(internal::IsCompleteTable(kPlanMethodNames));

// A group of the remaining mission: its robots and destinations (remaining indices, ascending).
struct Group {
  std::vector<int> robots;
  std::vector<int> destinations;
};

std::vector<int> Iota(int count) {
  std::vector<int> all(count);
  std::iota(all.begin(), all.end(), 0);
  return all;
}

// How robots are paired (docs/model.md "The approximate method", step 2).
enum class Pairing {
  // Most interchangeable first: how little robot i loses taking j's destination (or j taking
  // i's), the larger of the two.
  kInterchangeable,
  // Most to gain from hedging first: the chance that i fails before tau_k times what j gains
  // switching to i's destination, plus the same with i and j swapped.
  kRiskWeighted,
};

// The groups of `s` (a remaining mission at its time 0, two or more robots, checkpoints left).
std::vector<Group> FormGroups(const Scenario& s, const ApproximatePolicy::Options& options,
                              Pairing pairing) {
  const int n = s.num_robots(), m = s.num_destinations();
  if (n <= std::max(options.max_group_size, options.max_whole_team)) {
    return {Group{Iota(n), Iota(m)}};
  }
  // psi(i, d) from where the robot stands, and the no-failure assignment sigma.
  Eigen::MatrixXd psi(n, m);
  for (int i = 0; i < n; ++i) {
    for (int d = 0; d < m; ++d) psi(i, d) = internal::DriveTo(s, i, 0, s.robots[i].start, d).reward;
  }
  std::vector<int> sigma = internal::BestAssignment(
      s, 0, Iota(n),
      [&] {
        std::vector<Eigen::Vector2d> starts;
        for (const Robot& r : s.robots) starts.push_back(r.start);
        return starts;
      }(),
      Iota(m));
  const auto value = [&](int i, int d) { return d < 0 ? 0.0 : psi(i, d); };

  std::vector<double> failure(n);
  for (int i = 0; i < n; ++i) failure[i] = 1.0 - s.SurvivalProbability(i, 0, s.num_checkpoints());

  // Pairs that can stand in for each other (a robot without a destination stands in for
  // anyone at no loss of its own), merged greedily, the best score first.
  struct Candidate {
    double score;
    int i, j;
  };
  std::vector<Candidate> candidates;
  candidates.reserve(static_cast<std::size_t>(n) * (n - 1) / 2);
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      double score = -INFINITY;
      if (pairing == Pairing::kInterchangeable) {
        if (sigma[j] >= 0) score = std::max(score, psi(i, sigma[j]) - value(i, sigma[i]));
        if (sigma[i] >= 0) score = std::max(score, psi(j, sigma[i]) - value(j, sigma[j]));
      } else if (sigma[i] >= 0 || sigma[j] >= 0) {
        score = 0.0;
        // i fails, j survives and switches to i's destination (and the other way round).
        if (sigma[i] >= 0) {
          score +=
              failure[i] * (1 - failure[j]) * std::max(0.0, psi(j, sigma[i]) - value(j, sigma[j]));
        }
        if (sigma[j] >= 0) {
          score +=
              failure[j] * (1 - failure[i]) * std::max(0.0, psi(i, sigma[j]) - value(i, sigma[i]));
        }
      }
      if (std::isfinite(score)) candidates.push_back({score, i, j});
    }
  }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    return std::tie(b.score, a.i, a.j) < std::tie(a.score, b.i, b.j);
  });
  std::vector<int> group_of = Iota(n);
  std::vector<std::vector<int>> members(n);
  for (int i = 0; i < n; ++i) members[i] = {i};
  for (const Candidate& c : candidates) {
    const int a = group_of[c.i], b = group_of[c.j];
    if (a == b) continue;
    if (static_cast<int>(members[a].size() + members[b].size()) > options.max_group_size) continue;
    const int keep = std::min(a, b), gone = std::max(a, b);
    for (int r : members[gone]) group_of[r] = keep;
    members[keep].insert(members[keep].end(), members[gone].begin(), members[gone].end());
    std::sort(members[keep].begin(), members[keep].end());
    members[gone].clear();
  }
  std::vector<Group> groups;
  std::vector<int> index_of(n, -1);
  for (int g = 0; g < n; ++g) {
    if (members[g].empty()) continue;
    index_of[g] = static_cast<int>(groups.size());
    groups.push_back(Group{members[g], {}});
  }
  std::vector<bool> assigned(m, false);
  for (int i = 0; i < n; ++i) {
    if (sigma[i] < 0) continue;
    groups[index_of[group_of[i]]].destinations.push_back(sigma[i]);
    assigned[sigma[i]] = true;
  }
  // Spares: each unassigned destination to the group that values it most (the first on
  // ties), each group keeping its max_spare_destinations best.
  std::vector<std::vector<std::pair<double, int>>> spares(groups.size());
  for (int d = 0; d < m; ++d) {
    if (assigned[d]) continue;
    int best = -1;
    double best_value = -INFINITY;
    for (int i = 0; i < n; ++i) {
      if (psi(i, d) > best_value) best_value = psi(i, d), best = index_of[group_of[i]];
    }
    spares[best].push_back({-best_value, d});
  }
  for (std::size_t g = 0; g < groups.size(); ++g) {
    std::sort(spares[g].begin(), spares[g].end());
    const int keep =
        std::min<int>(options.max_spare_destinations, static_cast<int>(spares[g].size()));
    for (int q = 0; q < keep; ++q) groups[g].destinations.push_back(spares[g][q].second);
    // A group left without any (more robots than destinations, none spare): each member's
    // best destination, shared with the group that holds it (no joint plan for it).
    if (groups[g].destinations.empty()) {
      for (int i : groups[g].robots) {
        int best = 0;
        for (int d = 1; d < m; ++d) best = psi(i, d) > psi(i, best) ? d : best;
        groups[g].destinations.push_back(best);
      }
    }
    std::sort(groups[g].destinations.begin(), groups[g].destinations.end());
    groups[g].destinations.erase(
        std::unique(groups[g].destinations.begin(), groups[g].destinations.end()),
        groups[g].destinations.end());
  }
  return groups;
}

Scenario GroupScenario(const Scenario& s, const Group& group) {
  Scenario g;
  g.name = s.name + "/group";
  g.time_cost = s.time_cost;
  g.checkpoints = s.checkpoints;
  g.robots_may_idle = s.robots_may_idle;
  for (int r : group.robots) g.robots.push_back(s.robots[r]);
  for (int d : group.destinations) g.destinations.push_back(s.destinations[d]);
  return g;
}

// Order to head from `from` straight for destination d until tau_1 (remaining time): finish
// there when it is reachable and no other robot finishes there in this interval, else the
// farthest point along the way (the destination itself, to wait there, when it is taken).
Order HeadFor(const Scenario& s, int robot, int d, std::vector<bool>& taken) {
  const Robot& r = s.robots[robot];
  const Eigen::Vector2d target = s.destinations[d].position;
  const double reach = r.speed * s.checkpoints.front();
  const double distance = (target - r.start).norm();
  Order order;
  if (distance <= reach && !taken[d]) {
    order.kind = OrderKind::kFinish;
    order.destination = d;
    taken[d] = true;
  } else {
    order.kind = OrderKind::kWaypoint;
    order.position = distance <= reach
                         ? target
                         : Eigen::Vector2d(r.start + (target - r.start) * (reach / distance));
  }
  return order;
}

// What one group does from the state: its exact plan's root orders (or, alone, its best
// destination to head for) and that plan's value.
struct GroupDecision {
  double value = 0.0;
  std::vector<Order> orders;  // per member; kFinish and kWaypoint (remaining indices)
  std::vector<int> head;      // per member: a destination to head for, or -1
};

GroupDecision DecideGroup(const Scenario& s, const Group& group, const Planner& planner) {
  const Scenario gs = GroupScenario(s, group);
  const int size = static_cast<int>(group.robots.size());
  GroupDecision decision;
  decision.orders.assign(size, Order{});
  decision.head.assign(size, -1);
  if (size == 1) {
    const int i = group.robots[0];
    const int q =
        internal::BestLoneDestination(gs, 0, 0, gs.robots[0].start, Iota(gs.num_destinations()));
    if (q < 0) {
      decision.orders[0] = {OrderKind::kWaypoint, s.robots[i].start, -1};  // idles where it is
    } else {
      decision.head[0] = group.destinations[q];
      decision.value = internal::DriveTo(gs, 0, 0, gs.robots[0].start, q).ExpectedReward();
    }
    return decision;
  }
  const Plan plan = planner.Solve(gs);
  decision.value = plan.evaluation.expected_reward;
  if (plan.tree.node(0).kind == NodeKind::kDecision) {
    for (int q = 0; q < size; ++q) {
      const int f = plan.tree.FinishDestination(0, q);
      decision.orders[q] =
          f >= 0 ? Order{OrderKind::kFinish, Eigen::Vector2d::Zero(), group.destinations[f]}
                 : Order{OrderKind::kWaypoint, plan.policy.waypoint(0, q), -1};
    }
    return decision;
  }
  // Not expected (two or more robots with checkpoints left decide), but follow the group's
  // fixed routes if it happens.
  for (const Outcome& outcome : plan.evaluation.outcomes) {
    if (outcome.node != 0) continue;
    for (const Route& route : outcome.routes) {
      decision.head[route.robot] = group.destinations[route.destination];
    }
  }
  return decision;
}

// The groups and their decisions at a state.
struct Partition {
  std::vector<Group> groups;
  std::vector<GroupDecision> decisions;
  double value = 0.0;  // the sum of the groups' plan values
};

Partition ChosenPartition(const Scenario& s, const ApproximatePolicy::Options& options) {
  // Each pairing rule proposes a partition; the one whose groups' exact plans are worth more
  // in total wins (the first on ties). A group both propose is planned once.
  const Planner planner(options.planner);
  std::map<std::pair<std::vector<int>, std::vector<int>>, GroupDecision> planned;
  Partition best;
  best.value = -INFINITY;
  std::vector<Pairing> pairings = {Pairing::kInterchangeable};
  if (options.compare_pairings) pairings.push_back(Pairing::kRiskWeighted);
  for (Pairing pairing : pairings) {
    Partition candidate;
    for (const Group& group : FormGroups(s, options, pairing)) {
      const auto key = std::make_pair(group.robots, group.destinations);
      auto it = planned.find(key);
      if (it == planned.end()) it = planned.emplace(key, DecideGroup(s, group, planner)).first;
      candidate.groups.push_back(group);
      candidate.decisions.push_back(it->second);
      candidate.value += it->second.value;
    }
    if (candidate.value > best.value) best = std::move(candidate);
  }
  return best;
}

}  // namespace

std::string_view ToString(PlanMethod method) { return internal::NameOf(kPlanMethodNames, method); }

PlanMethod ParsePlanMethod(std::string_view text) {
  return internal::ParseName(kPlanMethodNames, "method", text);
}

Planner::Options ApproximatePolicy::Options::GroupPlannerOptions() {
  Planner::Options options;
  options.num_threads = 1;
  options.max_seconds = 0.0;
  return options;
}

bool ApproximatePolicy::Options::IsValid(std::string* why) const {
  std::vector<std::string> problems;
  if (max_group_size < 1) {
    problems.push_back(fmt::format("max_group_size = {}: must be >= 1", max_group_size));
  }
  if (max_whole_team < 1) {
    problems.push_back(fmt::format("max_whole_team = {}: must be >= 1", max_whole_team));
  }
  if (max_spare_destinations < 0) {
    problems.push_back(
        fmt::format("max_spare_destinations = {}: must be >= 0", max_spare_destinations));
  }
  std::string planner_why;
  if (!planner.IsValid(&planner_why)) problems.push_back("planner." + planner_why);
  if (why != nullptr) {
    why->clear();
    for (const std::string& p : problems) *why += (why->empty() ? "" : "\n") + p;
  }
  return problems.empty();
}

ApproximatePolicy::ApproximatePolicy(Scenario scenario, Options options)
    : scenario_(std::move(scenario)), options_(std::move(options)) {
  std::string why;
  if (!scenario_.IsValid(&why)) throw ScenarioError({why});
  if (!options_.IsValid(&why)) throw std::invalid_argument("ApproximatePolicy::Options: " + why);
}

std::vector<std::vector<int>> ApproximatePolicy::Groups(const MissionState& state) const {
  const RemainingMission remaining = Remaining(scenario_, state);
  std::vector<std::vector<int>> groups;
  if (remaining.Empty()) return groups;
  const Scenario& s = remaining.scenario;
  if (s.num_robots() < 2 || s.num_checkpoints() == 0) {
    groups.push_back(remaining.robots);
    return groups;
  }
  for (const Group& g : ChosenPartition(s, options_).groups) {
    std::vector<int> robots;
    for (int r : g.robots) robots.push_back(remaining.robots[r]);
    groups.push_back(robots);
  }
  return groups;
}

Orders ApproximatePolicy::Next(const MissionState& state) const {
  const RemainingMission remaining = Remaining(scenario_, state);
  Orders local;
  local.method = "approximate";
  local.orders.assign(remaining.robots.size(), Order{});
  if (remaining.Empty()) return ToOriginal(scenario_, remaining, local);
  const Scenario& s = remaining.scenario;
  const int n = s.num_robots();
  const std::vector<int> all = Iota(s.num_destinations());

  // The routes are fixed (docs/model.md's leaf rules): a lone survivor, or the last checkpoint.
  if (n == 1 || s.num_checkpoints() == 0) {
    std::vector<int> destination;
    if (n == 1) {
      destination = {internal::BestLoneDestination(s, 0, 0, s.robots[0].start, all)};
    } else {
      std::vector<Eigen::Vector2d> starts;
      for (const Robot& r : s.robots) starts.push_back(r.start);
      destination = internal::BestAssignment(s, 0, Iota(n), starts, all);
    }
    for (int i = 0; i < n; ++i) {
      if (destination[i] < 0) continue;
      local.orders[i] = {OrderKind::kDestination, Eigen::Vector2d::Zero(), destination[i]};
      local.expected_reward +=
          internal::DriveTo(s, i, 0, s.robots[i].start, destination[i]).ExpectedReward();
    }
    return ToOriginal(scenario_, remaining, local);
  }

  const Partition chosen = ChosenPartition(s, options_);
  local.expected_reward = chosen.value;
  std::vector<bool> taken(s.num_destinations(), false);
  // The planned finishes first (groups share no destination), then the robots heading for a
  // destination finish there only if nobody else does in this interval.
  for (std::size_t g = 0; g < chosen.groups.size(); ++g) {
    const std::vector<int>& robots = chosen.groups[g].robots;
    for (std::size_t q = 0; q < robots.size(); ++q) {
      const Order& order = chosen.decisions[g].orders[q];
      local.orders[robots[q]] = order;
      if (order.kind == OrderKind::kFinish) taken[order.destination] = true;
    }
  }
  for (std::size_t g = 0; g < chosen.groups.size(); ++g) {
    const std::vector<int>& robots = chosen.groups[g].robots;
    for (std::size_t q = 0; q < robots.size(); ++q) {
      const int d = chosen.decisions[g].head[q];
      if (d >= 0) local.orders[robots[q]] = HeadFor(s, robots[q], d, taken);
    }
  }
  return ToOriginal(scenario_, remaining, local);
}

Plan ApproximatePlan(const Scenario& scenario, const ApproximatePolicy::Options& options,
                     const BeliefTree::Options& tree_options, const StopCondition& stop) {
  const auto start = std::chrono::steady_clock::now();
  const ApproximatePolicy policy(scenario, options);
  const int n = scenario.num_robots();
  int decisions = 0;
  PolicyTree built = BuildPolicy(
      scenario, tree_options,
      [&](const BeliefTree& tree, const BeliefNode& node,
          const std::vector<Eigen::Vector2d>& positions, std::vector<Move>& moves) {
        if (stop.ShouldStop()) {
          throw std::runtime_error(fmt::format(
              "the approximate plan was stopped after {} of its decision nodes", decisions));
        }
        MissionState state;
        state.checkpoint = node.checkpoint;
        for (int r = 0; r < n; ++r) {
          const bool alive = Contains(node.alive, r);
          if (alive) state.alive.push_back(r);
          state.positions.push_back(alive ? positions[r] : scenario.robots[r].start);
          if (Contains(node.finished, r)) {
            state.finished.emplace_back(r, tree.FinishedDestination(node.id, r));
          }
        }
        for (int d = 0; d < scenario.num_destinations(); ++d) {
          if (Contains(node.closed, d)) state.closed.push_back(d);
        }
        const Orders orders = policy.Next(state);
        for (int r : state.alive) {
          const Order& order = orders.orders[r];
          moves[r].waypoint = order.kind == OrderKind::kWaypoint ? order.position : positions[r];
          if (order.kind == OrderKind::kFinish) moves[r].finish_destination = order.destination;
        }
        ++decisions;
      });
  const auto built_at = std::chrono::steady_clock::now();
  Plan plan;
  plan.scenario = scenario;
  plan.tree = std::move(built.tree);
  plan.policy = std::move(built.policy);
  plan.evaluation = Evaluate(plan.scenario, plan.tree, plan.policy);
  Planner::Summary& summary = plan.summary;
  summary.method = "approximate";
  summary.termination = plan.tree.num_decision_nodes() > 0 ? PlanTermination::kConverged
                                                           : PlanTermination::kNothingToOptimise;
  summary.message = fmt::format(
      "approximate: groups of at most {} robots planned exactly at each of {} decision nodes",
      options.max_group_size, plan.tree.num_decision_nodes());
  summary.num_decision_nodes = plan.tree.num_decision_nodes();
  for (int id : plan.tree.decision_nodes())
    summary.num_waypoints += Count(plan.tree.node(id).alive);
  summary.expected_reward = plan.evaluation.expected_reward;
  summary.options = options.planner;
  summary.options.tree = tree_options;
  summary.solve_seconds = std::chrono::duration<double>(built_at - start).count();
  summary.total_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return plan;
}

std::vector<Orders> AllAliveBranch(const ApproximatePolicy& policy, const StopCondition& stop) {
  const Scenario& s = policy.scenario();
  std::vector<Orders> branch;
  MissionState state = InitialState(s);
  for (;;) {
    if (!branch.empty() && stop.ShouldStop()) break;
    Orders orders = policy.Next(state);
    const bool fixed = std::none_of(orders.orders.begin(), orders.orders.end(), [](const Order& o) {
      return o.kind == OrderKind::kWaypoint || o.kind == OrderKind::kFinish;
    });
    branch.push_back(std::move(orders));
    const Orders& last = branch.back();
    if (fixed || state.checkpoint >= s.num_checkpoints()) break;
    // Everybody survives: waypoints are reached, finishes reported.
    MissionState next;
    next.checkpoint = state.checkpoint + 1;
    next.positions = state.positions;
    next.finished = state.finished;
    next.closed = state.closed;
    for (int r : state.alive) {
      const Order& order = last.orders[r];
      if (order.kind == OrderKind::kFinish) {
        next.finished.emplace_back(r, order.destination);
        next.closed.push_back(order.destination);
      } else {
        if (order.kind == OrderKind::kWaypoint) next.positions[r] = order.position;
        next.alive.push_back(r);
      }
    }
    std::sort(next.finished.begin(), next.finished.end());
    std::sort(next.closed.begin(), next.closed.end());
    state = std::move(next);
  }
  return branch;
}

namespace {

// Planner::Estimate is within this factor of the measured solve times on its calibration set
// (docs/benchmarks.md, "Time estimate"): auto starts the exact planner only when even this
// multiple of the estimate fits the time limit, so that it never starts a tree it cannot finish.
constexpr double kEstimateMargin = 2.5;

}  // namespace

MethodChoice ChooseMethod(const Scenario& scenario, PlanMethod requested,
                          const Planner::Options& options) {
  const int n = scenario.num_robots(), k = scenario.num_checkpoints();
  if (requested != PlanMethod::kAuto) {
    return {requested, fmt::format("{}: as requested (--method {})", ToString(requested),
                                   ToString(requested))};
  }
  std::string why;
  if (scenario.num_destinations() > kMaxTreeDestinations) {
    return {PlanMethod::kApproximate,
            fmt::format("approximate: {} destinations, more than the {} an exact belief tree holds",
                        scenario.num_destinations(), kMaxTreeDestinations)};
  }
  if (!options.tree.IsValid(n, k, &why)) {
    return {PlanMethod::kApproximate,
            fmt::format("approximate: the exact belief tree does not fit: {}", why)};
  }
  const double estimate = Planner(options).Estimate(scenario).seconds;
  if (options.max_seconds > 0 && kEstimateMargin * estimate > options.max_seconds) {
    return {PlanMethod::kApproximate,
            fmt::format("approximate: the exact planner would take about {:.3g} s (up to {:.3g} s), "
                        "more than --max-seconds {:g}",
                        estimate, kEstimateMargin * estimate, options.max_seconds)};
  }
  return {PlanMethod::kExact,
          fmt::format("exact: {} robots x {} checkpoints fit the tree limits and the exact "
                      "planner's estimate ({:.3g} s) fits {}",
                      n, k, estimate,
                      options.max_seconds > 0
                          ? fmt::format("--max-seconds {:g}", options.max_seconds)
                          : std::string("no time limit"))};
}

}  // namespace hedge
