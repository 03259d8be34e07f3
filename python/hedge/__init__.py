"""hedge: plans where failure-prone robots drive between communication checkpoints.

A thin Python layer over hedge's C++ library (the ``_hedge`` extension):

    import hedge
    scenario = hedge.load_scenario("scenarios/thesis_exp1.yaml")
    plan = hedge.plan(scenario)
    plan.expected_reward, plan.waypoints            # a float, a numpy array
    hedge.simulate(scenario, plan, trials=100_000)  # Monte Carlo check of the exact value

Every function releases the GIL while the C++ code runs; Ctrl-C stops a long plan or
simulation. Bad scenarios raise :class:`ScenarioError` with the messages of the ``hedge`` CLI.
Many scenarios at once, locally or on a Dask cluster: :mod:`hedge.campaign`.
"""

from __future__ import annotations

import builtins
import math
import os
import warnings
from dataclasses import dataclass, field, asdict
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from ._hedge import (  # noqa: F401  (re-exported)
    Destination,
    Plan,
    PlannerSummary,
    Policy,
    Robot,
    Scenario,
    ScenarioError,
    failure_rate_from_survival,
)
from . import _hedge

__all__ = [
    "Destination", "Evaluation", "Node", "Outcome", "Plan", "PlannerSummary", "Policy", "Robot",
    "Route", "Scenario", "ScenarioError", "SimulationResult", "Comparison", "compare", "evaluate",
    "failure_rate_from_survival", "load_scenario", "plan", "policy", "render", "simulate",
]

ScenarioLike = Union[Scenario, str, "os.PathLike[str]"]


# --- Scenario ------------------------------------------------------------------------------

def load_scenario(path: Union[str, "os.PathLike[str]"]) -> Scenario:
    """Loads and validates a scenario YAML file (raises ScenarioError listing every problem)."""
    return _hedge._load_scenario_file(os.fspath(path))


def _from_yaml(text: str, source: str = "<string>") -> Scenario:
    """Parses and validates scenario YAML text; `source` names it in error messages."""
    return _hedge._parse_scenario(text, source)


def _yaml_flow(value: Any) -> str:
    """`value` (dicts, lists, strings, numbers, booleans) as YAML flow text, numbers exactly."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        v = float(value)
        if math.isnan(v):
            return ".nan"
        if math.isinf(v):
            return ".inf" if v > 0 else "-.inf"
        return repr(v)
    if isinstance(value, str):
        import json
        return json.dumps(value)  # a JSON string is a YAML double-quoted scalar
    if isinstance(value, dict):
        return "{" + ", ".join(f"{_yaml_flow(str(k))}: {_yaml_flow(v)}" for k, v in value.items()) + "}"
    if isinstance(value, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_yaml_flow(v) for v in value) + "]"
    if value is None:
        return "null"
    raise TypeError(f"cannot write {type(value).__name__} {value!r} into a scenario")


def _from_dict(data: Dict[str, Any], source: str = "<dict>") -> Scenario:
    """A scenario from the YAML file's mapping (as to_dict gives, or survival: {probability,
    time} per robot), checked by the same loader as files: the CLI's messages on errors."""
    data = dict(data)
    may_idle = data.pop("robots_may_idle", None)
    scenario = _from_yaml(_yaml_flow(data), source)
    if may_idle is not None:
        scenario.robots_may_idle = bool(may_idle)
    return scenario


def _scenario_eq(self: Scenario, other: object) -> bool:
    return isinstance(other, Scenario) and self.to_dict() == other.to_dict()


def _scenario_repr(self: Scenario) -> str:
    return (f"Scenario(name={self.name!r}, {self.num_robots} robots, {self.num_destinations} "
            f"destinations, checkpoints={list(self.checkpoints)})")


Scenario.from_yaml = staticmethod(_from_yaml)
Scenario.from_dict = staticmethod(_from_dict)
Scenario.__eq__ = _scenario_eq
Scenario.__hash__ = None
Scenario.__repr__ = _scenario_repr


