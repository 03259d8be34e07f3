// hedge.Plan, hedge.Policy and planning: the planner's result with its tree, policy,
// evaluation and summary, as attributes, numpy arrays and the CLI's JSON document.
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "hedge/approximate.h"
#include "hedge/baselines.h"
#include "hedge/bound.h"
#include "hedge/evaluate.h"
#include "hedge/io/json.h"
#include "hedge/io/names.h"
#include "hedge/stop_condition.h"

namespace py = pybind11;

namespace hedge::python {
namespace {

// True once the planner takes a StopCondition (then Ctrl-C cancels the solve itself; before,
// the solve runs to its end and the interrupt is raised after it).
template <typename P>
concept SolvesWithStopCondition = requires(const P& planner, const Scenario& scenario,
                                           const StopCondition& stop) {
  planner.Solve(scenario, stop);
};

template <typename P>
Plan Solve(const P& planner, const Scenario& scenario, const CancellationToken& token) {
  if constexpr (SolvesWithStopCondition<P>) {
    return planner.Solve(scenario, StopCondition().WithToken(token));
  } else {
    (void)token;
    return planner.Solve(scenario);
  }
}

py::list Names(const Scenario& s, RobotSet set) {
  py::list names;
  for (int i = 0; i < s.num_robots(); ++i) {
    if (Contains(set, i)) names.append(s.robots[i].name);
  }
  return names;
}

py::dict RouteDict(const Scenario& s, const Route& r) {
  py::dict d;
  d["robot"] = s.robots[r.robot].name;
  d["destination"] = s.destinations[r.destination].name;
  d["arrival"] = r.arrival;
  d["completion_probability"] = r.completion_probability;
  d["reward"] = r.reward;
  return d;
}

py::list OutcomeDicts(const Scenario& s, const std::vector<Outcome>& outcomes) {
  py::list out;
  for (const Outcome& o : outcomes) {
    py::dict d;
    d["node"] = o.node;
    d["probability"] = o.probability;
    d["contribution"] = o.contribution;
    py::list routes;
    for (const Route& r : o.routes) routes.append(RouteDict(s, r));
    d["routes"] = routes;
    out.append(d);
  }
  return out;
}

// A planned point as the scenario's frame writes it ([lat, lon] in a geodetic one), as the
// CLI's JSON does.
py::array_t<double> Point(const Frame& frame, const Eigen::Vector2d& planned) {
  const Eigen::Vector2d p = frame.FromPlane(planned);
  py::array_t<double> a(2);
  a.mutable_at(0) = p.x();
  a.mutable_at(1) = p.y();
  return a;
}

// One dict per node, the fields of the CLI's JSON node with points as numpy arrays (in the
// scenario's frame).
py::list NodeDicts(const Scenario& s, const BeliefTree& tree, const Policy& policy) {
  py::list out;
  for (const BeliefNode& node : tree.nodes()) {
    py::dict d;
    d["id"] = node.id;
    d["parent"] = node.parent < 0 ? py::object(py::none()) : py::object(py::int_(node.parent));
    d["checkpoint"] = node.checkpoint;
    d["time"] = node.time;
    d["probability"] = node.probability;
    d["kind"] = std::string(ToString(node.kind));
    d["alive"] = Names(s, node.alive);
    d["dead"] = Names(s, node.dead);
    d["finished"] = Names(s, node.finished);
    py::dict positions, waypoints, finishing;
    for (int i = 0; i < s.num_robots(); ++i) {
      if (!Contains(node.alive, i)) continue;
      positions[py::str(s.robots[i].name)] =
          Point(s.frame, PositionAt(s, tree, policy, node.id, i));
      if (node.kind != NodeKind::kDecision) continue;
      waypoints[py::str(s.robots[i].name)] =
          Point(s.frame, policy.waypoint(node.decision_index, i));
      if (const int f = tree.FinishDestination(node.id, i); f >= 0) {
        finishing[py::str(s.robots[i].name)] = s.destinations[f].name;
      }
    }
    d["positions"] = positions;
    d["waypoints"] = waypoints;
    d["finishing"] = finishing;
    py::list closed;
    for (int j = 0; j < s.num_destinations(); ++j) {
      if (Contains(node.closed, j)) closed.append(s.destinations[j].name);
    }
    d["closed"] = closed;
    out.append(d);
  }
  return out;
}

// waypoints[decision_index, robot, :] in the scenario's frame, NaN for robots not alive at the
// node.
py::array_t<double> WaypointArray(const Frame& frame, const BeliefTree& tree,
                                  const Policy& policy) {
  const int n = tree.num_robots();
  py::array_t<double> a({tree.num_decision_nodes(), n, 2});
  auto w = a.mutable_unchecked<3>();
  for (int k = 0; k < tree.num_decision_nodes(); ++k) {
    const BeliefNode& node = tree.node(tree.decision_nodes()[k]);
    for (int i = 0; i < n; ++i) {
      const bool alive = Contains(node.alive, i);
      const Eigen::Vector2d p =
          alive ? frame.FromPlane(policy.waypoint(k, i))
                : Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
      w(k, i, 0) = p.x();
      w(k, i, 1) = p.y();
    }
  }
  return a;
}

// positions[node, robot, :] at every node's checkpoint in the scenario's frame, NaN for robots
// not alive there.
py::array_t<double> PositionArray(const Scenario& s, const BeliefTree& tree, const Policy& policy) {
  const int n = tree.num_robots();
  py::array_t<double> a({tree.num_nodes(), n, 2});
  auto w = a.mutable_unchecked<3>();
  for (const BeliefNode& node : tree.nodes()) {
    for (int i = 0; i < n; ++i) {
      const bool alive = Contains(node.alive, i);
      const Eigen::Vector2d p =
          alive ? s.frame.FromPlane(PositionAt(s, tree, policy, node.id, i))
                : Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
      w(node.id, i, 0) = p.x();
      w(node.id, i, 1) = p.y();
    }
  }
  return a;
}

// The bound's fields (hedge/bound.h), read and written by one table: plan.bound's dict and the
// pickle's tuple (in this order, which is also the order pickles had before the table).
const std::vector<OptionField<Bound>>& BoundFields() {
  using B = Bound;
  static const std::vector<OptionField<B>> fields = {
      Field<B>("value", &B::value),
      Field<B>("method", &B::method),
      Field<B>("confidence", &B::confidence),
      Field<B>("mean", &B::mean),
      Field<B>("standard_error", &B::standard_error),
      Field<B>("num_patterns", &B::num_patterns),
      Field<B>("num_samples", &B::num_samples),
      Field<B>("no_failure_value", &B::no_failure_value),
      Field<B>("seconds", &B::seconds),
  };
  return fields;
}

// The options by PlannerOptionsFrom's names: what the plan was made with.
py::dict PlannerOptionsDict(const Planner::Options& o) { return DictOf(PlannerOptionFields(), o); }

py::tuple SummaryState(const Planner::Summary& s) {
  return py::make_tuple(std::string(ToString(s.termination)), s.message, s.num_decision_nodes,
                        s.num_waypoints, s.num_starts, s.num_alternations, s.num_continuous_solves,
                        s.iterations, s.expected_reward, s.tree_seconds, s.solve_seconds,
                        s.total_seconds, s.num_unconverged_solves, PlannerOptionsDict(s.options));
}
Planner::Summary SummaryFromState(const py::tuple& t) {
  if (t.size() != 14)
    throw std::invalid_argument("hedge.PlannerSummary: pickled state has the wrong size");
  Planner::Summary s;
  s.termination = ParsePlanTermination(t[0].cast<std::string>());
  s.message = t[1].cast<std::string>();
  s.num_decision_nodes = t[2].cast<int>();
  s.num_waypoints = t[3].cast<int>();
  s.num_starts = t[4].cast<int>();
  s.num_alternations = t[5].cast<int>();
  s.num_continuous_solves = t[6].cast<int>();
  s.iterations = t[7].cast<int>();
  s.expected_reward = t[8].cast<double>();
  s.tree_seconds = t[9].cast<double>();
  s.solve_seconds = t[10].cast<double>();
  s.total_seconds = t[11].cast<double>();
  s.num_unconverged_solves = t[12].cast<int>();
  s.options = PlannerOptionsFrom(t[13].cast<py::dict>());
  return s;
}

}  // namespace

void SetOptions(const char* function, const py::dict& kwargs, const OptionSetters& setters) {
  for (auto [key, value] : kwargs) {
    const std::string name = key.cast<std::string>();
    const auto setter = setters.find(name);
    if (setter == setters.end()) {
      // The nearest name, as the scenario loader suggests keys (hedge/io/names.h); every
      // name only when none is near.
      std::vector<std::string_view> names;
      for (const auto& [k, unused] : setters) names.push_back(k);
      if (const auto nearest = NearestName(name, names)) {
        throw py::type_error(std::string(function) + ": unknown option '" + name +
                             "' (did you mean '" + std::string(*nearest) + "'?)");
      }
      std::string known;
      for (const auto& [k, unused] : setters) known += (known.empty() ? "" : ", ") + k;
      throw py::type_error(std::string(function) + ": unknown option '" + name +
                           "' (expected one of " + known + ")");
    }
    setter->second(value);
  }
}

const std::vector<OptionField<Planner::Options>>& PlannerOptionFields() {
  using O = Planner::Options;
  // The tree's limits by their own names, as the CLI's --max-nodes and --max-decision-nodes.
  static const std::vector<OptionField<O>> fields = {
      Field<O>("max_nodes", &BeliefTree::Options::max_nodes, &O::tree),
      Field<O>("max_decision_nodes", &BeliefTree::Options::max_decision_nodes, &O::tree),
      Field<O>("max_enumerated_choices", &O::max_enumerated_choices),
      Field<O>("max_lone_search_outcomes", &O::max_lone_search_outcomes),
      Field<O>("max_starts", &O::max_starts),
      Field<O>("max_refined_starts", &O::max_refined_starts),
      Field<O>("max_alternations", &O::max_alternations),
      Field<O>("max_finish_passes", &O::max_finish_passes),
      Field<O>("max_finish_search_starts", &O::max_finish_search_starts),
      Field<O>("max_subtree_passes", &O::max_subtree_passes),
      Field<O>("max_subtree_starts", &O::max_subtree_starts),
      Field<O>("max_subtree_search_nodes", &O::max_subtree_search_nodes),
      Field<O>("coarse_to_fine_checkpoints", &O::coarse_to_fine_checkpoints),
      Field<O>("max_seconds", &O::max_seconds),
      Field<O>("num_threads", &O::num_threads),
      Field<O>("max_lbfgs_iterations", &O::max_lbfgs_iterations),
      Field<O>("function_tolerance", &O::function_tolerance),
      Field<O>("gradient_tolerance", &O::gradient_tolerance),
      Field<O>("interior_point", &O::interior_point),
  };
  return fields;
}

// Planner::Options from keyword arguments, by the field table's names (and the deprecated
// max_solve_seconds and threads).
Planner::Options PlannerOptionsFrom(const py::dict& kwargs) {
  Planner::Options o;
  SetOptions("hedge.plan", kwargs,
             SettersOf(PlannerOptionFields(), o,
                       {{"max_solve_seconds", "max_seconds"}, {"threads", "num_threads"}}));
  if (std::string why; !o.IsValid(&why)) throw std::invalid_argument("hedge.plan: " + why);
  return o;
}

namespace {

Evaluation EvaluateOn(const Scenario& scenario, const BeliefTree& tree, const Policy& policy) {
  py::gil_scoped_release release;
  return Evaluate(scenario, tree, policy);
}

py::dict EvaluationDict(const Scenario& s, const Evaluation& e) {
  py::dict d;
  d["expected_reward"] = e.expected_reward;
  d["outcomes"] = OutcomeDicts(s, e.outcomes);
  d["finishes"] = OutcomeDicts(s, e.finishes);
  return d;
}

}  // namespace

py::tuple TreePolicyState(const BeliefTree& tree, const Policy& policy) {
  py::list finishes;
  for (int id : tree.decision_nodes()) {
    for (int i = 0; i < tree.num_robots(); ++i) {
      if (const int d = tree.FinishDestination(id, i); d >= 0)
        finishes.append(py::make_tuple(id, i, d));
    }
  }
  std::vector<double> waypoints;
  waypoints.reserve(2 * policy.waypoints.size());
  for (const Eigen::Vector2d& w : policy.waypoints) {
    waypoints.push_back(w.x());
    waypoints.push_back(w.y());
  }
  return py::make_tuple(policy.num_robots, finishes, waypoints, policy.routes);
}

namespace {

PolicyTree Rebuild(const Scenario& scenario, const std::map<int, std::vector<FinishOrder>>& orders,
                   Policy policy, std::int64_t num_nodes) {
  BeliefTree::Options options;
  options.max_nodes = std::max(options.max_nodes, num_nodes);
  options.max_decision_nodes = std::max(options.max_decision_nodes, num_nodes);
  // Node ids follow from the finish orders alone, so the same orders rebuild the same tree.
  BeliefTree tree =
      BeliefTree::Build(scenario, options, [&](const BeliefTree&, const BeliefNode& node) {
        const auto it = orders.find(node.id);
        return it == orders.end() ? std::vector<FinishOrder>{} : it->second;
      });
  if (std::string why; !PolicyFits(scenario, tree, policy, &why)) {
    throw std::invalid_argument("the policy does not fit the scenario: " + why);
  }
  return {std::move(tree), std::move(policy)};
}

}  // namespace

PolicyTree TreePolicyFromState(const Scenario& scenario, const py::tuple& t) {
  std::map<int, std::vector<FinishOrder>> orders;
  for (py::handle h : t[1]) {
    const auto f = h.cast<py::tuple>();
    orders[f[0].cast<int>()].push_back({f[1].cast<int>(), f[2].cast<int>()});
  }
  Policy policy;
  policy.num_robots = t[0].cast<int>();
  const auto xy = t[2].cast<std::vector<double>>();
  for (std::size_t i = 0; i + 1 < xy.size(); i += 2)
    policy.waypoints.emplace_back(xy[i], xy[i + 1]);
  policy.routes = t[3].cast<std::vector<int>>();
  return Rebuild(scenario, orders, std::move(policy), std::numeric_limits<int>::max());
}

PolicyTree RebuildOn(const Scenario& scenario, const BeliefTree& tree, const Policy& policy) {
  std::map<int, std::vector<FinishOrder>> orders;
  for (int id : tree.decision_nodes()) {
    for (int i = 0; i < tree.num_robots(); ++i) {
      if (const int d = tree.FinishDestination(id, i); d >= 0) orders[id].push_back({i, d});
    }
  }
  return Rebuild(scenario, orders, policy, tree.num_nodes());
}

namespace {

// hedge.PlannerSummary: the planner's Summary, read-only.
void BindPlannerSummary(py::module_& m) {
  py::class_<Planner::Summary>(m, "PlannerSummary")
      .def_property_readonly(
          "termination",
          [](const Planner::Summary& s) { return std::string(ToString(s.termination)); })
      .def_readonly("message", &Planner::Summary::message)
      .def_readonly("num_decision_nodes", &Planner::Summary::num_decision_nodes)
      .def_readonly("num_waypoints", &Planner::Summary::num_waypoints)
      .def_readonly("num_starts", &Planner::Summary::num_starts)
      .def_readonly("num_alternations", &Planner::Summary::num_alternations)
      .def_readonly("num_continuous_solves", &Planner::Summary::num_continuous_solves)
      .def_readonly("num_unconverged_solves", &Planner::Summary::num_unconverged_solves)
      .def_readonly("iterations", &Planner::Summary::iterations)
      .def_property_readonly(
          "options", [](const Planner::Summary& s) { return PlannerOptionsDict(s.options); },
          "the options the plan was made with, by hedge.plan's names")
      .def_readonly("expected_reward", &Planner::Summary::expected_reward)
      .def_readonly("tree_seconds", &Planner::Summary::tree_seconds)
      .def_readonly("solve_seconds", &Planner::Summary::solve_seconds)
      .def_readonly("total_seconds", &Planner::Summary::total_seconds)
      .def("brief_report", &Planner::Summary::BriefReport)
      .def("full_report", &Planner::Summary::FullReport)
      .def("__repr__", &Planner::Summary::BriefReport)
      .def(py::pickle(&SummaryState, &SummaryFromState));
}

// hedge.Policy: a policy with its tree and scenario (a plan's, or a baseline's).
void BindPolicy(py::module_& m) {
  py::class_<BoundPolicy>(m, "Policy", "a policy on its belief tree: a plan's, or a baseline")
      .def_readonly("name", &BoundPolicy::name)
      .def_readonly("scenario", &BoundPolicy::scenario)
      .def_property_readonly("num_decision_nodes",
                             [](const BoundPolicy& p) { return p.tree.num_decision_nodes(); })
      .def_property_readonly(
          "waypoints",
          [](const BoundPolicy& p) { return WaypointArray(p.scenario.frame, p.tree, p.policy); })
      .def("__repr__",
           [](const BoundPolicy& p) {
             return py::str("Policy({!r}, {} decision nodes)")
                 .format(p.name, p.tree.num_decision_nodes());
           })
      .def(py::pickle(
          [](const BoundPolicy& p) {
            return py::make_tuple(p.name, ScenarioState(p.scenario),
                                  TreePolicyState(p.tree, p.policy));
          },
          [](const py::tuple& t) {
            BoundPolicy p;
            p.name = t[0].cast<std::string>();
            p.scenario = ScenarioFromState(t[1].cast<py::tuple>());
            PolicyTree pt = TreePolicyFromState(p.scenario, t[2].cast<py::tuple>());
            p.tree = std::move(pt.tree);
            p.policy = std::move(pt.policy);
            return p;
          }));
}

// A Plan's pickled state: the scenario, tree and policy, summary and bound; the evaluation is
// recomputed on unpickling (it follows from the rest).
py::tuple PlanState(const Plan& p) {
  // The bound travels as its fields (it is a measurement: recomputing it could differ
  // when the original was stopped early).
  py::object bound = py::none();
  if (p.bound) {
    py::list values;
    for (const auto& field : BoundFields()) values.append(field.get(*p.bound));
    bound = py::tuple(values);
  }
  return py::make_tuple(ScenarioState(p.scenario), TreePolicyState(p.tree, p.policy),
                        SummaryState(p.summary), bound);
}

Plan PlanFromState(const py::tuple& t) {
  Plan p;
  p.scenario = ScenarioFromState(t[0].cast<py::tuple>());
  PolicyTree pt = TreePolicyFromState(p.scenario, t[1].cast<py::tuple>());
  p.tree = std::move(pt.tree);
  p.policy = std::move(pt.policy);
  p.evaluation = EvaluateOn(p.scenario, p.tree, p.policy);
  p.summary = SummaryFromState(t[2].cast<py::tuple>());
  if (t.size() > 3 && !t[3].is_none()) {
    const py::tuple b = t[3].cast<py::tuple>();
    const auto& fields = BoundFields();
    if (b.size() != fields.size())
      throw std::invalid_argument("hedge.Plan: pickled bound has the wrong size");
    Bound& bound = p.bound.emplace();
    for (std::size_t f = 0; f < fields.size(); ++f) fields[f].set(bound, b[f]);
  }
  return p;
}

// hedge.Plan: the plan, its tree and evaluation as numpy arrays and dicts.
void BindPlanType(py::module_& m) {
  py::class_<Plan>(m, "Plan")
      .def_property_readonly("expected_reward",
                             [](const Plan& p) { return p.evaluation.expected_reward; })
      .def_readonly("summary", &Plan::summary)
      .def_property_readonly("is_success", &Plan::is_success,
                             "the search ran to its end (converged, or nothing to optimise)")
      .def_readonly("scenario", &Plan::scenario)
      .def(
          "to_json",
          [](const Plan& p) {
            std::ostringstream out;
            WriteJson(p, out);
            return out.str();
          },
          "the document `hedge plan --json` prints")
      .def("_nodes", [](const Plan& p) { return NodeDicts(p.scenario, p.tree, p.policy); })
      .def("_outcomes",
           [](const Plan& p) { return OutcomeDicts(p.scenario, p.evaluation.outcomes); })
      .def("_finishes",
           [](const Plan& p) { return OutcomeDicts(p.scenario, p.evaluation.finishes); })
      .def_property_readonly(
          "waypoints",
          [](const Plan& p) { return WaypointArray(p.scenario.frame, p.tree, p.policy); },
          "waypoints[decision, robot] = (x, y), or (lat, lon) in a geodetic frame; NaN where "
          "the robot is not alive")
      .def_property_readonly(
          "positions", [](const Plan& p) { return PositionArray(p.scenario, p.tree, p.policy); },
          "positions[node, robot] = (x, y), or (lat, lon) in a geodetic frame, at the node's "
          "checkpoint; NaN where the robot is not alive")
      .def_property_readonly("decision_nodes",
                             [](const Plan& p) { return p.tree.decision_nodes(); })
      .def_property_readonly("parents",
                             [](const Plan& p) {
                               std::vector<int> parents;
                               for (const BeliefNode& node : p.tree.nodes())
                                 parents.push_back(node.parent);
                               return parents;
                             })
      .def_property_readonly("policy",
                             [](const Plan& p) {
                               return BoundPolicy{"plan", p.scenario, p.tree, p.policy};
                             })
      .def_property_readonly(
          "bound",
          [](const Plan& p) -> py::object {
            if (!p.bound) return py::none();
            py::dict d = DictOf(BoundFields(), *p.bound);
            d["gap"] = p.bound->value - p.evaluation.expected_reward;
            return d;
          },
          "the upper bound on any policy's expected reward (docs/model.md \"An upper bound\") as "
          "a dict (value, method, confidence, gap = value - expected_reward, ...), or None")
      .def_property_readonly(
          "method", [](const Plan& p) { return p.summary.method; },
          "\"exact\" or \"approximate\": how the plan was made")
      .def("__repr__",
           [](const Plan& p) {
             return py::str("Plan({!r}, expected_reward={}, {})")
                 .format(p.scenario.name, p.evaluation.expected_reward,
                         ToString(p.summary.termination));
           })
      .def(py::pickle(&PlanState, &PlanFromState));
}

// The module functions hedge/__init__.py wraps: _plan, _baseline, _evaluate ...
void BindPlanFunctions(py::module_& m) {
  // The field table's names, for the test that compares them with planner.h's fields.
  m.def("_plan_option_names", [] {
    std::vector<std::string> names;
    for (const auto& field : PlannerOptionFields()) names.push_back(field.name);
    return names;
  });
  m.def("_bound_field_names", [] {
    std::vector<std::string> names;
    for (const auto& field : BoundFields()) names.push_back(field.name);
    return names;
  });
  // Whether Ctrl-C cancels a running solve (else it is raised once the solve ends).
  m.attr("_plan_cancellable") = SolvesWithStopCondition<Planner>;
  m.def("_plan", [](const Scenario& scenario, const py::dict& options, const std::string& method) {
    const Planner::Options planner_options = PlannerOptionsFrom(options);
    const Planner planner(planner_options);
    const PlanMethod chosen =
        ChooseMethod(scenario, ParsePlanMethod(method), planner_options).method;
    return RunInterruptibly([&](const CancellationToken& token) {
      // The approximate plan: its decision at every decision node of the exact tree, scored
      // by the exact evaluator (std::length_error when the tree is past options' limits).
      Plan plan = chosen == PlanMethod::kApproximate
                      ? ApproximatePlan(scenario, {}, planner_options.tree,
                                        StopCondition().WithToken(token))
                      : Solve(planner, scenario, token);
      // As `hedge plan` does: every plan reports the bound on any policy (docs/model.md).
      plan.bound = UpperBound(scenario, {}, StopCondition().WithToken(token));
      return plan;
    });
  });
  // `plan`, when given, is the toward baselines' extra start, as in `hedge compare`; `planner`
  // holds hedge.plan's options, whose max_seconds (default 60) limits a toward baseline's
  // optimisation as `hedge compare --max-seconds` does (stopped: the best found so far).
  m.def(
      "_baseline",
      [](const Scenario& scenario, const std::string& text, const BoundPolicy* plan,
         const py::dict& planner) {
        const Baseline baseline = ParseBaseline(scenario, text);
        // The limit is a toward baseline's only (its optimisation); a rule-based one has no
        // part worth returning (it would throw StoppedError), as in the CLI.
        const double limit =
            baseline.kind == BaselineKind::kToward ? PlannerOptionsFrom(planner).max_seconds : 0.0;
        std::optional<PolicyTree> start;
        if (plan) start = PolicyTree{plan->tree, plan->policy};
        // Ctrl-C stops a toward baseline's optimisation (and raises KeyboardInterrupt).
        PolicyTree pt = RunInterruptibly([&](const CancellationToken& token) {
          return BuildBaseline(scenario, baseline, {}, start ? &*start : nullptr,
                               StopCondition().WithToken(token).WithBudget(limit));
        });
        return BoundPolicy{BaselineName(scenario, baseline), scenario, std::move(pt.tree),
                           std::move(pt.policy)};
      },
      py::arg("scenario"), py::arg("text"), py::arg("plan") = nullptr,
      py::arg("planner") = py::dict());
  m.def("_standard_baselines", [](const Scenario& scenario) {
    std::vector<std::string> names;
    for (const Baseline& b : StandardBaselines(scenario))
      names.push_back(BaselineName(scenario, b));
    return names;
  });
  // The exact evaluation of `policy` on `scenario` (which may differ from the scenario it was
  // made for in rates, rewards or positions, not in its robots, destinations or checkpoints).
  m.def("_evaluate", [](const Scenario& scenario, const BoundPolicy& policy) {
    const PolicyTree pt = RebuildOn(scenario, policy.tree, policy.policy);
    return EvaluationDict(scenario, EvaluateOn(scenario, pt.tree, pt.policy));
  });
}

}  // namespace

void BindPlan(py::module_& m) {
  BindPlannerSummary(m);
  BindPolicy(m);
  BindPlanType(m);
  BindPlanFunctions(m);
}

}  // namespace hedge::python
