// Independent check of the planner for three and more robots, and for m != n (docs/model.md).
//
// The reference here is derived from docs/model.md alone: nothing of hedge's evaluator or planner
// internals is used for it. From hedge we take only the scenario types and loader, and the
// planner's result (expected reward, tree shape and waypoints).
//
// Scope: no robot can reach any destination by the last checkpoint tau_k (at its own speed), so
// nobody finishes early and a reward is counted iff its robot is alive at tau_k.
//
// Model. A knowledge state is the history of alive sets (A_0 = everyone, A_1, ..., A_j), A_l
// the robots alive at tau_l. At a knowledge state at tau_j, j < k, with |A_j| >= 2, every alive
// robot i gets a waypoint within v_i (tau_{j+1} - tau_j) of where it is; each alive robot then
// survives the interval independently with p_i,j+1 = exp(-lambda_i (tau_{j+1} - tau_j)). The
// child with survivors S (subset of A_j, probability prod_{i in S} p * prod_{i not in S} (1-p)):
//   S = {}        : 0
//   S = {i}       : S_i(j+1 -> k) * max_d [M_d - c (tau_{j+1} + |d - x_i| / v_i)]
//                   (every arrival is after tau_k, so the counting chance S_i does not depend on
//                   the destination: the lone survivor maximises psi itself, negative or not)
//   |S| >= 2, j+1 = k : max over injective assignments of min(|S|, m) pairs of
//                   sum [M_d - c (tau_k + |d - x_i| / v_i)] (no failures after tau_k)
//   |S| >= 2, j+1 < k : the knowledge state (A_0, ..., A_j, S), recursively.
// The expected counted reward is the root's value.
//
// The reference maximises it over ALL waypoints of the tree by a multi-start coordinate
// pattern search over polar step parameters: the waypoint of robot i at a node is
// x_i + R * clamp(s, 0, 1) * (cos a, sin a), R the reach radius, so every point is feasible.
// A coordinate of a node only changes that node's subtree, so moves are judged on the subtree
// value (same sign as the change of the whole expected reward).

#include <doctest/doctest.h>

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <numbers>
#include <numeric>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "hedge/belief_tree.h"
#include "hedge/io/scenario_file.h"
#include "hedge/planner.h"
#include "hedge/policy.h"
#include "hedge/scenario.h"

#include "test_support.h"

namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kMaxRobots = 8;
constexpr int kMaxDestinations = 16;
using Positions = std::array<Eigen::Vector2d, kMaxRobots>;

using hedge::test::Describe;

int PopCount(std::uint32_t mask) { return static_cast<int>(std::popcount(mask)); }

// One knowledge state with two or more robots alive before tau_k.
struct StateNode {
  int parent = -1;
  int j = 0;  // at tau_j
  std::uint32_t alive = 0;
  std::vector<std::uint32_t> history;  // alive sets at tau_0..tau_j
  std::vector<int> robots;             // the alive robots, increasing
  int offset = 0;                      // first polar parameter: (s, a) per alive robot
  struct Child {
    std::uint32_t survivors = 0;
    double probability = 0.0;  // given this state
    int state = -1;            // a StateNode, or -1 for a leaf
  };
  std::vector<Child> children;  // non-empty survivor sets only
};

class Model {
 public:
  explicit Model(const hedge::Scenario& s) : s_(s) {
    n_ = s.num_robots();
    m_ = s.num_destinations();
    k_ = s.num_checkpoints();
    REQUIRE(n_ >= 2);
    REQUIRE(n_ <= kMaxRobots);
    REQUIRE(k_ >= 1);
    REQUIRE(m_ <= kMaxDestinations);
    tau_.assign(k_ + 1, 0.0);
    for (int j = 1; j <= k_; ++j) tau_[j] = s.checkpoints[j - 1];
    p_.assign(n_, std::vector<double>(k_ + 1, 1.0));
    to_end_.assign(n_, std::vector<double>(k_ + 1, 1.0));
    for (int i = 0; i < n_; ++i) {
      for (int j = 1; j <= k_; ++j) {
        p_[i][j] = hedge::test::IntervalSurvival(s.robots[i].failure_rate, tau_[j - 1], tau_[j]);
      }
      for (int j = k_ - 1; j >= 0; --j) to_end_[i][j] = to_end_[i][j + 1] * p_[i][j + 1];
    }
    const std::uint32_t everyone = (1u << n_) - 1u;
    Build(-1, {everyone});
  }

  int num_states() const { return static_cast<int>(states_.size()); }
  int num_params() const { return num_params_; }
  const StateNode& state(int id) const { return states_[id]; }
  int k() const { return k_; }
  int n() const { return n_; }
  double Radius(int id, int robot) const {
    const int j = states_[id].j;
    return s_.robots[robot].speed * (tau_[j + 1] - tau_[j]);
  }

  // Value of the subtree rooted at state `id`, the alive robots being at pos[] at its
  // checkpoint; `waypoint(id, t, robot, from)` is where robot (the t-th alive one) is sent.
  template <typename Waypoint>
  double Subtree(int id, const Positions& pos, const Waypoint& waypoint) const {
    const StateNode& node = states_[id];
    Positions next = pos;
    for (std::size_t t = 0; t < node.robots.size(); ++t) {
      const int i = node.robots[t];
      next[i] = waypoint(id, static_cast<int>(t), i, pos[i]);
    }
    const int j1 = node.j + 1;
    double value = 0.0;
    for (const StateNode::Child& child : node.children) {
      double v;
      if (PopCount(child.survivors) == 1) {
        const int i = std::countr_zero(child.survivors);
        v = to_end_[i][j1] * Lone(i, next[i], tau_[j1]);
      } else if (child.state >= 0) {
        v = Subtree(child.state, next, waypoint);
      } else {
        v = Final(child.survivors, next);
      }
      value += child.probability * v;
    }
    return value;
  }

