// Shared by the _hedge extension's sources: what each registers, and the policy state that
// plans and policies pickle through.
#pragma once

#include <chrono>
#include <exception>
#include <functional>
#include <future>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <type_traits>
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

// A failure rate is a float in Python when constant and the file's list of pieces
// ([{"until": 20.0, "rate": 0.01}, {"rate": 0.05}]) when it changes over time; both ways, so
// that attributes, constructors, to_dict and pickles speak the scenario file's language.
namespace pybind11::detail {
template <>
struct type_caster<hedge::FailureRate> {
  PYBIND11_TYPE_CASTER(hedge::FailureRate, const_name("float | list[dict]"));

  bool load(handle src, bool convert) {
    if (PyFloat_Check(src.ptr()) || PyLong_Check(src.ptr()) ||
        (convert && PyNumber_Check(src.ptr()) && !PySequence_Check(src.ptr()))) {
      const double rate = PyFloat_AsDouble(src.ptr());
      if (rate == -1.0 && PyErr_Occurred()) {
        PyErr_Clear();
        return false;
      }
      value = rate;
      return true;
    }
    if (!PyList_Check(src.ptr()) && !PyTuple_Check(src.ptr())) return false;
    std::vector<hedge::RatePiece> pieces;
    const auto list = reinterpret_borrow<sequence>(src);
    for (std::size_t p = 0; p < list.size(); ++p) {
      const object element = list[p];
      if (!isinstance<dict>(element)) {
        throw value_error("failure_rate[" + std::to_string(p) +
                          "]: a piece must be a dict {'until': t, 'rate': a} (the last one "
                          "without 'until')");
      }
      const auto piece = reinterpret_borrow<dict>(element);
      for (auto item : piece) {
        const std::string key = str(item.first);
        if (key != "until" && key != "rate") {
          throw value_error("failure_rate[" + std::to_string(p) + "]." + key +
                            ": unknown key (valid keys: until, rate)");
        }
      }
      if (!piece.contains("rate")) {
        throw value_error("failure_rate[" + std::to_string(p) + "].rate: missing");
      }
      hedge::RatePiece& out = pieces.emplace_back();
      out.rate = piece["rate"].cast<double>();
      if (piece.contains("until")) out.until = piece["until"].cast<double>();
    }
    value = hedge::FailureRate(std::move(pieces));
    return true;
  }

  static handle cast(const hedge::FailureRate& src, return_value_policy, handle) {
    if (src.IsConstant() && src.pieces[0].until == std::numeric_limits<double>::infinity()) {
      return PyFloat_FromDouble(src.pieces[0].rate);
    }
    list pieces;
    for (const hedge::RatePiece& piece : src.pieces) {
      dict p;
      if (piece.until != std::numeric_limits<double>::infinity()) p["until"] = piece.until;
      p["rate"] = piece.rate;
      pieces.append(std::move(p));
    }
    return pieces.release();
  }
};
}  // namespace pybind11::detail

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
// hedge.sweep (python/src/sweep_bindings.cc).
void BindSweep(pybind11::module_& m);
// Simulator::Summary as the dict hedge.SimulationResult reads (python/src/module.cc).
pybind11::dict SummaryDict(const Simulator::Summary& s);
// The approximate method's MissionPolicy: the one place the bindings wire branch approx's
// ApproximatePolicy (python/src/online_bindings.cc).
std::unique_ptr<MissionPolicy> MakeApproximateMissionPolicy(const Scenario& scenario);

// Setters of an Options struct's fields by name.
using OptionSetters = std::map<std::string, std::function<void(pybind11::handle)>>;

// One field of an Options struct as Python sees it: its name (the C++ field's, a nested one by
// its last part), how to set it from a Python value and how to read it back. One table per
// struct serves both directions, so the keyword arguments and the options a result reports
// cannot drift apart (tests/python/test_api.py compares each table with the header's fields).
template <typename Options>
struct OptionField {
  const char* name;
  std::function<void(Options&, pybind11::handle)> set;
  std::function<pybind11::object(const Options&)> get;
};

template <typename Options, typename Struct, typename T>
OptionField<Options> Field(const char* name, T Struct::*member, Struct Options::*outer = nullptr) {
  const auto at = [ member, outer ](auto& o) -> auto& {
    if constexpr (std::is_same_v<Struct, Options>) {
      return o.*member;
    } else {
      return (o.*outer).*member;
    }
  };
  return {name, [at](Options& o, pybind11::handle v) { at(o) = v.cast<T>(); },
          [at](const Options& o) { return pybind11::cast(at(o)); }};
}

