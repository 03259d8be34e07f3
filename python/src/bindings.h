// Shared by the _hedge extension's sources: what each registers, and the policy state that
// plans and policies pickle through.
#pragma once

#include <chrono>
#include <functional>
#include <future>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/pybind11.h>

#include "hedge/belief_tree.h"
#include "hedge/mission.h"
#include "hedge/simulate.h"
#include "hedge/io/scenario_file.h"
#include "hedge/planner.h"
#include "hedge/policy.h"
#include "hedge/scenario.h"
#include "hedge/stop_condition.h"

namespace hedge::python {

// A policy with the tree it is defined on and the scenario it was made for: what
// hedge.evaluate and hedge.simulate take (a plan's policy or a baseline).
struct BoundPolicy {
  std::string name;
  Scenario scenario;
  BeliefTree tree;
  Policy policy;
};

void BindScenario(pybind11::module_& m);
void BindPlan(pybind11::module_& m);
// plan.next, hedge.next and hedge.remaining (python/src/mission_bindings.cc).
void BindMission(pybind11::module_& m);
// hedge.schedule, when the library has include/hedge/schedule.h (else registers nothing).
void BindSchedule(pybind11::module_& m);
// The online Monte Carlo (python/src/online_bindings.cc).
void BindOnline(pybind11::module_& m);
// Simulator::Summary as the dict hedge.SimulationResult reads (python/src/module.cc).
pybind11::dict SummaryDict(const Simulator::Summary& s);
// The approximate method's MissionPolicy: the one place the bindings wire branch approx's
// ApproximatePolicy (python/src/online_bindings.cc).
std::unique_ptr<MissionPolicy> MakeApproximateMissionPolicy(const Scenario& scenario);

// Setters of an Options struct's fields by name.
using OptionSetters = std::map<std::string, std::function<void(pybind11::handle)>>;
// Calls the setter of every keyword argument; TypeError naming `function`, the unknown key and
// the known ones for a key without a setter.
void SetOptions(const char* function, const pybind11::dict& kwargs, const OptionSetters& setters);

// Planner::Options from keyword arguments named as its fields (TypeError for others).
Planner::Options PlannerOptionsFrom(const pybind11::dict& kwargs);

// Scenario <-> tuple, for pickling.
pybind11::tuple ScenarioState(const Scenario& scenario);
Scenario ScenarioFromState(const pybind11::tuple& state);

// A tree and its policy as plain values (the finish orders by node id, the waypoints and the
// fixed routes), and back: the tree is rebuilt from `scenario` with the same finish orders, so
// a policy can also be carried over to a scenario with other rates or rewards.
pybind11::tuple TreePolicyState(const BeliefTree& tree, const Policy& policy);
PolicyTree TreePolicyFromState(const Scenario& scenario, const pybind11::tuple& state);
// The same without going through Python objects.
PolicyTree RebuildOn(const Scenario& scenario, const BeliefTree& tree, const Policy& policy);

// Runs work(token) on another thread with the GIL released, checking for Ctrl-C every 50 ms:
// an interrupt cancels the token, waits for the work to stop and raises KeyboardInterrupt.
// Only the main thread sees signals; elsewhere (a Dask worker's thread) the check is a no-op.
template <typename Work>
auto RunInterruptibly(Work&& work) {
  const CancellationToken token;
  bool interrupted = false;
  std::future<decltype(work(token))> result;
  {
    pybind11::gil_scoped_release release;
    result = std::async(std::launch::async, [&] { return work(token); });
    while (result.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) {
      if (interrupted) continue;
      pybind11::gil_scoped_acquire acquire;
      if (PyErr_CheckSignals() != 0) {
        interrupted = true;
        token.Cancel();
      }
    }
  }
  if (interrupted) {
    try {
      result.get();
    } catch (...) {
      // The interrupt is what the user asked about.
    }
    throw pybind11::error_already_set();
  }
  return result.get();
}

}  // namespace hedge::python
