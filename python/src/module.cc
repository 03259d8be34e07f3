// The _hedge extension: hedge's C++ library for Python. hedge/__init__.py gives it Pythonic
// entry points (hedge.plan, hedge.simulate, ...); this file registers the classes, turns
// hedge's exceptions into Python ones and runs the simulator with the GIL released.
#include <string>
#include <vector>

#include <glog/logging.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "hedge/version.h"
#include "hedge/render/render.h"
#include "hedge/simulate.h"

namespace py = pybind11;

namespace hedge::python {
namespace {

Simulator::Options SimulatorOptions(std::int64_t trials, std::uint64_t seed, int threads,
                                    int running_average_points, double max_seconds) {
  Simulator::Options o;
  o.trials = trials;
  o.seed = seed;
  o.num_threads = threads;
  o.running_average_points = running_average_points;
  o.max_seconds = max_seconds;
  if (std::string why; !o.IsValid(&why)) throw std::invalid_argument("hedge.simulate: " + why);
  return o;
}

}  // namespace

const std::vector<OptionField<Simulator::Options>>& SimulatorOptionFields() {
  using O = Simulator::Options;
  static const std::vector<OptionField<O>> fields = {
      Field<O>("trials", &O::trials),
      Field<O>("seed", &O::seed),
      Field<O>("num_threads", &O::num_threads),
      Field<O>("running_average_points", &O::running_average_points),
      Field<O>("max_seconds", &O::max_seconds),
      ProgressField<O>("progress", &O::progress),
  };
  return fields;
}

Simulator::Options SimulatorOptionsFrom(const char* function, const py::dict& kwargs) {
  Simulator::Options o;
  SetOptions(function, kwargs, SettersOf(SimulatorOptionFields(), o, {{"threads", "num_threads"}}));
  if (std::string why; !o.IsValid(&why))
    throw std::invalid_argument(std::string(function) + ": " + why);
  return o;
}

py::dict SummaryDict(const Simulator::Summary& s) {
  py::dict d;
  d["termination"] = std::string(ToString(s.termination));
  d["message"] = s.message;
  d["trials"] = s.trials;
  d["requested_trials"] = s.requested_trials;
  d["seed"] = s.seed;
  d["threads"] = s.num_threads;
  d["mean"] = s.mean;
  d["standard_deviation"] = s.standard_deviation;
  d["standard_error"] = s.standard_error;
  d["ci95"] = py::make_tuple(s.ci95[0], s.ci95[1]);
  py::list running;
  for (const auto& p : s.running_average) running.append(py::make_tuple(p.trial, p.mean));
  d["running_average"] = running;
  d["seconds"] = s.seconds;
  d["trials_per_second"] = s.trials_per_second;
  return d;
}

namespace {

Simulator MakeSimulator(const Scenario& scenario, const BoundPolicy& policy) {
  const PolicyTree pt = RebuildOn(scenario, policy.tree, policy.policy);
  return Simulator(scenario, pt.tree, pt.policy);
}

py::dict Simulate(const Scenario& scenario, const BoundPolicy& policy, const py::dict& kwargs) {
  const Simulator::Options options = SimulatorOptionsFrom("hedge.simulate", kwargs);
  const Simulator simulator = MakeSimulator(scenario, policy);
  return RunWithProgress(options, [&](const Simulator::Options& o) { return simulator.Run(o); });
}

py::tuple ShareState(const Simulator::Share& s) {
  return py::make_tuple(s.first_block, s.shift, s.sums, s.squares, s.partials);
}
Simulator::Share ShareFromState(const py::tuple& t) {
  Simulator::Share s;
  s.first_block = t[0].cast<std::int64_t>();
  s.shift = t[1].cast<double>();
  s.sums = t[2].cast<std::vector<double>>();
  s.squares = t[3].cast<std::vector<double>>();
  s.partials = t[4].cast<std::vector<double>>();
  return s;
}

}  // namespace
}  // namespace hedge::python

