// The thesis' own numbers and figures (docs/model.md "Cases with known answers"), on the shipped
// scenarios.
#include <algorithm>
#include <cmath>
#include <functional>
#include <string>

#include <doctest/doctest.h>

#include "hedge/planner.h"
#include "hedge/scenario.h"

#include "test_support.h"

namespace {

using hedge::test::LoadShipped;

int RobotIndex(const hedge::Scenario& s, const std::string& name) {
  for (int i = 0; i < s.num_robots(); ++i)
    if (s.robots[i].name == name) return i;
  FAIL("no robot " << name);
  return -1;
}

int DestinationIndex(const hedge::Scenario& s, const std::string& name) {
  for (int d = 0; d < s.num_destinations(); ++d)
    if (s.destinations[d].name == name) return d;
  FAIL("no destination " << name);
  return -1;
}

// The outcome where exactly `alive` survive, first reached at checkpoint j.
const hedge::Outcome& OutcomeWith(const hedge::Plan& plan, hedge::RobotSet alive, int j) {
  for (const hedge::Outcome& o : plan.evaluation.outcomes) {
    const hedge::BeliefNode& node = plan.tree.node(o.node);
    if (node.alive == alive && node.checkpoint == j) return o;
  }
  FAIL("no outcome");
  return plan.evaluation.outcomes.front();
}

const hedge::Route& RouteOf(const hedge::Outcome& o, int robot) {
  for (const hedge::Route& r : o.routes)
    if (r.robot == robot) return r;
  FAIL("robot has no route");
  return o.routes.front();
}

// max over theta of f on the circle of radius `radius` around `center`: a dense scan then
// golden-section refinement, the thesis' polar reduction (section 2.2.2).
double MaxOnCircle(const Eigen::Vector2d& center, double radius,
                   const std::function<double(const Eigen::Vector2d&)>& f) {
  auto at = [&](double a) {
    return f(center + radius * Eigen::Vector2d(std::cos(a), std::sin(a)));
  };
  const int samples = 20000;
  int best = 0;
  for (int s = 1; s < samples; ++s)
    if (at(2 * M_PI * s / samples) > at(2 * M_PI * best / samples)) best = s;
  double lo = 2 * M_PI * (best - 1) / samples, hi = 2 * M_PI * (best + 1) / samples;
  const double g = (std::sqrt(5.0) - 1) / 2;
  while (hi - lo > 1e-13) {
    const double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
    (at(a) < at(b) ? lo : hi) = at(a) < at(b) ? a : b;
  }
  return at(0.5 * (lo + hi));
}

// The thesis' equations (11)-(14) for one checkpoint, each maximised over the choice bot's
// point q on its tau-circle, and the best of them (section 2.2.3: "took the maximum over all
// objective function maxima").
double BestOfFourStrategies(const hedge::Scenario& s) {
  const double tau = s.checkpoints.at(0);
  const double p1 = std::exp(-s.robots[0].failure_rate.rate() * tau);
  const double p2 = std::exp(-s.robots[1].failure_rate.rate() * tau);
  const Eigen::Vector2d r1 = s.robots[0].start, r2 = s.robots[1].start;
  const Eigen::Vector2d d1 = s.destinations[0].position, d2 = s.destinations[1].position;
  auto psi = [&](int d, double t) { return s.destinations[d].reward - t; };
  const double eq11 = p1 * psi(0, (d1 - r1).norm()) + p2 * psi(1, (d2 - r2).norm());
  const double eq13 = p1 * psi(1, (d2 - r1).norm()) + p2 * psi(0, (d1 - r2).norm());
  const double eq12 = MaxOnCircle(r1, tau, [&](const Eigen::Vector2d& q) {
    return p1 * (p2 * psi(0, (d1 - q).norm()) + (1 - p2) * psi(1, (d2 - q).norm()) - tau) +
           p2 * psi(1, (d2 - r2).norm());
  });
  const double eq14 = MaxOnCircle(r2, tau, [&](const Eigen::Vector2d& q) {
    return p2 * (p1 * psi(0, (d1 - q).norm()) + (1 - p1) * psi(1, (d2 - q).norm()) - tau) +
           p1 * psi(1, (d2 - r1).norm());
  });
  return std::max({eq11, eq12, eq13, eq14});
}

}  // namespace