  // Where the alive robots of state `id` are at its checkpoint.
  template <typename Waypoint>
  Positions PositionsAt(int id, const Waypoint& waypoint) const {
    std::vector<int> path;
    for (int a = states_[id].parent; a >= 0; a = states_[a].parent) path.push_back(a);
    Positions pos;
    for (int i = 0; i < n_; ++i) pos[i] = s_.robots[i].start;
    for (auto it = path.rbegin(); it != path.rend(); ++it) {
      const StateNode& node = states_[*it];
      Positions next = pos;
      for (std::size_t t = 0; t < node.robots.size(); ++t) {
        const int i = node.robots[t];
        next[i] = waypoint(*it, static_cast<int>(t), i, pos[i]);
      }
      pos = next;
    }
    return pos;
  }

  template <typename Waypoint>
  double Expected(const Waypoint& waypoint) const {
    return Subtree(0, PositionsAt(0, waypoint), waypoint);
  }

  // The polar parametrisation: q[offset + 2t] = s, q[offset + 2t + 1] = a.
  auto Polar(const std::vector<double>& q) const {
    return [this, &q](int id, int t, int robot, const Eigen::Vector2d& from) {
      const int o = states_[id].offset + 2 * t;
      const double r = Radius(id, robot) * std::clamp(q[o], 0.0, 1.0);
      return Eigen::Vector2d(from + r * Eigen::Vector2d(std::cos(q[o + 1]), std::sin(q[o + 1])));
    };
  }

  double Psi(int i, int d, const Eigen::Vector2d& x, double t) const {
    const hedge::Destination& dest = s_.destinations[d];
    return dest.reward - s_.time_cost * (t + (dest.position - x).norm() / s_.robots[i].speed);
  }

 private:
  double Lone(int i, const Eigen::Vector2d& x, double t) const {
    double best = -INFINITY;
    for (int d = 0; d < m_; ++d) best = std::max(best, Psi(i, d, x, t));
    return best;
  }

  // Best injective assignment of min(|alive|, m) pairs at tau_k, by exhaustive search.
  double Final(std::uint32_t alive, const Positions& x) const {
    std::array<int, kMaxRobots> robots{};
    int r = 0;
    for (int i = 0; i < n_; ++i) {
      if ((alive >> i) & 1u) robots[r++] = i;
    }
    std::array<std::array<double, kMaxDestinations>, kMaxRobots> psi{};
    for (int a = 0; a < r; ++a) {
      for (int d = 0; d < m_; ++d) psi[a][d] = Psi(robots[a], d, x[robots[a]], tau_[k_]);
    }
    double best = -INFINITY;
    if (r <= m_) {
      // Every robot to a distinct destination.
      auto go = [&](auto& self, int a, std::uint32_t used, double total) -> void {
        if (a == r) {
          best = std::max(best, total);
          return;
        }
        for (int d = 0; d < m_; ++d) {
          if (!((used >> d) & 1u)) self(self, a + 1, used | (1u << d), total + psi[a][d]);
        }
      };
      go(go, 0, 0u, 0.0);
    } else {
      // Every destination to a distinct robot; the others earn nothing.
      auto go = [&](auto& self, int d, std::uint32_t used, double total) -> void {
        if (d == m_) {
          best = std::max(best, total);
          return;
        }
        for (int a = 0; a < r; ++a) {
          if (!((used >> a) & 1u)) self(self, d + 1, used | (1u << a), total + psi[a][d]);
        }
      };
      go(go, 0, 0u, 0.0);
    }
    return best;
  }

  int Build(int parent, std::vector<std::uint32_t> history) {
    const int id = static_cast<int>(states_.size());
    states_.emplace_back();
    {
      StateNode& node = states_.back();
      node.parent = parent;
      node.j = static_cast<int>(history.size()) - 1;
      node.alive = history.back();
      node.history = history;
      for (int i = 0; i < n_; ++i) {
        if ((node.alive >> i) & 1u) node.robots.push_back(i);
      }
      node.offset = num_params_;
      num_params_ += 2 * static_cast<int>(node.robots.size());
    }
    const int j = states_[id].j;
    const std::uint32_t alive = states_[id].alive;
    // Every non-empty subset of the alive robots survives the interval.
    for (std::uint32_t sub = alive; sub != 0; sub = (sub - 1) & alive) {
      double probability = 1.0;
      for (int i = 0; i < n_; ++i) {
        if ((alive >> i) & 1u) probability *= ((sub >> i) & 1u) ? p_[i][j + 1] : 1.0 - p_[i][j + 1];
      }
      int child = -1;
      if (PopCount(sub) >= 2 && j + 1 < k_) {
        std::vector<std::uint32_t> h = history;
        h.push_back(sub);
        child = Build(id, h);
      }
      states_[id].children.push_back({sub, probability, child});
    }
    return id;
  }

  const hedge::Scenario& s_;
  int n_ = 0, m_ = 0, k_ = 0;
  std::vector<double> tau_;
  std::vector<std::vector<double>> p_, to_end_;
  std::vector<StateNode> states_;
  int num_params_ = 0;
};

