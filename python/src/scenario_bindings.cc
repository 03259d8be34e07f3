// hedge.Scenario, Robot, Destination: the C++ value types with their fields as attributes.
// Robot and Destination lists are bound by reference (scenario.robots[0].speed = 2 changes the
// scenario), checkpoints by value (assign a new list).
#include <string>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl_bind.h>

#include "bindings.h"
#include "hedge/io/scenario_file.h"
#include "model/scenario_fields.h"
#include "model/scenario_rules.h"

PYBIND11_MAKE_OPAQUE(std::vector<hedge::Robot>)
PYBIND11_MAKE_OPAQUE(std::vector<hedge::Destination>)

namespace py = pybind11;

namespace hedge::python {
namespace {

// Scenario::IsValid's problems as a list: it reports them one per line.
std::vector<std::string> Problems(const Scenario& s) {
  std::vector<std::string> problems;
  std::string why;
  if (s.IsValid(&why)) return problems;
  for (std::size_t begin = 0;;) {
    const std::size_t end = why.find('\n', begin);
    problems.push_back(why.substr(begin, end - begin));
    if (end == std::string::npos) return problems;
    begin = end + 1;
  }
}

// The scenario as the YAML file's mapping (to_dict, pickling), and back without the loader's
// checks, one overload per field type of src/model/scenario_fields.h.
template <typename T>
py::dict RecordDict(const T& record);
py::object ToPython(const std::string& value) { return py::str(value); }
py::object ToPython(double value) { return py::float_(value); }
py::object ToPython(bool value) { return py::bool_(value); }
py::object ToPython(const FailureRate& value) { return py::cast(value); }
py::object ToPython(const Eigen::Vector2d& value) {
  py::list point;
  point.append(value.x());
  point.append(value.y());
  return point;
}
py::object ToPython(const std::vector<double>& values) { return py::cast(values); }
py::object ToPython(FrameType value) { return py::str(std::string(ToString(value))); }
template <typename T>
py::dict RecordDict(const T& record);
py::object ToPython(const Frame& value) { return RecordDict(value); }
template <typename T>
py::object ToPython(const std::vector<T>& records) {
  py::list list;
  for (const T& record : records) list.append(RecordDict(record));
  return list;
}
template <typename T>
py::dict RecordDict(const T& record) {
  py::dict dict;
  internal::Fields<T>::Visit([&](const internal::FieldInfo& field, auto member) {
    dict[py::str(std::string(field.key))] = ToPython(record.*member);
  });
  return dict;
}

template <typename T>
T RecordFromDict(const py::dict& dict);
template <typename V>
void FromPython(py::handle value, V& field) {
  field = value.cast<V>();
}
void FromPython(py::handle value, Eigen::Vector2d& field) {
  const auto point = value.cast<std::vector<double>>();
  if (point.size() != 2) throw std::invalid_argument("hedge: a point must be a list of 2 numbers");
  field = {point[0], point[1]};
}
void FromPython(py::handle value, std::vector<double>& field) {
  field = value.cast<std::vector<double>>();
}
void FromPython(py::handle value, FrameType& field) {
  field = ParseFrameType(value.cast<std::string>());
}
void FromPython(py::handle value, Frame& field) {
  field = RecordFromDict<Frame>(value.cast<py::dict>());
}
template <typename T>
void FromPython(py::handle value, std::vector<T>& records) {
  for (py::handle element : value) records.push_back(RecordFromDict<T>(element.cast<py::dict>()));
}
// Keys the dict lacks keep the struct's defaults (pickles from before a field was added).
template <typename T>
T RecordFromDict(const py::dict& dict) {
  T record;
  internal::Fields<T>::Visit([&](const internal::FieldInfo& field, auto member) {
    const py::str key(std::string(field.key));
    if (dict.contains(key)) FromPython(dict[key], record.*member);
  });
  return record;
}

// Python attributes, one per field, with the tables' descriptions.
template <typename T>
void DefineFields(py::class_<T>& type) {
  internal::Fields<T>::Visit([&](const internal::FieldInfo& field, auto member) {
    // The keys are string literals (null-terminated, static).
    if (field.doc.empty()) {
      type.def_readwrite(field.key.data(), member);
    } else {
      type.def_readwrite(field.key.data(), member, field.doc.data());
    }
  });
}

// points[..., 2] mapped one by one by `map`; NaN points stay NaN (robots not alive).
template <typename Map>
py::array_t<double> MapPoints(const py::array_t<double, py::array::forcecast>& points, Map map) {
  if (points.ndim() < 1 || points.shape(points.ndim() - 1) != 2) {
    throw std::invalid_argument("hedge.Frame: points must have shape (..., 2), not " +
                                py::repr(py::tuple(py::cast(std::vector<py::ssize_t>(
                                             points.shape(), points.shape() + points.ndim()))))
                                    .cast<std::string>());
  }
  py::array_t<double> out(std::vector<py::ssize_t>(points.shape(), points.shape() + points.ndim()));
  const double* in = points.data();
  double* to = out.mutable_data();
  for (py::ssize_t k = 0; k < points.size(); k += 2) {
    const Eigen::Vector2d p(in[k], in[k + 1]);
    const Eigen::Vector2d q =
        p.array().isNaN().any() ? Eigen::Vector2d::Constant(std::nan("")) : map(p);
    to[k] = q.x();
    to[k + 1] = q.y();
  }
  return out;
}

}  // namespace

py::tuple ScenarioState(const Scenario& s) { return py::make_tuple(RecordDict(s)); }

Scenario ScenarioFromState(const py::tuple& t) {
  if (t.size() != 1)
    throw std::invalid_argument("hedge.Scenario: pickled state has the wrong size");
  return RecordFromDict<Scenario>(t[0].cast<py::dict>());
}

namespace {

// Robot and Destination, and their lists bound by reference (see the file comment).
void BindRecords(py::module_& m) {
  py::class_<Robot> robot(m, "Robot");
  robot
      .def(py::init(
               [](std::string name, Eigen::Vector2d start, double speed, FailureRate failure_rate) {
                 return Robot{std::move(name), start, speed, std::move(failure_rate)};
               }),
           py::arg("name"), py::arg("start") = Eigen::Vector2d::Zero(), py::arg("speed") = 1.0,
           py::arg("failure_rate") = 0.0)
      .def("__repr__",
           [](const Robot& r) {
             return py::str("Robot(name={!r}, start=[{}, {}], speed={}, failure_rate={})")
                 .format(r.name, r.start.x(), r.start.y(), r.speed, py::cast(r.failure_rate));
           })
      .def(py::pickle(&RecordDict<Robot>, &RecordFromDict<Robot>));
  DefineFields(robot);
  py::class_<Destination> destination(m, "Destination");
  destination
      .def(py::init([](std::string name, Eigen::Vector2d position, double reward) {
             return Destination{std::move(name), position, reward};
           }),
           py::arg("name"), py::arg("position") = Eigen::Vector2d::Zero(), py::arg("reward") = 0.0)
      .def("__repr__",
           [](const Destination& d) {
             return py::str("Destination(name={!r}, position=[{}, {}], reward={})")
                 .format(d.name, d.position.x(), d.position.y(), d.reward);
           })
      .def(py::pickle(&RecordDict<Destination>, &RecordFromDict<Destination>));
  DefineFields(destination);
  py::bind_vector<std::vector<Robot>>(m, "RobotList");
  py::bind_vector<std::vector<Destination>>(m, "DestinationList");
}

// FrameType and Frame, with the conversions between a frame's positions and the plane.
void BindFrame(py::module_& m) {
  py::enum_<FrameType>(m, "FrameType")
      .value("plane", FrameType::kPlane)
      .value("geodetic", FrameType::kGeodetic);
  py::class_<Frame> frame(m, "Frame", "how a scenario's positions are written (hedge/frame.h)");
  frame.def(py::init<>());
  DefineFields(frame);
  frame
      .def(
          "to_plane",
          [](const Frame& f, const py::array_t<double, py::array::forcecast>& points) {
            return MapPoints(points, [&](const Eigen::Vector2d& written) {
              if (std::string why; !IsValidPosition(f, written, &why)) {
                throw std::invalid_argument(
                    py::str("[{}, {}]: ").format(written.x(), written.y()).cast<std::string>() +
                    why);
              }
              return f.ToPlane(written);
            });
          },
          py::arg("points"),
          "points written in this frame ([lat, lon] degrees in a geodetic one), shape (..., 2), "
          "as the plane hedge plans in (metres east and north of the origin); ValueError for "
          "a latitude or longitude out of range")
      .def(
          "from_plane",
          [](const Frame& f, const py::array_t<double, py::array::forcecast>& points) {
            return MapPoints(points, [&](const Eigen::Vector2d& p) { return f.FromPlane(p); });
          },
          py::arg("points"), "the inverse of to_plane: plane points as this frame writes them");
}

// Scenario: its fields, validation, copies and pickling.
void BindScenarioType(py::module_& m) {
  py::class_<Scenario> scenario(m, "Scenario");
  DefineFields(scenario);
  scenario.def(py::init<>())
      .def(
          "to_dict", [](const Scenario& s) { return RecordDict(internal::WrittenInFrame(s)); },
          "the scenario as the YAML file's mapping (rates as failure_rate, positions in its "
          "frame: [lat, lon] in a geodetic one): from_dict's inverse")
      .def_property_readonly("num_robots", &Scenario::num_robots)
      .def_property_readonly("num_destinations", &Scenario::num_destinations)
      .def_property_readonly("num_checkpoints", &Scenario::num_checkpoints)
      .def("validate", &Problems,
           "every problem, one string each naming the field and value; empty when valid")
      .def(
          "check",
          [](const Scenario& s) {
            if (std::vector<std::string> problems = Problems(s); !problems.empty()) {
              throw ScenarioError(std::move(problems));
            }
          },
          "raises hedge.ScenarioError listing every problem")
      .def("copy", [](const Scenario& s) { return s; })
      .def("__copy__", [](const Scenario& s) { return s; })
      .def("__deepcopy__", [](const Scenario& s, py::dict) { return s; })
      .def(py::pickle(&RecordDict<Scenario>, &RecordFromDict<Scenario>));
}

// Reading scenarios (hedge/__init__.py wraps these) and the survival conversion.
void BindScenarioFunctions(py::module_& m) {
  m.def("_parse_scenario", &ParseScenario, py::arg("text"), py::arg("source") = "<string>");
  m.def("_load_scenario_file", &LoadScenarioFile, py::arg("path"));
  m.def("failure_rate_from_survival", &FailureRateFromSurvival, py::arg("probability"),
        py::arg("time"),
        "-ln(probability) / time: the rate at which a robot survives `time` with "
        "`probability`");
}

}  // namespace

void BindScenario(py::module_& m) {
  // In this order: pybind11 names a type in a signature only once it is bound.
  BindRecords(m);
  BindFrame(m);
  BindScenarioType(m);
  BindScenarioFunctions(m);
}

}  // namespace hedge::python