def _as_scenario(scenario: ScenarioLike) -> Scenario:
    if isinstance(scenario, Scenario):
        scenario.check()
        return scenario
    if isinstance(scenario, (str, os.PathLike)):
        return load_scenario(scenario)
    if isinstance(scenario, dict):
        return Scenario.from_dict(scenario)
    raise TypeError(f"expected a hedge.Scenario, a scenario file or a dict, not {type(scenario).__name__}")


# --- Plans ---------------------------------------------------------------------------------

@dataclass(frozen=True)
class Route:
    robot: str
    destination: str
    arrival: float
    completion_probability: float
    reward: float


@dataclass(frozen=True)
class Outcome:
    """A leaf with survivors (or a decision node's finishes): who drives where, and its share."""
    node: int
    probability: float
    contribution: float
    routes: Tuple[Route, ...]

    @staticmethod
    def _from(d: Dict[str, Any]) -> "Outcome":
        return Outcome(d["node"], d["probability"], d["contribution"],
                       tuple(Route(**r) for r in d["routes"]))


@dataclass(frozen=True)
class Node:
    """A knowledge state of the belief tree; positions and waypoints map robot names to numpy
    (x, y) arrays in the scenario's frame ((lat, lon) in a geodetic one; waypoints only at
    decision nodes)."""
    id: int
    parent: Optional[int]
    checkpoint: int
    time: float
    probability: float
    kind: str
    alive: Tuple[str, ...]
    dead: Tuple[str, ...]
    finished: Tuple[str, ...]
    positions: Dict[str, np.ndarray]
    waypoints: Dict[str, np.ndarray]
    finishing: Dict[str, str]
    closed: Tuple[str, ...]


def _plan_nodes(self: Plan) -> List[Node]:
    """Every node of the plan's belief tree, in id order (the CLI's JSON "nodes")."""
    return [Node(**{**d, "alive": tuple(d["alive"]), "dead": tuple(d["dead"]),
                    "finished": tuple(d["finished"]), "closed": tuple(d["closed"])})
            for d in self._nodes()]


def _plan_segments(self: Plan) -> Dict[str, np.ndarray]:
    """Per robot, every decision node's move as segments[robot][i] = [[x0, y0], [x1, y1]]: where
    the robot is at the node and where it is at the next checkpoint (for plotting)."""
    positions, waypoints = self.positions, self.waypoints
    out: Dict[str, List[np.ndarray]] = {r.name: [] for r in self.scenario.robots}
    for k, node in enumerate(self.decision_nodes):
        for i, robot in enumerate(self.scenario.robots):
            if not np.isnan(waypoints[k, i, 0]):
                out[robot.name].append(np.stack([positions[node, i], waypoints[k, i]]))
    return {name: np.array(s).reshape(-1, 2, 2) for name, s in out.items()}


Plan.nodes = property(_plan_nodes)
Plan.outcomes = property(lambda self: [Outcome._from(d) for d in self._outcomes()],
                         doc="every outcome (leaf with survivors) with its routes")
Plan.finishes = property(lambda self: [Outcome._from(d) for d in self._finishes()],
                         doc="finishes ordered before the last checkpoint")
Plan.segments = _plan_segments


def plan(scenario: ScenarioLike, method: str = "exact", **options: Any) -> Plan:
    """Plans `scenario` (a Scenario or a file). `method` is "exact" (the planner),
    "approximate" (the approximate method's decision at every node of the exact tree, scored
    exactly: docs/model.md "The approximate method") or "auto" (exact when the tree and the
    time estimate fit, as `hedge plan --method auto`); plan.method says which was used and
    plan.bound holds the upper bound on any policy. Options are Planner::Options' fields:
    max_starts, max_alternations, max_seconds (or the old max_solve_seconds), num_threads (or threads),
    max_nodes, max_decision_nodes, max_subtree_passes, ... The GIL is released while it runs;
    Ctrl-C raises KeyboardInterrupt."""
    return _hedge._plan(_as_scenario(scenario), options, method)


# --- Policies, evaluation ------------------------------------------------------------------

PolicyLike = Union[Plan, Policy, str]


def _planner_options(plan_options: Dict[str, Any]) -> Dict[str, Any]:
    """hedge.plan's keywords without `method`: the planner's options (a toward baseline's limit)."""
    return {k: v for k, v in plan_options.items() if k != "method"}