// The pattern search of tests/test_support.h over the polar parameters of every state node,
// swept node by node on the node's subtree value (cheaper than the whole expected reward).
// Returns the expected reward at q.
double PatternSearch(const Model& model, std::vector<double>& q, double initial_step,
                     double min_step, int max_sweeps) {
  std::vector<std::pair<int, int>> blocks;
  for (int id = 0; id < model.num_states(); ++id) {
    const StateNode& node = model.state(id);
    blocks.push_back({node.offset, node.offset + 2 * static_cast<int>(node.robots.size())});
  }
  const auto total = [&model](const std::vector<double>& x) {
    return model.Expected(model.Polar(x));
  };
  const auto subtree = [&model](int id, const std::vector<double>& at) {
    return [&model, id, pos = model.PositionsAt(id, model.Polar(at))](
               const std::vector<double>& x) { return model.Subtree(id, pos, model.Polar(x)); };
  };
  return hedge::test::PatternSearch(q, std::vector<double>(model.num_params(), initial_step),
                                    min_step, max_sweeps, blocks, total, subtree);
}

// All maps robot -> destination used as straight-line starts: injective when n <= m, onto
// (every destination covered, the spares shadowing someone) when n > m.
std::vector<std::vector<int>> StartAssignments(int n, int m) {
  std::vector<std::vector<int>> out;
  std::vector<int> a(n, 0);
  for (;;) {
    std::uint32_t used = 0;
    for (int d : a) used |= 1u << d;
    const int distinct = PopCount(used);
    if (distinct == std::min(n, m)) out.push_back(a);
    int i = 0;
    while (i < n && ++a[i] == m) a[i++] = 0;
    if (i == n) break;
  }
  return out;
}

struct SearchResult {
  double best = -INFINITY;
  int num_starts = 0;
};

SearchResult ReferenceSearch(const hedge::Scenario& s, const Model& model, std::mt19937& rng) {
  const int np = model.num_params();
  std::vector<std::vector<double>> starts;
  // (a) Everyone heads straight for its destination at full speed in every knowledge state:
  // s = 1 and the start's bearing (a straight line keeps it).
  for (const std::vector<int>& a : StartAssignments(s.num_robots(), s.num_destinations())) {
    std::vector<double> q(np);
    for (int id = 0; id < model.num_states(); ++id) {
      const StateNode& node = model.state(id);
      for (std::size_t t = 0; t < node.robots.size(); ++t) {
        const int i = node.robots[t];
        const Eigen::Vector2d to = s.destinations[a[i]].position - s.robots[i].start;
        q[node.offset + 2 * t] = 1.0;
        q[node.offset + 2 * t + 1] = std::atan2(to.y(), to.x());
      }
    }
    starts.push_back(q);
  }
  // (b) Random feasible starts: half at full speed, half at random fractions of it.
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int t = 0; t < 20; ++t) {
    std::vector<double> q(np);
    for (int c = 0; c < np; c += 2) {
      q[c] = t % 2 == 0 ? 1.0 : unit(rng);
      q[c + 1] = 2.0 * kPi * unit(rng);
    }
    starts.push_back(q);
  }
  std::vector<std::pair<double, std::vector<double>>> coarse;
  for (std::vector<double>& q : starts) {
    const double v = PatternSearch(model, q, 0.1, 1e-4, 3000);
    coarse.push_back({v, q});
  }
  std::sort(coarse.begin(), coarse.end(),
            [](const auto& x, const auto& y) { return x.first > y.first; });
  SearchResult result;
  result.num_starts = static_cast<int>(starts.size());
  for (std::size_t t = 0; t < coarse.size() && t < 4; ++t) {
    std::vector<double> q = coarse[t].second;
    result.best = std::max(result.best, PatternSearch(model, q, 1e-3, 1e-9, 20000));
  }
  return result;
}

// The planner's decision node for each of our state nodes, found by walking its tree from the
// root along the history (a child's survivors are its `alive` set: nobody finishes early).
std::vector<int> MapOntoPlannerTree(const Model& model, const hedge::Plan& plan) {
  const hedge::BeliefTree& tree = plan.tree;
  REQUIRE(tree.num_decision_nodes() == model.num_states());
  const int root = tree.decision_nodes().front();
  REQUIRE(tree.node(root).parent == -1);
  std::vector<int> out(model.num_states(), -1);
  for (int id = 0; id < model.num_states(); ++id) {
    const StateNode& state = model.state(id);
    int node = root;
    REQUIRE(tree.node(node).alive == state.history[0]);
    for (std::size_t l = 1; l < state.history.size(); ++l) {
      const hedge::BeliefNode& parent = tree.node(node);
      int next = -1;
      for (int c = parent.first_child; c < parent.first_child + parent.num_children; ++c) {
        if (tree.node(c).alive == state.history[l]) {
          REQUIRE(next == -1);
          next = c;
        }
      }
      REQUIRE(next != -1);
      node = next;
    }
    const hedge::BeliefNode& found = tree.node(node);
    REQUIRE(found.checkpoint == state.j);
    REQUIRE(found.decision_index >= 0);
    REQUIRE(found.finishing == 0u);
    REQUIRE(found.finished == 0u);
    out[id] = found.decision_index;
  }
  return out;
}

struct CaseReport {
  double planned = 0.0;
  double reference = 0.0;
  double planner_seconds = 0.0;
};

