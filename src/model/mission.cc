// The policy at execution time: mission states, the remaining mission, and the plan lookup.
#include "hedge/mission.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "enum_names.h"
#include "hedge/evaluate.h"
#include "model/leaf_rules.h"

namespace hedge {
namespace {

constexpr internal::EnumNames<OrderKind, 4> kOrderKindNames = {{
    {OrderKind::kWaypoint, "waypoint"},
    {OrderKind::kFinish, "finish"},
    {OrderKind::kDestination, "destination"},
    {OrderKind::kIdle, "idle"},
}};
static_assert(internal::IsCompleteTable(kOrderKindNames));

std::string Join(const std::vector<std::string>& lines) {
  std::string out;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (i > 0) out += '\n';
    out += lines[i];
  }
  return out;
}

std::string RobotName(const Scenario& scenario, int r) { return scenario.robots[r].name; }
std::string DestinationName(const Scenario& scenario, int d) {
  return scenario.destinations[d].name;
}

// "{r1, r3}" / "none".
template <typename NameOf>
std::string NameList(const std::vector<int>& indices, NameOf name_of) {
  if (indices.empty()) return "none";
  std::string out;
  for (std::size_t i = 0; i < indices.size(); ++i) {
    if (i > 0) out += ", ";
    out += name_of(indices[i]);
  }
  return out;
}

std::string FinishedList(const Scenario& scenario,
                         const std::vector<std::pair<int, int>>& finished) {
  if (finished.empty()) return "none";
  std::string out;
  for (std::size_t i = 0; i < finished.size(); ++i) {
    if (i > 0) out += ", ";
    out += RobotName(scenario, finished[i].first) + "=" +
           DestinationName(scenario, finished[i].second);
  }
  return out;
}

std::string FormatPoint(const Eigen::Vector2d& p) { return fmt::format("({}, {})", p.x(), p.y()); }

// What the state says of robot r: "alive", "finished at d1" or "dead".
std::string RobotStatus(const Scenario& scenario, const std::vector<int>& alive,
                        const std::vector<std::pair<int, int>>& finished, int r) {
  if (std::binary_search(alive.begin(), alive.end(), r)) return "alive";
  for (const auto& [robot, d] : finished) {
    if (robot == r) return "finished at " + DestinationName(scenario, d);
  }
  return "dead";
}

// ScenarioError with one problem per line of `why`.
[[noreturn]] void ThrowLines(const std::string& why) {
  std::vector<std::string> problems;
  std::size_t from = 0;
  while (from <= why.size()) {
    const std::size_t to = std::min(why.find('\n', from), why.size());
    problems.push_back(why.substr(from, to - from));
    from = to + 1;
  }
  throw ScenarioError(std::move(problems));
}

bool StrictlyAscending(const std::vector<int>& v) {
  return std::adjacent_find(v.begin(), v.end(), [](int a, int b) { return a >= b; }) == v.end();
}

}  // namespace

std::string_view ToString(OrderKind kind) { return internal::NameOf(kOrderKindNames, kind); }

OrderKind ParseOrderKind(std::string_view text) {
  return internal::ParseName(kOrderKindNames, "order kind", text);
}

namespace {

// MissionState::IsValid's checks, one part of the state each, collecting every problem.
class StateCheck {
 public:
  StateCheck(const MissionState& state, const Scenario& scenario)
      : state_(state),
        scenario_(scenario),
        n_(scenario.num_robots()),
        m_(scenario.num_destinations()),
        status_(n_, 0) {}

  std::vector<std::string> Problems() && {
    const int k = scenario_.num_checkpoints();
    if (state_.checkpoint < 0 || state_.checkpoint > k) {
      problems_.push_back(
          fmt::format("checkpoint = {}: must be from 0 to {} (the scenario has {} checkpoints)",
                      state_.checkpoint, k, k));
    }
    Alive();
    Finished();
    for (std::size_t i = 0; i < state_.closed.size(); ++i) {
      DestinationOk(fmt::format("closed[{}]", i), state_.closed[i]);
    }
    if (!StrictlyAscending(state_.closed))
      problems_.push_back("closed: must be strictly ascending");
    Positions();
    return std::move(problems_);
  }

 private:
  bool RobotOk(const std::string& field, int r) {
    if (r >= 0 && r < n_) return true;
    problems_.push_back(
        fmt::format("{} = {}: not a robot index (the scenario has {} robots)", field, r, n_));
    return false;
  }

  bool DestinationOk(const std::string& field, int d) {
    if (d >= 0 && d < m_) return true;
    problems_.push_back(fmt::format(
        "{} = {}: not a destination index (the scenario has {} destinations)", field, d, m_));
    return false;
  }

