// Independent brute-force check of the planner on two-robot scenarios (docs/model.md).
//
// The reference value here is derived from docs/model.md alone; nothing of hedge's evaluator or
// planner internals is used for it. From hedge we take only the scenario types and loader, and
// the planner's result (expected reward and waypoints).
//
// Two robots, k checkpoints, and no robot able to reach any destination by tau_k (so nobody
// ever finishes before tau_k, and a reward is counted iff its robot is alive at tau_k). The
// knowledge states with both robots alive form a chain D_0 (t = 0), D_1, ..., D_{k-1}; robot i
// is at x_i^0 = start and at x_i^j = the waypoint chosen at D_{j-1}. With
//   p_ij   = exp(-lambda_i (tau_j - tau_{j-1}))          (survive interval j)
//   P_j    = prod_{l <= j} p_1l p_2l                     (both alive at tau_j)
//   S_i(j) = prod_{j < l <= k} p_il                      (alive at tau_j -> alive at tau_k)
//   L_i(j, x) = max_d M_d - c (tau_j + |d - x| / v_i)    (lone survivor from x at tau_j)
//   A(x_1, x_2) = max_{d != d'} [M_d - c(tau_k + |d - x_1|/v_1)] + [M_d' - c(tau_k + |d' -
//   x_2|/v_2)]
// the expected counted reward is
//   E = sum_j P_{j-1} [p_1j (1 - p_2j) S_1(j) L_1(j, x_1^j) + (1 - p_1j) p_2j S_2(j) L_2(j, x_2^j)]
//       + P_k A(x_1^k, x_2^k).
// (The lone survivor's counting probability S_i(j) does not depend on its destination, since
// every arrival is after tau_k; so it maximises psi itself, negative or not. Both dead: 0.)
//
// For a fixed final pair (d, d') E splits into F_1(x_1^1..x_1^k; d) + F_2(x_2^1..x_2^k; d'),
// so the reference maximises each robot's chain separately and takes the best pair.

#include <doctest/doctest.h>

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "hedge/belief_tree.h"
#include "hedge/planner.h"
#include "hedge/policy.h"
#include "hedge/scenario.h"

#include "test_support.h"

namespace {

constexpr double kPi = std::numbers::pi;

using hedge::test::Describe;

// The probabilities of the formula above, straight from the rates.
struct Weights {
  int k = 0;
  std::vector<double> tau;                    // tau[0] = 0, ..., tau[k]
  std::array<std::vector<double>, 2> p;       // p[i][j], j = 1..k
  std::vector<double> both;                   // P_j, j = 0..k
  std::array<std::vector<double>, 2> to_end;  // S_i(j), j = 0..k
  std::array<std::vector<double>, 2> lone;    // weight of L_i(j, .), j = 1..k
};

Weights MakeWeights(const hedge::Scenario& s) {
  Weights w;
  w.k = static_cast<int>(s.checkpoints.size());
  const int k = w.k;
  w.tau.assign(k + 1, 0.0);
  for (int j = 1; j <= k; ++j) w.tau[j] = s.checkpoints[j - 1];
  for (int i = 0; i < 2; ++i) {
    w.p[i].assign(k + 1, 1.0);
    for (int j = 1; j <= k; ++j) {
      w.p[i][j] = hedge::test::IntervalSurvival(s.robots[i].failure_rate, w.tau[j - 1], w.tau[j]);
    }
    w.to_end[i].assign(k + 1, 1.0);
    for (int j = k - 1; j >= 0; --j) w.to_end[i][j] = w.to_end[i][j + 1] * w.p[i][j + 1];
  }
  w.both.assign(k + 1, 1.0);
  for (int j = 1; j <= k; ++j) w.both[j] = w.both[j - 1] * w.p[0][j] * w.p[1][j];
  for (int i = 0; i < 2; ++i) {
    const int o = 1 - i;
    w.lone[i].assign(k + 1, 0.0);
    for (int j = 1; j <= k; ++j) {
      w.lone[i][j] = w.both[j - 1] * w.p[i][j] * (1.0 - w.p[o][j]) * w.to_end[i][j];
    }
  }
  return w;
}

// psi of robot i finishing d after driving straight from x, starting at time t.
double Psi(const hedge::Scenario& s, int i, int d, const Eigen::Vector2d& x, double t) {
  const hedge::Destination& dest = s.destinations[d];
  return dest.reward - s.time_cost * (t + (dest.position - x).norm() / s.robots[i].speed);
}

double Lone(const hedge::Scenario& s, int i, const Eigen::Vector2d& x, double t) {
  double best = -INFINITY;
  for (int d = 0; d < s.num_destinations(); ++d) best = std::max(best, Psi(s, i, d, x, t));
  return best;
}

// E of the header comment, for positions x[i][j] (j = 0..k, x[i][0] = start).
double FullExpectedReward(const hedge::Scenario& s, const Weights& w,
                          const std::array<std::vector<Eigen::Vector2d>, 2>& x) {
  const int k = w.k;
  double e = 0.0;
  for (int j = 1; j <= k; ++j) {
    e += w.lone[0][j] * Lone(s, 0, x[0][j], w.tau[j]);
    e += w.lone[1][j] * Lone(s, 1, x[1][j], w.tau[j]);
  }
  double best_pair = -INFINITY;
  for (int d = 0; d < s.num_destinations(); ++d) {
    for (int e2 = 0; e2 < s.num_destinations(); ++e2) {
      if (d == e2) continue;
      best_pair =
          std::max(best_pair, Psi(s, 0, d, x[0][k], w.tau[k]) + Psi(s, 1, e2, x[1][k], w.tau[k]));
    }
  }
  return e + w.both[k] * best_pair;
}

// One robot's share F_i of E for a fixed final destination, as a function of the polar step
// parameters (s_j, a_j), j = 1..k: step j = R_j * clamp(s_j, 0, 1) * (cos a_j, sin a_j).
class RobotChain {
 public:
  RobotChain(const hedge::Scenario& s, const Weights& w, int robot, int final_destination)
      : s_(s), w_(w), robot_(robot), final_(final_destination) {
    radius_.assign(w.k + 1, 0.0);
    for (int j = 1; j <= w.k; ++j) radius_[j] = s.robots[robot].speed * (w.tau[j] - w.tau[j - 1]);
  }
  int dims() const { return 2 * w_.k; }
  double radius(int j) const { return radius_[j]; }

