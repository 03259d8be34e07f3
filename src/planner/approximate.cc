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
#include <atomic>
#include <cstring>
#include <map>
#include <mutex>
#include <numeric>
#include <shared_mutex>
#include <stdexcept>
#include <string>
#include <tuple>
#include <unordered_map>
#include <utility>
#include <vector>

#include "enum_names.h"
#include "hedge/assignment.h"
#include "hedge/evaluate.h"
#include "hedge/io/names.h"
#include "hedge/policy.h"
#include "model/leaf_rules.h"
#include "model/policy_rules.h"
#include "model/state_key.h"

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
// A pair of robots that could stand in for each other, and how much that is worth.
struct PairCandidate {
  double score;
  int i, j;
};

// Every pair that can stand in for each other (a robot without a destination stands in for
// anyone at no loss of its own), the best score first. psi(i, d) is robot i's reward at d from
// its start, sigma the no-failure assignment.
std::vector<PairCandidate> PairCandidates(const Scenario& s, const Eigen::MatrixXd& psi,
                                          const std::vector<int>& sigma, Pairing pairing) {
  const int n = s.num_robots();
  const auto value = [&](int i, int d) { return d < 0 ? 0.0 : psi(i, d); };
  std::vector<double> failure(n);
  for (int i = 0; i < n; ++i) failure[i] = 1.0 - s.SurvivalProbability(i, 0, s.num_checkpoints());
  std::vector<PairCandidate> candidates;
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
  std::sort(candidates.begin(), candidates.end(),
            [](const PairCandidate& a, const PairCandidate& b) {
              return std::tie(b.score, a.i, a.j) < std::tie(a.score, b.i, b.j);
            });
  return candidates;
}

// The candidates merged greedily into groups of at most max_group_size robots: group_of[i] is
// robot i's group's lowest original index, members[g] its robots (empty for merged-away g).
void MergePairs(const std::vector<PairCandidate>& candidates, int max_group_size,
                std::vector<int>& group_of, std::vector<std::vector<int>>& members) {
  const int n = static_cast<int>(group_of.size());
  group_of = Iota(n);
  members.assign(n, {});
  for (int i = 0; i < n; ++i) members[i] = {i};
  for (const PairCandidate& c : candidates) {
    const int a = group_of[c.i], b = group_of[c.j];
    if (a == b) continue;
    if (static_cast<int>(members[a].size() + members[b].size()) > max_group_size) continue;
    const int keep = std::min(a, b), gone = std::max(a, b);
    for (int r : members[gone]) group_of[r] = keep;
    members[keep].insert(members[keep].end(), members[gone].begin(), members[gone].end());
    std::sort(members[keep].begin(), members[keep].end());
    members[gone].clear();
  }
}

// Each group's destinations: its robots' sigma ones, then spares (each unassigned destination
// to the group that values it most, the first on ties, each group keeping its
// max_spare_destinations best); index_of maps a group_of value to its place in `groups`.
void AssignDestinations(const Eigen::MatrixXd& psi, const std::vector<int>& sigma,
                        const std::vector<int>& group_of, const std::vector<int>& index_of,
                        int max_spare_destinations, std::vector<Group>& groups) {
  const int n = static_cast<int>(psi.rows()), m = static_cast<int>(psi.cols());
  std::vector<bool> assigned(m, false);
  for (int i = 0; i < n; ++i) {
    if (sigma[i] < 0) continue;
    groups[index_of[group_of[i]]].destinations.push_back(sigma[i]);
    assigned[sigma[i]] = true;
  }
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
    const int keep = std::min<int>(max_spare_destinations, static_cast<int>(spares[g].size()));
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
}

