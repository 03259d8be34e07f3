"""hedge.sweep and campaign.sweep_many: the CLI's sweep (`hedge sweep --json`), and every point
checked against a plan of its own."""
import json
import math

import numpy as np
import pytest

import hedge
from hedge import _hedge, campaign
from conftest import SCENARIOS, run_cli

EXP1 = SCENARIOS / "thesis_exp1.yaml"


def cli_sweep(*args):
    return json.loads(run_cli("sweep", *args, "--json")[1])


def test_sweep_equals_the_cli_and_finds_the_jump():
    r = hedge.sweep(EXP1, "survival", "r2", (0.0, 1.0, 21))
    cli = cli_sweep(EXP1, "--robot", "r2", "--survival", "0:1:21")
    assert (r.parameter, r.target, r.watched, r.bisected_steps) == \
        (cli["parameter"], cli["target"], cli["watched"], cli["bisected_steps"])
    assert r.range == (cli["range"]["low"], cli["range"]["high"], cli["range"]["count"])
    assert [(p.parameter, p.expected_reward, list(p.first_waypoint)) for p in r.points] == \
        [(p["parameter"], p["expected_reward"], p["first_waypoint"]) for p in cli["points"]]
    assert [(j.parameter, j.low, j.high, list(j.before), list(j.after), j.distance)
            for j in r.jumps] == \
        [(j["parameter"], j["low"], j["high"], j["before"], j["after"], j["distance"])
         for j in cli["jumps"]]
    # The CSV is the one the CLI prints when nothing else is asked for; the jump it found is
    # then reported on stderr (issue 22: it was dropped when the CSV had stdout).
    _, out, err = run_cli("sweep", EXP1, "--robot", "r2", "--survival", "0:1:21")
    assert r.csv == out
    assert "r1's first waypoint jumps from" in err and f"at survival = {r.jumps[0].parameter:.6f}" in err
    assert r.stopped == "none" and r.seconds > 0
    assert r.parameters.shape == (21,) and r.first_waypoints.shape == (21, 2)

    # Independently: each point is the plan of the scenario with r2 surviving to tau_k with
    # that probability (rate -ln(p) / tau_k; p = 0 planned as min_survival), and the jump's
    # ends are where plans just either side of it send r1.
    s = hedge.load_scenario(EXP1)
    tau_k = s.checkpoints[-1]

    def planned(p):
        changed = s.copy()
        changed.robots[1].failure_rate = -math.log(max(p, 1e-9)) / tau_k if p < 1 else 0.0
        return hedge.plan(changed)

    for point in r.points[::5]:
        plan = planned(point.parameter)
        assert point.expected_reward == pytest.approx(plan.expected_reward, rel=1e-9, abs=1e-9)
    assert len(r.jumps) == 1
    jump = r.jumps[0]
    assert jump.distance > 1.0 and jump.high - jump.low < 1e-6
    for p, end in ((jump.low, jump.before), (jump.high, jump.after)):
        assert planned(p).waypoints[0, 0] == pytest.approx(end, abs=1e-6)


def test_sweep_takes_every_parameter_kind():
    by_reward = hedge.sweep(EXP1, "reward", "d2", "10:30:3", jump_bisections=0)
    cli = cli_sweep(EXP1, "--reward", "d2:10:30:3")
    assert [p.expected_reward for p in by_reward.points] == \
        [p["expected_reward"] for p in cli["points"]]
    assert by_reward.bisected_steps == 0 and by_reward.options["jump_bisections"] == 0
    # A checkpoint sweep names its checkpoint by number, as the CLI's JSON does.
    by_time = hedge.sweep(EXP1, "checkpoint", 1, (1.0, 3.0, 3), watched="r2")
    cli = cli_sweep(EXP1, "--checkpoint", "1:1:3:3", "--watch", "r2")
    assert by_time.target == cli["target"] == 1 and by_time.watched == "r2"
    assert [p.expected_reward for p in by_time.points] == \
        [p["expected_reward"] for p in cli["points"]]
    # The planner's options reach every plan.
    rate = hedge.sweep(EXP1, "failure_rate", "r1", (0.05, 0.2, 2), planner={"max_starts": 1})
    assert rate.points[1].expected_reward == pytest.approx(
        hedge.plan(campaign.grid(EXP1, {"robots[0].failure_rate": [0.2]})[0].scenario,
                   max_starts=1).expected_reward, rel=1e-12)