  std::vector<Eigen::Vector2d> Positions(const std::vector<double>& q) const {
    std::vector<Eigen::Vector2d> x(w_.k + 1);
    x[0] = s_.robots[robot_].start;
    for (int j = 1; j <= w_.k; ++j) {
      const double r = radius_[j] * std::clamp(q[2 * (j - 1)], 0.0, 1.0);
      const double a = q[2 * (j - 1) + 1];
      x[j] = x[j - 1] + r * Eigen::Vector2d(std::cos(a), std::sin(a));
    }
    return x;
  }

  // F_i at explicit positions x[0..k].
  double ValueAt(const std::vector<Eigen::Vector2d>& x) const {
    double f = 0.0;
    for (int j = 1; j <= w_.k; ++j) f += w_.lone[robot_][j] * Lone(s_, robot_, x[j], w_.tau[j]);
    return f + w_.both[w_.k] * Psi(s_, robot_, final_, x[w_.k], w_.tau[w_.k]);
  }
  double operator()(const std::vector<double>& q) const { return ValueAt(Positions(q)); }

 private:
  const hedge::Scenario& s_;
  const Weights& w_;
  int robot_;
  int final_;
  std::vector<double> radius_;
};

// Pattern search over (s_j, theta_j) pairs: tests/test_support.h.
using hedge::test::PatternSearch;

// k = 1: dense polar grid over the reach disc (boundary included), then pattern search from the
// best grid local maxima.
double MaximiseOneStep(const RobotChain& chain) {
  constexpr int kRadii = 400;
  constexpr int kAngles = 720;
  std::vector<double> grid(static_cast<std::size_t>(kRadii) * kAngles);
  std::vector<double> q(2);
  for (int r = 0; r < kRadii; ++r) {
    for (int a = 0; a < kAngles; ++a) {
      q[0] = static_cast<double>(r) / (kRadii - 1);
      q[1] = 2.0 * kPi * a / kAngles;
      grid[static_cast<std::size_t>(r) * kAngles + a] = chain(q);
    }
  }
  auto at = [&](int r, int a) {
    return grid[static_cast<std::size_t>(r) * kAngles + ((a % kAngles) + kAngles) % kAngles];
  };
  // Grid local maxima (over the 8 neighbours), best first.
  std::vector<std::pair<double, std::pair<int, int>>> peaks;
  for (int r = 0; r < kRadii; ++r) {
    for (int a = 0; a < kAngles; ++a) {
      const double v = at(r, a);
      bool peak = true;
      for (int dr = -1; dr <= 1 && peak; ++dr) {
        for (int da = -1; da <= 1 && peak; ++da) {
          if ((dr == 0 && da == 0) || r + dr < 0 || r + dr >= kRadii) continue;
          if (at(r + dr, a + da) > v) peak = false;
        }
      }
      if (peak) peaks.push_back({v, {r, a}});
    }
  }
  std::sort(peaks.begin(), peaks.end(),
            [](const auto& x, const auto& y) { return x.first > y.first; });
  if (peaks.size() > 12) peaks.resize(12);
  double best = -INFINITY;
  for (const auto& peak : peaks) {
    std::vector<double> start = {static_cast<double>(peak.second.first) / (kRadii - 1),
                                 2.0 * kPi * peak.second.second / kAngles};
    best = std::max(best, PatternSearch(chain, start, {1.0 / kRadii, 2.0 * kPi / kAngles}, 1e-11));
  }
  return best;
}

// k >= 2: multi-start pattern search over the robot's k steps.
double MaximiseChain(const hedge::Scenario& s, const RobotChain& chain, int k, std::mt19937& rng) {
  const int m = s.num_destinations();
  std::vector<std::vector<double>> starts;
  // Straight toward destination a for the first `sw` steps, then toward b, at full speed.
  for (int a = 0; a < m; ++a) {
    for (int b = 0; b < m; ++b) {
      for (int sw = (a == b ? k : 1); sw <= k; ++sw) {
        std::vector<double> q(2 * k);
        Eigen::Vector2d x = chain.Positions(std::vector<double>(2 * k, 0.0))[0];  // the start
        for (int j = 1; j <= k; ++j) {
          const Eigen::Vector2d to = s.destinations[j <= sw ? a : b].position - x;
          q[2 * (j - 1)] = 1.0;
          q[2 * (j - 1) + 1] = std::atan2(to.y(), to.x());
          x += chain.radius(j) * to.normalized();
        }
        starts.push_back(q);
      }
    }
  }
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int t = 0; t < 40; ++t) {
    std::vector<double> q(2 * k);
    for (int j = 0; j < k; ++j) {
      q[2 * j] = t % 2 == 0 ? 1.0 : unit(rng);
      q[2 * j + 1] = 2.0 * kPi * unit(rng);
    }
    starts.push_back(q);
  }
  // Coarse search from every start, then refine the best few to a tiny step.
  std::vector<std::pair<double, std::vector<double>>> coarse;
  for (std::vector<double>& q : starts) {
    const double v = PatternSearch(chain, q, std::vector<double>(2 * k, 0.1), 1e-4);
    coarse.push_back({v, q});
  }
  std::sort(coarse.begin(), coarse.end(),
            [](const auto& x, const auto& y) { return x.first > y.first; });
  double best = -INFINITY;
  for (std::size_t t = 0; t < coarse.size() && t < 6; ++t) {
    std::vector<double> q = coarse[t].second;
    best = std::max(best, PatternSearch(chain, q, std::vector<double>(2 * k, 1e-3), 1e-9));
  }
  return best;
}