TEST_CASE("Thesis experiment 1: the plan is the best of equations (11)-(14)") {
  const hedge::Scenario s = LoadShipped("thesis_exp1.yaml");
  const hedge::Plan plan = hedge::Planner().Solve(s);
  CHECK(plan.evaluation.expected_reward == doctest::Approx(BestOfFourStrategies(s)).epsilon(1e-9));
  CHECK(plan.evaluation.expected_reward == doctest::Approx(0.6598).epsilon(1e-4));
}

TEST_CASE("Thesis experiment 1: r1 ends at d2 after seeing r2 dead 25.0% of the time") {
  const hedge::Scenario s = LoadShipped("thesis_exp1.yaml");
  const hedge::Plan plan = hedge::Planner().Solve(s);
  const int r1 = RobotIndex(s, "r1"), r2 = RobotIndex(s, "r2");
  const hedge::Route& alone = RouteOf(OutcomeWith(plan, 1u << r1, 1), r1);
  CHECK(alone.destination == DestinationIndex(s, "d2"));
  CHECK(alone.completion_probability == doctest::Approx(0.25).epsilon(1e-12));  // two fair coins
  const hedge::Outcome& both = OutcomeWith(plan, (1u << r1) | (1u << r2), 1);
  CHECK(RouteOf(both, r1).destination == DestinationIndex(s, "d1"));
  CHECK(RouteOf(both, r2).destination == DestinationIndex(s, "d2"));
}

TEST_CASE("Thesis experiment 2: r1 goes to d1 2.0% of the time and switches to d2 8.0%") {
  const hedge::Scenario s = LoadShipped("thesis_exp2.yaml");
  const hedge::Plan plan = hedge::Planner().Solve(s);
  CHECK(plan.evaluation.expected_reward == doctest::Approx(BestOfFourStrategies(s)).epsilon(1e-9));
  const int r1 = RobotIndex(s, "r1"), r2 = RobotIndex(s, "r2");
  const hedge::Route& to_d1 = RouteOf(OutcomeWith(plan, (1u << r1) | (1u << r2), 1), r1);
  CHECK(to_d1.destination == DestinationIndex(s, "d1"));
  CHECK(to_d1.completion_probability == doctest::Approx(0.1 * 0.2).epsilon(1e-12));
  const hedge::Route& switched = RouteOf(OutcomeWith(plan, 1u << r1, 1), r1);
  CHECK(switched.destination == DestinationIndex(s, "d2"));
  CHECK(switched.completion_probability == doctest::Approx(0.1 * 0.8).epsilon(1e-12));
}

TEST_CASE("Thesis experiment 3: r1 completes d2 after learning at tau_1 that r2 failed 22.61%") {
  const hedge::Scenario s = LoadShipped("thesis_exp3.yaml");
  const hedge::Plan plan = hedge::Planner().Solve(s);
  const int r1 = RobotIndex(s, "r1"), r2 = RobotIndex(s, "r2");
  const hedge::Route& switched = RouteOf(OutcomeWith(plan, 1u << r1, 1), r1);
  CHECK(switched.destination == DestinationIndex(s, "d2"));
  // Survives to tau_1 (sqrt(0.5)), sees r2 dead (1 - sqrt(0.3)), survives to tau_2 (sqrt(0.5)).
  const double expected = std::sqrt(0.5) * (1 - std::sqrt(0.3)) * std::sqrt(0.5);
  CHECK(switched.completion_probability == doctest::Approx(expected).epsilon(1e-12));
  CHECK(std::round(1e4 * expected) / 100 == doctest::Approx(22.61));
  // r2 never switches: it goes to d2 in every outcome where it survives.
  for (const hedge::Outcome& o : plan.evaluation.outcomes) {
    for (const hedge::Route& route : o.routes) {
      if (route.robot == r2) CHECK(route.destination == DestinationIndex(s, "d2"));
    }
  }
}

