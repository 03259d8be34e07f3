// The online Monte Carlo for Python (hedge.simulate(..., method="approximate") and
// hedge.campaign.simulate_many's online shares): a policy named "approximate", "reactive" or
// "fixed", decided at every checkpoint of every trial; shares of trials combine to exactly the
// one-machine run.
#include <memory>
#include <string>
#include <vector>

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "hedge/approximate.h"
#include "hedge/baselines.h"
#include "hedge/online_baselines.h"
#include "hedge/online_simulate.h"
#include "hedge/simulate.h"

namespace py = pybind11;

namespace hedge::python {
namespace {

std::unique_ptr<MissionPolicy> OnlinePolicy(const Scenario& scenario, const std::string& name) {
  if (name == "approximate") return MakeApproximateMissionPolicy(scenario);
  Baseline baseline;
  try {
    baseline = ParseBaseline(scenario, name);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("policy ") + name + ": " + e.what());
  }
  return MakeOnlineBaseline(scenario, baseline);
}

const std::vector<OptionField<OnlineSimulator::Options>>& OnlineSimulatorOptionFields() {
  using O = OnlineSimulator::Options;
  static const std::vector<OptionField<O>> fields = {
      Field<O>("max_cached_decisions", &O::max_cached_decisions),
      Field<O>("reach_tolerance", &O::reach_tolerance),
  };
  return fields;
}

OnlineSimulator::Options OnlineOptionsFrom(const py::dict& kwargs) {
  OnlineSimulator::Options o;
  SetOptions("hedge.simulate", kwargs, SettersOf(OnlineSimulatorOptionFields(), o));
  if (std::string why; !o.IsValid(&why)) throw std::invalid_argument("hedge.simulate: " + why);
  return o;
}

}  // namespace

// --- The approximate method's wiring (branch approx) ---------------------------------------
std::unique_ptr<MissionPolicy> MakeApproximateMissionPolicy(const Scenario& scenario) {
  return std::make_unique<ApproximatePolicy>(scenario);
}

void BindOnline(py::module_& m) {
  // Rewards of trials [first, end) of a run with `seed`, in order.
  m.def(
      "_online_rewards",
      [](const Scenario& scenario, const std::string& policy_name, std::uint64_t seed,
         std::int64_t first, std::int64_t end, int threads, const py::dict& options) {
        const std::unique_ptr<MissionPolicy> policy = OnlinePolicy(scenario, policy_name);
        const OnlineSimulator simulator(scenario, *policy, OnlineOptionsFrom(options));
        py::gil_scoped_release release;
        return simulator.Rewards(seed, first, end, threads);
      },
      py::arg("scenario"), py::arg("policy"), py::arg("seed"), py::arg("first"), py::arg("end"),
      py::arg("threads"), py::arg("options") = py::dict());
  // A whole online run (hedge.simulate(..., method="approximate")): Simulator::Options' and
  // OnlineSimulator::Options' fields, each through its table.
  m.def("_simulate_online", [](const Scenario& scenario, const std::string& policy_name,
                               const py::dict& options, const py::dict& online) {
    const Simulator::Options run = SimulatorOptionsFrom("hedge.simulate", options);
    const std::unique_ptr<MissionPolicy> policy = OnlinePolicy(scenario, policy_name);
    const OnlineSimulator simulator(scenario, *policy, OnlineOptionsFrom(online));
    return RunWithProgress(run, [&](const Simulator::Options& o) { return simulator.Run(o); });
  });
  m.def("_online_simulator_option_names", [] {
    std::vector<std::string> names;
    for (const auto& field : OnlineSimulatorOptionFields()) names.push_back(field.name);
    return names;
  });
  // The run's summary from every trial's reward, in order (Simulator::SummariseAsRun).
  m.def("_online_summary", [](std::int64_t trials, std::uint64_t seed, int running_average_points,
                              const std::vector<double>& rewards) {
    Simulator::Options options;
    options.trials = trials;
    options.seed = seed;
    options.running_average_points = running_average_points;
    Simulator::Summary summary = Simulator::SummariseAsRun(options, rewards);
    summary.message = std::to_string(trials) + " trials online";
    return SummaryDict(summary);
  });
  m.def("_online_policy_name", [](const Scenario& scenario, const std::string& name) {
    if (name == "approximate") return name;
    return BaselineName(scenario, ParseBaseline(scenario, name));
  });
}

}  // namespace hedge::python