  void Alive() {
    const std::vector<int>& alive = state_.alive;
    for (std::size_t i = 0; i < alive.size(); ++i) {
      const std::string field = fmt::format("alive[{}]", i);
      if (!RobotOk(field, alive[i])) continue;
      if (status_[alive[i]] != 0) {
        problems_.push_back(fmt::format("{} = {} ({}): listed twice", field, alive[i],
                                        RobotName(scenario_, alive[i])));
      }
      status_[alive[i]] = kAlive;
    }
    if (!StrictlyAscending(alive)) problems_.push_back("alive: must be strictly ascending");
  }

  void Finished() {
    std::vector<int> closed_by(m_, -1);
    std::vector<int> finished_robots;
    for (std::size_t i = 0; i < state_.finished.size(); ++i) {
      const auto& [r, d] = state_.finished[i];
      const std::string field = fmt::format("finished[{}]", i);
      const bool r_ok = RobotOk(field + ".robot", r);
      const bool d_ok = DestinationOk(field + ".destination", d);
      if (r_ok) {
        finished_robots.push_back(r);
        if (status_[r] == kAlive) {
          problems_.push_back(fmt::format("{}.robot = {} ({}): both alive and finished", field, r,
                                          RobotName(scenario_, r)));
        } else if (status_[r] == kFinished) {
          problems_.push_back(
              fmt::format("{}.robot = {} ({}): finished twice", field, r, RobotName(scenario_, r)));
        }
        status_[r] = kFinished;
      }
      if (!d_ok) continue;
      if (closed_by[d] >= 0) {
        problems_.push_back(fmt::format("{}.destination = {} ({}): also finished by {}", field, d,
                                        DestinationName(scenario_, d),
                                        RobotName(scenario_, closed_by[d])));
      } else if (r_ok) {
        closed_by[d] = r;
      }
      if (!std::binary_search(state_.closed.begin(), state_.closed.end(), d)) {
        problems_.push_back(
            fmt::format("{}.destination = {} ({}): finished there but not in closed", field, d,
                        DestinationName(scenario_, d)));
      }
    }
    if (!StrictlyAscending(finished_robots)) {
      problems_.push_back("finished: must be strictly ascending by robot");
    }
  }

  void Positions() {
    const auto& positions = state_.positions;
    if (static_cast<int>(positions.size()) != n_) {
      problems_.push_back(
          fmt::format("positions: {} given, the scenario has {} robots", positions.size(), n_));
      return;
    }
    for (int r : state_.alive) {
      if (r < 0 || r >= n_) continue;
      if (!positions[r].allFinite()) {
        problems_.push_back(fmt::format("positions[{}] ({}) = {}: must be finite", r,
                                        RobotName(scenario_, r), FormatPoint(positions[r])));
      } else if (positions[r].cwiseAbs().maxCoeff() > 1e12) {
        // As a scenario's coordinates (docs/robustness.md): the remaining mission starts there.
        problems_.push_back(
            fmt::format("positions[{}] ({}) = {}: coordinates must be between -1e12 and 1e12", r,
                        RobotName(scenario_, r), FormatPoint(positions[r])));
      }
    }
  }

  static constexpr int kAlive = 1;
  static constexpr int kFinished = 2;

  const MissionState& state_;
  const Scenario& scenario_;
  const int n_;
  const int m_;
  std::vector<int> status_;  // per robot: 0, kAlive or kFinished
  std::vector<std::string> problems_;
};

}  // namespace

bool MissionState::IsValid(const Scenario& scenario, std::string* why) const {
  const std::vector<std::string> problems = StateCheck(*this, scenario).Problems();
  if (!problems.empty() && why != nullptr) *why = Join(problems);
  return problems.empty();
}

MissionState InitialState(const Scenario& scenario) {
  MissionState state;
  for (int r = 0; r < scenario.num_robots(); ++r) {
    state.alive.push_back(r);
    state.positions.push_back(scenario.robots[r].start);
  }
  return state;
}