std::vector<Group> FormGroups(const Scenario& s, const ApproximatePolicy::Options& options,
                              Pairing pairing, int max_group_size) {
  const int n = s.num_robots(), m = s.num_destinations();
  if (n <= std::max(max_group_size, options.max_whole_team)) {
    return {Group{Iota(n), Iota(m)}};
  }
  // psi(i, d) from where the robot stands, and the no-failure assignment sigma.
  Eigen::MatrixXd psi(n, m);
  for (int i = 0; i < n; ++i) {
    for (int d = 0; d < m; ++d) psi(i, d) = internal::DriveTo(s, i, 0, s.robots[i].start, d).reward;
  }
  std::vector<Eigen::Vector2d> starts;
  for (const Robot& r : s.robots) starts.push_back(r.start);
  const std::vector<int> sigma = internal::BestAssignment(s, 0, Iota(n), starts, Iota(m));

  std::vector<int> group_of(n);
  std::vector<std::vector<int>> members;
  MergePairs(PairCandidates(s, psi, sigma, pairing), max_group_size, group_of, members);
  std::vector<Group> groups;
  std::vector<int> index_of(n, -1);
  for (int g = 0; g < n; ++g) {
    if (members[g].empty()) continue;
    index_of[g] = static_cast<int>(groups.size());
    groups.push_back(Group{members[g], {}});
  }
  AssignDestinations(psi, sigma, group_of, index_of, options.max_spare_destinations, groups);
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
// destination to head for) and that plan's value. Destinations are the group's own indices
// (into its scenario), so that states whose groups have the same numbers share the decision.
struct GroupDecision {
  double value = 0.0;
  std::vector<Order> orders;  // per member; kFinish and kWaypoint
  std::vector<int> head;      // per member: a destination to head for, or -1
};

GroupDecision DecideGroup(const Scenario& gs, const Planner& planner, const StopCondition& stop) {
  const int size = gs.num_robots();
  GroupDecision decision;
  decision.orders.assign(size, Order{});
  decision.head.assign(size, -1);
  if (size == 1) {
    const int q =
        internal::BestLoneDestination(gs, 0, 0, gs.robots[0].start, Iota(gs.num_destinations()));
    if (q < 0) {
      decision.orders[0] = {OrderKind::kWaypoint, gs.robots[0].start, -1};  // idles where it is
    } else {
      decision.head[0] = q;
      decision.value = internal::DriveTo(gs, 0, 0, gs.robots[0].start, q).ExpectedReward();
    }
    return decision;
  }
  const Plan plan = planner.Solve(gs, stop);
  decision.value = plan.evaluation.expected_reward;
  if (plan.tree.node(0).kind == NodeKind::kDecision) {
    for (int q = 0; q < size; ++q) {
      const int f = plan.tree.FinishDestination(0, q);
      decision.orders[q] = f >= 0 ? Order{OrderKind::kFinish, Eigen::Vector2d::Zero(), f}
                                  : Order{OrderKind::kWaypoint, plan.policy.waypoint(0, q), -1};
    }
    return decision;
  }
  // Not expected (two or more robots with checkpoints left decide), but follow the group's
  // fixed routes if it happens.
  for (const Outcome& outcome : plan.evaluation.outcomes) {
    if (outcome.node != 0) continue;
    for (const Route& route : outcome.routes) decision.head[route.robot] = route.destination;
  }
  return decision;
}

// The group plan's key: every number its scenario is made of, bit for bit (not the names).
std::string GroupKey(const Scenario& gs) {
  std::string key;
  const auto put = [&](double x) { internal::AppendBits(key, x); };
  put(gs.time_cost);
  put(gs.robots_may_idle ? 1.0 : 0.0);
  put(gs.num_robots());
  for (const Robot& r : gs.robots) {
    put(r.start.x()), put(r.start.y()), put(r.speed);
    // The whole schedule: two groups that differ only in a later piece plan differently.
    put(static_cast<double>(r.failure_rate.pieces.size()));
    for (const RatePiece& piece : r.failure_rate.pieces) put(piece.until), put(piece.rate);
  }
  put(gs.num_destinations());
  for (const Destination& d : gs.destinations)
    put(d.position.x()), put(d.position.y()), put(d.reward);
  for (double t : gs.checkpoints) put(t);
  return key;
}

}  // namespace

struct ApproximatePolicy::GroupCache {
  std::shared_mutex mutex;
  std::unordered_map<std::string, std::shared_ptr<const GroupDecision>> plans;
  std::atomic<std::int64_t> computed{0};
  // Decisions by MissionStateKey (Decision is defined further down).
  std::shared_mutex decisions_mutex;
  std::unordered_map<std::string, std::shared_ptr<const Decision>> decisions;
};