def policy(scenario: ScenarioLike, name: str = "plan", **plan_options: Any) -> Policy:
    """A policy by the CLI's name: "plan" (plans the scenario), "reactive", "fixed",
    "toward:ROBOT=DESTINATION" or "committed:ROBOT=DESTINATION". `plan_options` are hedge.plan's;
    their max_seconds (default 60) also limits a toward baseline's optimisation of the other
    robots, as `hedge simulate --max-seconds` does (stopped: the best found so far)."""
    s = _as_scenario(scenario)
    if name == "plan":
        return plan(s, **plan_options).policy
    try:
        return _hedge._baseline(s, name, None, _planner_options(plan_options))
    except ValueError as e:
        # The library's one parser words every message; the CLI only adds where it came from.
        raise ValueError(f"--policy {name}: {e}") from None


def _as_policy(scenario: Scenario, which: PolicyLike) -> Policy:
    if isinstance(which, Plan):
        return which.policy
    if isinstance(which, Policy):
        return which
    if isinstance(which, str):
        return policy(scenario, which)
    raise TypeError(f"expected a hedge.Plan, hedge.Policy or a policy name, not {type(which).__name__}")


@dataclass(frozen=True)
class Evaluation:
    expected_reward: float
    outcomes: Tuple[Outcome, ...]
    finishes: Tuple[Outcome, ...]


def evaluate(scenario: ScenarioLike, plan_or_policy: PolicyLike) -> Evaluation:
    """The exact expected reward of a plan, policy or named baseline on `scenario` (which may
    differ from the plan's own in rates, rewards or positions)."""
    s = _as_scenario(scenario)
    d = _hedge._evaluate(s, _as_policy(s, plan_or_policy))
    return Evaluation(d["expected_reward"], tuple(Outcome._from(o) for o in d["outcomes"]),
                      tuple(Outcome._from(o) for o in d["finishes"]))


# --- Simulation ----------------------------------------------------------------------------

def _z_score(mean: float, exact: float, standard_error: float) -> float:
    """(mean - exact) / se, as `hedge simulate` prints it; 0 or +-inf when se is 0, NaN
    (undefined) when any of them is (one trial, none, or no exact value)."""
    if math.isnan(mean) or math.isnan(exact) or math.isnan(standard_error):
        return math.nan
    if standard_error > 0.0:
        return (mean - exact) / standard_error
    difference = mean - exact
    if abs(difference) <= 1e-9 * max(1.0, abs(exact)):
        return 0.0
    return math.copysign(math.inf, difference)


@dataclass(frozen=True)
class SimulationResult:
    """A Monte Carlo run of one policy against its exact expected reward (`hedge simulate`)."""
    scenario: str
    policy: str
    trials: int
    requested_trials: int
    seed: int
    mean: float
    standard_deviation: float
    standard_error: float
    ci95: Tuple[float, float]
    exact_expected_reward: float
    z: float
    termination: str
    message: str
    num_threads: int = 0
    seconds: float = 0.0
    trials_per_second: float = 0.0
    running_average: Tuple[Tuple[int, float], ...] = field(default=(), repr=False)

    # The numbers that do not depend on how or where the run was done.
    _NUMBERS = ("scenario", "policy", "trials", "requested_trials", "seed", "mean",
                "standard_deviation", "standard_error", "ci95", "exact_expected_reward", "z",
                "termination", "running_average")

    @property
    def threads(self) -> int:
        """Deprecated: num_threads."""
        warnings.warn("SimulationResult.threads is deprecated; use num_threads", DeprecationWarning, 2)
        return self.num_threads

    def numbers(self) -> Dict[str, Any]:
        """Every field that must agree between two runs of the same work (not the timing)."""
        return {k: getattr(self, k) for k in self._NUMBERS}

    def to_record(self) -> Dict[str, Any]:
        record = asdict(self)
        record.pop("running_average")
        record["ci95_low"], record["ci95_high"] = record.pop("ci95")
        return record

    @staticmethod
    def _from(scenario: Scenario, policy_name: str, exact: float, d: Dict[str, Any]) -> "SimulationResult":
        return SimulationResult(
            scenario=scenario.name, policy=policy_name, trials=d["trials"],
            requested_trials=d["requested_trials"], seed=d["seed"], mean=d["mean"],
            standard_deviation=d["standard_deviation"], standard_error=d["standard_error"],
            ci95=tuple(d["ci95"]), exact_expected_reward=exact,
            z=_z_score(d["mean"], exact, d["standard_error"]), termination=d["termination"],
            message=d["message"], num_threads=d["threads"], seconds=d["seconds"],
            trials_per_second=d["trials_per_second"],
            running_average=tuple(tuple(p) for p in d["running_average"]))


