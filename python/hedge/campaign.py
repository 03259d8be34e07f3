"""hedge.campaign: many plans and Monte Carlo runs at once, on local processes or a Dask cluster.

    from hedge import campaign
    cases = campaign.grid(scenario, {"robots[0].failure_rate": [0.05, 0.1, 0.2]})
    plans = campaign.plan_many(cases)                          # a process pool over the cores
    sweeps = campaign.sweep_many(cases, "survival", "r2", (0, 1, 51))   # hedge.sweep of each
    runs = campaign.simulate_many(cases, trials=10**7, client=dask_client)   # a Dask cluster
    runs.to_records()                                          # rows for a table (pandas, csv)

Every task is deterministic: one task plans one scenario; a simulation of (scenario, seed) is
split into shares of the simulator's fixed blocks of trials, and the shares combine to exactly
the numbers of one `hedge.simulate` run on one machine. Results come back in input order and
equal a serial run's (apart from timings).

An error names the item ("scenarios[2] (bad.yaml): ..."). With errors="raise" (the default)
the first failed item's error is raised; with errors="record" a failed item comes back in its
place as a `Failure` (its index, parameters, error type and message) and the rest still run.
"""

from __future__ import annotations

import concurrent.futures
import copy
import itertools
import math
import multiprocessing
import os
import re
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, Iterable, List, Optional, Sequence, Tuple, Union

from . import _hedge
from . import (Plan, Policy, Scenario, SimulationResult, _as_scenario, plan, policy as _policy)

__all__ = ["Case", "Failure", "Results", "grid", "plan_many", "simulate_many"]

_MAX_TRIALS = _hedge._max_trials


@dataclass(frozen=True)
class Case:
    """One scenario of a campaign, with the parameters that made it (for the records)."""
    scenario: Scenario
    params: Dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Failure:
    """An item that failed in a campaign run with errors="record", in the item's place."""
    index: int                     # the item's position in the input
    params: Dict[str, Any]         # its parameters (the file, the grid point), as a Case's
    error: str                     # the exception's type name ("ScenarioError", "OSError", ...)
    message: str                   # "scenarios[INDEX] (FILE): the exception's message"


_ERRORS = ("raise", "record")


def _check_errors(errors: str) -> None:
    if errors not in _ERRORS:
        raise ValueError(f"errors = {errors!r}: must be 'raise' or 'record'")


def _named(error: BaseException, where: str) -> BaseException:
    """`error` again, its message prefixed with the item it came from (and its problems too)."""
    try:
        named = type(error)(f"{where}: {error}")
    except Exception:  # an exception type that takes other arguments
        named = RuntimeError(f"{where}: {type(error).__name__}: {error}")
    if hasattr(error, "problems"):
        named.problems = [f"{where}: {p}" for p in error.problems]
    return named


def _where(index: int, item: Any) -> str:
    if isinstance(item, (str, os.PathLike)):
        return f"scenarios[{index}] ({os.fspath(item)})"
    if isinstance(item, Case) and "file" in item.params:
        return f"scenarios[{index}] ({item.params['file']})"
    return f"scenarios[{index}]"


_PATH_PART = re.compile(r"([A-Za-z_]+)(?:\[(\d+)\])?$")


def _set_path(data: Dict[str, Any], path: str, value: Any) -> None:
    """Sets `path` ("time_cost", "robots[1].failure_rate", "destinations[0].position") in the
    scenario's dict; the names are the YAML file's, as in error messages."""
    parts = path.split(".")
    target: Any = data
    for i, part in enumerate(parts):
        m = _PATH_PART.match(part)
        if not m:
            raise KeyError(f"grid parameter {path!r}: cannot read {part!r}")
        key, index = m.group(1), m.group(2)
        last = i == len(parts) - 1
        if key not in target:
            raise KeyError(f"grid parameter {path!r}: the scenario has no {key!r}")
        if index is None:
            if last:
                target[key] = value
            else:
                target = target[key]
            continue
        items = target[key]
        if int(index) >= len(items):
            raise KeyError(f"grid parameter {path!r}: {key} has only {len(items)} entries")
        if last:
            items[int(index)] = value
        else:
            target = items[int(index)]


