// hedge.schedule: the checkpoint-schedule search (include/hedge/schedule.h), with the GIL
// released and Ctrl-C cancelling it through its StopCondition.
#include "bindings.h"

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

// The schedule search's options but `planner` (hedge.schedule's planner={...}).
const std::vector<OptionField<ScheduleOptimizer::Options>>& ScheduleOptionFields() {
  using O = ScheduleOptimizer::Options;
  static const std::vector<OptionField<O>> fields = {
      Field<O>("checkpoints", &O::checkpoints),
      Field<O>("max_checkpoints", &O::max_checkpoints),
      Field<O>("cost", &O::cost),
      Field<O>("horizon", &O::horizon),
      Field<O>("min_gap", &O::min_gap),
      Field<O>("max_seconds", &O::max_seconds),
      Field<O>("max_evaluations", &O::max_evaluations),
      Field<O>("scan_points", &O::scan_points),
      Field<O>("coarse_scan_points", &O::coarse_scan_points),
      Field<O>("grid_points", &O::grid_points),
      Field<O>("random_starts", &O::random_starts),
      Field<O>("refined_starts", &O::refined_starts),
      Field<O>("max_gradient_iterations", &O::max_gradient_iterations),
      Field<O>("time_tolerance", &O::time_tolerance),
      Field<O>("num_threads", &O::num_threads),
      ProgressField<O>("progress", &O::progress),
  };
  return fields;
}

ScheduleOptimizer::Options ScheduleOptions(const py::dict& kwargs, const py::dict& planner) {
  ScheduleOptimizer::Options o;
  SetOptions("hedge.schedule", kwargs,
             SettersOf(ScheduleOptionFields(), o, {{"threads", "num_threads"}}));
  o.planner = PlannerOptionsFrom(planner);
  if (std::string why; !o.IsValid(&why)) throw std::invalid_argument("hedge.schedule: " + why);
  return o;
}

py::dict Optimize(const Scenario& scenario, const py::dict& kwargs, const py::dict& planner) {
  const ScheduleOptimizer optimizer(ScheduleOptions(kwargs, planner));
  ScheduleOptimizer::Result r = RunInterruptibly([&](const CancellationToken& token) {
    return optimizer.Optimize(scenario, StopCondition().WithToken(token));
  });
  RethrowProgressFailure(optimizer.options().progress);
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
  m.def("_schedule_option_names", [] {
    std::vector<std::string> names;
    for (const auto& field : ScheduleOptionFields()) names.push_back(field.name);
    return names;
  });
}

}  // namespace hedge::python