def simulate(scenario: ScenarioLike, policy: PolicyLike = "plan", *, method: str = "exact",
             threads: Optional[int] = None, **options: Any) -> SimulationResult:
    """Simulates `policy` (a Plan, a Policy, or a name: "plan", "reactive", "fixed",
    "straight:ROBOT=DESTINATION") on `scenario` and scores it exactly. Options are
    Simulator::Options' fields: trials (1,000,000), seed (1), num_threads (0: every hardware
    thread; `threads` is its deprecated spelling), running_average_points (0 here), max_seconds
    (0: no limit) and progress (a callable (done, total), called about ten times a second; a
    falsy return other than None stops the run). Trial t's failures depend only on (seed, t):
    the numbers never depend on num_threads.

    method="approximate": the policy is decided online at every checkpoint of every trial (no
    belief tree, so any team size): "plan" is the approximate policy, "reactive" and "fixed"
    their online forms; exact_expected_reward is then NaN (not computed). The online
    simulator's own options (OnlineSimulator::Options: max_cached_decisions,
    reach_tolerance) are keywords too, for this method only."""
    if threads is not None:
        options["num_threads"] = _deprecated_threads(options.get("num_threads", 0), threads)
    options.setdefault("running_average_points", 0)
    online = {k: options.pop(k) for k in _hedge._online_simulator_option_names() if k in options}
    s = _as_scenario(scenario)
    if method == "approximate":
        name = _online_name(s, policy)
        d = _hedge._simulate_online(s, name, options, online)
        return SimulationResult._from(s, _hedge._online_policy_name(s, name), math.nan, d)
    if method != "exact":
        raise ValueError(f"hedge.simulate: method = {method!r}: must be 'exact' or 'approximate'")
    if online:
        raise TypeError(f"hedge.simulate: {', '.join(online)}: an option of the online simulator "
                        "(method='approximate'), not of method='exact'")
    p = _as_policy(s, policy)
    exact = _hedge._evaluate(s, p)["expected_reward"]
    return SimulationResult._from(s, p.name, exact, _hedge._simulate(s, p, options))


def _deprecated_threads(num_threads: int, threads: Optional[int]) -> int:
    if threads is None:
        return num_threads
    warnings.warn("threads= is deprecated; use num_threads=", DeprecationWarning, 3)
    return threads


def _online_name(scenario: Scenario, policy: Any) -> str:
    if not isinstance(policy, str):
        raise TypeError("method='approximate' takes a policy name ('plan', 'reactive', 'fixed'), "
                        f"not {type(policy).__name__}")
    return "approximate" if policy == "plan" else policy


@dataclass(frozen=True)
class Comparison:
    """`hedge compare`: the plan and the standard baselines, simulated with one seed."""
    scenario: str
    rows: Tuple[SimulationResult, ...]

    def gain_over_reactive(self, row: SimulationResult) -> float:
        reactive = builtins.next((r.exact_expected_reward for r in self.rows if r.policy == "reactive"), 0.0)
        return row.exact_expected_reward - reactive

    def to_records(self) -> List[Dict[str, Any]]:
        return [{**r.to_record(), "gain_over_reactive": self.gain_over_reactive(r)} for r in self.rows]


def compare(scenario: ScenarioLike, *, trials: int = 1_000_000, seed: int = 1, num_threads: int = 0,
            threads: Optional[int] = None, **plan_options: Any) -> Comparison:
    """The plan against the baselines (reactive, fixed, straight:...), as `hedge compare`."""
    num_threads = _deprecated_threads(num_threads, threads)
    s = _as_scenario(scenario)
    planned = plan(s, **plan_options).policy
    # The plan is the toward baselines' extra start, and its limit theirs, as in `hedge compare`.
    limits = _planner_options(plan_options)
    policies = [planned] + [_hedge._baseline(s, n, planned, limits)
                            for n in _hedge._standard_baselines(s)]
    return Comparison(s.name, tuple(simulate(s, p, trials=trials, seed=seed, num_threads=num_threads)
                                    for p in policies))