def grid(scenario: Union[Scenario, str, "os.PathLike[str]"],
         axes: Dict[str, Sequence[Any]]) -> List[Case]:
    """Every combination of the values in `axes` (the first axis varies slowest), each applied
    to a copy of `scenario` by its field path: {"robots[0].failure_rate": [0.1, 0.2],
    "time_cost": [0.5, 1.0]}. Each scenario is validated (ScenarioError on a bad value)."""
    base = _as_scenario(scenario).to_dict()
    names = list(axes)
    cases = []
    for values in itertools.product(*(list(axes[n]) for n in names)):
        data = copy.deepcopy(base)
        for name, value in zip(names, values):
            _set_path(data, name, value)
        params = dict(zip(names, values))
        cases.append(Case(Scenario.from_dict(data, f"grid point {params}"), params))
    return cases


def _cases(scenarios: Any, errors: str = "raise") -> List[Union[Case, Failure]]:
    """The items as Cases; an item that cannot be read raises, named, or (errors="record")
    becomes a Failure in its place."""
    _check_errors(errors)
    if isinstance(scenarios, (Scenario, Case, str, os.PathLike)):
        scenarios = [scenarios]
    cases: List[Union[Case, Failure]] = []
    for index, item in enumerate(scenarios):
        params = {"file": os.fspath(item)} if isinstance(item, (str, os.PathLike)) else {}
        try:
            cases.append(item if isinstance(item, Case) else Case(_as_scenario(item), params))
        except Exception as error:
            named = _named(error, _where(index, item))
            if errors == "raise":
                raise named from error
            cases.append(Failure(index, params, type(error).__name__, str(named)))
    return cases


class _TaskError:
    """What a task returns instead of raising: the exception travels back to be named."""

    def __init__(self, error: BaseException):
        self.error = error


def _guarded(fn: Callable[..., Any], *args: Any) -> Any:
    try:
        return fn(*args)
    except Exception as error:
        return _TaskError(error)


def _failed(task: _TaskError, index: int, case: Union[Case, Failure], errors: str) -> Failure:
    """The error of item `index`, named: raised (errors="raise") or returned as its Failure."""
    named = _named(task.error, _where(index, case))
    if errors == "raise":
        raise named from task.error
    return Failure(index, case.params, type(task.error).__name__, str(named))


def _settle(results: List[Any], cases: Sequence[Union[Case, Failure]], errors: str) -> List[Any]:
    """Per item: its result, or its error named (raised, or recorded as a Failure)."""
    return [_failed(r, i, c, errors) if isinstance(r, _TaskError) else r
            for i, (r, c) in enumerate(zip(results, cases))]


class Results(list):
    """The campaign's results in input order (a list), with each input's parameters."""

    def __init__(self, items: Iterable[Any], cases: Sequence[Case], seeds: Sequence[Optional[int]]):
        super().__init__(items)
        self.cases = list(cases)
        self.seeds = list(seeds)

    def to_records(self) -> List[Dict[str, Any]]:
        """One row (a flat dict) per result: its parameters, then its numbers."""
        rows = []
        for result, case in zip(self, self.cases):
            if isinstance(result, Failure):
                rows.append({**result.params, "error": result.error, "message": result.message})
                continue
            row: Dict[str, Any] = {"scenario": case.scenario.name, **case.params}
            if isinstance(result, Plan):
                s = result.summary
                row.update(expected_reward=result.expected_reward, termination=s.termination,
                           decision_nodes=s.num_decision_nodes, starts=s.num_starts,
                           iterations=s.iterations, total_seconds=s.total_seconds)
            else:
                row.update(result.to_record())
            rows.append(row)
        return rows


# --- Running tasks -------------------------------------------------------------------------

def _is_dask(client: Any) -> bool:
    return hasattr(client, "submit") and hasattr(client, "gather") and hasattr(client, "scatter")


def _workers(client: Any, max_workers: Optional[int]) -> int:
    if client is None:
        return max_workers or os.cpu_count() or 1
    if _is_dask(client):
        return max(1, sum(client.nthreads().values()))
    return getattr(client, "_max_workers", None) or os.cpu_count() or 1