namespace {

// One group's decision, from the cache when its numbers were planned before. A plan the stop
// cut short is not remembered: the memory must give what a whole plan gives.
std::shared_ptr<const GroupDecision> CachedDecision(const Scenario& gs, const Planner& planner,
                                                    ApproximatePolicy::GroupCache& cache,
                                                    std::int64_t capacity,
                                                    const StopCondition& stop) {
  if (gs.num_robots() == 1) {
    return std::make_shared<const GroupDecision>(DecideGroup(gs, planner, stop));
  }
  std::string key;
  if (capacity > 0) {
    key = GroupKey(gs);
    const std::shared_lock lock(cache.mutex);
    const auto found = cache.plans.find(key);
    if (found != cache.plans.end()) return found->second;
  }
  auto decision = std::make_shared<const GroupDecision>(DecideGroup(gs, planner, stop));
  ++cache.computed;
  if (capacity > 0 && !stop.ShouldStop()) {
    const std::unique_lock lock(cache.mutex);
    if (static_cast<std::int64_t>(cache.plans.size()) < capacity)
      cache.plans.emplace(key, decision);
  }
  return decision;
}

// The groups of one candidate partition and their decisions at a state.
struct Partition {
  std::vector<Group> groups;
  std::vector<std::shared_ptr<const GroupDecision>> decisions;
  double value = 0.0;  // the sum of the groups' plan values
};

// The candidate partitions at a state: one per pairing rule (pairs), and for small teams the
// same rules with groups of three; duplicates dropped.
std::vector<Partition> CandidatePartitions(const Scenario& s,
                                           const ApproximatePolicy::Options& options,
                                           ApproximatePolicy::GroupCache& cache,
                                           const StopCondition& stop) {
  const Planner planner(options.planner);
  std::vector<std::pair<Pairing, int>> rules = {
      {Pairing::kInterchangeable, options.max_group_size}};
  if (options.compare_pairings) rules.push_back({Pairing::kRiskWeighted, options.max_group_size});
  if (s.num_robots() <= options.max_triple_team && options.max_group_size < 3) {
    rules.push_back({Pairing::kInterchangeable, 3});
    if (options.compare_pairings) rules.push_back({Pairing::kRiskWeighted, 3});
  }
  std::vector<Partition> partitions;
  std::vector<std::vector<std::vector<int>>> seen;
  for (const auto& [pairing, size] : rules) {
    Partition candidate;
    candidate.groups = FormGroups(s, options, pairing, size);
    std::vector<std::vector<int>> signature;
    for (const Group& g : candidate.groups) {
      signature.push_back(g.robots);
      signature.back().push_back(-1);
      signature.back().insert(signature.back().end(), g.destinations.begin(), g.destinations.end());
    }
    if (std::find(seen.begin(), seen.end(), signature) != seen.end()) continue;
    seen.push_back(signature);
    for (const Group& group : candidate.groups) {
      candidate.decisions.push_back(CachedDecision(GroupScenario(s, group), planner, cache,
                                                   options.max_cached_group_plans, stop));
      candidate.value += candidate.decisions.back()->value;
    }
    partitions.push_back(std::move(candidate));
  }
  return partitions;
}

// A partition's orders for the team (remaining indices): the planned finishes first (groups
// share no destination), then the robots heading for a destination finish there only if
// nobody else does in this interval.
std::vector<Order> TeamOrders(const Scenario& s, const Partition& partition) {
  std::vector<Order> orders(s.num_robots());
  std::vector<bool> taken(s.num_destinations(), false);
  for (std::size_t g = 0; g < partition.groups.size(); ++g) {
    const Group& group = partition.groups[g];
    for (std::size_t q = 0; q < group.robots.size(); ++q) {
      Order order = partition.decisions[g]->orders[q];
      if (order.kind == OrderKind::kFinish) {
        order.destination = group.destinations[order.destination];
        taken[order.destination] = true;
      }
      orders[group.robots[q]] = order;
    }
  }
  for (std::size_t g = 0; g < partition.groups.size(); ++g) {
    const Group& group = partition.groups[g];
    for (std::size_t q = 0; q < group.robots.size(); ++q) {
      const int d = partition.decisions[g]->head[q];
      if (d >= 0)
        orders[group.robots[q]] = HeadFor(s, group.robots[q], group.destinations[d], taken);
    }
  }
  return orders;
}

// The exact value of the remaining mission `s` (two or more robots, checkpoints left) when
// the team follows `first` at its root (null: reactive's decision there too) and reactive's at
// every later decision node (docs/model.md "Comparison strategies"); the leaves follow the
// leaf rules. *root gets the root's orders.
double RolloutValue(const Scenario& s, const std::vector<Order>* first, std::vector<Order>* root) {
  const int n = s.num_robots();
  const PolicyTree built = BuildPolicy(
      s, BeliefTree::Options{},
      [&](const BeliefTree& tree, const BeliefNode& node,
          const std::vector<Eigen::Vector2d>& positions, std::vector<Move>& moves) {
        if (node.id == 0 && first != nullptr) {
          for (int i = 0; i < n; ++i) {
            if (!Contains(node.alive, i)) continue;
            const Order& o = (*first)[i];
            moves[i].waypoint = o.kind == OrderKind::kWaypoint ? o.position : positions[i];
            if (o.kind == OrderKind::kFinish) {
              moves[i].finish_destination = o.destination;
              moves[i].waypoint = s.destinations[o.destination].position;
            }
          }
          return;
        }
        std::vector<int> rows;
        std::vector<Eigen::Vector2d> at;
        for (int i = 0; i < n; ++i) {
          if (!Contains(node.alive, i)) continue;
          rows.push_back(i);
          at.push_back(positions[i]);
        }
        const std::vector<int> target =
            internal::BestAssignment(s, node.checkpoint, rows, at, tree.OpenDestinations(node.id));
        DestinationSet taken = node.closed;
        for (std::size_t r = 0; r < rows.size(); ++r) {
          moves[rows[r]] = hedge::HeadFor(s, tree, node, rows[r], at[r], target[r], &taken);
        }
      });
  if (root != nullptr) {
    root->assign(n, Order{});
    for (int i = 0; i < n; ++i) {
      const int f = built.tree.FinishDestination(0, i);
      (*root)[i] = f >= 0 ? Order{OrderKind::kFinish, Eigen::Vector2d::Zero(), f}
                          : Order{OrderKind::kWaypoint, built.policy.waypoint(0, i), -1};
    }
  }
  return Evaluate(s, built.tree, built.policy).expected_reward;
}

// The exact value of the remaining mission when the team follows `first` (remaining indices)
// at its root and `policy` at every later decision node, each asked with the original
// scenario's mission state there (so that a plan or a trial asking for that state later gets
// the remembered decision, bit for bit); the leaves follow the leaf rules.
double OwnPolicyValue(const ApproximatePolicy& policy, const MissionState& state,
                      const RemainingMission& remaining, const std::vector<Order>& first,
                      const StopCondition& stop) {
  const Scenario& s = remaining.scenario;
  const int n = s.num_robots();
  std::vector<int> local(policy.scenario().num_destinations(), -1);
  for (std::size_t d = 0; d < remaining.destinations.size(); ++d)
    local[remaining.destinations[d]] = static_cast<int>(d);
  const PolicyTree built = BuildPolicy(
      s, BeliefTree::Options{},
      [&](const BeliefTree& tree, const BeliefNode& node,
          const std::vector<Eigen::Vector2d>& positions, std::vector<Move>& moves) {
        if (node.id == 0) {
          for (int i = 0; i < n; ++i) {
            const Order& o = first[i];
            moves[i].waypoint = o.kind == OrderKind::kWaypoint ? o.position : positions[i];
            if (o.kind == OrderKind::kFinish) moves[i].finish_destination = o.destination;
          }
          return;
        }
        MissionState child;
        child.checkpoint = state.checkpoint + node.checkpoint;
        child.positions = state.positions;
        child.finished = state.finished;
        child.closed = state.closed;
        for (int i = 0; i < n; ++i) {
          const int r = remaining.robots[i];
          if (Contains(node.alive, i)) {
            child.alive.push_back(r);
            child.positions[r] = positions[i];
          }
          if (Contains(node.finished, i)) {
            child.finished.emplace_back(
                r, remaining.destinations[tree.FinishedDestination(node.id, i)]);
          }
        }
        for (int d = 0; d < s.num_destinations(); ++d) {
          if (Contains(node.closed, d)) child.closed.push_back(remaining.destinations[d]);
        }
        std::sort(child.finished.begin(), child.finished.end());
        std::sort(child.closed.begin(), child.closed.end());
        const Orders orders = policy.Next(child, stop);
        for (int i = 0; i < n; ++i) {
          if (!Contains(node.alive, i)) continue;
          const Order& o = orders.orders[remaining.robots[i]];
          moves[i].waypoint = o.kind == OrderKind::kWaypoint ? o.position : positions[i];
          if (o.kind == OrderKind::kFinish) moves[i].finish_destination = local[o.destination];
        }
      });
  return Evaluate(s, built.tree, built.policy).expected_reward;
}

}  // namespace