RemainingMission Remaining(const Scenario& scenario, const MissionState& state) {
  if (std::string why; !state.IsValid(scenario, &why)) ThrowLines(why);
  RemainingMission remaining;
  const int j = state.checkpoint;
  const double tau = scenario.CheckpointTime(j);
  remaining.time_offset = tau;
  remaining.checkpoint_offset = j;
  Scenario& out = remaining.scenario;
  out.name = fmt::format("{}@{}", scenario.name, tau);
  out.time_cost = scenario.time_cost;
  out.robots_may_idle = scenario.robots_may_idle;
  // The same plane, so the same frame: a geodetic mission's rest is written in [lat, lon] too.
  out.frame = scenario.frame;
  for (int i = j; i < scenario.num_checkpoints(); ++i) {
    out.checkpoints.push_back(scenario.checkpoints[i] - tau);
  }
  for (int r : state.alive) {
    Robot robot = scenario.robots[r];
    robot.start = state.positions[r];
    // Its rate belongs to absolute time: the remaining mission's time 0 is tau_j.
    robot.failure_rate = robot.failure_rate.From(tau);
    out.robots.push_back(std::move(robot));
    remaining.robots.push_back(r);
  }
  for (int d = 0; d < scenario.num_destinations(); ++d) {
    if (std::binary_search(state.closed.begin(), state.closed.end(), d)) continue;
    Destination destination = scenario.destinations[d];
    destination.reward -= scenario.time_cost * tau;
    out.destinations.push_back(std::move(destination));
    remaining.destinations.push_back(d);
  }
  return remaining;
}

Orders ToOriginal(const Scenario& original, const RemainingMission& remaining,
                  const Orders& orders) {
  Orders out;
  out.checkpoint = orders.checkpoint + remaining.checkpoint_offset;
  out.time = orders.time + remaining.time_offset;
  out.expected_reward = orders.expected_reward;
  out.method = orders.method;
  out.orders.assign(original.num_robots(), Order{});
  for (std::size_t r = 0; r < remaining.robots.size() && r < orders.orders.size(); ++r) {
    Order order = orders.orders[r];
    if (order.destination >= 0) order.destination = remaining.destinations.at(order.destination);
    out.orders[remaining.robots[r]] = order;
  }
  return out;
}

MissionState StateAt(const Scenario& scenario, const BeliefTree& tree, const Policy& policy,
                     int node_id) {
  const BeliefNode& node = tree.node(node_id);
  MissionState state;
  state.checkpoint = node.checkpoint;
  for (int r = 0; r < scenario.num_robots(); ++r) {
    if (Contains(node.alive, r)) {
      state.alive.push_back(r);
      state.positions.push_back(PositionAt(scenario, tree, policy, node_id, r));
    } else {
      state.positions.push_back(scenario.robots[r].start);
    }
    if (Contains(node.finished, r)) {
      state.finished.emplace_back(r, tree.FinishedDestination(node_id, r));
    }
  }
  for (int d = 0; d < scenario.num_destinations(); ++d) {
    if (Contains(node.closed, d)) state.closed.push_back(d);
  }
  return state;
}

PlanPolicy::PlanPolicy(Scenario scenario, BeliefTree tree, Policy policy, Options options)
    : scenario_(std::move(scenario)),
      tree_(std::move(tree)),
      policy_(std::move(policy)),
      options_(std::move(options)) {
  // Evaluate checks the fit, and its outcomes carry the leaf rules' routes: the one copy of
  // those rules decides the leaves here too.
  const Evaluation evaluation = Evaluate(scenario_, tree_, policy_);
  const int num_nodes = tree_.num_nodes();
  std::vector<double> contribution(num_nodes, 0.0);
  route_.assign(num_nodes, {});
  for (const Outcome& outcome : evaluation.outcomes) {
    std::vector<int>& route = route_[outcome.node];
    route.assign(scenario_.num_robots(), -1);
    for (const Route& r : outcome.routes) route[r.robot] = r.destination;
    for (int at = outcome.node; at >= 0; at = tree_.node(at).parent) {
      contribution[at] += outcome.contribution;
    }
  }
  for (const Outcome& finish : evaluation.finishes) {
    for (int at = finish.node; at >= 0; at = tree_.node(at).parent) {
      contribution[at] += finish.contribution;
    }
  }
  value_from_.assign(num_nodes, 0.0);
  for (int id = 0; id < num_nodes; ++id) {
    const double p = tree_.node(id).probability;
    value_from_[id] = p > 0 ? contribution[id] / p : 0.0;
    const MissionState state = StateAt(scenario_, tree_, policy_, id);
    nodes_by_key_[Key{state.checkpoint, state.alive, state.finished, state.closed}].push_back(id);
    if (tree_.node(id).kind == NodeKind::kLoneSurvivor &&
        state.checkpoint < scenario_.num_checkpoints()) {
      lone_leaves_[{state.alive, state.finished, state.closed}].push_back(id);
    }
  }
}

