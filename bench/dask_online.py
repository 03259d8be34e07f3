#!/usr/bin/python3
"""Issue 19's "the same on a Dask cluster": the approximate policy decided online in Monte Carlo
trials, once on this machine (hedge.simulate, 2 threads) and once on a distributed.LocalCluster
of 2 single-threaded worker processes (hedge.campaign.simulate_many in one share per worker),
with the wall and CPU seconds of each and a check that the numbers are equal bit for bit.

  build/bench/field_trial_scenario 20 3 > field-n20-k3.yaml
  PYTHONPATH=build/python nice -n 10 /usr/bin/python3 bench/dask_online.py field-n20-k3.yaml \
      --trials 1000 --seed 1

Exits 1 when the two runs' numbers differ.
"""
import argparse
import os
import resource
import sys
import time

import distributed

import hedge
from hedge import campaign

KEYS = ("mean", "standard_error", "standard_deviation", "trials", "seed")


def cpu_seconds():
    """This process's CPU (user + system, every thread)."""
    u = resource.getrusage(resource.RUSAGE_SELF)
    return u.ru_utime + u.ru_stime


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario")
    parser.add_argument("--trials", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()

    wall, cpu = time.perf_counter(), cpu_seconds()
    one = hedge.simulate(args.scenario, "plan", trials=args.trials, seed=args.seed,
                         method="approximate", num_threads=args.workers)
    wall, cpu = time.perf_counter() - wall, cpu_seconds() - cpu
    print(f"one machine ({args.workers} threads): {wall:.1f} s wall, {cpu:.1f} s CPU; "
          f"mean {one.mean!r} se {one.standard_error!r}")

    with distributed.LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        client.wait_for_workers(args.workers)
        before = client.run(cpu_seconds)
        wall = time.perf_counter()
        remote = campaign.simulate_many([args.scenario], "plan", trials=args.trials,
                                        seeds=[args.seed], client=client, method="approximate")[0]
        wall = time.perf_counter() - wall
        after = client.run(cpu_seconds)
    cpu = sum(after[w] - before[w] for w in after)
    print(f"LocalCluster ({args.workers} worker processes x 1 thread): {wall:.1f} s wall, "
          f"{cpu:.1f} s CPU in the workers; mean {remote.mean!r} se {remote.standard_error!r}")
    differ = [k for k in KEYS if getattr(remote, k) != getattr(one, k)]
    print("numbers equal bit for bit:", "yes" if not differ else f"NO ({', '.join(differ)})")
    print(f"load average {os.getloadavg()[0]:.1f}")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
