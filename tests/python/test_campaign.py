"""hedge.campaign on a local process pool: the same results as a serial run, in input order;
Monte Carlo shares that combine to exactly one run's numbers."""
import pickle

import pytest

import hedge
from hedge import _hedge, campaign
from conftest import SCENARIOS, SMALL, without_timings


def serial_plans(scenarios):
    return [hedge.plan(s) for s in scenarios]


def test_plan_many_files_equals_serial_in_order():
    files = [SCENARIOS / name for name in reversed(SMALL)]
    results = campaign.plan_many(files)
    assert [without_timings(p.to_json()) for p in results] == \
        [without_timings(p.to_json()) for p in serial_plans(files)]
    records = results.to_records()
    assert [r["file"] for r in records] == [str(f) for f in files]
    assert [r["expected_reward"] for r in records] == [p.expected_reward for p in results]


def test_grid_applies_each_value_and_plans_like_serial():
    base = hedge.load_scenario(SCENARIOS / "thesis_exp1.yaml")
    cases = campaign.grid(base, {"robots[0].failure_rate": [0.05, 0.1, 0.2],
                                 "destinations[1].reward": [15.0, 20.0]})
    assert [c.params for c in cases] == [
        {"robots[0].failure_rate": r, "destinations[1].reward": d}
        for r in (0.05, 0.1, 0.2) for d in (15.0, 20.0)]
    for c in cases:
        assert c.scenario.robots[0].failure_rate == c.params["robots[0].failure_rate"]
        assert c.scenario.destinations[1].reward == c.params["destinations[1].reward"]
        assert c.scenario.robots[1].failure_rate == base.robots[1].failure_rate
    results = campaign.plan_many(cases, max_workers=2)
    serial = serial_plans([c.scenario for c in cases])
    assert [p.expected_reward for p in results] == [p.expected_reward for p in serial]
    # More reward at d2 never hurts: an independent sanity check of the sweep's direction.
    rewards = [r["expected_reward"] for r in results.to_records()]
    for i in range(0, len(rewards), 2):
        assert rewards[i + 1] > rewards[i]
    with pytest.raises(hedge.ScenarioError, match=r"robots\[0\]\.failure_rate = -1"):
        campaign.grid(base, {"robots[0].failure_rate": [-1.0]})
    with pytest.raises(KeyError, match="robots has only 2 entries"):
        campaign.grid(base, {"robots[5].speed": [1.0]})


def test_simulate_many_shares_combine_to_one_run():
    # 200,001 trials: 49 blocks of 4,096, the last one short; shares of 16 or 17 blocks.
    files = [SCENARIOS / "thesis_exp2.yaml", SCENARIOS / "early_finish.yaml"]
    results = campaign.simulate_many(files, "reactive", trials=200001, seeds=[1, 7], shares=3,
                                     running_average_points=30)
    assert len(results) == 4 and results.seeds == [1, 7, 1, 7]
    for r, (f, seed) in zip(results, [(f, s) for f in files for s in (1, 7)]):
        one = hedge.simulate(f, "reactive", trials=200001, seed=seed, running_average_points=30)
        assert r.numbers() == one.numbers()
    records = results.to_records()
    assert [r["seed"] for r in records] == [1, 7, 1, 7]


def test_simulate_many_plans_first_then_simulates():
    cases = campaign.grid(SCENARIOS / "thesis_exp1.yaml", {"time_cost": [0.5, 1.0]})
    results = campaign.simulate_many(cases, trials=30000, seeds=3, shares=2)
    for r, c in zip(results, cases):
        plan = hedge.plan(c.scenario)
        assert r.exact_expected_reward == plan.expected_reward
        assert r.numbers() == hedge.simulate(c.scenario, plan, trials=30000, seed=3).numbers()
    assert pickle.loads(pickle.dumps(results))[0] == results[0]


def test_shares_must_cover_every_block_once():
    s = hedge.load_scenario(SCENARIOS / "thesis_exp1.yaml")
    p = hedge.policy(s, "fixed")
    trials = 3 * 4096
    assert _hedge._num_blocks(trials) == 3
    shares = [_hedge._run_share(s, p, trials, 1, 0, b, b + 1) for b in range(3)]
    assert _hedge._combine_shares(trials, 1, 0, shares[::-1])["mean"] == \
        hedge.simulate(s, p, trials=trials, seed=1).mean
    with pytest.raises(ValueError, match="block 2 of 3 is in no share"):
        _hedge._combine_shares(trials, 1, 0, shares[:2])
    with pytest.raises(ValueError, match="block 0 is in two shares"):
        _hedge._combine_shares(trials, 1, 0, shares + shares[:1])
    with pytest.raises(ValueError, match=r"blocks \[2, 5\)"):
        _hedge._run_share(s, p, trials, 1, 0, 2, 5)


def test_schedule_many_equals_serial():
    files = [SCENARIOS / "thesis_exp1.yaml", SCENARIOS / "thesis_exp2.yaml"]
    results = campaign.schedule_many(files, checkpoints=2)
    assert [r.numbers() for r in results] == [hedge.schedule(f, checkpoints=2).numbers() for f in files]
    assert [r["checkpoints"] for r in results.to_records()] == [list(r.checkpoints) for r in results]


