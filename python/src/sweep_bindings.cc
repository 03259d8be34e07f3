// hedge.sweep: re-plan across a parameter range and find the jumps of a robot's first waypoint
// (include/hedge/sweep.h, `hedge sweep`), with the GIL released and Ctrl-C ending the sweep
// through its StopCondition.
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "hedge/sweep.h"

namespace py = pybind11;

namespace hedge::python {
namespace {

// A first waypoint (or a jump's ends) in the scenario's frame, as `hedge sweep --json` writes
// it ([lat, lon] in a geodetic one); None when there is none.
py::object FramePoint(const Frame& frame, const Eigen::Vector2d& planned) {
  if (!planned.allFinite()) return py::none();
  const Eigen::Vector2d p = frame.FromPlane(planned);
  return py::make_tuple(p.x(), p.y());
}

SweepRange RangeFrom(py::handle value) {
  if (py::isinstance<py::str>(value)) return ParseSweepRange(value.cast<std::string>());
  const auto items = value.cast<std::vector<py::object>>();
  if (items.size() != 3) {
    throw std::invalid_argument("hedge.sweep: range = " + py::repr(value).cast<std::string>() +
                                ": want (low, high, count) or \"LO:HI:N\"");
  }
  SweepRange range;
  range.low = items[0].cast<double>();
  range.high = items[1].cast<double>();
  range.count = items[2].cast<int>();
  return range;
}

// Every field of SweepSpec by its C++ name; the range as (low, high, count) or "LO:HI:N".
const std::vector<OptionField<SweepSpec>>& SweepOptionFields() {
  using O = SweepSpec;
  static const std::vector<OptionField<O>> fields = {
      {"parameter",
       [](O& o, py::handle v) { o.parameter = ParseSweepParameter(v.cast<std::string>()); },
       [](const O& o) -> py::object { return py::str(std::string(ToString(o.parameter))); }},
      Field<O>("target", &O::target),
      Field<O>("checkpoint", &O::checkpoint),
      Field<O>("watched", &O::watched),
      {"range", [](O& o, py::handle v) { o.range = RangeFrom(v); },
       [](const O& o) -> py::object {
         return py::make_tuple(o.range.low, o.range.high, o.range.count);
       }},
      Field<O>("min_survival", &O::min_survival),
      Field<O>("jump_bisections", &O::jump_bisections),
      Field<O>("spike_factor", &O::spike_factor),
  };
  return fields;
}

// `max_seconds` (0: none) is the whole sweep's limit, as `hedge sweep --max-seconds`.
py::dict Sweep(const Scenario& scenario, const py::dict& kwargs, const py::dict& planner,
               double max_seconds) {
  SweepSpec spec;
  SetOptions("hedge.sweep", kwargs, SettersOf(SweepOptionFields(), spec));
  const Planner::Options planner_options = PlannerOptionsFrom(planner);
  // RunSweep checks the spec too; checked here first so that a bad one says it is the sweep's.
  if (std::string why; !spec.IsValid(scenario, &why)) {
    throw std::invalid_argument("hedge.sweep: " + why);
  }
  // Checked before the clock starts: AfterSeconds' own message would not name the keyword.
  if (!(max_seconds >= 0)) {
    throw std::invalid_argument(
        fmt::format("hedge.sweep: max_seconds {}: must be >= 0 (0: no limit)", max_seconds));
  }
  const auto start = std::chrono::steady_clock::now();
  const SweepResult r = RunInterruptibly([&](const CancellationToken& token) {
    return RunSweep(scenario, spec, planner_options, {},
                    StopCondition().WithToken(token).WithBudget(max_seconds));
  });
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const Frame& frame = r.scenario.frame;
  py::list points;
  for (const SweepPoint& p : r.points) {
    points.append(
        py::make_tuple(p.parameter, p.expected_reward, FramePoint(frame, p.first_waypoint)));
  }
  py::list jumps;
  for (const SweepJump& j : r.jumps) {
    py::dict d;
    d["parameter"] = j.parameter();
    d["low"] = j.low;
    d["high"] = j.high;
    d["before"] = FramePoint(frame, j.before);
    d["after"] = FramePoint(frame, j.after);
    // In the plane (metres in a geodetic frame), as the CLI's JSON.
    d["distance"] = (j.after - j.before).norm();
    jumps.append(d);
  }
  py::dict d;
  d["options"] = DictOf(SweepOptionFields(), r.spec);
  d["target"] = spec.parameter == SweepParameter::kCheckpoint
                    ? py::object(py::int_(spec.checkpoint))
                    : py::object(py::str(spec.target));
  d["watched"] = r.scenario.robots[r.watched].name;
  d["points"] = points;
  d["jumps"] = jumps;
  d["bisected_steps"] = r.bisected_steps;
  d["stopped"] = std::string(ToString(r.stopped));
  d["seconds"] = seconds;
  d["csv"] = ToCsv(r);
  return d;
}

}  // namespace

void BindSweep(py::module_& m) {
  m.def("_sweep", &Sweep);
  m.def("_sweep_option_names", [] {
    std::vector<std::string> names;
    for (const auto& field : SweepOptionFields()) names.push_back(field.name);
    return names;
  });
}

}  // namespace hedge::python