# --- Figures -------------------------------------------------------------------------------

_ROUTES = ("auto", "each", "per-destination")
_LAYOUTS = ("auto", "single", "per-robot")


def render(plan: Plan, path: Union[str, "os.PathLike[str]"], *, width: int = 900, height: int = 700,
           font_scale: float = 1.0, title: Optional[str] = None, show_hyperbola: bool = True,
           show_reach_circles: bool = True, min_probability: float = 0.0,
           max_route_labels: int = 24, label_every: int = 0, routes: str = "auto",
           min_route_probability: float = 0.01, layout: str = "auto") -> str:
    """Draws the plan figure (as `hedge render`, with its options: docs/figures.md) to an .svg,
    .png or .pdf file, written atomically; returns the path. `title=None` is the scenario's
    name and expected reward, `""` no title. `routes` is "auto", "each" or "per-destination",
    `layout` "auto", "single" or "per-robot". Options out of range raise ValueError naming them
    (e.g. a width under 480 x font_scale)."""
    path = os.fspath(path)
    if routes not in _ROUTES:
        raise ValueError(f"render: routes = {routes!r} must be one of {', '.join(_ROUTES)}")
    if layout not in _LAYOUTS:
        raise ValueError(f"render: layout = {layout!r} must be one of {', '.join(_LAYOUTS)}")
    _hedge._render(plan, path, dict(
        width=width, height=height, font_scale=font_scale, title=title,
        show_hyperbola=show_hyperbola, show_reach_circles=show_reach_circles,
        min_probability=min_probability, max_route_labels=max_route_labels,
        label_every=label_every, routes=routes, min_route_probability=min_route_probability,
        layout=layout))
    return path


# --- Checkpoint schedules (when the library has include/hedge/schedule.h) -------------------

@dataclass(frozen=True)
class ScheduleResult:
    """`hedge schedule`: the best checkpoint times and what each schedule is worth."""
    scenario: str
    checkpoints: Tuple[float, ...]
    expected_reward: float
    horizon: float
    best_count: int
    evenly_spaced: Dict[str, Any]
    given: Optional[Dict[str, Any]]
    by_count: Tuple[Dict[str, Any], ...]
    landscape: Tuple[Tuple[float, float], ...]
    termination: str
    message: str
    evaluations: int
    seconds: float = 0.0
    plan: Optional[Plan] = field(default=None, repr=False, compare=False)

    def numbers(self) -> Dict[str, Any]:
        """Every field that must agree between two runs of the same search (not the timing)."""
        return {k: getattr(self, k) for k in ("scenario", "checkpoints", "expected_reward",
                                              "horizon", "best_count", "evenly_spaced", "given",
                                              "by_count", "landscape", "termination", "evaluations")}

    def to_record(self) -> Dict[str, Any]:
        return {"scenario": self.scenario, "checkpoints": list(self.checkpoints),
                "expected_reward": self.expected_reward, "best_count": self.best_count,
                "evenly_spaced_expected_reward": self.evenly_spaced["expected_reward"],
                "termination": self.termination, "evaluations": self.evaluations,
                "seconds": self.seconds}


def schedule(scenario: ScenarioLike, checkpoints: Optional[int] = None, *,
             planner: Optional[Dict[str, Any]] = None, **options: Any) -> ScheduleResult:
    """Chooses when to communicate: the best `checkpoints` = K checkpoint times (the last,
    the horizon, fixed), as `hedge schedule --checkpoints K`; or max_checkpoints=K with
    cost=C for the best count. Other options are ScheduleOptimizer::Options' fields
    (horizon, min_gap, max_seconds, max_evaluations, threads, ...); `planner` holds
    hedge.plan's options for every inner plan. Ctrl-C cancels the search."""
    s = _as_scenario(scenario)
    if checkpoints is not None:
        options["checkpoints"] = checkpoints
    d = _hedge._schedule(s, options, planner or {})
    return ScheduleResult(
        scenario=s.name, checkpoints=tuple(d["best"]["checkpoints"]),
        expected_reward=d["best"]["expected_reward"], horizon=d["horizon"],
        best_count=d["best_count"], evenly_spaced=d["evenly_spaced"], given=d["given"],
        by_count=tuple(d["by_count"]), landscape=tuple(tuple(p) for p in d["landscape"]),
        termination=d["termination"], message=d["message"], evaluations=d["evaluations"],
        seconds=d["seconds"], plan=d["plan"])