def test_simulate_many_online_shares_are_one_run():
    # The online simulator (method="approximate") in shares of trials: exactly one run's
    # numbers, which for reactive and fixed are also the tree simulator's (the online baselines
    # give the tree baselines' orders at every node).
    files = [SCENARIOS / "early_finish.yaml", SCENARIOS / "three_robots.yaml"]
    for policy in ("reactive", "fixed"):
        results = campaign.simulate_many(files, policy, trials=5001, seeds=[2, 9], shares=3,
                                         running_average_points=10, method="approximate")
        for r, (f, seed) in zip(results, [(f, s) for f in files for s in (2, 9)]):
            one = hedge.simulate(f, policy, trials=5001, seed=seed, running_average_points=10,
                                 method="approximate", num_threads=2)
            tree = hedge.simulate(f, policy, trials=5001, seed=seed, running_average_points=10)
            for key in ("mean", "standard_error", "standard_deviation", "running_average",
                        "trials", "seed"):
                assert getattr(r, key) == getattr(one, key) == getattr(tree, key), key
            assert r.policy == policy
    # The approximate policy itself ("plan" with method="approximate").
    results = campaign.simulate_many(files[:1], "plan", trials=600, seeds=3, shares=4,
                                     method="approximate")
    one = hedge.simulate(files[0], "plan", trials=600, seed=3, method="approximate")
    assert results[0].policy == one.policy == "approximate"
    assert (results[0].mean, results[0].standard_error) == (one.mean, one.standard_error)
    with pytest.raises(TypeError, match="policy name"):
        campaign.simulate_many(files, hedge.policy(files[0], "fixed"), method="approximate")
    with pytest.raises(ValueError, match="method = 'fast'"):
        campaign.simulate_many(files, "fixed", method="fast")


def test_campaign_errors_name_the_item_and_can_be_recorded(tmp_path):
    # bad.yaml has one known problem; huge.yaml is valid but its tree is over the size limit
    # (20 robots, one checkpoint: 2^20 + 1 nodes), so it fails when planned, not when loaded.
    bad = tmp_path / "bad.yaml"
    bad.write_text("checkpoints: [1.0]\nrobots:\n  - {name: r1, start: [0.0, 5.0], failure_rate: -0.1}\n"
                   "destinations:\n  - {name: d1, position: [0.0, 0.0], reward: 10.0}\n")
    huge = tmp_path / "huge.yaml"
    rows = "\n".join(f"  - {{name: r{i}, start: [{i}.0, 5.0], failure_rate: 0.1}}" for i in range(20))
    huge.write_text(f"checkpoints: [1.0]\nrobots:\n{rows}\ndestinations:\n"
                    "  - {name: d1, position: [0.0, 0.0], reward: 10.0}\n")
    good = SCENARIOS / "thesis_exp1.yaml"
    items = [good, bad, good, huge]

    with pytest.raises(hedge.ScenarioError, match=r"scenarios\[1\] \(.*bad\.yaml\): .*failure_rate = -0\.1") as raised:
        campaign.plan_many(items, max_workers=1)
    assert all(p.startswith("scenarios[1] (") for p in raised.value.problems)
    with pytest.raises(ValueError, match=r"errors = 'ignore'"):
        campaign.plan_many(items, errors="ignore")

    for workers in (1, 2):  # in process, and through a process pool (errors travel back pickled)
        results = campaign.plan_many(items, max_workers=workers, errors="record")
        assert [type(r).__name__ for r in results] == ["Plan", "Failure", "Plan", "Failure"]
        assert results[0].expected_reward == hedge.plan(good).expected_reward == results[2].expected_reward
        assert (results[1].index, results[1].error) == (1, "ScenarioError")
        assert results[1].params == {"file": str(bad)}
        assert "failure_rate = -0.1" in results[1].message
        assert results[3].index == 3 and results[3].message.startswith(f"scenarios[3] ({huge}): ")
        assert "belief tree too large" in results[3].message
        records = results.to_records()
        assert records[1] == {"file": str(bad), "error": "ScenarioError", "message": results[1].message}

    runs = campaign.simulate_many([good, bad], "reactive", trials=2000, seeds=[1, 2],
                                  max_workers=1, errors="record")
    assert [type(r).__name__ for r in runs] == ["SimulationResult", "SimulationResult", "Failure", "Failure"]
    assert runs[0].mean == hedge.simulate(good, "reactive", trials=2000, seed=1).mean


def test_simulate_many_records_real_timings():
    good = SCENARIOS / "thesis_exp1.yaml"
    for method in ("exact", "approximate"):
        (run,) = campaign.simulate_many([good], "reactive", trials=20000, shares=3, max_workers=1,
                                        method=method)
        # Worker time summed over the shares: positive, and the rate is what it implies.
        assert run.seconds > 0 and run.num_threads == 3
        assert run.trials_per_second == pytest.approx(run.trials / run.seconds)