CaseReport CheckScenario(const hedge::Scenario& s, std::mt19937& rng) {
  INFO(Describe(s));
  // The scope: nobody can reach any destination by tau_k.
  for (const hedge::Robot& r : s.robots) {
    for (const hedge::Destination& d : s.destinations) {
      REQUIRE((d.position - r.start).norm() > r.speed * s.checkpoints.back() * 1.01);
    }
  }
  const Model model(s);
  const auto started = std::chrono::steady_clock::now();
  const hedge::Planner planner;
  const hedge::Plan plan = planner.Solve(s);
  CaseReport report;
  report.planner_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  report.planned = plan.evaluation.expected_reward;
  REQUIRE(plan.policy.num_robots == s.num_robots());

  // (1) Our evaluator at the planner's waypoints, and their reach.
  const std::vector<int> index = MapOntoPlannerTree(model, plan);
  auto planner_waypoint = [&](int id, int /*t*/, int robot, const Eigen::Vector2d& /*from*/) {
    return plan.policy.waypoint(index[id], robot);
  };
  for (int id = 0; id < model.num_states(); ++id) {
    const Positions pos = model.PositionsAt(id, planner_waypoint);
    for (int i : model.state(id).robots) {
      const double step = (plan.policy.waypoint(index[id], i) - pos[i]).norm();
      CAPTURE(id);
      CAPTURE(i);
      CHECK(step <= model.Radius(id, i) + 1e-9);
    }
  }
  const double ours = model.Expected(planner_waypoint);
  CHECK(std::abs(ours - report.planned) <= 1e-9);

  // (2) The planner matches or beats the independent multi-start search.
  const auto search_started = std::chrono::steady_clock::now();
  const SearchResult search = ReferenceSearch(s, model, rng);
  const double search_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - search_started).count();
  report.reference = search.best;
  CAPTURE(report.planned);
  CAPTURE(search.best);
  CHECK(report.planned >= search.best - 1e-6);
  if (report.planned > search.best + 1e-6) {
    MESSAGE("planner beats the reference search by " << report.planned - search.best << " on "
                                                     << Describe(s));
  }
  MESSAGE(std::setprecision(12) << s.name << ": n = " << s.num_robots()
                                << ", m = " << s.num_destinations()
                                << ", k = " << s.num_checkpoints() << ", " << model.num_states()
                                << " decision nodes, planner " << report.planned << " in "
                                << report.planner_seconds << " s, search " << search.best << " in "
                                << search_seconds << " s (" << search.num_starts
                                << " starts, planner - search = " << report.planned - search.best
                                << ")");
  return report;
}

using hedge::test::LoadShipped;

using hedge::test::RandomScenario;
// Every per-interval survival probability in [0.2, 0.95], starts above their reach, nobody
// within 5% of reaching a destination by tau_k.
constexpr hedge::test::RandomScenarioStyle kStyle{.min_horizon = 1.5,
                                                  .max_horizon = 5.0,
                                                  .jittered_checkpoints = true,
                                                  .survival_in_every_interval = true,
                                                  .start_half_width = 10.0,
                                                  .start_low = 7.0,
                                                  .start_high = 14.0,
                                                  .start_above_reach = true,
                                                  .destination_half_height = 3.0,
                                                  .reach_margin = 1.05};

}  // namespace

TEST_CASE(
    "Planner: shipped multi-robot scenarios match or beat an independent multi-start search") {
  std::mt19937 rng(31337);
  for (const char* file : {"three_robots.yaml", "more_robots_than_destinations.yaml",
                           "more_destinations_than_robots.yaml"}) {
    CAPTURE(file);
    const hedge::Scenario s = LoadShipped(file);
    CheckScenario(s, rng);
  }
}

TEST_CASE("Planner: three and four robots match or beat an independent multi-start search") {
  std::mt19937 rng(20250117);
  struct Shape {
    int n, m, k;
  };
  const std::vector<Shape> shapes = {
      {3, 3, 1}, {3, 3, 1}, {3, 3, 2}, {3, 3, 2}, {3, 3, 2},  // n = 3
      {4, 4, 1}, {4, 4, 1}, {4, 4, 2}, {4, 4, 2},             // n = 4
  };
  int serial = 0;
  for (const Shape& shape : shapes) {
    const hedge::Scenario s = RandomScenario(rng, shape.n, shape.m, shape.k, serial++, kStyle);
    CheckScenario(s, rng);
  }
}

TEST_CASE("Planner: m != n matches or beats an independent multi-start search") {
  std::mt19937 rng(99173);
  struct Shape {
    int n, m, k;
  };
  const std::vector<Shape> shapes = {
      {3, 2, 1}, {3, 2, 2}, {2, 4, 1}, {2, 4, 2}, {3, 4, 2}, {4, 3, 1}, {4, 3, 2},
  };
  int serial = 100;
  for (const Shape& shape : shapes) {
    const hedge::Scenario s = RandomScenario(rng, shape.n, shape.m, shape.k, serial++, kStyle);
    CheckScenario(s, rng);
  }
}

TEST_CASE(
    "Planner: five robots that never fail take the plain optimal assignment on straight paths") {
  std::mt19937 rng(555);
  for (int k : {1, 2}) {
    CAPTURE(k);
    hedge::Scenario s = RandomScenario(rng, 5, 5, k, 500 + k, kStyle);
    for (hedge::Robot& r : s.robots) r.failure_rate = 0.0;
    INFO(Describe(s));
    const auto [best, assignment] = hedge::test::BruteForceBest(hedge::test::StraightRewards(s));
    const auto started = std::chrono::steady_clock::now();
    const hedge::Plan plan = hedge::Planner().Solve(s);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    MESSAGE("n = 5, k = " << k << ": planner " << plan.evaluation.expected_reward << " in "
                          << seconds << " s, optimal assignment " << best);
    CHECK(std::abs(plan.evaluation.expected_reward - best) <= 1e-9);
    // Our evaluator agrees, and the all-alive chain follows the straight full-speed paths.
    const Model model(s);
    const std::vector<int> index = MapOntoPlannerTree(model, plan);
    auto planner_waypoint = [&](int id, int, int robot, const Eigen::Vector2d&) {
      return plan.policy.waypoint(index[id], robot);
    };
    CHECK(std::abs(model.Expected(planner_waypoint) - best) <= 1e-9);
    int state = 0;  // the all-alive state at tau_j
    for (int j = 0; j < k; ++j) {
      for (int i = 0; i < 5; ++i) {
        const Eigen::Vector2d start = s.robots[i].start;
        const Eigen::Vector2d to = (s.destinations[assignment[i]].position - start).normalized();
        const Eigen::Vector2d straight = start + s.robots[i].speed * s.checkpoints[j] * to;
        CAPTURE(j);
        CAPTURE(i);
        CHECK((plan.policy.waypoint(index[state], i) - straight).norm() <= 1e-4);
      }
      if (j + 1 < k) {
        for (const StateNode::Child& child : model.state(state).children) {
          if (child.survivors == model.state(state).alive) state = child.state;
        }
        REQUIRE(state > 0);
      }
    }
  }
}