namespace {

// The plan's knowledge state at the state's checkpoint nearest to it: the fewest robots and
// destinations whose status differs (the first on ties); nullopt when the plan has no node at
// that checkpoint.
template <typename NodesByKey>
std::optional<MissionState> NearestKnowledgeState(const Scenario& s, const BeliefTree& tree,
                                                  const Policy& policy,
                                                  const NodesByKey& nodes_by_key,
                                                  const MissionState& state) {
  std::optional<MissionState> best;
  int best_distance = 0;
  for (const auto& [key, ids] : nodes_by_key) {
    if (std::get<0>(key) != state.checkpoint) continue;
    MissionState candidate = StateAt(s, tree, policy, ids.front());
    int distance = 0;
    for (int r = 0; r < s.num_robots(); ++r) {
      distance += RobotStatus(s, state.alive, state.finished, r) !=
                  RobotStatus(s, candidate.alive, candidate.finished, r);
    }
    std::vector<int> sym;
    std::set_symmetric_difference(state.closed.begin(), state.closed.end(),
                                  candidate.closed.begin(), candidate.closed.end(),
                                  std::back_inserter(sym));
    distance += static_cast<int>(sym.size());
    if (!best || distance < best_distance) {
      best = std::move(candidate);
      best_distance = distance;
    }
  }
  return best;
}

// A state no plan node has: names the plan's nearest knowledge state and what differs.
[[noreturn]] void ThrowUnreachable(const Scenario& s, const MissionState& state,
                                   const std::optional<MissionState>& nearest) {
  auto robot = [&](int r) { return RobotName(s, r); };
  auto destination = [&](int d) { return DestinationName(s, d); };
  const std::string described =
      fmt::format("checkpoint {} with alive {}, finished {}, closed {}", state.checkpoint,
                  NameList(state.alive, robot), FinishedList(s, state.finished),
                  NameList(state.closed, destination));
  if (!nearest) {
    throw ScenarioError({fmt::format("the plan has no node at checkpoint {} (state: {})",
                                     state.checkpoint, described)});
  }
  const MissionState& there = *nearest;
  std::vector<std::string> differences;
  for (int r = 0; r < s.num_robots(); ++r) {
    const std::string in_state = RobotStatus(s, state.alive, state.finished, r);
    const std::string in_plan = RobotStatus(s, there.alive, there.finished, r);
    if (in_state != in_plan) {
      differences.push_back(
          fmt::format("{}: {} in the state, {} in the plan", robot(r), in_state, in_plan));
    }
  }
  for (int d = 0; d < s.num_destinations(); ++d) {
    const bool in_state = std::binary_search(state.closed.begin(), state.closed.end(), d);
    const bool in_plan = std::binary_search(there.closed.begin(), there.closed.end(), d);
    if (in_state != in_plan) {
      differences.push_back(fmt::format("{}: {} in the state, {} in the plan", destination(d),
                                        in_state ? "closed" : "open", in_plan ? "closed" : "open"));
    }
  }
  throw ScenarioError({fmt::format(
      "the plan cannot reach the state ({}); its nearest node at checkpoint {} (alive {}, "
      "finished {}, closed {}) differs: {}",
      described, state.checkpoint, NameList(there.alive, robot), FinishedList(s, there.finished),
      NameList(there.closed, destination), fmt::join(differences, "; "))});
}

}  // namespace

int PlanPolicy::NodeOf(const MissionState& state, const std::vector<bool>* compare_position) const {
  if (std::string why; !state.IsValid(scenario_, &why)) ThrowLines(why);
  const Scenario& s = scenario_;
  auto robot = [&](int r) { return RobotName(s, r); };
  const auto found =
      nodes_by_key_.find(Key{state.checkpoint, state.alive, state.finished, state.closed});
  if (found == nodes_by_key_.end()) {
    ThrowUnreachable(s, state, NearestKnowledgeState(s, tree_, policy_, nodes_by_key_, state));
  }
  // Among the nodes of this knowledge state (deaths at different times), the nearest within
  // the tolerance (the largest distance of a robot from the plan's position), the first on ties.
  std::string first_difference;
  int nearest = -1;
  double nearest_distance = 0.0;
  for (int id : found->second) {
    std::string difference;
    double distance = 0.0;
    for (int r : state.alive) {
      if (compare_position != nullptr && !(*compare_position)[r]) continue;
      const Eigen::Vector2d plan = PositionAt(s, tree_, policy_, id, r);
      const Eigen::Vector2d& given = state.positions[r];
      const double off = (plan - given).norm();
      distance = std::max(distance, off);
      if (off > options_.position_tolerance + ReachTolerance(plan, given)) {
        // In the scenario's frame, as the positions were given ([lat, lon] in a geodetic one).
        difference = fmt::format("position of {} = {}: the plan has {} at checkpoint {}", robot(r),
                                 FormatPoint(s.frame.FromPlane(given)),
                                 FormatPoint(s.frame.FromPlane(plan)), state.checkpoint);
        break;
      }
    }
    if (difference.empty()) {
      if (nearest < 0 || distance < nearest_distance) {
        nearest = id;
        nearest_distance = distance;
      }
    } else if (first_difference.empty()) {
      first_difference = difference;
    }
  }
  if (nearest >= 0) return nearest;
  if (found->second.size() > 1) {
    first_difference += fmt::format(
        " (and {} other plan nodes with this knowledge state, "
        "after deaths at other times, differ too)",
        found->second.size() - 1);
  }
  throw ScenarioError({first_difference});
}

