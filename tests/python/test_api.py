"""hedge's Python API against the CLI on the shipped scenarios, and against independent checks
(the reach discs, the Monte Carlo simulator, the SVG's strokes)."""
import json
import math
import os
import pickle
import re
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import hedge
from hedge import _hedge
from conftest import ROOT, SCENARIOS, SMALL, run_cli, scenario_files, without_timings


@pytest.mark.parametrize("path", scenario_files(), ids=lambda p: p.stem)
def test_plan_matches_cli_json(path):
    _, out, _ = run_cli("plan", path, "--json")
    plan = hedge.plan(path)
    cli = without_timings(out)
    assert plan.expected_reward == cli["expected_reward"]
    assert without_timings(plan.to_json()) == cli
    # The numpy views hold the document's numbers, in the scenario's frame as the JSON writes
    # them (a geodetic frame's [lat, lon] too).
    for node, doc in zip(plan.nodes, cli["nodes"]):
        assert node.id == doc["id"] and node.kind == doc["kind"]
        for robot, xy in doc["positions"].items():
            assert node.positions[robot].tolist() == xy
        for robot, xy in doc.get("waypoints", {}).items():
            assert node.waypoints[robot].tolist() == xy
    assert [o.contribution for o in plan.outcomes] == [o["contribution"] for o in cli["outcomes"]]


@pytest.mark.parametrize("name", SMALL + ["early_finish.yaml"])
def test_waypoints_lie_in_their_reach_discs(name):
    # Independent of the planner: a robot moves at most speed * (tau_{j+1} - tau_j) per interval.
    s = hedge.load_scenario(SCENARIOS / name)
    plan = hedge.plan(s)
    taus = [0.0] + list(s.checkpoints)
    nodes = plan.nodes
    assert plan.waypoints.shape == (len(plan.decision_nodes), s.num_robots, 2)
    for k, node_id in enumerate(plan.decision_nodes):
        node = nodes[node_id]
        for i, robot in enumerate(s.robots):
            if robot.name not in node.alive:
                assert np.isnan(plan.waypoints[k, i]).all()
                continue
            reach = robot.speed * (taus[node.checkpoint + 1] - taus[node.checkpoint])
            step = np.linalg.norm(plan.waypoints[k, i] - plan.positions[node_id, i])
            assert step <= reach * (1 + 1e-9) + 1e-9
    segments = plan.segments()
    assert sum(len(v) for v in segments.values()) == sum(len(nodes[n].alive) for n in plan.decision_nodes)


def test_scenario_fields_dict_and_pickle_round_trip():
    s = hedge.load_scenario(SCENARIOS / "thesis_exp1.yaml")
    assert s.name == "thesis-experiment-1" and list(s.checkpoints) == [5.0]
    assert s.robots[0].name == "r1" and s.robots[0].start.tolist() == [0.0, 10.0]
    # survives 5 time units with probability 0.5 (the file): rate ln 2 / 5
    assert s.robots[0].failure_rate == pytest.approx(math.log(2) / 5, rel=1e-15)
    assert hedge.Scenario.from_dict(s.to_dict()) == s
    assert pickle.loads(pickle.dumps(s)) == s
    text = (SCENARIOS / "thesis_exp1.yaml").read_text()
    assert hedge.Scenario.from_yaml(text) == s
    s.robots[1].speed = 2.0  # robots are bound by reference
    assert s.to_dict()["robots"][1]["speed"] == 2.0
    assert hedge.Scenario.from_dict(s.to_dict()) == s
    s.checkpoints = [2.0, 5.0]
    assert s.num_checkpoints == 2


