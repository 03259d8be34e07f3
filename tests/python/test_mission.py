"""hedge.next, plan.next and hedge.remaining (issue 19) against the CLI's `hedge next` and the
plan's own nodes: the same orders for the same state, and errors naming the value."""
import json

import numpy as np
import pytest

import hedge
from hedge import campaign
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


# --- Geodetic scenarios: Python speaks the scenario's frame ([lat, lon]) ---------------------

def _enu(origin, points):
    """WGS84 [lat, lon] (height 0) as metres east and north of `origin` on its tangent plane,
    by the textbook formulas (geodetic -> ECEF -> ENU): what GeographicLib's LocalCartesian
    computes, written independently of it."""
    a, f = 6378137.0, 1 / 298.257223563
    e2 = f * (2 - f)

    def ecef(lat, lon):
        lat, lon = np.radians(lat), np.radians(lon)
        n = a / np.sqrt(1 - e2 * np.sin(lat) ** 2)
        return np.stack([n * np.cos(lat) * np.cos(lon), n * np.cos(lat) * np.sin(lon),
                         n * (1 - e2) * np.sin(lat)], axis=-1)

    points = np.asarray(points, dtype=float)
    d = ecef(points[..., 0], points[..., 1]) - ecef(*origin)
    lat0, lon0 = np.radians(origin)
    east = np.array([-np.sin(lon0), np.cos(lon0), 0.0])
    north = np.array([-np.sin(lat0) * np.cos(lon0), -np.sin(lat0) * np.sin(lon0), np.cos(lat0)])
    return np.stack([d @ east, d @ north], axis=-1)


def test_geodetic_positions_are_latitude_longitude_everywhere():
    import yaml
    path = SCENARIOS / "field_mdrs.yaml"
    s = hedge.load_scenario(path)
    origin = tuple(s.frame.origin)
    doc = yaml.safe_load(path.read_text())
    # to_dict speaks the file's language; the attributes hold the plane hedge plans in (metres
    # east and north: the file's degrees through the independent projection, within 1 mm).
    d = s.to_dict()
    for robot, written, attribute in zip(doc["robots"], d["robots"], s.robots):
        assert written["start"] == pytest.approx(robot["start"], abs=1e-12)
        assert np.abs(_enu(origin, robot["start"]) - attribute.start).max() < 1e-3
    for dest, written in zip(doc["destinations"], d["destinations"]):
        assert written["position"] == pytest.approx(dest["position"], abs=1e-12)
    # from_dict reads degrees back (it went wrong when to_dict wrote metres), and a grid over a
    # geodetic scenario works.
    again = hedge.Scenario.from_dict(d)
    assert np.abs(again.robots[2].start - s.robots[2].start).max() < 1e-6
    assert campaign.grid(s, {"time_cost": [2.0]})[0].scenario.robots[1].start.tolist() == \
        pytest.approx(s.robots[1].start.tolist(), abs=1e-6)

    plan = hedge.plan(s)
    # Waypoints and positions in degrees: back-projected independently they are the plane's
    # points (to_plane, within 1 mm), and every move fits in its reach disc in metres.
    w = plan.waypoints
    assert np.nanmax(np.abs(w[..., 0] - origin[0])) < 0.1 and np.nanmax(np.abs(w[..., 1] - origin[1])) < 0.1
    alive = ~np.isnan(w[..., 0])
    assert np.abs(_enu(origin, w[alive]) - s.frame.to_plane(w[alive])).max() < 1e-3
    assert np.abs(s.frame.from_plane(s.frame.to_plane(w[alive])) - w[alive]).max() < 1e-11
    assert np.isnan(s.frame.to_plane(w)[~alive]).all()
    taus = [0.0] + list(s.checkpoints)
    nodes = plan.nodes
    for k, node_id in enumerate(plan.decision_nodes):
        for i, robot in enumerate(s.robots):
            if robot.name not in nodes[node_id].alive:
                continue
            step = np.linalg.norm(_enu(origin, w[k, i]) - _enu(origin, plan.positions[node_id, i]))
            reach = robot.speed * (taus[nodes[node_id].checkpoint + 1] - taus[nodes[node_id].checkpoint])
            assert step <= reach + 1e-3
    assert nodes[0].positions["rover_b"] == pytest.approx(doc["robots"][1]["start"], abs=1e-12)
    assert plan.policy.waypoints[0].tolist() == w[0].tolist()

    # plan.next, hedge.next and hedge.remaining take and give degrees, as `hedge next`.
    orders = plan.next({"checkpoint": 0})
    assert [o["position"] for o in orders.orders.values()] == [tuple(p) for p in w[0]]
    state = {"checkpoint": 1, "alive": ["rover_a", "rover_b"],
             "positions": {"rover_a": (38.4005, -110.7954), "rover_b": (38.4054, -110.7842)}}
    exact = hedge.next(s, state)
    _, out, _ = run_cli("next", path, "--at", 1, "--alive", "rover_a,rover_b", "--position",
                        "rover_a=38.4005,-110.7954", "--position", "rover_b=38.4054,-110.7842",
                        "--method", "exact", "--json")
    cli = json.loads(out)
    assert exact.expected_reward == cli["expected_reward"]
    for robot, order in cli["orders"].items():
        assert list(exact.orders[robot]["position"]) == order["position"]
    rest = hedge.remaining(s, state)
    written = rest.scenario.to_dict()
    assert written["frame"]["type"] == "geodetic"
    assert written["robots"][0]["start"] == pytest.approx([38.4005, -110.7954], abs=1e-12)
    assert hedge.plan(rest.scenario).expected_reward == pytest.approx(exact.expected_reward, rel=1e-9)

    # A position off the plan is refused in degrees, as it was given (it said metres).
    with pytest.raises(hedge.ScenarioError, match=r"position of rover_a = \(38.4005\d*, -110.7954\d*\): "
                                                  r"the plan has \(38.40055\d*, -110.79546"):
        plan.next({"checkpoint": 1, "alive": ["rover_a"], "positions": {"rover_a": (38.4005, -110.7954)}})
    # Bad positions name the robot and the value.
    with pytest.raises(hedge.ScenarioError, match=r"positions: rover_a = \[95.0, 0.0\]: latitude 95 out of range"):
        plan.next({"checkpoint": 1, "alive": ["rover_a"], "positions": {"rover_a": (95, 0)}})
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 2\)"):
        s.frame.to_plane([1.0, 2.0, 3.0])