Orders PlanPolicy::OrdersAt(int node_id) const {
  const BeliefNode& node = tree_.node(node_id);
  Orders orders;
  orders.checkpoint = node.checkpoint;
  orders.time = scenario_.CheckpointTime(node.checkpoint);
  orders.expected_reward = value_from_[node_id];
  orders.method = options_.method;
  orders.orders.assign(scenario_.num_robots(), Order{});
  for (int r = 0; r < scenario_.num_robots(); ++r) {
    if (!Contains(node.alive, r)) continue;
    Order& order = orders.orders[r];
    if (node.kind == NodeKind::kDecision) {
      const int d = tree_.FinishDestination(node_id, r);
      if (d >= 0) {
        order.kind = OrderKind::kFinish;
        order.destination = d;
      } else {
        order.kind = OrderKind::kWaypoint;
        order.position = policy_.waypoint(node.decision_index, r);
      }
    } else if (!route_[node_id].empty() && route_[node_id][r] >= 0) {
      order.kind = OrderKind::kDestination;
      order.destination = route_[node_id][r];
    }
  }
  return orders;
}

Orders PlanPolicy::Next(const MissionState& state) const { return Next(state, nullptr); }

Orders PlanPolicy::Next(const MissionState& state,
                        const std::vector<bool>* compare_position) const {
  if (std::string why; !state.IsValid(scenario_, &why)) ThrowLines(why);
  if (state.alive.empty() ||
      static_cast<int>(state.closed.size()) == scenario_.num_destinations()) {
    // Nothing more can be earned, whatever the history.
    Orders orders;
    orders.checkpoint = state.checkpoint;
    orders.time = scenario_.CheckpointTime(state.checkpoint);
    orders.method = options_.method;
    orders.orders.assign(scenario_.num_robots(), Order{});
    return orders;
  }
  try {
    return OrdersAt(NodeOf(state, compare_position));
  } catch (const ScenarioError&) {
    Orders orders;
    if (FollowFixedRoute(state, compare_position, &orders)) return orders;
    throw;
  }
}

bool PlanPolicy::FollowFixedRoute(const MissionState& state,
                                  const std::vector<bool>* compare_position, Orders* orders) const {
  if (state.alive.size() != 1) return false;
  const auto found = lone_leaves_.find({state.alive, state.finished, state.closed});
  if (found == lone_leaves_.end()) return false;
  const int r = state.alive.front();
  const int j = state.checkpoint;
  const double now = scenario_.CheckpointTime(j);
  for (int id : found->second) {
    const BeliefNode& leaf = tree_.node(id);
    if (leaf.checkpoint >= j) continue;
    const int d = route_[id].empty() ? -1 : route_[id][r];
    const Eigen::Vector2d from = PositionAt(scenario_, tree_, policy_, id, r);
    Eigen::Vector2d at = from;
    if (d >= 0) {
      const Eigen::Vector2d to = scenario_.destinations[d].position;
      const double distance = (to - from).norm();
      const double driven = scenario_.robots[r].speed * (now - leaf.time);
      // Arrived by now: it reported the finish at or before tau_j, so it is not alive here.
      if (driven >= distance) continue;
      at = from + (to - from) * (driven / distance);
    }
    const bool compared = compare_position == nullptr || (*compare_position)[r];
    if (compared && (at - state.positions[r]).norm() >
                        options_.position_tolerance + ReachTolerance(at, state.positions[r])) {
      continue;
    }
    orders->checkpoint = j;
    orders->time = now;
    orders->method = options_.method;
    orders->orders.assign(scenario_.num_robots(), Order{});
    orders->expected_reward = 0.0;
    if (d >= 0) {
      orders->orders[r].kind = OrderKind::kDestination;
      orders->orders[r].destination = d;
      orders->expected_reward = internal::DriveTo(scenario_, r, j, at, d).ExpectedReward();
    }
    return true;
  }
  return false;
}

}  // namespace hedge