// A Python callable as an Options' progress callback (Simulator's, the schedule search's),
// called with (done, total) and the GIL held, from whichever thread the run calls it on; a
// falsy return (not None) asks a run that can stop to stop. The first exception it raises is
// kept, the run is asked to stop, and RethrowIfFailed raises it once the run is over. Copies
// share the callable and the failure, so copies of the options need no GIL.
struct PythonProgress {
  std::shared_ptr<pybind11::object> function;
  std::shared_ptr<std::exception_ptr> failure = std::make_shared<std::exception_ptr>();

  explicit PythonProgress(pybind11::handle callable)
      : function(new pybind11::object(pybind11::reinterpret_borrow<pybind11::object>(callable)),
                 [](pybind11::object* f) {
                   pybind11::gil_scoped_acquire gil;
                   delete f;
                 }) {}

  bool operator()(std::int64_t done, std::int64_t total) const {
    pybind11::gil_scoped_acquire gil;
    if (*failure) return false;
    try {
      const pybind11::object keep_going = (*function)(done, total);
      return keep_going.is_none() || keep_going.cast<bool>();
    } catch (...) {
      *failure = std::current_exception();
      return false;
    }
  }
  void RethrowIfFailed() const {
    if (*failure) std::rethrow_exception(*failure);
  }
};

// The field of a progress callback: a callable or None; reads back the callable (or None).
template <typename Options, typename Fn>
OptionField<Options> ProgressField(const char* name, Fn Options::*member) {
  return {name,
          [member, name](Options& o, pybind11::handle v) {
            if (v.is_none()) {
              o.*member = nullptr;
              return;
            }
            if (PyCallable_Check(v.ptr()) == 0) {
              throw pybind11::type_error(std::string(name) + " = " +
                                         pybind11::repr(v).cast<std::string>() +
                                         ": must be a callable (done, total) or None");
            }
            o.*member = PythonProgress(v);
          },
          [member](const Options& o) -> pybind11::object {
            if (const auto* p = (o.*member).template target<PythonProgress>()) return *p->function;
            return pybind11::none();
          }};
}

// Raises what a PythonProgress in `progress` raised during the run, if anything.
template <typename Fn>
void RethrowProgressFailure(const Fn& progress) {
  if (const auto* p = progress.template target<PythonProgress>()) p->RethrowIfFailed();
}

// The setters of `table` on `options`, plus `aliases` (old name -> field name).
template <typename Options>
OptionSetters SettersOf(const std::vector<OptionField<Options>>& table, Options& options,
                        const std::map<std::string, std::string>& aliases = {}) {
  OptionSetters setters;
  for (const OptionField<Options>& field : table) {
    setters[field.name] = [&options, set = field.set](pybind11::handle v) { set(options, v); };
  }
  for (const auto& [alias, name] : aliases) setters[alias] = setters.at(name);
  return setters;
}

// Every field of `options` by the table's names.
template <typename Options>
pybind11::dict DictOf(const std::vector<OptionField<Options>>& table, const Options& options) {
  pybind11::dict d;
  for (const OptionField<Options>& field : table) d[field.name] = field.get(options);
  return d;
}

// The field tables (python/src/plan_bindings.cc, schedule_bindings.cc, module.cc,
// online_bindings.cc).
const std::vector<OptionField<Planner::Options>>& PlannerOptionFields();
// Calls the setter of every keyword argument; TypeError naming `function`, the unknown key and
// the known ones for a key without a setter.
void SetOptions(const char* function, const pybind11::dict& kwargs, const OptionSetters& setters);

const std::vector<OptionField<Simulator::Options>>& SimulatorOptionFields();
// Simulator::Options from keyword arguments named as its fields (TypeError for others, and the
// deprecated `threads`); std::invalid_argument naming `function` when they are out of range.
Simulator::Options SimulatorOptionsFrom(const char* function, const pybind11::dict& kwargs);

// Runs run(options) with the GIL released, `options.progress` (called on this thread about ten
// times a second) also checking for Ctrl-C, which stops the run and raises KeyboardInterrupt;
// an exception of the caller's progress callable is raised after the run.
template <typename Run>
pybind11::dict RunWithProgress(Simulator::Options options, Run run) {
  const auto user = options.progress;
  bool interrupted = false;
  options.progress = [&](std::int64_t done, std::int64_t total) {
    pybind11::gil_scoped_acquire acquire;
    if (PyErr_CheckSignals() != 0) interrupted = true;
    return !interrupted && (!user || user(done, total));
  };
  Simulator::Summary summary;
  {
    pybind11::gil_scoped_release release;
    summary = run(options);
  }
  if (interrupted) throw pybind11::error_already_set();
  RethrowProgressFailure(user);
  return SummaryDict(summary);
}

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