// Issue 12's case: the better plan changes the final assignment of the subtree where r1 died
// in the first interval (r2 -> d3 and r3 -> d2 instead of r2 -> d2 and r3 -> d1), and needs the
// root's waypoints to move with it. An independent multi-start search over the waypoints (exact
// evaluation, 300 starts; issue 12) found 7.388380 where hedge used to stop at 7.381094; this
// file's search and evaluator check the planner's value and waypoints independently as well.
TEST_CASE(
    "Planner: three robots, a first-level subtree's assignment chosen jointly with the root") {
  const hedge::Scenario s = hedge::ParseScenario(R"(
name: h6-three-k2-samestart
checkpoints: [2.5, 5.0]
robots:
  - {name: r1, start: [3.0, 11.0], survival: {probability: 0.3, time: 5.0}}
  - {name: r2, start: [3.0, 11.0], survival: {probability: 0.6, time: 5.0}}
  - {name: r3, start: [-5.0, 10.0], speed: 1.3, survival: {probability: 0.5, time: 5.0}}
destinations:
  - {name: d1, position: [-10.0, 0.0], reward: 14.0}
  - {name: d2, position: [0.0, -1.0], reward: 18.0}
  - {name: d3, position: [10.0, 0.0], reward: 16.0}
)",
                                                 "h6");
  std::mt19937 rng(6);
  const CaseReport report = CheckScenario(s, rng);
  CHECK(report.planned >= 7.388380 - 1e-6);
}

// The worst case of the wider study below: one checkpoint, so the root's children are final
// outcomes, and in "r3 died" (p 0.46) r1 and r2 should swap d1 and d3, which only pays with the
// root's waypoints moved for it (up to 2.76). The study's independent 300-start search found
// 15.611880 where hedge stopped at 15.388464; the joint first-level search now restarts the
// root's final outcomes too.
TEST_CASE(
    "Planner: three robots, one checkpoint, a root outcome's assignment chosen jointly with the "
    "root") {
  const hedge::Scenario s = hedge::ParseScenario(R"(
name: wide-579
time_cost: 1.6213493031993023
checkpoints: [5.0021600896646579]
robots:
  - {name: r1, start: [-3.9897377751638698, 3.7004867166469486], speed: 1.6441286496079404, failure_rate: 0.027594007096582652}
  - {name: r2, start: [-3.9897377751638698, 3.7004867166469486], speed: 1.4370335271534811, failure_rate: 0.048064192708854432}
  - {name: r3, start: [-8.1849598076165631, 6.7216680940022977], speed: 0.56677396724729756, failure_rate: 0.21996791359608558}
destinations:
  - {name: d1, position: [-11.675379825500606, 2.421657986374143], reward: 22.906235777585643}
  - {name: d2, position: [-8.9227344378515792, -0.016662995064355091], reward: 11.020671057815932}
  - {name: d3, position: [-13.467247683237467, -2.0873921739630248], reward: 16.895484462108293}
)",
                                                 "wide-579");
  const hedge::Plan plan = hedge::Planner().Solve(s);
  CHECK(plan.evaluation.expected_reward >= 15.611880 - 1e-6);
  CHECK(hedge::IsDrivable(s, plan.tree, plan.policy, nullptr));
}

// ---------------------------------------------------------------------------------------------
// Issue 12's wider study: how often does a wider independent search still beat hedge on random
// three- and four-robot scenarios? Off by default beyond a small smoke sample; set
//   HEDGE_WIDE_SAMPLES (default 2)  random scenarios, and
//   HEDGE_WIDE_STARTS  (default 26) starts of the independent search per scenario,
// e.g. HEDGE_WIDE_SAMPLES=200 HEDGE_WIDE_STARTS=300 multi_robot_search_test -tc='*wider*'.
// HEDGE_WIDE_EARLY_ONLY=1 skips the samples in which nobody can reach a destination by tau_k:
// for a change to the finish-order search or to what runs only where robots can finish early,
// whose plans there cannot change (the search's random starts then differ from a full run's).
// The search runs over the waypoints of hedge's tree, holding hedge's finish orders where it
// gives any (a robot able to reach a destination by tau_k may be ordered to finish early; its
// waypoint is then unused): a valid policy, so its value is a lower bound on the optimum, and if
// it beats hedge, hedge missed a better plan. Where nobody can reach a destination by tau_k,
// nobody finishes early and the search is judged by this file's Model alone (independent of
// hedge's evaluator and planner; it must agree with hedge::Evaluate at the search's best plan);
// elsewhere by hedge::Evaluate (docs/model.md's exact value, early arrivals included), a plan out
// of reach counting as -infinity.

#include <cstdlib>
#include <limits>

#include "hedge/evaluate.h"