def _run(fn: Callable[..., Any], tasks: List[Tuple[Any, ...]], client: Any,
         max_workers: Optional[int]) -> List[Any]:
    """fn(*task) for every task, results in task order: on a local process pool (client None),
    a concurrent.futures executor, or a dask.distributed Client."""
    if not tasks:
        return []
    if client is None:
        workers = min(len(tasks), _workers(None, max_workers))
        if workers <= 1:
            return [fn(*t) for t in tasks]
        # forkserver: the parent may hold threads (the planner's, Dask's), which fork would copy
        # in whatever state they are in.
        context = multiprocessing.get_context("forkserver")
        with concurrent.futures.ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
            return [f.result() for f in [pool.submit(fn, *t) for t in tasks]]
    if _is_dask(client):
        futures = [client.submit(fn, *t, pure=False) for t in tasks]
        return client.gather(futures)
    if isinstance(client, concurrent.futures.Executor):
        return [f.result() for f in [client.submit(fn, *t) for t in tasks]]
    raise TypeError(f"client must be None, a concurrent.futures.Executor or a dask.distributed "
                    f"Client, not {type(client).__name__}")


def _plan_task(scenario: Scenario, options: Dict[str, Any]) -> Plan:
    return plan(scenario, **options)


def _share_task(scenario: Scenario, policy: Policy, trials: int, seed: int,
                running_average_points: int, first_block: int, end_block: int) -> tuple:
    start = time.perf_counter()
    state = _hedge._run_share(scenario, policy, trials, seed, running_average_points, first_block,
                              end_block)
    return state, time.perf_counter() - start


# --- Campaigns -----------------------------------------------------------------------------

def _run_items(fn: Callable[..., Any], cases: List[Union[Case, Failure]], args: Tuple[Any, ...],
               client: Any, max_workers: Optional[int], errors: str) -> List[Any]:
    """fn(case.scenario, *args) for every readable item, one task each; Failures stay in place."""
    live = [i for i, c in enumerate(cases) if isinstance(c, Case)]
    done = _run(_guarded, [(fn, cases[i].scenario, *args) for i in live], client, max_workers)
    results: List[Any] = list(cases)
    for i, result in zip(live, done):
        results[i] = result
    return _settle(results, cases, errors)


def plan_many(scenarios: Any, *, client: Any = None, max_workers: Optional[int] = None,
              errors: str = "raise", **options: Any) -> Results:
    """hedge.plan for every scenario (files, Scenario objects, Cases from grid()), one task
    each; `options` as hedge.plan's. Returns the Plans in input order (errors: module text)."""
    cases = _cases(scenarios, errors)
    plans = _run_items(_plan_task, cases, (options,), client, max_workers, errors)
    return Results(plans, cases, [None] * len(cases))


