// hedge.schedule: the checkpoint-schedule search (include/hedge/schedule.h), with the GIL
// released and Ctrl-C cancelling it through its StopCondition. Registered only when the
// library has it.
#include "bindings.h"

#if __has_include("hedge/schedule.h")
#include <string>

#include <pybind11/stl.h>

#include "hedge/schedule.h"

namespace py = pybind11;

namespace hedge::python {
namespace {

py::dict ValueDict(const ScheduleValue& v) {
  py::dict d;
  d["checkpoints"] = v.checkpoints;
  d["expected_reward"] = v.expected_reward;
  return d;
}

ScheduleOptimizer::Options ScheduleOptions(const py::dict& kwargs, const py::dict& planner) {
  ScheduleOptimizer::Options o;
  const OptionSetters fields = {
      {"checkpoints", [&](py::handle v) { o.checkpoints = v.cast<int>(); }},
      {"max_checkpoints", [&](py::handle v) { o.max_checkpoints = v.cast<int>(); }},
      {"cost", [&](py::handle v) { o.cost = v.cast<double>(); }},
      {"horizon", [&](py::handle v) { o.horizon = v.cast<double>(); }},
      {"min_gap", [&](py::handle v) { o.min_gap = v.cast<double>(); }},
      {"max_seconds", [&](py::handle v) { o.max_seconds = v.cast<double>(); }},
      {"max_evaluations", [&](py::handle v) { o.max_evaluations = v.cast<std::int64_t>(); }},
      {"scan_points", [&](py::handle v) { o.scan_points = v.cast<int>(); }},
      {"grid_points", [&](py::handle v) { o.grid_points = v.cast<int>(); }},
      {"random_starts", [&](py::handle v) { o.random_starts = v.cast<int>(); }},
      {"refined_starts", [&](py::handle v) { o.refined_starts = v.cast<int>(); }},
      {"num_threads", [&](py::handle v) { o.num_threads = v.cast<int>(); }},
      {"threads", [&](py::handle v) { o.num_threads = v.cast<int>(); }},
  };
  SetOptions("hedge.schedule", kwargs, fields);
  o.planner = PlannerOptionsFrom(planner);
  if (std::string why; !o.IsValid(&why)) throw std::invalid_argument("hedge.schedule: " + why);
  return o;
}

py::dict Optimize(const Scenario& scenario, const py::dict& kwargs, const py::dict& planner) {
  const ScheduleOptimizer optimizer(ScheduleOptions(kwargs, planner));
  ScheduleOptimizer::Result r = RunInterruptibly([&](const CancellationToken& token) {
    return optimizer.Optimize(scenario, StopCondition().WithToken(token));
  });
  py::dict d;
  d["horizon"] = r.horizon;
  d["best"] = ValueDict(r.best);
  d["given"] = r.given ? py::object(ValueDict(*r.given)) : py::object(py::none());
  d["evenly_spaced"] = ValueDict(r.evenly_spaced);
  d["best_count"] = r.best_count;
  py::list rows;
  for (const ScheduleCount& c : r.by_count) {
    py::dict row;
    row["count"] = c.count;
    row["checkpoints"] = c.best.checkpoints;
    row["expected_reward"] = c.best.expected_reward;
    row["net_reward"] = c.net_reward;
    row["nested"] = c.nested;
    rows.append(row);
  }
  d["by_count"] = rows;
  d["landscape"] = r.landscape;
  d["termination"] = std::string(ToString(r.summary.termination));
  d["message"] = r.summary.message;
  d["evaluations"] = r.summary.evaluations;
  d["seconds"] = r.summary.seconds;
  d["plan"] = py::cast(std::move(r.plan));
  return d;
}

}  // namespace

void BindSchedule(py::module_& m) {
  m.def("_schedule", &Optimize);
}

}  // namespace hedge::python

#else

namespace hedge::python {
void BindSchedule(pybind11::module_&) {}
}  // namespace hedge::python

#endif
