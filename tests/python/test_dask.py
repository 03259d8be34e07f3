"""A campaign on a real Dask cluster: a dask-scheduler and a dask-worker started here as their
own processes on 127.0.0.1 (and stopped here, also when a test fails), with results equal to
the local run's."""
import os
import signal
import socket
import subprocess
import sys
import time

import pytest

import hedge
from hedge import campaign
from conftest import SCENARIOS, SMALL, without_timings

import distributed  # tools/install-deps installs it: a missing package is a failure, not a skip

BIN = os.path.dirname(sys.executable)


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def stop(process):
    if process.poll() is None:
        process.send_signal(signal.SIGINT)
        try:
            process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait(timeout=10)


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    logs = tmp_path_factory.mktemp("dask")
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = dict(os.environ)  # PYTHONPATH (set by ctest) lets the worker import hedge
    processes = []

    def start(name, args):
        # The dask-scheduler / dask-worker commands beside this interpreter (Debian's
        # python3-distributed), else the same entry points through -m.
        command = os.path.join(BIN, f"dask-{name}")
        if not os.path.exists(command):
            command = [sys.executable, "-m", f"distributed.cli.dask_{name}"]
        else:
            command = [command]
        log = open(logs / f"{name}.log", "w")
        processes.append(subprocess.Popen(command + args, stdout=log, stderr=subprocess.STDOUT,
                                          env=env, cwd=logs))

    try:
        start("scheduler", ["--host", "127.0.0.1", "--port", str(port), "--no-dashboard"])
        start("worker", [address, "--nworkers", "2", "--nthreads", "1", "--no-dashboard",
                         "--memory-limit", "0", "--host", "127.0.0.1", "--local-directory",
                         str(logs)])
        c = distributed.Client(address, timeout=60)
        try:
            c.wait_for_workers(2, timeout=60)
            yield c
        finally:
            c.close(timeout=10)
    except Exception:
        for name in ("scheduler", "worker"):
            sys.stderr.write((logs / f"{name}.log").read_text())
        raise
    finally:
        for p in reversed(processes):
            stop(p)


def test_the_cluster_runs_in_other_processes(client):
    pids = client.run(os.getpid)
    assert len(pids) == 2 and os.getpid() not in pids.values()


def test_plan_many_on_dask_equals_local(client):
    files = [SCENARIOS / name for name in SMALL]
    remote = campaign.plan_many(files, client=client)
    local = campaign.plan_many(files)
    assert [without_timings(p.to_json()) for p in remote] == \
        [without_timings(p.to_json()) for p in local]
    assert [r["expected_reward"] for r in remote.to_records()] == \
        [r["expected_reward"] for r in local.to_records()]


def test_simulate_many_on_dask_equals_local_and_one_run(client):
    cases = campaign.grid(SCENARIOS / "thesis_exp2.yaml", {"robots[0].failure_rate": [0.05, 0.2]})
    remote = campaign.simulate_many(cases, trials=100001, seeds=[1, 2], client=client,
                                    running_average_points=10)
    local = campaign.simulate_many(cases, trials=100001, seeds=[1, 2], shares=5,
                                   running_average_points=10)
    assert [r.numbers() for r in remote] == [r.numbers() for r in local]
    one = hedge.simulate(cases[1].scenario, trials=100001, seed=2, running_average_points=10)
    assert remote[3].numbers() == one.numbers()


def test_errors_on_the_cluster_are_the_local_ones(client):
    path = SCENARIOS / "thesis_exp1.yaml"
    with pytest.raises(ValueError) as local:
        hedge.plan(path, max_nodes=2)
    with pytest.raises(ValueError) as remote:
        campaign.plan_many([path], client=client, max_nodes=2)
    # The same error, named by the item it came from.
    assert type(remote.value) is type(local.value)
    assert str(remote.value) == f"scenarios[0] ({path}): {local.value}"
    recorded = campaign.plan_many([path, path], client=client, errors="record", max_nodes=2)
    assert [r.message for r in recorded] == [f"scenarios[{i}] ({path}): {local.value}" for i in (0, 1)]


def test_online_simulation_on_dask_equals_one_machine(client):
    # method="approximate" (the online simulator) in shares of trials on the cluster: exactly
    # the one-machine run's numbers for the seed.
    path = SCENARIOS / "three_robots.yaml"
    remote = campaign.simulate_many([path], "reactive", trials=3001, seeds=[4], client=client,
                                    running_average_points=10, method="approximate")
    one = hedge.simulate(path, "reactive", trials=3001, seed=4, running_average_points=10,
                         method="approximate")
    for key in ("mean", "standard_error", "standard_deviation", "running_average", "trials"):
        assert getattr(remote[0], key) == getattr(one, key), key


def test_sweep_many_on_dask_equals_local(client):
    files = [SCENARIOS / "thesis_exp1.yaml", SCENARIOS / "thesis_fig14.yaml"]
    remote = campaign.sweep_many(files, "survival", "r2", (0, 1, 11), client=client)
    local = campaign.sweep_many(files, "survival", "r2", (0, 1, 11))
    assert [r.numbers() for r in remote] == [r.numbers() for r in local]
    assert remote[0].jumps and all(r.seconds > 0 for r in remote)
    # A remote error is the local one, named.
    recorded = campaign.sweep_many(files, "survival", "r9", (0, 1, 3), client=client,
                                   errors="record")
    assert [r.message for r in recorded] == [
        f"scenarios[{i}] ({f}): hedge.sweep: sweep robot 'r9': no such robot in the scenario"
        for i, f in enumerate(files)]