namespace {

// True when some robot can reach some destination by tau_k (the Model's scope excludes it).
bool AnyEarlyArrival(const hedge::Scenario& s) {
  for (const hedge::Robot& r : s.robots) {
    for (const hedge::Destination& d : s.destinations) {
      if ((d.position - r.start).norm() <= r.speed * s.checkpoints.back() * 1.01) return true;
    }
  }
  return false;
}

// Issue 12's random three- and four-robot scenarios: 2-5 destinations, k = 1-3 (n = 3) or 1-2
// (n = 4), speeds in [0.5, 2], per-interval survival in [0.2, 0.95], rewards in [5, 25], c in
// [0.3, 2], tau_k in [1.5, 6]. A third have some robot able to reach some destination by tau_k
// (early finishes possible), a third have none, and a third of each have robots sharing a start.
hedge::Scenario WideRandomScenario(std::mt19937& rng, int serial) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  auto integer = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  const int n = integer(3, 4);
  const int m = integer(2, 5);
  const int k = n == 3 ? integer(1, 3) : integer(1, 2);
  const int early = integer(0, 2);  // 0: must arrive early somewhere, else: nobody can
  const bool shared = integer(0, 2) == 0;
  hedge::Scenario s;
  s.name = "wide-" + std::to_string(serial);
  s.time_cost = uniform(0.3, 2.0);
  const double last = uniform(1.5, 6.0);
  std::vector<double> cuts;
  for (int j = 1; j < k; ++j) cuts.push_back(last * (j + uniform(-0.3, 0.3)) / k);
  std::sort(cuts.begin(), cuts.end());
  cuts.push_back(last);
  s.checkpoints = cuts;
  double shortest = INFINITY, longest = 0.0;
  for (int j = 0; j < k; ++j) {
    const double dt = cuts[j] - (j ? cuts[j - 1] : 0.0);
    shortest = std::min(shortest, dt);
    longest = std::max(longest, dt);
  }
  const double lo = -std::log(0.95) / shortest, hi = -std::log(0.2) / longest;
  REQUIRE(lo < hi);
  for (int i = 0; i < n; ++i) {
    hedge::Robot r;
    r.name = "r" + std::to_string(i + 1);
    r.speed = uniform(0.5, 2.0);
    r.failure_rate = lo * std::pow(hi / lo, unit(rng));
    s.robots.push_back(r);
  }
  for (int d = 0; d < m; ++d) {
    s.destinations.push_back(
        {"d" + std::to_string(d + 1), Eigen::Vector2d::Zero(), uniform(5.0, 25.0)});
  }
  for (int attempt = 0;; ++attempt) {
    REQUIRE(attempt < 100000);
    for (hedge::Robot& r : s.robots) {
      // Early: starts 2-9 above the destinations' band; else beyond everyone's reach.
      const double above = early == 0 ? uniform(2.0, 9.0) : uniform(7.0, 14.0) + r.speed * last;
      r.start = Eigen::Vector2d(uniform(-10, 10), above);
    }
    if (shared) s.robots[1].start = s.robots[0].start;
    for (hedge::Destination& d : s.destinations)
      d.position = Eigen::Vector2d(uniform(-14, 14), uniform(-3, 3));
    if (AnyEarlyArrival(s) == (early == 0)) break;
  }
  return s;
}

// The waypoints of `tree` as polar step parameters, as Model::Polar but on hedge's decision
// nodes: q[offset[d] + 2 t], q[offset[d] + 2 t + 1] for the t-th alive robot of decision index d
// that is not sent to finish.
struct WideLayout {
  std::vector<int> node;                 // decision index -> tree node id
  std::vector<int> offset;               // decision index -> first parameter
  std::vector<std::vector<int>> robots;  // decision index -> alive non-finishing robots
  int num_params = 0;
};

WideLayout MakeWideLayout(const hedge::BeliefTree& tree) {
  WideLayout layout;
  for (int id : tree.decision_nodes()) {
    const hedge::BeliefNode& node = tree.node(id);
    REQUIRE(node.decision_index == static_cast<int>(layout.node.size()));
    layout.node.push_back(id);
    layout.offset.push_back(layout.num_params);
    std::vector<int> alive;
    for (int i = 0; i < tree.num_robots(); ++i) {
      if (((node.alive & ~node.finishing) >> i) & 1u) alive.push_back(i);
    }
    layout.num_params += 2 * static_cast<int>(alive.size());
    layout.robots.push_back(std::move(alive));
  }
  return layout;
}

// The policy of parameters q (decision nodes come parents first, so positions are known); the
// decision nodes (tree ids) in `held` keep held_policy's waypoints instead (their parameters then
// do nothing).
void WidePolicy(const hedge::Scenario& s, const hedge::BeliefTree& tree, const WideLayout& layout,
                const std::vector<double>& q, hedge::Policy& policy,
                const std::vector<int>& held = {}, const hedge::Policy* held_policy = nullptr) {
  for (std::size_t d = 0; d < layout.node.size(); ++d) {
    const hedge::BeliefNode& node = tree.node(layout.node[d]);
    const int parent_decision = node.parent < 0 ? -1 : tree.node(node.parent).decision_index;
    for (int i = 0; i < tree.num_robots(); ++i) {  // finishers: unused, kept where they are
      if ((node.finishing >> i) & 1u) {
        policy.waypoint(static_cast<int>(d), i) =
            parent_decision < 0 ? s.robots[i].start : policy.waypoint(parent_decision, i);
      }
    }
    for (std::size_t t = 0; t < layout.robots[d].size(); ++t) {
      const int i = layout.robots[d][t];
      const Eigen::Vector2d from =
          parent_decision < 0 ? s.robots[i].start : policy.waypoint(parent_decision, i);
      const int o = layout.offset[d] + 2 * static_cast<int>(t);
      const double r = hedge::ReachRadius(s, tree, layout.node[d], i) * std::clamp(q[o], 0.0, 1.0);
      policy.waypoint(static_cast<int>(d), i) =
          from + r * Eigen::Vector2d(std::cos(q[o + 1]), std::sin(q[o + 1]));
      if (std::find(held.begin(), held.end(), layout.node[d]) != held.end()) {
        policy.waypoint(static_cast<int>(d), i) = held_policy->waypoint(static_cast<int>(d), i);
      }
    }
  }
}