def _split(num_blocks: int, shares: int) -> List[Tuple[int, int]]:
    shares = max(1, min(shares, num_blocks))
    bounds = [num_blocks * i // shares for i in range(shares + 1)]
    return [(bounds[i], bounds[i + 1]) for i in range(shares)]


def _online_share_task(scenario: Scenario, policy: str, seed: int, first: int, end: int,
                       options: Dict[str, Any]) -> Tuple[List[float], float]:
    # One thread per task: the cluster's workers are the parallelism.
    start = time.perf_counter()
    rewards = _hedge._online_rewards(scenario, policy, seed, first, end, 1, options)
    return rewards, time.perf_counter() - start


def _timed(summary: Dict[str, Any], share_seconds: Sequence[float]) -> None:
    """A combined run's timings: `seconds` is the worker time its shares took, summed (what one
    worker alone would have taken), `threads` the number of shares it ran as."""
    seconds = sum(share_seconds)
    summary["seconds"] = seconds
    summary["trials_per_second"] = summary["trials"] / seconds if seconds > 0 else 0.0
    summary["threads"] = len(share_seconds)


def _simulate_many_online(cases: List[Union[Case, Failure]], policy: Any, trials: int,
                          seed_list: List[int], shares: Optional[int], running_average_points: int,
                          client: Any, max_workers: Optional[int], errors: str,
                          online_options: Dict[str, Any]) -> Results:
    if not isinstance(policy, str):
        raise TypeError("method='approximate' takes a policy name ('plan', 'reactive', 'fixed'), "
                        f"not {type(policy).__name__}")
    name = "approximate" if policy == "plan" else policy
    if not 1 <= trials <= _MAX_TRIALS:
        raise ValueError(f"hedge.simulate: trials = {trials}: must be between 1 and {_MAX_TRIALS}")
    # Shares of trials (an online trial costs decisions, so finer than the simulator's blocks):
    # each is the rewards of its trials, in order; all of them in order are the run's.
    ranges = _split(trials, shares or _workers(client, max_workers))
    tasks, runs = _share_tasks(
        cases, seed_list, ranges, lambda c, seed, first, end: (
            _online_share_task, cases[c].scenario, name, seed, first, end, online_options))
    parts = _run(_guarded, tasks, client, max_workers)

    def summarise(c: int, seed: int, payloads: List[List[float]]) -> Dict[str, Any]:
        rewards = [r for part in payloads for r in part]
        return _hedge._online_summary(trials, seed, running_average_points, rewards)

    def result(c: int, summary: Dict[str, Any]) -> SimulationResult:
        scenario = cases[c].scenario
        return SimulationResult._from(scenario, _hedge._online_policy_name(scenario, name),
                                      math.nan, summary)

    return _runs_results(runs, cases, cases, parts, summarise, result, errors)


def simulate_many(scenarios: Any, policy: Any = "plan", *, trials: int = 1_000_000,
                  seeds: Union[int, Sequence[int]] = 1, shares: Optional[int] = None,
                  running_average_points: int = 0, client: Any = None,
                  max_workers: Optional[int] = None,
                  plan_options: Optional[Dict[str, Any]] = None,
                  method: str = "exact", errors: str = "raise",
                  online_options: Optional[Dict[str, Any]] = None) -> Results:
    """hedge.simulate for every scenario and seed (one result per (scenario, seed), scenarios
    outer). `policy` is a name ("plan": each scenario is planned first, one task each;
    "reactive", "fixed", "straight:R=D"), or a Plan or Policy used for every scenario. Each run
    is split into `shares` tasks (default: one per worker) of the simulator's blocks of trials;
    the shares combine to exactly `hedge.simulate(scenario, policy, trials=, seed=)`.

    method="approximate": the policy decided online at every checkpoint of every trial
    ("plan": the approximate policy; "reactive", "fixed"), in shares of trials that combine to
    exactly `hedge.simulate(scenario, policy, trials=, seed=, method="approximate")`;
    `online_options` holds the online simulator's (max_cached_decisions, reach_tolerance).

    errors: as the module text says; an item that fails (to load, to plan, to simulate) gives
    one Failure per seed in its place."""
    cases = _cases(scenarios, errors)
    seed_list = [seeds] if isinstance(seeds, int) else list(seeds)
    if method == "approximate":
        return _simulate_many_online(cases, policy, trials, seed_list, shares,
                                     running_average_points, client, max_workers, errors,
                                     online_options or {})
    if method != "exact":
        raise ValueError(f"simulate_many: method = {method!r}: must be 'exact' or 'approximate'")
    if isinstance(policy, (Plan, Policy)):
        one = policy.policy if isinstance(policy, Plan) else policy
        policies = [one if isinstance(c, Case) else c for c in cases]
    elif policy == "plan":
        plans = _run_items(_plan_task, cases, (plan_options or {},), client, max_workers, errors)
        policies = [p.policy if isinstance(p, Plan) else p for p in plans]
    elif isinstance(policy, str):
        policies = _settle([_guarded(_policy, c.scenario, policy) if isinstance(c, Case) else c
                            for c in cases], cases, errors)
    else:
        raise TypeError(f"policy must be a name, a hedge.Plan or a hedge.Policy, not {type(policy).__name__}")
    # Refused here, with the simulator's message, before any task is sent.
    if not 1 <= trials <= _MAX_TRIALS:
        raise ValueError(f"hedge.simulate: trials = {trials}: must be between 1 and {_MAX_TRIALS}")
    ranges = _split(_hedge._num_blocks(trials), shares or _workers(client, max_workers))
    sent: List[Any] = policies
    if _is_dask(client):
        # Each policy travels to the cluster once, not once per share.
        sent = [p if isinstance(p, Failure) else client.scatter(p, broadcast=False) for p in policies]
    tasks, runs = _share_tasks(
        policies, seed_list, ranges, lambda c, seed, first, end: (
            _share_task, cases[c].scenario, sent[c], trials, seed, running_average_points,
            first, end))
    states = _run(_guarded, tasks, client, max_workers)

    def summarise(c: int, seed: int, payloads: List[tuple]) -> Dict[str, Any]:
        return _hedge._combine_shares(trials, seed, running_average_points, payloads)

    def result(c: int, summary: Dict[str, Any]) -> SimulationResult:
        scenario, p = cases[c].scenario, policies[c]
        exact = _hedge._evaluate(scenario, p)["expected_reward"]
        return SimulationResult._from(scenario, p.name, exact, summary)

    return _runs_results(runs, cases, policies, states, summarise, result, errors)


def _share_tasks(items: Sequence[Any], seed_list: Sequence[int], ranges: List[Tuple[int, int]],
                 make_task: Callable[[int, int, int, int], Tuple[Any, ...]]):
    """The tasks of every (item, seed) run, items outer: make_task(item, seed, first, end) for
    each share's range; an item that already failed (a Failure) gets none. Also each run's
    (item, seed, its first task, its number of tasks), for _runs_results."""
    tasks: List[Tuple[Any, ...]] = []
    runs: List[Tuple[int, int, int, int]] = []
    for c, item in enumerate(items):
        live = not isinstance(item, Failure)
        for seed in seed_list:
            runs.append((c, seed, len(tasks), len(ranges) if live else 0))
            if live:
                tasks.extend(make_task(c, seed, first, end) for first, end in ranges)
    return tasks, runs


def _runs_results(runs: List[Tuple[int, int, int, int]], cases: List[Union[Case, Failure]],
                  items: Sequence[Any], parts: List[Any],
                  summarise: Callable[[int, int, List[Any]], Dict[str, Any]],
                  result: Callable[[int, Dict[str, Any]], Any], errors: str) -> Results:
    """One result per (item, seed) run from its shares' (payload, seconds): a failed item
    (`items[c]` a Failure) stays failed and a failed share fails its run; else
    result(item, summary) with summary = summarise(item, seed, payloads) and its timings."""
    results, run_cases, run_seeds = [], [], []
    for c, seed, begin, count in runs:
        shares = parts[begin:begin + count]
        if isinstance(items[c], Failure):
            outcome = items[c]
        elif failed := next((s for s in shares if isinstance(s, _TaskError)), None):
            outcome = _failed(failed, c, cases[c], errors)
        else:
            summary = summarise(c, seed, [payload for payload, _ in shares])
            _timed(summary, [seconds for _, seconds in shares])
            outcome = result(c, summary)
        results.append(outcome)
        run_cases.append(cases[c])
        run_seeds.append(seed)
    return Results(results, run_cases, run_seeds)


from . import schedule as _schedule

def _schedule_task(scenario: Scenario, options: Dict[str, Any]) -> Any:
    return _schedule(scenario, **options)

def schedule_many(scenarios: Any, *, client: Any = None, max_workers: Optional[int] = None,
                  errors: str = "raise", **options: Any) -> Results:
    """hedge.schedule for every scenario, one task each; `options` as hedge.schedule's
    (checkpoints=K, planner={...}, ...). Returns the ScheduleResults in input order (errors:
    module text)."""
    cases = _cases(scenarios, errors)
    results = _run_items(_schedule_task, cases, (options,), client, max_workers, errors)
    return Results(results, cases, [None] * len(cases))

__all__ += ["schedule_many"]


from . import sweep as _sweep


def _sweep_task(scenario: Scenario, parameter: str, target: Any, values: Any,
                options: Dict[str, Any]) -> Any:
    return _sweep(scenario, parameter, target, values, **options)


def sweep_many(scenarios: Any, parameter: str, target: Any = None, range: Any = None, *,  # noqa: A002
               client: Any = None, max_workers: Optional[int] = None, errors: str = "raise",
               **options: Any) -> Results:
    """hedge.sweep of every scenario over the same parameter, one task each; `parameter`,
    `target`, `range` and `options` (planner={...}, watched=, jump_bisections=, ...) as
    hedge.sweep's. Returns the SweepResults in input order (errors: module text); each
    result's `seconds` is the time its task took."""
    cases = _cases(scenarios, errors)
    results = _run_items(_sweep_task, cases, (parameter, target, range, options), client,
                         max_workers, errors)
    return Results(results, cases, [None] * len(cases))


__all__ += ["sweep_many"]