PYBIND11_MODULE(_hedge, m) {
  namespace hp = hedge::python;
  m.doc() = "hedge's C++ library; use the hedge package, not this module";
  m.attr("__version__") = HEDGE_VERSION_STRING;
  // Ceres logs through glog; its line-search warnings are not the user's concern (as in the CLI).
  FLAGS_minloglevel = google::GLOG_ERROR;
  if (!google::IsGoogleLoggingInitialized()) google::InitGoogleLogging("hedge");

  // hedge.ScenarioError(ValueError): the message is the CLI's lines, .problems the list.
  static py::exception<hedge::ScenarioError> scenario_error(m, "ScenarioError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const hedge::ScenarioError& e) {
      py::object error = py::handle(scenario_error)(e.what());
      error.attr("problems") = py::cast(e.problems());
      PyErr_SetObject(scenario_error.ptr(), error.ptr());
    }
  });

  hp::BindScenario(m);
  hp::BindPlan(m);
  hp::BindMission(m);
  hp::BindSchedule(m);
  hp::BindOnline(m);
  hp::BindSweep(m);

  m.def("_simulate", &hp::Simulate, py::arg("scenario"), py::arg("policy"), py::arg("options"));
  m.def("_simulator_option_names", [] {
    std::vector<std::string> names;
    for (const auto& field : hp::SimulatorOptionFields()) names.push_back(field.name);
    return names;
  });
  m.attr("_max_trials") = hedge::Simulator::kMaxTrials;
  m.def("_num_blocks", &hedge::Simulator::NumBlocks, py::arg("trials"));
  m.def("_run_share", [](const hedge::Scenario& scenario, const hp::BoundPolicy& policy,
                         std::int64_t trials, std::uint64_t seed, int running_average_points,
                         std::int64_t first_block, std::int64_t end_block) {
    const hedge::Simulator::Options options =
        hp::SimulatorOptions(trials, seed, 1, running_average_points, 0.0);
    const hedge::Simulator simulator = hp::MakeSimulator(scenario, policy);
    hedge::Simulator::Share share;
    {
      py::gil_scoped_release release;
      share = simulator.RunShare(options, first_block, end_block);
    }
    return hp::ShareState(share);
  });
  m.def("_combine_shares", [](std::int64_t trials, std::uint64_t seed, int running_average_points,
                              const std::vector<py::tuple>& states) {
    const hedge::Simulator::Options options =
        hp::SimulatorOptions(trials, seed, 1, running_average_points, 0.0);
    std::vector<hedge::Simulator::Share> shares;
    for (const py::tuple& t : states) shares.push_back(hp::ShareFromState(t));
    return hp::SummaryDict(hedge::Simulator::Combine(options, shares));
  });

  // The figure options by name (hedge.render checks the names and the enum texts).
  m.def("_render", [](const hedge::Plan& plan, const std::string& path, const py::dict& given) {
    hedge::RenderOptions options;
    for (const auto& [key, value] : given) {
      const std::string name = py::cast<std::string>(key);
      if (name == "width") {
        options.width = py::cast<int>(value);
      } else if (name == "height") {
        options.height = py::cast<int>(value);
      } else if (name == "font_scale") {
        options.font_scale = py::cast<double>(value);
      } else if (name == "title") {
        if (!value.is_none()) options.title = py::cast<std::string>(value);
      } else if (name == "show_hyperbola") {
        options.show_hyperbola = py::cast<bool>(value);
      } else if (name == "show_reach_circles") {
        options.show_reach_circles = py::cast<bool>(value);
      } else if (name == "min_probability") {
        options.min_probability = py::cast<double>(value);
      } else if (name == "max_route_labels") {
        options.max_route_labels = py::cast<int>(value);
      } else if (name == "label_every") {
        options.label_every = py::cast<int>(value);
      } else if (name == "min_route_probability") {
        options.min_route_probability = py::cast<double>(value);
      } else if (name == "routes") {
        const std::string text = py::cast<std::string>(value);
        options.route_arrows = text == "each" ? hedge::RenderOptions::RouteArrows::kEach
                               : text == "per-destination"
                                   ? hedge::RenderOptions::RouteArrows::kPerDestination
                                   : hedge::RenderOptions::RouteArrows::kAuto;
      } else if (name == "layout") {
        const std::string text = py::cast<std::string>(value);
        options.layout = text == "single"      ? hedge::RenderOptions::PlanLayout::kSingle
                         : text == "per-robot" ? hedge::RenderOptions::PlanLayout::kPerRobot
                                               : hedge::RenderOptions::PlanLayout::kAuto;
      } else {
        throw py::type_error("render: unknown option '" + name + "'");
      }
    }
    py::gil_scoped_release release;
    hedge::RenderPlan(plan, options, path);
  });
}