struct WideResult {
  double best = -INFINITY;
  std::vector<double> q;
  int num_starts = 0;
};

// `num_starts` starts: the straight-line starts of StartAssignments first (every robot heading
// for its destination in every knowledge state; shuffled, as many as fit), then random feasible
// ones; each searched coarsely, the best four refined.
template <typename Value>
WideResult WideSearch(const hedge::Scenario& s, const hedge::BeliefTree& tree,
                      const WideLayout& layout, const Value& value, int num_starts,
                      std::mt19937& rng) {
  const int np = layout.num_params;
  std::vector<std::vector<int>> straight = StartAssignments(s.num_robots(), s.num_destinations());
  std::shuffle(straight.begin(), straight.end(), rng);
  std::vector<std::vector<double>> starts;
  for (const std::vector<int>& a : straight) {
    if (static_cast<int>(starts.size()) >= num_starts) break;
    std::vector<double> q(np);
    for (std::size_t d = 0; d < layout.node.size(); ++d) {
      for (std::size_t t = 0; t < layout.robots[d].size(); ++t) {
        const int i = layout.robots[d][t];
        const Eigen::Vector2d to = s.destinations[a[i]].position - s.robots[i].start;
        q[layout.offset[d] + 2 * t] = 1.0;
        q[layout.offset[d] + 2 * t + 1] = std::atan2(to.y(), to.x());
      }
    }
    starts.push_back(std::move(q));
  }
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int t = 0; static_cast<int>(starts.size()) < num_starts; ++t) {
    std::vector<double> q(np);
    for (int c = 0; c < np; c += 2) {
      q[c] = t % 2 == 0 ? 1.0 : unit(rng);
      q[c + 1] = 2.0 * kPi * unit(rng);
    }
    starts.push_back(std::move(q));
  }
  (void)tree;
  std::vector<std::pair<double, std::vector<double>>> coarse;
  for (std::vector<double>& q : starts) {
    const double v = hedge::test::PatternSearch(value, q, std::vector<double>(np, 0.1), 1e-4, 3000);
    coarse.push_back({v, q});
  }
  std::sort(coarse.begin(), coarse.end(),
            [](const auto& x, const auto& y) { return x.first > y.first; });
  WideResult result;
  result.num_starts = static_cast<int>(starts.size());
  result.q = coarse.front().second;  // even if every start is out of reach
  for (std::size_t t = 0; t < coarse.size() && t < 4; ++t) {
    std::vector<double> q = coarse[t].second;
    const double v =
        hedge::test::PatternSearch(value, q, std::vector<double>(np, 1e-3), 1e-9, 20000);
    if (v > result.best) {
      result.best = v;
      result.q = q;
    }
  }
  return result;
}

// The samples of the wider study (docs/benchmarks.md, "The wider study") on which the search
// still beats hedge by more than 1e-9 relative: three of the study's seven (wide-579, wide-619,
// wide-221 and wide-450 are found since the root-outcome restarts). A loss anywhere else fails:
// a new case for that table, or a regression of the planner.
constexpr std::array<int, 3> kKnownLosses = {13, 544, 687};

bool IsKnownLoss(int serial) {
  return std::find(kKnownLosses.begin(), kKnownLosses.end(), serial) != kKnownLosses.end();
}

}  // namespace

