// The policy at execution time for Python: plan.next(state), hedge.next(scenario, state) and
// hedge.remaining(scenario, state). hedge/__init__.py resolves the state's names to indices;
// here the library checks and answers.
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "hedge/exact_policy.h"
#include "hedge/mission.h"

namespace py = pybind11;

namespace hedge::python {
namespace {

MissionState StateFrom(int checkpoint, std::vector<int> alive,
                       std::vector<std::pair<int, int>> finished, std::vector<int> closed,
                       std::vector<Eigen::Vector2d> positions) {
  MissionState state;
  state.checkpoint = checkpoint;
  state.alive = std::move(alive);
  state.finished = std::move(finished);
  state.closed = std::move(closed);
  state.positions = std::move(positions);
  return state;
}

// {"checkpoint", "time", "expected_reward", "method", "orders": [(kind, (x, y), destination)]},
// one order per robot of the scenario, positions in the scenario's frame (as `hedge next`).
py::dict OrdersDict(const Frame& frame, const Orders& orders) {
  py::dict d;
  d["checkpoint"] = orders.checkpoint;
  d["time"] = orders.time;
  d["expected_reward"] = orders.expected_reward;
  d["method"] = orders.method;
  py::list list;
  for (const Order& order : orders.orders) {
    const Eigen::Vector2d p = frame.FromPlane(order.position);
    list.append(py::make_tuple(std::string(ToString(order.kind)), py::make_tuple(p.x(), p.y()),
                               order.destination));
  }
  d["orders"] = list;
  return d;
}

}  // namespace

void BindMission(py::module_& m) {
  m.def("_next_plan",
        [](const Plan& plan, int checkpoint, std::vector<int> alive,
           std::vector<std::pair<int, int>> finished, std::vector<int> closed,
           std::vector<Eigen::Vector2d> positions, std::vector<bool> compare, double tolerance) {
          PlanPolicy::Options options;
          options.position_tolerance = tolerance;
          const PlanPolicy policy(plan.scenario, plan.tree, plan.policy, options);
          const MissionState state = StateFrom(checkpoint, std::move(alive), std::move(finished),
                                               std::move(closed), std::move(positions));
          return OrdersDict(plan.scenario.frame, policy.Next(state, &compare));
        });
  m.def("_next_exact", [](const Scenario& scenario, int checkpoint, std::vector<int> alive,
                          std::vector<std::pair<int, int>> finished, std::vector<int> closed,
                          std::vector<Eigen::Vector2d> positions, const py::dict& options) {
    const ExactPolicy policy(scenario, PlannerOptionsFrom(options));
    const MissionState state = StateFrom(checkpoint, std::move(alive), std::move(finished),
                                         std::move(closed), std::move(positions));
    Orders orders;
    {
      py::gil_scoped_release release;
      orders = policy.Next(state);
    }
    return OrdersDict(scenario.frame, orders);
  });
  m.def("_remaining", [](const Scenario& scenario, int checkpoint, std::vector<int> alive,
                         std::vector<std::pair<int, int>> finished, std::vector<int> closed,
                         std::vector<Eigen::Vector2d> positions) {
    const RemainingMission rest =
        Remaining(scenario, StateFrom(checkpoint, std::move(alive), std::move(finished),
                                      std::move(closed), std::move(positions)));
    // Nothing remains: no scenario (it would not be a valid one).
    py::object remaining_scenario = py::none();
    if (!rest.Empty()) remaining_scenario = py::cast(rest.scenario);
    return py::make_tuple(remaining_scenario, rest.robots, rest.destinations, rest.time_offset,
                          rest.checkpoint_offset);
  });
}

}  // namespace hedge::python