def test_failure_rate_schedules_in_python():
    # A constant rate is a float, a schedule the file's list of pieces (docs/python.md).
    s = hedge.load_scenario(SCENARIOS / "wear_out.yaml")
    assert s.robots[0].failure_rate == [{"until": 2.0, "rate": 0.25}, {"rate": 0.02}]
    assert s.to_dict()["robots"][1]["failure_rate"][1] == {"until": 5.0, "rate": 0.1}
    assert hedge.Scenario.from_dict(s.to_dict()) == s
    assert pickle.loads(pickle.dumps(s)) == s
    # Set from Python: a schedule, then a constant; the plan's value follows the integral.
    one = hedge.Scenario.from_dict({
        "checkpoints": [10.0, 30.0, 40.0],
        "robots": [{"name": "r1", "start": [0.0, 0.0], "failure_rate": 0.0}],
        "destinations": [{"name": "far", "position": [25.0, 0.0], "reward": 100.0}]})
    one.robots[0].failure_rate = [{"until": 20.0, "rate": 0.01}, {"rate": 0.05}]
    # Arrives at 25, reports at tau_2 = 30: (100 - 25) exp(-(0.01 * 20 + 0.05 * 10)).
    assert hedge.plan(one).expected_reward == pytest.approx(75 * math.exp(-0.7), rel=1e-12)
    one.robots[0].failure_rate = 0.02
    assert one.robots[0].failure_rate == 0.02
    assert hedge.plan(one).expected_reward == pytest.approx(75 * math.exp(-0.6), rel=1e-12)
    robot = hedge.Robot("r9", failure_rate=[{"until": 1.0, "rate": 0.5}, {"rate": 0.0}])
    assert robot.failure_rate[0] == {"until": 1.0, "rate": 0.5}
    with pytest.raises(ValueError, match=r"failure_rate\[0\]\.rate: missing"):
        one.robots[0].failure_rate = [{"until": 1.0}, {"rate": 0.1}]
    one.robots[0].failure_rate = [{"until": 30.0, "rate": 0.1}, {"until": 20.0, "rate": 0.1}, {"rate": 0.0}]
    with pytest.raises(hedge.ScenarioError,
                       match=r"robots\[0\]\.failure_rate\[1\]\.until = 20: must be greater than"):
        hedge.plan(one)