double ReferenceExpectedReward(const hedge::Scenario& s, std::mt19937& rng) {
  const Weights w = MakeWeights(s);
  const int m = s.num_destinations();
  std::array<std::vector<double>, 2> best_share;  // [robot][final destination]
  for (int i = 0; i < 2; ++i) {
    best_share[i].resize(m);
    for (int d = 0; d < m; ++d) {
      const RobotChain chain(s, w, i, d);
      best_share[i][d] = w.k == 1 ? MaximiseOneStep(chain) : MaximiseChain(s, chain, w.k, rng);
    }
  }
  double best = -INFINITY;
  for (int d = 0; d < m; ++d) {
    for (int e = 0; e < m; ++e) {
      if (d != e) best = std::max(best, best_share[0][d] + best_share[1][e]);
    }
  }
  return best;
}

// The planner's positions x[i][0..k] along the both-alive chain, with structural checks.
std::array<std::vector<Eigen::Vector2d>, 2> PlannerPositions(const hedge::Scenario& s,
                                                             const hedge::Plan& plan) {
  const int k = s.num_checkpoints();
  std::array<std::vector<Eigen::Vector2d>, 2> x;
  for (int i = 0; i < 2; ++i) x[i].assign(k + 1, s.robots[i].start);
  std::vector<int> chain(k, -1);  // node id of D_j
  for (int id : plan.tree.decision_nodes()) {
    const hedge::BeliefNode& node = plan.tree.node(id);
    REQUIRE(node.alive == 3u);
    REQUIRE(node.checkpoint >= 0);
    REQUIRE(node.checkpoint < k);
    REQUIRE(chain[node.checkpoint] == -1);
    chain[node.checkpoint] = id;
  }
  for (int j = 0; j < k; ++j) {
    REQUIRE(chain[j] != -1);
    if (j > 0) REQUIRE(plan.tree.node(chain[j]).parent == chain[j - 1]);
    const int index = plan.tree.node(chain[j]).decision_index;
    for (int i = 0; i < 2; ++i) x[i][j + 1] = plan.policy.waypoint(index, i);
  }
  return x;
}