TEST_CASE("Planner: a wider independent search on random three- and four-robot scenarios") {
  const int samples = hedge::test::EnvironmentCount("HEDGE_WIDE_SAMPLES", 1);
  const int num_starts = std::max(1, hedge::test::EnvironmentCount("HEDGE_WIDE_STARTS", 6));
  // To rerun one sample: its serial.
  const int first = hedge::test::EnvironmentCount("HEDGE_WIDE_FIRST", 0);
  std::mt19937 scenarios(1212);
  std::mt19937 rng(4242);
  int lost = 0, early_count = 0, shared_count = 0;
  double worst_gap = -INFINITY;  // (search - hedge) / max(1, |hedge|), the largest
  std::string worst;             // its scenario
  const auto started = std::chrono::steady_clock::now();
  for (int serial = 0; serial < first + samples; ++serial) {
    const hedge::Scenario s = WideRandomScenario(scenarios, serial);
    if (serial < first) continue;
    INFO(hedge::test::ScenarioYaml(s));
    const bool early = AnyEarlyArrival(s);
    if (!early && hedge::test::EnvironmentCount("HEDGE_WIDE_EARLY_ONLY", 0) > 0) continue;
    early_count += early;
    shared_count += s.robots[0].start == s.robots[1].start;
    // The YAML reloads to the same scenario, so a reported case can be rerun with `hedge plan`.
    const hedge::Scenario reloaded = hedge::ParseScenario(hedge::test::ScenarioYaml(s), s.name);
    CHECK(reloaded.robots[2].failure_rate == s.robots[2].failure_rate);
    CHECK(reloaded.checkpoints == s.checkpoints);

    const hedge::Plan plan = hedge::Planner().Solve(s);
    // Hedge's plan is drivable and its value is the exact evaluation of its policy.
    CHECK(hedge::IsDrivable(s, plan.tree, plan.policy, nullptr));
    const double planned = hedge::Evaluate(s, plan.tree, plan.policy).expected_reward;
    CHECK(std::abs(planned - plan.evaluation.expected_reward) <=
          1e-9 * std::max(1.0, std::abs(planned)));

    const hedge::BeliefTree& tree = plan.tree;
    const WideLayout layout = MakeWideLayout(tree);
    if (layout.num_params == 0) MESSAGE(s.name << ": hedge's tree leaves no waypoint to choose");
    hedge::Policy policy;
    policy.num_robots = s.num_robots();
    policy.waypoints.assign(static_cast<std::size_t>(layout.node.size()) * s.num_robots(),
                            Eigen::Vector2d::Zero());
    // HEDGE_WIDE_HOLD="0 9": the search keeps hedge's waypoints at those decision nodes (tree ids;
    // 0 is the root), to see which moves a gain needs.
    std::vector<int> held;
    if (const char* text = std::getenv("HEDGE_WIDE_HOLD")) {
      std::istringstream in(text);
      for (int id; in >> id;) held.push_back(id);
    }
    auto exact = [&](const std::vector<double>& q) {
      WidePolicy(s, tree, layout, q, policy, held, &plan.policy);
      if (!hedge::IsDrivable(s, tree, policy, nullptr))
        return -std::numeric_limits<double>::infinity();
      return hedge::Evaluate(s, tree, policy).expected_reward;
    };
    WideResult search;
    if (early) {
      search = WideSearch(s, tree, layout, exact, num_starts, rng);
    } else {
      const Model model(s);
      const std::vector<int> index = MapOntoPlannerTree(model, plan);
      auto independent = [&](const std::vector<double>& q) {
        WidePolicy(s, tree, layout, q, policy, held, &plan.policy);
        return model.Expected([&](int id, int, int robot, const Eigen::Vector2d&) {
          return policy.waypoint(index[id], robot);
        });
      };
      search = WideSearch(s, tree, layout, independent, num_starts, rng);
      // Both evaluators are exact: they agree at the search's best plan.
      CHECK(std::abs(exact(search.q) - search.best) <= 1e-9 * std::max(1.0, std::abs(search.best)));
    }
    // The search's best plan is drivable and exactly evaluated.
    const double found = exact(search.q);
    CHECK(std::abs(found - search.best) <= 1e-9 * std::max(1.0, std::abs(found)));
    CHECK(hedge::IsDrivable(s, tree, policy, nullptr));

    if (hedge::test::EnvironmentCount("HEDGE_WIDE_DETAIL", 0) > 0) {
      // Where the two plans differ: each outcome whose routes (who goes where) differ, with its
      // share of each plan's value, and how far apart the waypoints are at each decision node.
      const hedge::Evaluation ours = hedge::Evaluate(s, tree, policy);
      std::ostringstream out;
      out << std::setprecision(9) << s.name
          << " detail (outcome node: hedge's routes / the search's):";
      for (std::size_t o = 0; o < ours.outcomes.size(); ++o) {
        const hedge::Outcome& a = plan.evaluation.outcomes[o];
        const hedge::Outcome& b = ours.outcomes[o];
        auto routes = [](const hedge::Outcome& x) {
          std::string text;
          for (const hedge::Route& r : x.routes) {
            text += " r" + std::to_string(r.robot + 1) + "->d" + std::to_string(r.destination + 1);
          }
          return text;
        };
        if (routes(a) != routes(b)) {
          const hedge::BeliefNode& node = tree.node(a.node);
          out << "\n  node " << a.node << " (below node " << node.parent << ", t = " << node.time
              << ", p = " << node.probability << ", alive mask " << node.alive << ", finished mask "
              << node.finished << "):" << routes(a) << " (" << a.contribution << ") /" << routes(b)
              << " (" << b.contribution << ")";
        }
      }
      for (std::size_t d = 0; d < layout.node.size(); ++d) {
        double moved = 0.0;
        for (int i : layout.robots[d]) {
          moved = std::max(moved, (policy.waypoint(static_cast<int>(d), i) -
                                   plan.policy.waypoint(static_cast<int>(d), i))
                                      .norm());
        }
        out << "\n  decision node " << layout.node[d] << ": waypoints differ by up to " << moved;
      }
      MESSAGE(out.str());
    }
    const double gap = (found - planned) / std::max(1.0, std::abs(planned));
    if (gap > 1e-9) ++lost;
    CHECK_MESSAGE((gap <= 1e-9 || IsKnownLoss(serial)),
                  s.name << ": the independent search beats hedge by " << gap
                         << " relative, and it is not one of docs/benchmarks.md's known cases");
    if (gap > worst_gap) {
      worst_gap = gap;
      worst = hedge::test::ScenarioYaml(s);
    }
    MESSAGE(std::setprecision(12)
            << s.name << ": n = " << s.num_robots() << ", m = " << s.num_destinations()
            << ", k = " << s.num_checkpoints() << std::string(early ? ", early" : "")
            << std::string(s.robots[0].start == s.robots[1].start ? ", shared start" : "") << ", "
            << plan.evaluation.finishes.size() << " finish nodes"
            << ": hedge " << planned << " (" << hedge::ToString(plan.summary.termination)
            << "), search " << found << " (" << search.num_starts << " starts), relative gap "
            << gap);
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  MESSAGE("wider study: " << samples << " samples (" << early_count << " with early arrivals, "
                          << shared_count << " with a shared start), " << num_starts
                          << " starts: the search beat hedge by more than 1e-9 "
                          << "relative on " << lost << ", worst gap " << worst_gap << ", in "
                          << seconds << " s; the worst sample:\n"
                          << worst);
}