def _perturbed(value):
    """Every leaf moved away from where it was, staying valid (as scenario_fields_test.cc)."""
    if isinstance(value, bool):
        return not value
    if isinstance(value, float):
        return value * 1.25 + (0.125 if value == 0 else 0.0)
    if isinstance(value, str):
        return value + "x"
    if isinstance(value, dict) and value.get("type") == "plane":
        # The frame: Python keeps positions in the plane (a geodetic frame's round trip through
        # degrees is C++'s, tests/scenario_fields_test.cc).
        return value
    if isinstance(value, dict):
        return {k: _perturbed(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_perturbed(v) for v in value]
    raise TypeError(f"a scenario field of type {type(value).__name__}: teach this test its type")


def _assert_attributes_match(obj, mapping):
    for key, value in mapping.items():
        attr = getattr(obj, key)
        if isinstance(value, list) and value and isinstance(value[0], dict):
            assert len(attr) == len(value)
            for element, element_dict in zip(attr, value):
                _assert_attributes_match(element, element_dict)
        elif isinstance(value, dict):  # a record held by value (the frame)
            _assert_attributes_match(attr, value)
        elif isinstance(value, list):
            assert list(np.asarray(attr).tolist()) == value, key
        else:
            # Enumerations (the frame's type) compare by their name.
            assert attr == value or getattr(attr, "name", None) == value, key


def test_every_scenario_field_round_trips_through_dict_yaml_and_pickle():
    # to_dict walks the C++ field tables (src/model/scenario_fields.h), so a field added there
    # is changed and checked here without editing this test.
    base = hedge.load_scenario(SCENARIOS / "thesis_exp1.yaml").to_dict()
    data = _perturbed(base)
    s = hedge.Scenario.from_dict(data)  # through the YAML loader
    assert s.to_dict() == data
    _assert_attributes_match(s, data)
    assert pickle.loads(pickle.dumps(s)).to_dict() == data
    assert pickle.loads(pickle.dumps(s.robots[0])).name == data["robots"][0]["name"]
    # At least the keys of the file schema (docs/file-formats.md, "Scenario files").
    assert {"name", "time_cost", "checkpoints", "robots", "destinations",
            "robots_may_idle"} <= set(data)
    assert {"name", "start", "failure_rate", "speed"} <= set(data["robots"][0])


def test_plan_and_policy_pickle():
    plan = hedge.plan(SCENARIOS / "early_finish.yaml")
    copy = pickle.loads(pickle.dumps(plan))
    assert copy.to_json() == plan.to_json()
    assert copy.summary.full_report() == plan.summary.full_report()
    assert copy.summary.options == plan.summary.options
    assert plan.is_success and plan.summary.options["max_starts"] == 24
    assert hedge.plan(SCENARIOS / "thesis_exp1.yaml", max_starts=3).summary.options["max_starts"] == 3
    policy = pickle.loads(pickle.dumps(plan.policy))
    assert hedge.evaluate(plan.scenario, policy).expected_reward == plan.expected_reward


def test_simulate_matches_cli_and_the_exact_value():
    path = SCENARIOS / "thesis_exp2.yaml"
    for policy in ("plan", "reactive"):
        _, out, _ = run_cli("simulate", path, "--policy", policy, "--trials", 200000, "--seed", 5,
                            "--json")
        cli = json.loads(out)
        r = hedge.simulate(path, policy, trials=200000, seed=5, num_threads=1)
        for key in ("mean", "standard_error", "standard_deviation", "exact_expected_reward", "z",
                    "trials", "seed"):
            assert getattr(r, key) == cli[key], key
        assert list(r.ci95) == cli["ci95"] and r.policy == cli["policy"]
        # The simulator is the independent check of the exact value.
        assert abs(r.z) < 5


def test_simulate_does_not_depend_on_threads():
    s = hedge.load_scenario(SCENARIOS / "three_robots.yaml")
    p = hedge.policy(s, "reactive")
    one = hedge.simulate(s, p, trials=50000, seed=9, num_threads=1, running_average_points=20)
    two = hedge.simulate(s, p, trials=50000, seed=9, num_threads=2, running_average_points=20)
    assert one.numbers() == two.numbers()
    assert (one.num_threads, two.num_threads) == (1, 2)
    # The old spelling still works for one release, and says so.
    with pytest.warns(DeprecationWarning, match="num_threads"):
        old = hedge.simulate(s, p, trials=50000, seed=9, threads=2, running_average_points=20)
    assert old.num_threads == 2 and old.numbers() == two.numbers()
    with pytest.warns(DeprecationWarning, match="num_threads"):
        assert old.threads == 2


def test_evaluate_a_plan_on_changed_rates_agrees_with_simulation():
    s = hedge.load_scenario(SCENARIOS / "thesis_exp1.yaml")
    plan = hedge.plan(s)
    assert hedge.evaluate(s, plan).expected_reward == plan.expected_reward
    riskier = s.copy()
    riskier.robots[0].failure_rate = 0.3
    exact = hedge.evaluate(riskier, plan).expected_reward
    assert exact != plan.expected_reward
    run = hedge.simulate(riskier, plan, trials=400000, seed=3)
    assert run.exact_expected_reward == exact
    assert abs(run.mean - exact) < 5 * run.standard_error


def test_compare_rows_as_cli():
    path = SCENARIOS / "thesis_exp1.yaml"
    _, out, _ = run_cli("compare", path, "--trials", 20000, "--seed", 2, "--json")
    cli = json.loads(out)
    c = hedge.compare(path, trials=20000, seed=2)
    records = c.to_records()
    assert [r["policy"] for r in records] == [p["policy"] for p in cli["policies"]]
    for r, p in zip(records, cli["policies"]):
        assert r["exact_expected_reward"] == p["exact_expected_reward"]
        assert r["mean"] == p["mean"]
        assert r["gain_over_reactive"] == pytest.approx(p["gain_over_reactive"], abs=1e-12)


def test_render_draws_one_bevel_stroke_per_decision_move(tmp_path):
    plan = hedge.plan(SCENARIOS / "early_finish.yaml")
    out = hedge.render(plan, tmp_path / "plan.svg")
    svg = open(out).read()
    # render.h: every decision node's segment per alive robot is the only bevel-joined stroke.
    expected = sum(len(plan.nodes[n].alive) for n in plan.decision_nodes)
    assert svg.count("stroke-linejoin:bevel") == expected
    with pytest.raises(ValueError, match="extension"):
        hedge.render(plan, tmp_path / "plan.txt")
    assert not (tmp_path / "plan.txt").exists()


BAD = """\
checkpoints: [5]
robots:
  - {name: r1, start: [0, 0], speeed: 2, failure_rate: -1}
destinations: []
"""


def cli_errors(stderr, path=None):
    # The CLI names the file before each problem that does not already name it; the library's
    # messages are the rest.
    lines = [line.removeprefix("error: ") for line in stderr.splitlines()]
    return [line.removeprefix(f"{path}: ") for line in lines] if path else lines


def test_scenario_errors_have_the_cli_messages(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(BAD)
    status, _, err = run_cli("plan", bad, check=False)
    assert status == 1
    with pytest.raises(hedge.ScenarioError) as e:
        hedge.load_scenario(bad)
    assert e.value.problems == cli_errors(err, bad)
    assert str(e.value) == "\n".join(cli_errors(err, bad))
    assert isinstance(e.value, ValueError)
    with pytest.raises(hedge.ScenarioError) as e:
        hedge.Scenario.from_yaml(BAD, str(bad))
    assert e.value.problems == cli_errors(err, bad)
    # A missing file, and the messages of IsValid on an edited scenario.
    status, _, err = run_cli("plan", tmp_path / "missing.yaml", check=False)
    with pytest.raises(hedge.ScenarioError) as e:
        hedge.plan(tmp_path / "missing.yaml")
    assert status == 1 and e.value.problems == cli_errors(err)
    s = hedge.load_scenario(SCENARIOS / "thesis_exp1.yaml")
    s.robots[1].failure_rate = -0.2
    with pytest.raises(hedge.ScenarioError, match=r"robots\[1\]\.failure_rate = -0\.2: must be >= 0"):
        hedge.plan(s)
    d = hedge.load_scenario(SCENARIOS / "thesis_exp1.yaml").to_dict()
    d["robots"][0]["sped"] = 1
    with pytest.raises(hedge.ScenarioError, match=r"robots\[0\]\.sped: unknown key \(did you mean 'speed'\?\)"):
        hedge.Scenario.from_dict(d)


def test_other_errors_have_the_cli_messages():
    path = SCENARIOS / "thesis_exp1.yaml"
    for policy in ("foo", "straight:r9=d1"):
        status, _, err = run_cli("simulate", path, "--policy", policy, "--trials", 10, check=False)
        with pytest.raises(ValueError) as e:
            hedge.simulate(path, policy, trials=10)
        assert status == 1 and err.strip() == f"error: {path}: {e.value}"
    # hedge.plan is the exact planner; the CLI's default (auto) would plan approximately.
    status, _, err = run_cli("plan", path, "--method", "exact", "--max-nodes", 2, check=False)
    with pytest.raises(ValueError) as e:
        hedge.plan(path, max_nodes=2)
    # The CLI's stderr starts with the line that says which method it used.
    assert status == 1 and err.strip().splitlines()[-1] == f"error: {path}: {e.value}"
    with pytest.raises(TypeError, match="unknown option 'max_strats' \\(did you mean 'max_starts'\\?\\)"):
        hedge.plan(path, max_strats=3)
    with pytest.raises(ValueError, match="trials = 0"):
        hedge.simulate(path, "reactive", trials=0)


SLOW_PLAN = textwrap.dedent("""
    import sys, hedge
    s = hedge.load_scenario(sys.argv[1])
    s.checkpoints = [1.0 * (j + 1) for j in range(16)]
    print("planning", flush=True)
    try:
        hedge.plan(s, max_seconds=float(sys.argv[2]), threads=1)
    except KeyboardInterrupt:
        print("interrupted", flush=True)
        sys.exit(3)
    print("finished", flush=True)
""")


def interrupted_after(script_and_args, started, timeout):
    """Runs a Python script that prints `started` and then works, sends it SIGINT a second
    later, checks that it caught KeyboardInterrupt (it prints "interrupted", exits 3) and
    returns the seconds from the signal to its exit."""
    p = subprocess.Popen([sys.executable, "-c", *script_and_args], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    try:
        assert p.stdout.readline().strip() == started
        time.sleep(1.0)
        start = time.monotonic()
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=timeout)
        stopped_after = time.monotonic() - start
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    assert "interrupted" in out, err
    assert p.returncode == 3
    return stopped_after


def test_ctrl_c_interrupts_a_plan():
    # Four robots over sixteen checkpoints take far longer than the budget (over 60 s here). With the planner's
    # cancellation SIGINT stops the solve itself, well before a 40 s budget; without it
    # (Planner::Solve without a StopCondition) the interrupt is raised when a 3 s budget ends.
    # Either way it becomes KeyboardInterrupt, never lost.
    cancellable = hedge._hedge._plan_cancellable
    budget = 40.0 if cancellable else 3.0
    stopped_after = interrupted_after([SLOW_PLAN, str(SCENARIOS / "four_robots.yaml"), str(budget)],
                                      "planning", timeout=budget + 60)
    if cancellable:
        assert stopped_after < budget / 2


# bench/families.h ManyRobots(8, 2): toward:r1=d1 optimises 7 robots from 8 starts, about 4.6 s
# unstopped.
MANY_ROBOTS_8X2 = {
    "checkpoints": [3.0, 6.0],
    "robots": [{"name": f"r{i + 1}", "start": [7.0 * i, 12.0], "speed": 1.0,
                "failure_rate": 0.05 + 0.03 * i} for i in range(8)],
    "destinations": [{"name": f"d{i + 1}", "position": [9.0 * i - 4.0, 0.0],
                      "reward": 10.0 + 2.5 * i} for i in range(8)]}

SLOW_TOWARD = textwrap.dedent("""
    import json, sys, hedge
    s = hedge.Scenario.from_dict(json.loads(sys.argv[1]))
    print("building", flush=True)
    try:
        hedge.policy(s, "toward:r1=d1")
    except KeyboardInterrupt:
        print("interrupted", flush=True)
        raise SystemExit(3)
    print("finished", flush=True)
""")


def test_ctrl_c_interrupts_a_toward_baseline():
    # The toward optimisation takes the interrupt's token: it stops at its next evaluation, far
    # sooner than it would end (a generous sanity bound, the machine may be loaded).
    assert interrupted_after([SLOW_TOWARD, json.dumps(MANY_ROBOTS_8X2)], "building",
                             timeout=120) < 5.0


def test_a_toward_baseline_stops_at_max_seconds_with_the_best_so_far():
    # Stopped at 0.05 s, the search has run a prefix of the same starts and solves, so its best is
    # at most the whole search's (and below it, unless the limit were not applied).
    s = hedge.Scenario.from_dict(MANY_ROBOTS_8X2)
    start = time.monotonic()
    cut = hedge.policy(s, "toward:r1=d1", max_seconds=0.05)
    assert time.monotonic() - start < 5.0
    whole = hedge.policy(s, "toward:r1=d1", max_seconds=0)
    cut_value = hedge.evaluate(s, cut).expected_reward
    whole_value = hedge.evaluate(s, whole).expected_reward
    assert cut_value < whole_value
    # The limit is the toward optimisation's only: a rule-based baseline, which has no part
    # worth returning, is made whole under any limit (stopped, it would raise).
    four = SCENARIOS / "four_robots.yaml"
    for name in ("reactive", "fixed", "committed:r1=d1"):
        assert hedge.evaluate(four, hedge.policy(four, name, max_seconds=1e-6)).expected_reward == \
            hedge.evaluate(four, hedge.policy(four, name)).expected_reward


@pytest.mark.skipif(not os.environ.get("HEDGE_PYTHON_INSTALL_DIR"), reason="no install rules")
def test_cmake_install_gives_an_importable_package(tmp_path):
    prefix = tmp_path / "prefix"
    subprocess.run(["cmake", "--install", os.environ["HEDGE_BUILD_DIR"], "--prefix", str(prefix)],
                   check=True, capture_output=True, timeout=120)
    site = prefix / os.environ["HEDGE_PYTHON_INSTALL_DIR"]
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(site)
    p = subprocess.run([sys.executable, "-c", "import hedge, sys; print(hedge.__file__); "
                        "print(hedge.plan(sys.argv[1]).expected_reward)",
                        str(SCENARIOS / "thesis_exp1.yaml")],
                       env=env, capture_output=True, text=True, timeout=60, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    where, reward = p.stdout.split()
    assert where.startswith(str(site / "hedge"))
    assert float(reward) == hedge.plan(SCENARIOS / "thesis_exp1.yaml").expected_reward


def test_schedule_matches_cli_and_its_own_plan():
    path = SCENARIOS / "thesis_exp1.yaml"
    _, out, _ = run_cli("schedule", path, "--checkpoints", 2, "--json")
    cli = json.loads(out)
    r = hedge.schedule(path, checkpoints=2)
    assert list(r.checkpoints) == cli["best"]["checkpoints"]
    assert r.expected_reward == cli["best"]["expected_reward"]
    assert r.checkpoints[-1] == 5.0  # the horizon, the scenario's last checkpoint, stays
    # Independently: the schedule's value is the plan's with those checkpoints, and the search
    # does no worse than evenly spaced checkpoints.
    s = hedge.load_scenario(path)
    s.checkpoints = list(r.checkpoints)
    assert hedge.plan(s).expected_reward == pytest.approx(r.expected_reward, rel=1e-12, abs=1e-12)
    assert r.expected_reward >= r.evenly_spaced["expected_reward"]
    assert pickle.loads(pickle.dumps(r)) == r
    with pytest.raises(TypeError, match="unknown option 'chekpoints'"):
        hedge.schedule(path, chekpoints=2)


def test_version_and_campaign_come_with_import_hedge():
    # The version is project()'s in CMakeLists.txt; hedge.campaign needs no import of its own.
    root = os.path.join(os.path.dirname(__file__), "..", "..", "CMakeLists.txt")
    with open(root) as f:
        project = next(line for line in f if line.startswith("project("))
    assert hedge.__version__ and f"VERSION {hedge.__version__} " in project
    assert callable(hedge.campaign.plan_many)


def _header_fields(header, struct, stop_at="bool IsValid("):
    """Every field (`type name = default;` or `type name;`, of any type: numbers, strings,
    callbacks, nested structs) of `struct` in a public header, read from the header itself: a
    field added there and not to the Python table fails below. (A deprecated alias, which
    starts with [[deprecated]], is not a field of its own.)"""
    text = (ROOT / "include" / "hedge" / header).read_text()
    body = text[text.index(struct):]
    body = body[:body.index(stop_at)]
    return re.findall(r"^\s+(?:const\s+)?[\w:]+(?:<[^;]*>)?\s+(\w+)\s*(?:=[^;]*)?;", body, re.M)


def test_every_option_field_is_reachable_from_python():
    # The nested structs: the planner's tree limits are keywords of their own, and the schedule
    # search's planner options are hedge.schedule's planner={...}.
    planner = [f for f in _header_fields("planner.h", "struct Options {") if f != "tree"]
    tree = _header_fields("belief_tree.h", "struct Options {")
    assert {"max_seconds", "max_lone_search_outcomes"} <= set(planner) and set(tree) == {"max_decision_nodes", "max_nodes"}
    assert sorted(_hedge._plan_option_names()) == sorted(planner + tree)
    schedule = _header_fields("schedule.h", "struct Options {")
    assert {"coarse_scan_points", "max_gradient_iterations", "time_tolerance", "planner", "progress"} <= set(schedule)
    assert sorted(_hedge._schedule_option_names() + ["planner"]) == sorted(schedule)
    simulator = _header_fields("simulate.h", "struct Options {")
    assert {"trials", "seed", "progress"} <= set(simulator) and "threads" not in simulator
    assert sorted(_hedge._simulator_option_names()) == sorted(simulator)
    online = _header_fields("online_simulate.h", "struct Options {")
    assert sorted(_hedge._online_simulator_option_names()) == sorted(online) == \
        ["max_cached_decisions", "reach_tolerance"]
    # Results by a table too: plan.bound (and its pickle) carries every field of Bound.
    bound = _header_fields("bound.h", "struct Bound {", stop_at="};")
    assert sorted(_hedge._bound_field_names()) == sorted(bound)
    bounded = hedge.plan(SCENARIOS / "thesis_exp1.yaml")
    b = bounded.bound
    assert sorted(b) == sorted(bound + ["gap"]) and b["gap"] == b["value"] - 0.6598300562505255
    assert pickle.loads(pickle.dumps(bounded)).bound == b
    sweep = _header_fields("sweep.h", "struct SweepSpec {")
    assert {"parameter", "range", "spike_factor"} <= set(sweep)
    assert sorted(_hedge._sweep_option_names()) == sorted(sweep)

    # Each planner field set from Python is the one the plan reports (read back by the same
    # table), and the deprecated spellings set the same fields.
    s = hedge.load_scenario(SCENARIOS / "thesis_exp1.yaml")
    defaults = hedge.plan(s).summary.options
    assert sorted(defaults) == sorted(planner + tree)
    for name, value in defaults.items():
        changed = value * 2 if name not in ("num_threads",) else 1
        if name in ("function_tolerance", "gradient_tolerance"):
            changed = value * 10
        if isinstance(value, bool):
            changed = not value
        assert hedge.plan(s, **{name: changed}).summary.options[name] == changed, name
    assert hedge.plan(s, max_solve_seconds=7.0).summary.options["max_seconds"] == 7.0
    assert hedge.plan(s, threads=1).summary.options["num_threads"] == 1
    assert hedge.plan(s, max_lone_search_outcomes=0).summary.options["max_lone_search_outcomes"] == 0


def test_every_simulator_option_does_what_it_says():
    s = hedge.load_scenario(SCENARIOS / "thesis_exp1.yaml")
    plan = hedge.plan(s)
    run = hedge.simulate(s, plan, trials=5000, seed=3, num_threads=2, running_average_points=7,
                         max_seconds=1000.0)
    assert (run.trials, run.seed, run.num_threads, len(run.running_average)) == (5000, 3, 2, 7)
    assert run.termination == "completed"
    # A billion trials never end before the first call (a tenth of a second in): returning
    # False there stops the run with the trials done so far.
    calls = []

    def first_call_stops(done, total):
        calls.append((done, total))
        return len(calls) < 2

    stopped = hedge.simulate(s, plan, trials=10**9, progress=first_call_stops)
    assert stopped.termination == "cancelled" and stopped.trials < 10**9
    assert len(calls) == 2 and all(total == 10**9 and 0 <= done <= total for done, total in calls)

    class Stop(Exception):
        pass

    def fails(done, total):
        raise Stop(f"at {done}")

    with pytest.raises(Stop):
        hedge.simulate(s, plan, trials=10**9, progress=fails)
    with pytest.raises(TypeError, match="progress = 3: must be a callable"):
        hedge.simulate(s, plan, trials=10, progress=3)
    with pytest.raises(TypeError, match=r"unknown option 'trial' \(did you mean 'trials'\?\)"):
        hedge.simulate(s, plan, trial=10)
    with pytest.raises(ValueError, match="hedge.simulate: .*trials = 0"):
        hedge.simulate(s, plan, trials=0)

    # The online simulator's options: remembering no decisions changes nothing (the policy is
    # deterministic), and they belong to method="approximate" only.
    path = SCENARIOS / "three_robots.yaml"
    a = hedge.simulate(path, "reactive", trials=400, seed=2, method="approximate")
    b = hedge.simulate(path, "reactive", trials=400, seed=2, method="approximate",
                       max_cached_decisions=0, reach_tolerance=1e-5)
    for key in ("mean", "standard_error", "trials", "seed", "termination"):
        assert getattr(a, key) == getattr(b, key), key
    with pytest.raises(TypeError, match="max_cached_decisions: an option of the online simulator"):
        hedge.simulate(path, "reactive", trials=10, max_cached_decisions=0)
    with pytest.raises(ValueError, match="reach_tolerance"):
        hedge.simulate(path, "reactive", trials=10, method="approximate", reach_tolerance=-1.0)
    calls.clear()
    stopped = hedge.simulate(path, "reactive", trials=10**8, method="approximate",
                             progress=first_call_stops)
    assert stopped.termination == "cancelled" and stopped.trials < 10**8
    assert len(calls) == 2 and all(total == 10**8 for _, total in calls)


def test_schedule_progress_is_called():
    calls = []
    hedge.schedule(SCENARIOS / "thesis_exp1.yaml", 2, scan_points=5, coarse_scan_points=3,
                   random_starts=1, refined_starts=1, grid_points=0,
                   progress=lambda done, total: calls.append((done, total)))
    assert calls and all(0 <= done <= total for done, total in calls)
