"""hedge.next, plan.next and hedge.remaining (issue 19) against the CLI's `hedge next` and the
plan's own nodes: the same orders for the same state, and errors naming the value."""
import json

import pytest

import hedge
from conftest import SCENARIOS, SMALL, run_cli


def _state_of(node):
    return hedge.MissionState(
        checkpoint=node.checkpoint, alive=node.alive,
        closed=node.closed,
        positions={r: tuple(node.positions[r]) for r in node.alive})


@pytest.mark.parametrize("name", SMALL)
def test_plan_next_gives_every_decision_node_its_waypoints(name):
    plan = hedge.plan(SCENARIOS / name)
    for node in plan.nodes:
        if node.kind != "decision" or node.finished:
            continue
        orders = plan.next(_state_of(node))
        assert orders.method == "plan" and orders.checkpoint == node.checkpoint
        for robot in node.alive:
            if robot in node.finishing:
                assert orders.orders[robot] == {"kind": "finish",
                                                "destination": node.finishing[robot]}
            else:
                assert orders.orders[robot] == {"kind": "waypoint",
                                                "position": tuple(node.waypoints[robot])}


def test_a_robot_dies_at_tau_1_python_and_cli_agree():
    path = SCENARIOS / "thesis_exp3.yaml"
    scenario = hedge.load_scenario(path)
    plan = hedge.plan(scenario)
    start = plan.next(hedge.MissionState())
    assert start.expected_reward == pytest.approx(plan.expected_reward, rel=1e-12)
    # r2 is dead at tau_1: r1 alone, at its first waypoint.
    x, y = start.orders["r1"]["position"]
    state = {"checkpoint": 1, "alive": ["r1"], "positions": {"r1": (x, y)}}
    looked = plan.next(state)
    replanned = hedge.next(scenario, state)
    _, out, _ = run_cli("next", path, "--at", 1, "--alive", "r1", "--position", f"r1={x!r},{y!r}",
                        "--json")
    cli = json.loads(out)
    for orders in (looked, replanned):
        assert orders.checkpoint == cli["checkpoint"] == 1 and orders.time == cli["time"] == 3.0
        assert orders.orders == cli["orders"] == {"r1": {"kind": "destination", "destination": "d2"}}
        assert orders.expected_reward == pytest.approx(cli["expected_reward"], rel=1e-12)
    assert (looked.method, replanned.method) == ("plan", "exact")
    # The remaining mission: r1 from there, rewards 10 - 3 and 15 - 3, one checkpoint at 3.
    rest = hedge.remaining(scenario, state)
    assert rest.robots == (0,) and rest.destinations == (0, 1)
    assert rest.time_offset == 3.0 and rest.checkpoint_offset == 1
    assert [d.reward for d in rest.scenario.destinations] == [7.0, 12.0]
    assert list(rest.scenario.checkpoints) == [3.0]
    assert hedge.plan(rest.scenario).expected_reward == pytest.approx(replanned.expected_reward,
                                                                      rel=1e-12)
    # Nothing remains once nobody is alive.
    assert hedge.remaining(scenario, {"checkpoint": 1, "alive": []}).scenario is None


def test_bad_states_name_the_value():
    scenario = hedge.load_scenario(SCENARIOS / "thesis_exp3.yaml")
    plan = hedge.plan(scenario)
    with pytest.raises(hedge.ScenarioError, match="alive: unknown robot 'r9'"):
        plan.next({"checkpoint": 1, "alive": ["r9"]})
    with pytest.raises(hedge.ScenarioError, match="finished: unknown destination 'east'"):
        hedge.next(scenario, {"checkpoint": 1, "alive": ["r1"], "finished": {"r2": "east"},
                              "positions": {"r1": (0, 0)}})
    with pytest.raises(hedge.ScenarioError, match=r"position of r1 = \(5, 5\)"):
        plan.next({"checkpoint": 1, "alive": ["r1", "r2"], "positions": {"r1": (5, 5)}})
    with pytest.raises(hedge.ScenarioError, match="r1's position is needed"):
        hedge.next(scenario, {"checkpoint": 1, "alive": ["r1"]})
    with pytest.raises(hedge.ScenarioError, match="both alive and finished"):
        hedge.remaining(scenario, {"checkpoint": 1, "alive": ["r1"], "finished": {"r1": "d1"}})
    with pytest.raises(hedge.ScenarioError, match="checkpoint = 3: must be from 0 to 2"):
        hedge.remaining(scenario, {"checkpoint": 3, "alive": ["r1"]})


def test_approximate_plan_and_bound_match_the_cli():
    path = SCENARIOS / "three_robots.yaml"
    exact = hedge.plan(path)
    approximate = hedge.plan(path, method="approximate")
    assert exact.method == "exact" and approximate.method == "approximate"
    # Three robots are planned whole at every state: the exact decisions, to the planner's search.
    assert approximate.expected_reward == pytest.approx(exact.expected_reward, rel=1e-6)
    for p in (exact, approximate):
        b = p.bound
        assert b["method"] in ("clairvoyant-exact", "clairvoyant-sampled")
        assert b["value"] >= p.expected_reward - 1e-9
        assert b["gap"] == pytest.approx(b["value"] - p.expected_reward)
    _, out, _ = run_cli("plan", path, "--method", "approximate", "--json")
    doc = json.loads(out)
    assert doc["expected_reward"] == pytest.approx(approximate.expected_reward, rel=1e-12)
    assert doc["bound"]["value"] == pytest.approx(approximate.bound["value"], rel=1e-12)
    with pytest.raises(ValueError, match="greedy"):
        hedge.plan(path, method="greedy")