def test_max_seconds_stops_the_whole_sweep_with_the_values_so_far():
    # 41 plans of four robots x 4 checkpoints take about 2.5 s; the limit stops the sweep early.
    four = SCENARIOS / "four_robots.yaml"
    whole = hedge.sweep(four, "survival", "r1", (0.0, 1.0, 41), jump_bisections=0)
    cut = hedge.sweep(four, "survival", "r1", (0.0, 1.0, 41), jump_bisections=0, max_seconds=0.3)
    assert whole.stopped == "none" and len(whole.points) == 41
    assert cut.stopped == "deadline" and 1 <= len(cut.points) < 41
    # The plans before the stop are whole: the same as the unlimited sweep's (the last one may
    # have been cut short).
    assert cut.points[:-1] == whole.points[:len(cut.points) - 1]
    with pytest.raises(ValueError, match="max_seconds -1"):
        hedge.sweep(EXP1, "survival", "r2", (0.0, 1.0, 3), max_seconds=-1)


def test_bad_sweeps_say_what_is_wrong():
    with pytest.raises(TypeError, match=r"unknown option 'jump_bisection' \(did you mean 'jump_bisections'\?\)"):
        hedge.sweep(EXP1, "survival", "r2", (0, 1, 5), jump_bisection=3)
    with pytest.raises(ValueError, match="sweep robot 'r9': no such robot"):
        hedge.sweep(EXP1, "survival", "r9", (0, 1, 5))
    with pytest.raises(ValueError, match="survival range 0:2: probabilities must lie in"):
        hedge.sweep(EXP1, "survival", "r2", (0, 2, 5))
    with pytest.raises(ValueError, match="N = 1 must be >= 2"):
        hedge.sweep(EXP1, "survival", "r2", (0, 1, 1))
    with pytest.raises(ValueError, match="range"):
        hedge.sweep(EXP1, "survival", "r2", (0, 1))
    with pytest.raises(ValueError, match="'speed'"):
        hedge.sweep(EXP1, "speed", "r2", (0, 1, 3))
    with pytest.raises(TypeError, match="unknown option 'max_strats'"):
        hedge.sweep(EXP1, "survival", "r2", (0, 1, 3), planner={"max_strats": 1})


def test_sweep_in_a_geodetic_frame_gives_latitude_and_longitude():
    path = SCENARIOS / "field_mdrs.yaml"
    r = hedge.sweep(path, "failure_rate", "rover_a", (1e-5, 1e-4, 2), jump_bisections=0)
    cli = json.loads(run_cli("sweep", path, "--robot", "rover_a", "--rate", "1e-5:1e-4:2",
                             "--json")[1])
    assert [list(p.first_waypoint) for p in r.points] == \
        [p["first_waypoint"] for p in cli["points"]]
    # The CSV too (it wrote metres in a geodetic frame), as the CLI prints it.
    lines = r.csv.splitlines()
    assert lines[0] == "parameter,expected_reward,waypoint_lat,waypoint_lon"
    assert [tuple(map(float, line.split(",")[2:])) for line in lines[1:]] == \
        [p.first_waypoint for p in r.points]
    assert r.csv == run_cli("sweep", path, "--robot", "rover_a", "--rate", "1e-5:1e-4:2",
                            "--watch", r.watched)[1]
    for p in r.points:
        lat, lon = p.first_waypoint
        assert abs(lat - 38.406) < 0.05 and abs(lon + 110.79) < 0.05


def test_sweep_many_equals_serial_and_records_failures(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("checkpoints: [1]\n")
    items = [EXP1, SCENARIOS / "thesis_fig14.yaml", bad]
    results = campaign.sweep_many(items, "survival", "r2", (0, 1, 5), errors="record",
                                  max_workers=2)
    assert [r.numbers() for r in results[:2]] == \
        [hedge.sweep(f, "survival", "r2", (0, 1, 5)).numbers() for f in items[:2]]
    assert isinstance(results[2], campaign.Failure)
    assert results[2].message.startswith(f"scenarios[2] ({bad}): ")
    records = results.to_records()
    assert records[0]["file"] == str(EXP1) and records[0]["points"] == 5
    assert all(r["seconds"] > 0 for r in records[:2]) and records[2]["error"] == "ScenarioError"
    # errors="raise": the first failed item's error, named.
    with pytest.raises(ValueError, match=r"^scenarios\[0\] \(.*thesis_exp1.yaml\): hedge.sweep: "
                                         r"sweep robot 'r7'"):
        campaign.sweep_many(items[:2], "survival", "r7", (0, 1, 3))