__all__ += ["ScheduleResult", "schedule"]


# --- Parameter sweeps (`hedge sweep`) ------------------------------------------------------

@dataclass(frozen=True)
class SweepPoint:
    """One swept value: the plan's expected reward and where the watched robot is sent at time 0
    (in the scenario's frame: (lat, lon) in a geodetic one; None when the root is not a
    decision node)."""
    parameter: float
    expected_reward: float
    first_waypoint: Optional[Tuple[float, float]]


@dataclass(frozen=True)
class SweepJump:
    """The watched robot's first waypoint leaps from `before` to `after` between `low` and
    `high` (bisected); `parameter` = (low + high) / 2, `distance` in the plane (metres in a
    geodetic frame)."""
    parameter: float
    low: float
    high: float
    before: Tuple[float, float]
    after: Tuple[float, float]
    distance: float


@dataclass(frozen=True)
class SweepResult:
    """`hedge sweep`: the scenario re-planned at every value of a range, and the jumps of a
    robot's first waypoint (the thesis' Figure 13)."""
    scenario: str
    parameter: str
    target: Union[str, int]        # the robot or destination by name; J for a checkpoint sweep
    watched: str
    range: Tuple[float, float, int]
    points: Tuple[SweepPoint, ...]
    jumps: Tuple[SweepJump, ...]
    bisected_steps: int
    stopped: str                   # "none" when the sweep ran to its end
    options: Dict[str, Any] = field(repr=False)
    seconds: float = 0.0
    csv: str = field(default="", repr=False)   # the text `hedge sweep` prints (its CSV)

    @property
    def parameters(self) -> np.ndarray:
        return np.array([p.parameter for p in self.points])

    @property
    def expected_rewards(self) -> np.ndarray:
        return np.array([p.expected_reward for p in self.points])

    @property
    def first_waypoints(self) -> np.ndarray:
        """first_waypoints[i] = the watched robot's first waypoint at points[i], NaN for none."""
        nan = (math.nan, math.nan)
        return np.array([p.first_waypoint or nan for p in self.points]).reshape(-1, 2)

    def numbers(self) -> Dict[str, Any]:
        """Every field that must agree between two runs of the same sweep (not the timing)."""
        return {k: getattr(self, k) for k in ("scenario", "parameter", "target", "watched",
                                              "range", "points", "jumps", "bisected_steps",
                                              "stopped")}

    def to_record(self) -> Dict[str, Any]:
        first = self.jumps[0] if self.jumps else None
        return {"parameter": self.parameter, "target": self.target, "watched": self.watched,
                "points": len(self.points), "jumps": len(self.jumps),
                "first_jump": first.parameter if first else math.nan,
                "first_jump_distance": first.distance if first else math.nan,
                "bisected_steps": self.bisected_steps, "stopped": self.stopped,
                "seconds": self.seconds}


