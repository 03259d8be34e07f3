// Shared by the _hedge extension's sources: what each registers, and the policy state that
// plans and policies pickle through.
#pragma once

#include <string>
#include <vector>

#include <pybind11/pybind11.h>

#include "hedge/belief_tree.h"
#include "hedge/planner.h"
#include "hedge/policy.h"
#include "hedge/scenario.h"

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

// Solves with the GIL released; Ctrl-C cancels the solve (Python's KeyboardInterrupt is
// raised once the planner has stopped).
Plan SolveInterruptibly(const Planner& planner, const Scenario& scenario);

}  // namespace hedge::python