void CheckScenario(const hedge::Scenario& s, std::mt19937& rng) {
  INFO(Describe(s));
  REQUIRE(s.num_robots() == 2);
  const hedge::Planner planner;
  const hedge::Plan plan = planner.Solve(s);
  const double planned = plan.evaluation.expected_reward;

  // The evaluator: the formula at the planner's own waypoints, and the reach discs.
  const Weights w = MakeWeights(s);
  const auto x = PlannerPositions(s, plan);
  for (int i = 0; i < 2; ++i) {
    for (int j = 1; j <= w.k; ++j) {
      const double reach = s.robots[i].speed * (w.tau[j] - w.tau[j - 1]);
      INFO("robot " << i << " step " << j);
      CHECK((x[i][j] - x[i][j - 1]).norm() <= reach + 1e-9);
    }
  }
  const double formula = FullExpectedReward(s, w, x);
  CHECK(std::abs(formula - planned) <= 1e-9);

  // The optimum.
  const double reference = ReferenceExpectedReward(s, rng);
  INFO("planner " << std::to_string(planned) << " (" << planned - reference
                  << " above the reference), reference " << reference);
  CHECK(planned >= reference - 1e-6);
  if (w.k == 1) CHECK(std::abs(planned - reference) <= 1e-6);
  if (planned > reference + 1e-6) {
    MESSAGE("planner beats the reference search by " << planned - reference << " on "
                                                     << Describe(s));
  }
}

using hedge::test::LoadShipped;

using hedge::test::RandomScenario;

}  // namespace

TEST_CASE("Planner: matches a dense search over both reach discs for one checkpoint") {
  std::mt19937 rng(20240601);
  for (const char* file : {"thesis_exp1.yaml", "thesis_exp2.yaml"}) {
    CAPTURE(file);
    const hedge::Scenario s = LoadShipped(file);
    REQUIRE(s.num_checkpoints() == 1);
    CheckScenario(s, rng);
  }
  for (int t = 0; t < 10; ++t) {
    const hedge::Scenario s = RandomScenario(rng, 2, 2 + t % 2, 1, t);
    CheckScenario(s, rng);
  }
}

TEST_CASE(
    "Planner: is at least as good as a multi-start search over each robot's checkpoint chain") {
  std::mt19937 rng(777);
  for (const char* file : {"thesis_exp3.yaml", "thesis_fig14.yaml", "wear_out.yaml"}) {
    CAPTURE(file);
    const hedge::Scenario s = LoadShipped(file);
    CheckScenario(s, rng);
  }
  for (int t = 0; t < 24; ++t) {
    const int k = 2 + t % 3;
    const hedge::Scenario s = RandomScenario(rng, 2, 2 + (t / 3) % 2, k, 100 + t);
    CheckScenario(s, rng);
  }
}

TEST_CASE("Planner: handles extreme survival odds and unequal speeds like the search does") {
  std::mt19937 rng(4242);
  for (int t = 0; t < 8; ++t) {
    const int k = 1 + t % 4;
    hedge::Scenario s = RandomScenario(rng, 2, 2 + t % 2, k, 200 + t);
    // Per-interval survival pinned near the ends of [0.05, 0.95], and very different speeds.
    const double mean_interval = s.checkpoints.back() / k;
    s.robots[0].failure_rate = -std::log(t % 2 == 0 ? 0.05 : 0.95) / mean_interval;
    s.robots[1].failure_rate = -std::log(t % 2 == 0 ? 0.95 : 0.05) / mean_interval;
    s.robots[0].speed = 0.5;
    s.robots[1].speed = 2.0;
    // Keep the no-reach rule at the new speeds.
    bool reachable = false;
    for (const hedge::Robot& r : s.robots) {
      for (const hedge::Destination& d : s.destinations) {
        if ((d.position - r.start).norm() <= r.speed * s.checkpoints.back() * 1.02)
          reachable = true;
      }
    }
    if (reachable) {
      for (hedge::Robot& r : s.robots) r.start.y() += 2.0 * 6.0 * 2.0;
    }
    CheckScenario(s, rng);
  }
}