def sweep(scenario: ScenarioLike, parameter: str, target: Union[str, int, None] = None,
          range: Any = None, *, planner: Optional[Dict[str, Any]] = None,  # noqa: A002
          max_seconds: float = 0.0, **options: Any) -> SweepResult:
    """Re-plans `scenario` at `range` = (low, high, count) (or "LO:HI:N") values of
    `parameter`, as `hedge sweep`: "survival" or "failure_rate" of the robot `target`,
    "reward" of the destination `target`, or "checkpoint" J = `target` (an int). Other options
    are SweepSpec's fields (watched, jump_bisections, spike_factor, min_survival); `planner`
    holds hedge.plan's options for every plan. `max_seconds` (0: none) stops the whole sweep
    there with the values planned so far (`stopped` "deadline"), as `hedge sweep
    --max-seconds`. Ctrl-C ends the sweep (KeyboardInterrupt)."""
    s = _as_scenario(scenario)
    options["parameter"] = parameter
    if target is not None:
        if parameter == "checkpoint" and isinstance(target, (int, np.integer)) \
                and not isinstance(target, bool):
            options["checkpoint"] = int(target)
        else:
            options["target"] = target
    if range is not None:
        options["range"] = range
    d = _hedge._sweep(s, options, planner or {}, float(max_seconds))
    return SweepResult(
        scenario=s.name, parameter=d["options"]["parameter"], target=d["target"],
        watched=d["watched"], range=tuple(d["options"]["range"]),
        points=tuple(SweepPoint(p, e, None if w is None else tuple(w)) for p, e, w in d["points"]),
        jumps=tuple(SweepJump(j["parameter"], j["low"], j["high"], tuple(j["before"]),
                              tuple(j["after"]), j["distance"]) for j in d["jumps"]),
        bisected_steps=d["bisected_steps"], stopped=d["stopped"], options=d["options"],
        seconds=d["seconds"], csv=d["csv"])


__all__ += ["SweepJump", "SweepPoint", "SweepResult", "sweep"]


# --- The mission at execution time ---------------------------------------------------------

@dataclass(frozen=True)
class MissionState:
    """What the team knows at checkpoint tau_j (docs/model.md "The policy at execution time"),
    by name: the robots alive and unfinished (None: every robot, at checkpoint 0 only), the
    finished ones {robot: destination}, the closed destinations (a finished robot's is closed
    anyway) and the alive robots' positions {robot: (x, y)}, in the scenario's frame ((lat, lon)
    in a geodetic one, as `hedge next --position`; default: the plan's, or the starts at
    checkpoint 0). A dict with these keys is accepted wherever a state is."""
    checkpoint: int = 0
    alive: Optional[Tuple[str, ...]] = None
    finished: Dict[str, str] = field(default_factory=dict)
    closed: Tuple[str, ...] = ()
    positions: Dict[str, Tuple[float, float]] = field(default_factory=dict)


@dataclass(frozen=True)
class Orders:
    """Every alive robot's order until the next checkpoint, as `hedge next --json` prints
    them: orders[robot] = {"kind": "waypoint", "position": (x, y)} (in the scenario's frame:
    (lat, lon) in a geodetic one), {"kind": "finish" or
    "destination", "destination": name} or {"kind": "idle"}; expected_reward is the expected
    counted reward still to come under the method's policy."""
    checkpoint: int
    time: float
    expected_reward: float
    method: str
    orders: Dict[str, Dict[str, Any]]


@dataclass(frozen=True)
class RemainingMission:
    """The rest of the mission from a state, a scenario of its own (None when nothing remains:
    nobody alive or nothing open). Its robot r is the original robot robots[r], its
    destination d the original destinations[d] (indices); its times start at time_offset =
    tau_j, its checkpoint i is the original checkpoint i + checkpoint_offset, and its rewards
    are M_d - c tau_j."""
    scenario: Optional[Scenario]
    robots: Tuple[int, ...]
    destinations: Tuple[int, ...]
    time_offset: float
    checkpoint_offset: int


def _index_of(items: Sequence[Any], name: str, what: str, kind: str) -> int:
    names = [item.name for item in items]
    if name in names:
        return names.index(name)
    raise ScenarioError(f"{what}: unknown {kind} {name!r} (the scenario has {', '.join(names)})")