// The decision at a state with two or more robots and checkpoints left.
struct ApproximatePolicy::Decision {
  std::vector<Order> orders;  // remaining indices
  double value = 0.0;
  std::vector<Group> groups;  // the partition used (empty: reactive's decision)
  bool scored = false;        // by the tree (then remembered: the comparison re-asks these)
};

namespace {

using Decision = ApproximatePolicy::Decision;

// The orders robot i could take instead of its order in `orders`: heading for each destination,
// or its order in each candidate partition (finishes only at destinations nobody else takes).
std::vector<Order> AlternativeOrders(const Scenario& s, const std::vector<Partition>& partitions,
                                     const std::vector<Order>& orders, int i) {
  const int n = s.num_robots(), m = s.num_destinations();
  std::vector<bool> taken(m, false);
  for (int j = 0; j < n; ++j) {
    if (j != i && orders[j].kind == OrderKind::kFinish) taken[orders[j].destination] = true;
  }
  std::vector<Order> tries;
  for (int d = 0; d < m; ++d) {
    std::vector<bool> t = taken;
    tries.push_back(HeadFor(s, i, d, t));
  }
  for (const Partition& p : partitions) {
    const Order o = TeamOrders(s, p)[i];
    if (o.kind != OrderKind::kFinish || !taken[o.destination]) tries.push_back(o);
  }
  return tries;
}

// Up to `passes` rounds of one robot at a time, its order replaced by each alternative, kept
// when the rollout score rises (the groups cannot see a robot outside them that should back up
// their destinations, nor which spare to hedge toward). True when an order changed.
bool ImproveRobotByRobot(const Scenario& s, const std::vector<Partition>& partitions, int passes,
                         const StopCondition& stop, Decision& best) {
  bool changed = false;
  for (int pass = 0; pass < passes; ++pass) {
    bool improved = false;
    for (int i = 0; i < s.num_robots(); ++i) {
      for (const Order& o : AlternativeOrders(s, partitions, best.orders, i)) {
        if (stop.ShouldStop()) return changed;
        const Order& now = best.orders[i];
        if (o.kind == now.kind && o.destination == now.destination &&
            (o.kind != OrderKind::kWaypoint || o.position == now.position)) {
          continue;
        }
        std::vector<Order> orders = best.orders;
        orders[i] = o;
        const double value = RolloutValue(s, &orders, nullptr);
        if (value > best.value + 1e-12 * (1 + std::abs(value))) {
          best.orders = std::move(orders);
          best.value = value;
          improved = changed = true;
        }
      }
    }
    if (!improved) break;
  }
  return changed;
}

// The rollout scores "then reactive"; the policy itself follows later. Keeps whichever of the
// searched decision and the one before the search is worth more when the policy follows.
void KeepBetterByOwnPolicy(const ApproximatePolicy& policy, const MissionState& state,
                           const RemainingMission& remaining, const Decision& before,
                           const StopCondition& stop, Decision& best) {
  const double searched = OwnPolicyValue(policy, state, remaining, best.orders, stop);
  const double kept = OwnPolicyValue(policy, state, remaining, before.orders, stop);
  if (kept > searched + 1e-12 * (1 + std::abs(kept))) {
    best = before;
    best.value = kept;
  } else {
    best.value = searched;
  }
}

// Once `stop` fires the decision is the best candidate scored so far (the first partition's when
// none is); the group plans stop inside too. A stop stays fired, so the caller can tell.
Decision Decide(const ApproximatePolicy& policy, const MissionState& state,
                const RemainingMission& remaining, ApproximatePolicy::GroupCache& cache,
                const StopCondition& stop) {
  const Scenario& s = remaining.scenario;
  const ApproximatePolicy::Options& options = policy.options();
  std::vector<Partition> partitions = CandidatePartitions(s, options, cache, stop);
  const bool whole = partitions.size() == 1 && partitions[0].groups.size() == 1;
  const TreeSize size = EstimateTreeSize(s.num_robots(), s.num_checkpoints());
  const int n = s.num_robots(), m = s.num_destinations();
  // One scoring's work: an assignment of the robots to the destinations at every tree node.
  const double scoring = static_cast<double>(size.nodes) * n * m;
  const double candidates = static_cast<double>(partitions.size()) + 1;
  // RolloutValue builds the tree with the default limits, which a long horizon can pass even
  // within the work budget (5 robots, 2 destinations, 17 checkpoints).
  const bool rollout = !whole && n <= kMaxTreeRobots && m <= kMaxTreeDestinations &&
                       candidates * scoring <= options.max_rollout_work &&
                       BeliefTree::Options{}.IsValid(n, s.num_checkpoints(), nullptr);
  Decision best;
  best.value = -INFINITY;
  for (const Partition& p : partitions) {
    Decision candidate{TeamOrders(s, p), p.value, p.groups};
    if (rollout) {
      if (stop.ShouldStop()) {
        if (best.orders.empty()) best = std::move(candidate);
        return best;
      }
      candidate.value = RolloutValue(s, &candidate.orders, nullptr);
    }
    if (candidate.value > best.value) best = std::move(candidate);
  }
  if (!rollout || stop.ShouldStop()) return best;
  // Reactive's own decision is a candidate: with the same score, the policy is a rollout of
  // reactive and never worth less than it (its value from every state at least the score).
  Decision reactive;
  reactive.value = RolloutValue(s, nullptr, &reactive.orders);
  if (reactive.value > best.value) best = std::move(reactive);
  // Then the robot-by-robot search, when its work fits the budget too.
  const double search = options.rollout_passes * n * (m + candidates) * scoring;
  const int passes =
      candidates * scoring + search <= options.max_rollout_work ? options.rollout_passes : 0;
  const Decision before = best;
  const bool changed = ImproveRobotByRobot(s, partitions, passes, stop, best);
  // At the last checkpoint but one, "then reactive" is "then this policy" (the leaf rules
  // follow), so the search's score is already the value.
  if (!stop.ShouldStop() && changed && options.compare_by_own_policy && s.num_checkpoints() >= 2) {
    KeepBetterByOwnPolicy(policy, state, remaining, before, stop, best);
  }
  best.scored = true;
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
  if (max_triple_team < 0) {
    problems.push_back(fmt::format("max_triple_team = {}: must be >= 0", max_triple_team));
  }
  if (rollout_passes < 0) {
    problems.push_back(fmt::format("rollout_passes = {}: must be >= 0", rollout_passes));
  }
  if (!(max_rollout_work >= 0) || !std::isfinite(max_rollout_work)) {
    problems.push_back(
        fmt::format("max_rollout_work = {}: must be finite and >= 0", max_rollout_work));
  }
  if (max_cached_group_plans < 0) {
    problems.push_back(
        fmt::format("max_cached_group_plans = {}: must be >= 0", max_cached_group_plans));
  }
  if (max_cached_decisions < 0) {
    problems.push_back(
        fmt::format("max_cached_decisions = {}: must be >= 0", max_cached_decisions));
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
  cache_ = std::make_shared<GroupCache>();
}

std::int64_t ApproximatePolicy::group_plans() const { return cache_->computed.load(); }

std::vector<std::vector<int>> ApproximatePolicy::Groups(const MissionState& state) const {
  const RemainingMission remaining = Remaining(scenario_, state);
  std::vector<std::vector<int>> groups;
  if (remaining.Empty()) return groups;
  const Scenario& s = remaining.scenario;
  if (s.num_robots() < 2 || s.num_checkpoints() == 0) {
    groups.push_back(remaining.robots);
    return groups;
  }
  const std::shared_ptr<const Decision> decision = DecideAt(state, remaining, {});
  if (decision->groups.empty()) {  // reactive's decision: the team as one
    groups.push_back(remaining.robots);
    return groups;
  }
  for (const Group& g : decision->groups) {
    std::vector<int> robots;
    for (int r : g.robots) robots.push_back(remaining.robots[r]);
    groups.push_back(robots);
  }
  return groups;
}

Orders ApproximatePolicy::Next(const MissionState& state) const { return Next(state, {}); }

Orders ApproximatePolicy::Next(const MissionState& state, const StopCondition& stop) const {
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

  const std::shared_ptr<const Decision> decision = DecideAt(state, remaining, stop);
  local.expected_reward = decision->value;
  local.orders = decision->orders;
  return ToOriginal(scenario_, remaining, local);
}

std::shared_ptr<const ApproximatePolicy::Decision> ApproximatePolicy::DecideAt(
    const MissionState& state, const RemainingMission& remaining, const StopCondition& stop) const {
  const std::int64_t capacity = options_.max_cached_decisions;
  std::string key;
  if (capacity > 0) {
    key = internal::MissionStateKey(state);
    const std::shared_lock lock(cache_->decisions_mutex);
    const auto found = cache_->decisions.find(key);
    if (found != cache_->decisions.end()) return found->second;
  }
  auto decision = std::make_shared<const Decision>(Decide(*this, state, remaining, *cache_, stop));
  // Only the states small enough to be scored: the comparison by the policy's own value asks
  // for no others, and large teams' decisions are many and big (the simulator remembers those).
  // Nor one the stop may have cut short: the memory must give what a whole decision gives.
  if (capacity > 0 && decision->scored && !stop.ShouldStop()) {
    const std::unique_lock lock(cache_->decisions_mutex);
    if (static_cast<std::int64_t>(cache_->decisions.size()) < capacity)
      cache_->decisions.emplace(key, decision);
  }
  return decision;
}

Plan ApproximatePlan(const Scenario& scenario, const ApproximatePolicy::Options& options,
                     const BeliefTree::Options& tree_options, const StopCondition& stop) {
  const auto start = std::chrono::steady_clock::now();
  const ApproximatePolicy policy(scenario, options);
  const int n = scenario.num_robots();
  int decisions = 0;
  // Past the stop the other decision nodes follow the reactive rule (one assignment each): the
  // plan stays whole, drivable and exactly valued, the best found so far.
  StopCondition::Reason stopped = StopCondition::Reason::kNone;
  const MoveRule reactive = internal::ReactiveRule(scenario);
  PolicyTree built = BuildPolicy(
      scenario, tree_options,
      [&](const BeliefTree& tree, const BeliefNode& node,
          const std::vector<Eigen::Vector2d>& positions, std::vector<Move>& moves) {
        if (stopped == StopCondition::Reason::kNone) stopped = stop.Check();
        if (stopped != StopCondition::Reason::kNone) {
          reactive(tree, node, positions, moves);
          return;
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
        const Orders orders = policy.Next(state, stop);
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
      "approximate: groups of at most {} robots ({} in teams of at most {}) planned exactly at "
      "each of {} decision nodes",
      options.max_group_size, std::max(options.max_group_size, 3), options.max_triple_team,
      plan.tree.num_decision_nodes());
  if (stopped != StopCondition::Reason::kNone) {
    summary.termination = PlanTerminationOf(stopped, summary.termination);
    summary.message = fmt::format(
        "approximate: {} after {} of {} decision nodes, the others follow the reactive rule: "
        "the plan is the best found so far (drivable, its expected reward exact)",
        stopped == StopCondition::Reason::kDeadline ? "stopped by the time limit" : "cancelled",
        decisions, plan.tree.num_decision_nodes());
  }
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
    Orders orders = policy.Next(state, stop);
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

// Planner::Estimate is within this factor of the measured solve times on its calibration sets
// (docs/benchmarks.md, "Time estimate": every team of three or more, 90% of two-robot missions):
// auto starts the exact planner only when even this multiple of the estimate fits the time
// limit, so that it does not start a tree it cannot finish (a two-robot mission that does stops
// at the limit with the best plan found).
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
    return {
        PlanMethod::kApproximate,
        fmt::format("approximate: the exact planner would take about {:.3g} s (up to {:.3g} s), "
                    "more than --max-seconds {:g}",
                    estimate, kEstimateMargin * estimate, options.max_seconds)};
  }
  return {
      PlanMethod::kExact,
      fmt::format("exact: {} x {} fit the tree limits and the exact "
                  "planner's estimate ({:.3g} s) fits {}",
                  Counted(n, "robot"), Counted(k, "checkpoint"), estimate,
                  options.max_seconds > 0 ? fmt::format("--max-seconds {:g}", options.max_seconds)
                                          : std::string("no time limit"))};
}

}  // namespace hedge
