// hedge.Scenario, Robot, Destination: the C++ value types with their fields as attributes.
// Robot and Destination lists are bound by reference (scenario.robots[0].speed = 2 changes the
// scenario), checkpoints by value (assign a new list).
#include <string>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>
#include <pybind11/stl_bind.h>

#include "bindings.h"
#include "hedge/io/scenario_file.h"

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

py::tuple RobotState(const Robot& r) {
  return py::make_tuple(r.name, r.start.x(), r.start.y(), r.speed, r.failure_rate);
}
Robot RobotFromState(const py::tuple& t) {
  Robot r;
  r.name = t[0].cast<std::string>();
  r.start = {t[1].cast<double>(), t[2].cast<double>()};
  r.speed = t[3].cast<double>();
  r.failure_rate = t[4].cast<double>();
  return r;
}
py::tuple DestinationState(const Destination& d) {
  return py::make_tuple(d.name, d.position.x(), d.position.y(), d.reward);
}
Destination DestinationFromState(const py::tuple& t) {
  Destination d;
  d.name = t[0].cast<std::string>();
  d.position = {t[1].cast<double>(), t[2].cast<double>()};
  d.reward = t[3].cast<double>();
  return d;
}

}  // namespace

py::tuple ScenarioState(const Scenario& s) {
  py::list robots, destinations;
  for (const Robot& r : s.robots) robots.append(RobotState(r));
  for (const Destination& d : s.destinations) destinations.append(DestinationState(d));
  return py::make_tuple(s.name, s.time_cost, s.checkpoints, robots, destinations, s.robots_may_idle);
}

Scenario ScenarioFromState(const py::tuple& t) {
  if (t.size() != 6) throw std::invalid_argument("hedge.Scenario: pickled state has the wrong size");
  Scenario s;
  s.name = t[0].cast<std::string>();
  s.time_cost = t[1].cast<double>();
  s.checkpoints = t[2].cast<std::vector<double>>();
  for (py::handle r : t[3]) s.robots.push_back(RobotFromState(r.cast<py::tuple>()));
  for (py::handle d : t[4]) s.destinations.push_back(DestinationFromState(d.cast<py::tuple>()));
  s.robots_may_idle = t[5].cast<bool>();
  return s;
}

void BindScenario(py::module_& m) {
  py::class_<Robot>(m, "Robot")
      .def(py::init([](std::string name, Eigen::Vector2d start, double speed, double failure_rate) {
             return Robot{std::move(name), start, speed, failure_rate};
           }),
           py::arg("name"), py::arg("start") = Eigen::Vector2d::Zero(), py::arg("speed") = 1.0,
           py::arg("failure_rate") = 0.0)
      .def_readwrite("name", &Robot::name)
      .def_readwrite("start", &Robot::start)
      .def_readwrite("speed", &Robot::speed)
      .def_readwrite("failure_rate", &Robot::failure_rate, "exponential failure rate per unit time")
      .def("__repr__", [](const Robot& r) {
        return py::str("Robot(name={!r}, start=[{}, {}], speed={}, failure_rate={})")
            .format(r.name, r.start.x(), r.start.y(), r.speed, r.failure_rate);
      })
      .def(py::pickle(&RobotState, &RobotFromState));
  py::class_<Destination>(m, "Destination")
      .def(py::init([](std::string name, Eigen::Vector2d position, double reward) {
             return Destination{std::move(name), position, reward};
           }),
           py::arg("name"), py::arg("position") = Eigen::Vector2d::Zero(), py::arg("reward") = 0.0)
      .def_readwrite("name", &Destination::name)
      .def_readwrite("position", &Destination::position)
      .def_readwrite("reward", &Destination::reward)
      .def("__repr__", [](const Destination& d) {
        return py::str("Destination(name={!r}, position=[{}, {}], reward={})")
            .format(d.name, d.position.x(), d.position.y(), d.reward);
      })
      .def(py::pickle(&DestinationState, &DestinationFromState));
  py::bind_vector<std::vector<Robot>>(m, "RobotList");
  py::bind_vector<std::vector<Destination>>(m, "DestinationList");

  py::class_<Scenario>(m, "Scenario")
      .def(py::init<>())
      .def_readwrite("name", &Scenario::name)
      .def_readwrite("time_cost", &Scenario::time_cost, "phi(t) = time_cost * t")
      .def_readwrite("checkpoints", &Scenario::checkpoints,
                     "tau_1 < ... < tau_k (a copy: assign a new list to change them)")
      .def_readwrite("robots", &Scenario::robots)
      .def_readwrite("destinations", &Scenario::destinations)
      .def_readwrite("robots_may_idle", &Scenario::robots_may_idle)
      .def_property_readonly("num_robots", &Scenario::num_robots)
      .def_property_readonly("num_destinations", &Scenario::num_destinations)
      .def_property_readonly("num_checkpoints", &Scenario::num_checkpoints)
      .def("validate", &Problems,
           "every problem, one string each naming the field and value; empty when valid")
      .def("check",
           [](const Scenario& s) {
             if (std::vector<std::string> problems = Problems(s); !problems.empty()) {
               throw ScenarioError(std::move(problems));
             }
           },
           "raises hedge.ScenarioError listing every problem")
      .def("copy", [](const Scenario& s) { return s; })
      .def("__copy__", [](const Scenario& s) { return s; })
      .def("__deepcopy__", [](const Scenario& s, py::dict) { return s; })
      .def(py::pickle(&ScenarioState, &ScenarioFromState));

  m.def("_parse_scenario", &ParseScenario, py::arg("text"), py::arg("source") = "<string>");
  m.def("_load_scenario_file", &LoadScenarioFile, py::arg("path"));
  m.def("failure_rate_from_survival", &FailureRateFromSurvival, py::arg("probability"),
        py::arg("time"), "-ln(probability) / time: the rate at which a robot survives `time` with "
        "`probability`");
}

}  // namespace hedge::python