def _resolve_state(s: Scenario, state: Union[MissionState, Dict[str, Any]]):
    """The state's names as indices: (checkpoint, alive, finished, closed, positions, given)."""
    if isinstance(state, dict):
        state = MissionState(**state)
    if not isinstance(state, MissionState):
        raise TypeError(f"expected a hedge.MissionState or a dict, not {type(state).__name__}")
    robots, destinations = list(s.robots), list(s.destinations)
    if state.alive is None:
        if state.checkpoint != 0:
            raise ScenarioError(f"alive: must be given at checkpoint {state.checkpoint}")
        alive = list(range(len(robots)))
    else:
        alive = sorted(_index_of(robots, name, "alive", "robot") for name in state.alive)
    finished = sorted((_index_of(robots, r, "finished", "robot"),
                       _index_of(destinations, d, "finished", "destination"))
                      for r, d in state.finished.items())
    closed = {_index_of(destinations, d, "closed", "destination") for d in state.closed}
    closed |= {d for _, d in finished}
    positions = [np.asarray(r.start, dtype=float) for r in robots]
    given = [False] * len(robots)
    for name, point in state.positions.items():
        i = _index_of(robots, name, "positions", "robot")
        if i not in alive:
            raise ScenarioError(f"positions: {name} is not alive (only alive robots have positions)")
        x, y = point
        # Given in the scenario's frame ([lat, lon] in a geodetic one), as `hedge next
        # --position`; the library works in the plane.
        try:
            positions[i] = s.frame.to_plane(np.array([float(x), float(y)]))
        except ValueError as e:
            raise ScenarioError(f"positions: {name} = {e}") from None
        given[i] = True
    return state.checkpoint, alive, finished, sorted(closed), positions, given


def _orders_from(s: Scenario, alive: Sequence[int], d: Dict[str, Any]) -> Orders:
    by_robot: Dict[str, Dict[str, Any]] = {}
    for i in alive:
        kind, position, destination = d["orders"][i]
        entry: Dict[str, Any] = {"kind": kind}
        if kind == "waypoint":
            entry["position"] = tuple(position)
        elif destination >= 0:
            entry["destination"] = s.destinations[destination].name
        by_robot[s.robots[i].name] = entry
    return Orders(d["checkpoint"], d["time"], d["expected_reward"], d["method"], by_robot)


def _plan_next(self: Plan, state: Union[MissionState, Dict[str, Any]], *,
               position_tolerance: float = 1e-6) -> Orders:
    """The plan's orders at `state` (as `hedge next --plan`): raises ScenarioError naming what
    differs for a state or positions the plan cannot reach. Positions not given are the plan's."""
    checkpoint, alive, finished, closed, positions, given = _resolve_state(self.scenario, state)
    d = _hedge._next_plan(self, checkpoint, alive, finished, closed, positions, given,
                          position_tolerance)
    return _orders_from(self.scenario, alive, d)


Plan.next = _plan_next


def next(scenario: ScenarioLike, state: Union[MissionState, Dict[str, Any]],  # noqa: A001
         **options: Any) -> Orders:
    """The orders at `state` by planning the rest of the mission exactly (as `hedge next`
    without --plan, method "exact"): every alive robot's position is needed after checkpoint
    0. Options are hedge.plan's."""
    s = _as_scenario(scenario)
    checkpoint, alive, finished, closed, positions, given = _resolve_state(s, state)
    if checkpoint > 0:
        for i in alive:
            if not given[i]:
                raise ScenarioError(f"positions: {s.robots[i].name}'s position is needed at "
                                    f"checkpoint {checkpoint} (without a plan)")
    d = _hedge._next_exact(s, checkpoint, alive, finished, closed, positions, options)
    return _orders_from(s, alive, d)


def remaining(scenario: ScenarioLike, state: Union[MissionState, Dict[str, Any]]) -> RemainingMission:
    """The remaining mission from `state` (as `hedge next --remaining-scenario`): edit its
    scenario (a changed reward, a new destination) and plan it."""
    s = _as_scenario(scenario)
    checkpoint, alive, finished, closed, positions, _ = _resolve_state(s, state)
    rest, robots, destinations, offset, checkpoint_offset = _hedge._remaining(
        s, checkpoint, alive, finished, closed, positions)
    return RemainingMission(rest, tuple(robots), tuple(destinations), offset, checkpoint_offset)


__all__ += ["MissionState", "Orders", "RemainingMission", "next", "remaining"]

# The project version (CMakeLists.txt's project(), through include/hedge/version.h).
__version__ = _hedge.__version__

# `import hedge` gives hedge.campaign too (it needs nothing beyond the standard library until a
# Dask client is passed in).
from . import campaign  # noqa: E402  (needs everything above)

__all__ += ["campaign"]