TEST_CASE("Thesis 2.1.8: a robot that never switches drives a straight line at full speed") {
  for (const char* file : {"thesis_exp1.yaml", "thesis_exp3.yaml", "thesis_fig14.yaml"}) {
    CAPTURE(file);
    const hedge::Scenario s = LoadShipped(file);
    const hedge::Plan plan = hedge::Planner().Solve(s);
    const int r2 = RobotIndex(s, "r2");
    const Eigen::Vector2d start = s.robots[r2].start;
    const Eigen::Vector2d direction =
        (s.destinations[DestinationIndex(s, "d2")].position - start).normalized();
    for (int id : plan.tree.decision_nodes()) {
      const hedge::BeliefNode& node = plan.tree.node(id);
      const Eigen::Vector2d w = plan.policy.waypoint(node.decision_index, r2);
      const double along = (w - start).dot(direction);
      CHECK(along == doctest::Approx(s.CheckpointTime(node.checkpoint + 1)).epsilon(1e-6));
      CHECK(std::abs((w - start - along * direction).norm()) < 1e-5);
    }
  }
}

TEST_CASE("Thesis Figure 14: r1's path curves toward d1") {
  const hedge::Scenario s = LoadShipped("thesis_fig14.yaml");
  const hedge::Plan plan = hedge::Planner().Solve(s);
  const int r1 = RobotIndex(s, "r1");
  // The chain of decision nodes where both are alive gives r1's path.
  std::vector<Eigen::Vector2d> path = {s.robots[r1].start};
  for (int id : plan.tree.decision_nodes()) {
    path.push_back(plan.policy.waypoint(plan.tree.node(id).decision_index, r1));
  }
  REQUIRE(path.size() == 5);
  // Every segment turns clockwise from the previous one, toward d1 on the left: the heading
  // angle strictly decreases, and the last heading points closer to d1 than the first.
  std::vector<double> heading;
  for (std::size_t j = 1; j < path.size(); ++j) {
    const Eigen::Vector2d step = path[j] - path[j - 1];
    heading.push_back(std::atan2(step.y(), step.x()));
  }
  for (std::size_t j = 1; j < heading.size(); ++j) CHECK(heading[j] < heading[j - 1] - 0.05);
  const Eigen::Vector2d to_d1 = s.destinations[DestinationIndex(s, "d1")].position - path.back();
  const double toward = std::atan2(to_d1.y(), to_d1.x());
  CHECK(std::abs(heading.back() - toward) < std::abs(heading.front() - toward));
  // Not a straight line: the middle waypoints leave the chord from start to end.
  const Eigen::Vector2d chord = (path.back() - path.front()).normalized();
  double deviation = 0.0;
  for (const Eigen::Vector2d& p : path) {
    const Eigen::Vector2d off = p - path.front();
    deviation = std::max(deviation, std::abs(off.x() * chord.y() - off.y() * chord.x()));
  }
  CHECK(deviation > 0.3);
}

TEST_CASE("Thesis equation (17): a lone robot prefers d2 exactly on its side of the hyperbola") {
  // k = 0: nobody can fail, so the one robot simply takes its best destination from q.
  for (double c : {1.0, 0.5, 2.0}) {
    hedge::Scenario s;
    s.time_cost = c;
    s.destinations = {{"d1", {-10.0, 0.0}, 10.0}, {"d2", {10.0, 0.0}, 15.0}};
    const double threshold = (15.0 - 10.0) / c;  // phi^{-1}(M(d2) - M(d1))
    for (int x = -20; x <= 20; x += 2) {
      for (int y = -12; y <= 12; y += 3) {
        s.robots = {{"r1", {x + 0.1, y + 0.1}, 1.0, 0.0}};
        const hedge::Plan plan = hedge::Planner().Solve(s);
        const Eigen::Vector2d q = s.robots[0].start;
        const bool prefers_d2 =
            (s.destinations[1].position - q).norm() - (s.destinations[0].position - q).norm() <
            threshold;
        CAPTURE(q.transpose());
        CHECK(plan.evaluation.outcomes.at(0).routes.at(0).destination == (prefers_d2 ? 1 : 0));
      }
    }
  }
}
