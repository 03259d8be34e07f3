#!/usr/bin/python3
"""SciPy SLSQP reference for hedge's two-robot problem (docs/model.md).

The "researcher's alternative": every waypoint of the both-alive chain is a
variable, the speed limits are SLSQP inequality constraints, and the objective
is docs/model.md's exact expected counted reward, discrete choices (lone survivor's
destination, final assignment) taken as a max inside the objective.  That max,
and the report rule's jump at every checkpoint, make the objective nonsmooth
and discontinuous: SLSQP is used on it as is, with the analytic gradient of
the active branch.

Usage (Debian's Python, which has python3-scipy and python3-yaml):

    /usr/bin/python3 bench/scipy_reference.py SCENARIO.yaml [--k K] \
        [--starts N] [--gradient analytic|numeric]
    /usr/bin/python3 bench/scipy_reference.py SCENARIO.yaml [--k K] \
        --hedge-json PLAN.json
    /usr/bin/python3 bench/scipy_reference.py SCENARIO.yaml \
        --compare-hedge build/hedge --ks 1,2,4,8,16,32,64

Failure rates may be constant (failure_rate: a or survival: {...}) or change
over time ([{until: t, rate: a}, ..., {rate: a}]): every survival is
exp(-integral of the rate), the schedule's pieces integrated here. Only plane
scenarios (no geodetic frame) and only scenarios where no robot can reach a
destination before the last checkpoint are accepted: then no robot can be sent to finish early and the
both-alive chain holds waypoints only.

Timing: "seconds" is the SLSQP solve in this process (all starts, without
Python's start-up and imports); --compare-hedge times hedge as the wall clock
of the whole `hedge plan --json` command.
"""

import argparse
import itertools
import json
import math
import os
import subprocess
import sys
import tempfile
import time

# One BLAS thread: the timing should be of one core, and the machine is shared.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402
import yaml  # noqa: E402
from scipy.optimize import minimize  # noqa: E402


class ScenarioError(Exception):
    pass


class TimeLimit(Exception):
    pass


def load_raw(path):
    with open(path, encoding="utf-8") as f:
        return yaml.safe_load(f)


def with_even_checkpoints(raw, k):
    """Replace the checkpoints with k evenly spaced in (0, T], T the last."""
    checkpoints = raw.get("checkpoints") or []
    if not checkpoints or k < 1:
        raise ScenarioError("--k needs K >= 1 and at least one checkpoint")
    last = float(checkpoints[-1])
    out = dict(raw)
    out["checkpoints"] = [last * j / k for j in range(1, k + 1)]
    return out


def failure_rate(robot, where):
    """The robot's failure rate as pieces [(until, rate)], the last until = inf: a constant
    rate (or survival) is one piece; a schedule [{until: t, rate: a}, ..., {rate: a}]
    (docs/file-formats.md) is checked here, as this reference reads the YAML itself."""
    if "failure_rate" not in robot:
        survival = robot["survival"]
        return [(math.inf,
                 -math.log(float(survival["probability"])) / float(survival["time"]))]
    value = robot["failure_rate"]
    if not isinstance(value, list):
        return [(math.inf, float(value))]
    if not value:
        raise ScenarioError(f"{where}.failure_rate = []: the schedule must not be empty")
    pieces, previous = [], 0.0
    for n, piece in enumerate(value):
        at = f"{where}.failure_rate[{n}]"
        if not isinstance(piece, dict) or "rate" not in piece:
            raise ScenarioError(f"{at} = {piece!r}: want {{until: t, rate: a}} "
                                "(the last piece without until)")
        rate = float(piece["rate"])
        if not rate >= 0 or math.isinf(rate):
            raise ScenarioError(f"{at}.rate = {rate}: must be finite and >= 0")
        last = n == len(value) - 1
        if last != ("until" not in piece):
            raise ScenarioError(f"{at}: only the last piece runs to the end (without until)")
        until = math.inf if last else float(piece["until"])
        if not until > previous:
            raise ScenarioError(f"{at}.until = {until}: must be greater than {previous}")
        pieces.append((until, rate))
        previous = until
    return pieces


def cumulative_hazard(pieces, t):
    """H(t) = the integral of the rate from 0 to t (t an array), piece by piece."""
    t = np.asarray(t, dtype=float)
    total, begin = np.zeros_like(t), 0.0
    for until, rate in pieces:
        if rate > 0:
            total += rate * np.clip(np.minimum(t, until) - begin, 0.0, None)
        begin = until
    return total


class TwoRobotProblem:
    """docs/model.md's expected reward as a function of the both-alive waypoints.

    Variables z, shape (2, k, 2): z[i, j - 1] is robot i's position at tau_j
    while both robots are alive (tau_0 = 0 is the start, not a variable).
    """

    def __init__(self, raw):
        robots = raw["robots"]
        if len(robots) != 2:
            raise ScenarioError(f"need exactly two robots, got {len(robots)}")
        self.names = [r["name"] for r in robots]
        self.start = np.array([r["start"] for r in robots], dtype=float)
        self.speed = np.array([float(r.get("speed", 1.0)) for r in robots])
        if (raw.get("frame") or {}).get("type", "plane") != "plane":
            raise ScenarioError("frame: only plane scenarios (positions [x, y]) are modelled "
                                "here, not a geodetic frame's [lat, lon]")
        self.rates = [failure_rate(r, f"robots[{i}]") for i, r in enumerate(robots)]
        dests = raw["destinations"]
        self.dest = np.array([d["position"] for d in dests], dtype=float)
        self.reward = np.array([float(d["reward"]) for d in dests])
        self.cost = float(raw.get("time_cost", 1.0))
        self.tau = np.concatenate(
            ([0.0], np.array(raw.get("checkpoints") or [], dtype=float)))
        self.k = len(self.tau) - 1
        self.m = len(self.dest)
        dt = np.diff(self.tau)
        self.max_step = self.speed[:, None] * dt[None, :]  # (2, k)

        tau_k = self.tau[-1]
        for i in range(2):
            dist = np.linalg.norm(self.dest - self.start[i], axis=1)
            if np.any(dist <= self.speed[i] * tau_k):
                raise ScenarioError(
                    f"robot {self.names[i]} can reach a destination by the "
                    f"last checkpoint t = {tau_k}: early finishing is "
                    "possible, which this reference does not model")

        # p[i, j - 1]: robot i survives (tau_{j-1}, tau_j].
        # H[i, j]: robot i's cumulative hazard at tau_j (rates may change over time).
        self.hazard = np.array([cumulative_hazard(r, self.tau) for r in self.rates])
        self.p = np.exp(-np.diff(self.hazard, axis=1))
        both = self.p[0] * self.p[1]
        self.alive_before = np.concatenate(([1.0], np.cumprod(both)[:-1]))
        self.alive_last = float(np.prod(both)) if self.k else 1.0
        # Weight of "only robot i is alive at tau_j" (the other died in the
        # interval); both dying there earns nothing.
        self.lone_weight = np.vstack((
            self.alive_before * self.p[0] * (1 - self.p[1]),
            self.alive_before * (1 - self.p[0]) * self.p[1]))

    def lone_values(self, i, x):
        """Best counted reward of robot i alone at tau_j, j = 1..k, and its
        gradient in x (shape (k, 2))."""
        diff = self.dest[None, :, :] - x[:, None, :]
        dist = np.hypot(diff[..., 0], diff[..., 1])
        tau_j = self.tau[1:, None]
        arrival = tau_j + dist / self.speed[i]
        # Report at the first checkpoint at or after arrival, else at tau_k.
        report = np.minimum(np.searchsorted(self.tau, arrival, side="left"),
                            self.k)
        q = np.exp(-(self.hazard[i][report] - self.hazard[i][1:, None]))
        value = q * (self.reward[None, :] - self.cost * arrival)
        best = np.argmax(value, axis=1)
        rows = np.arange(self.k)
        d = diff[rows, best]
        norm = np.maximum(dist[rows, best], 1e-300)[:, None]
        grad = (q[rows, best] * self.cost / self.speed[i])[:, None] * d / norm
        return value[rows, best], grad, best

    def final_value(self, x1, x2):
        """Best assignment at tau_k with both alive, and its gradient."""
        xs = (x1, x2)
        psi, grads = [], []
        for i in range(2):
            diff = self.dest - xs[i]
            dist = np.maximum(np.hypot(diff[:, 0], diff[:, 1]), 1e-300)
            psi.append(self.reward
                       - self.cost * (self.tau[-1] + dist / self.speed[i]))
            grads.append((self.cost / self.speed[i]) * diff / dist[:, None])
        g1, g2 = np.zeros(2), np.zeros(2)
        if self.m == 1:
            # Rectangular assignment: one pair, the better robot takes it.
            if psi[0][0] >= psi[1][0]:
                return psi[0][0], grads[0][0], g2, (0, None)
            return psi[1][0], g1, grads[1][0], (None, 0)
        total = psi[0][:, None] + psi[1][None, :]
        np.fill_diagonal(total, -np.inf)
        a, b = np.unravel_index(np.argmax(total), total.shape)
        return total[a, b], grads[0][a], grads[1][b], (a, b)

    def value_and_grad(self, z):
        if self.k == 0:
            value = self.final_value(self.start[0], self.start[1])[0]
            return value, np.zeros(0)
        z = z.reshape(2, self.k, 2)
        grad = np.zeros_like(z)
        total = 0.0
        for i in range(2):
            value, g, _ = self.lone_values(i, z[i])
            total += float(self.lone_weight[i] @ value)
            grad[i] = self.lone_weight[i][:, None] * g
        value, g1, g2, _ = self.final_value(z[0, -1], z[1, -1])
        total += self.alive_last * value
        grad[0, -1] += self.alive_last * g1
        grad[1, -1] += self.alive_last * g2
        return total, grad.ravel()

    def value(self, z):
        return self.value_and_grad(z)[0]

    def steps(self, z):
        z = z.reshape(2, self.k, 2)
        prev = np.concatenate((self.start[:, None, :], z[:, :-1]), axis=1)
        return z - prev

    def constraints(self, z):
        # Dimensionless squared form: 1 - |step|^2 / (v dt)^2 >= 0, so that
        # short intervals are not drowned by SLSQP's absolute tolerances.
        s = self.steps(z)
        return (1.0 - np.sum(s * s, axis=2) / self.max_step ** 2).ravel()

    def constraints_jac(self, z):
        s = self.steps(z)
        k = self.k
        jac = np.zeros((2, k, 2, k, 2))
        scale = -2.0 / self.max_step ** 2
        for i in range(2):
            j = np.arange(k)
            jac[i, j, i, j, :] = scale[i][:, None] * s[i]
            jac[i, j[1:], i, j[1:] - 1, :] = -scale[i][1:, None] * s[i][1:]
        return jac.reshape(2 * k, 4 * k)

    def max_violation(self, z):
        """Largest relative excess of a step over v dt (0 when feasible)."""
        if self.k == 0:
            return 0.0
        length = np.linalg.norm(self.steps(z), axis=2)
        return float(max(0.0, np.max(length / self.max_step - 1.0)))

    def make_feasible(self, z):
        """Shorten any step SLSQP left too long, so the point is a plan."""
        z = z.reshape(2, self.k, 2).copy()
        for i in range(2):
            prev = self.start[i]
            for j in range(self.k):
                step = z[i, j] - prev
                length = np.linalg.norm(step)
                if length > self.max_step[i, j]:
                    z[i, j] = prev + step * (self.max_step[i, j] / length)
                prev = z[i, j]
        return z.ravel()

    def straight_line(self, targets):
        """Full speed from the starts toward targets[i] (never reached)."""
        z = np.zeros((2, self.k, 2))
        for i in range(2):
            u = self.dest[targets[i]] - self.start[i]
            u /= np.linalg.norm(u)
            z[i] = self.start[i] + np.outer(np.cumsum(self.max_step[i]), u)
        return z.ravel()

    def time0_assignments(self):
        """Assignments of the robots to destinations, best at time 0 first."""
        def value(pair):
            return sum(self.reward[d] - self.cost
                       * np.linalg.norm(self.dest[d] - self.start[i])
                       / self.speed[i] for i, d in enumerate(pair))
        if self.m == 1:
            pairs = [(0, 0)]
        else:
            pairs = list(itertools.permutations(range(self.m), 2))
        return sorted(pairs, key=value, reverse=True)

    def starting_points(self, n, seed):
        points = [self.straight_line(p) for p in self.time0_assignments()]
        rng = np.random.default_rng(seed)
        while len(points) < n:
            z = np.zeros((2, self.k, 2))
            for i in range(2):
                angle = rng.uniform(0, 2 * np.pi, self.k)
                length = self.max_step[i] * rng.uniform(0, 1, self.k)
                steps = length[:, None] * np.column_stack(
                    (np.cos(angle), np.sin(angle)))
                z[i] = self.start[i] + np.cumsum(steps, axis=0)
            points.append(z.ravel())
        return points[:n]


def solve(problem, starts=1, seed=0, ftol=1e-10, maxiter=5000,
          max_seconds=math.inf, gradient="analytic"):
    """SLSQP from each start; returns a dict of the best (re-evaluated).

    gradient "numeric" leaves every derivative to SLSQP's finite differences
    (objective and constraints), as a first attempt would.
    """
    t0 = time.perf_counter()
    if problem.k == 0:
        return {"k": 0, "expected_reward": problem.value(np.zeros(0)),
                "seconds": time.perf_counter() - t0, "iterations": 0,
                "success": True, "message": "no variables",
                "_z": np.zeros(0)}
    constraint = {"type": "ineq", "fun": problem.constraints}
    if gradient == "analytic":
        constraint["jac"] = problem.constraints_jac

        def objective(z):
            value, grad = problem.value_and_grad(z)
            return -value, -grad
    else:
        def objective(z):
            return -problem.value(z)
    best = None
    iterations = 0
    messages = []
    success = True
    for z0 in problem.starting_points(starts, seed):
        last = [z0, 0]  # latest iterate and iteration count

        def watch(zk, last=last):
            last[0], last[1] = zk, last[1] + 1
            if time.perf_counter() - t0 > max_seconds:
                raise TimeLimit

        try:
            res = minimize(objective, z0, jac=gradient == "analytic",
                           method="SLSQP",
                           constraints=[constraint], callback=watch,
                           options={"ftol": ftol, "maxiter": maxiter})
            z, nit, ok, msg = res.x, res.nit, res.success, res.message
            stopped = False
        except TimeLimit:
            z, nit, ok, stopped = last[0], last[1], False, True
            msg = f"stopped after {max_seconds} s"
        iterations += nit
        success = success and ok
        messages.append(msg)
        # The exact objective at a feasible point, not SLSQP's own number.
        zf = problem.make_feasible(z)
        value = problem.value(zf)
        if best is None or value > best[0]:
            best = (value, zf, problem.max_violation(z), problem.value(z))
        if stopped:
            break
    return {"k": problem.k, "expected_reward": best[0],
            "seconds": time.perf_counter() - t0, "iterations": iterations,
            "success": bool(success),
            "message": "; ".join(sorted(set(messages))),
            "slsqp_objective": best[3], "max_step_violation": best[2],
            "starts": len(messages), "gradient": gradient, "_z": best[1]}


def hedge_chain(problem, plan):
    """Waypoints of hedge's both-alive decision nodes as our variables."""
    chain = sorted((n for n in plan["nodes"] if n["kind"] == "decision"
                    and not n["dead"] and not n["finished"]),
                   key=lambda n: n["checkpoint"])
    if [n["checkpoint"] for n in chain] != list(range(problem.k)):
        raise ScenarioError("hedge's plan has no full both-alive chain")
    if any(n.get("finishing") for n in chain):
        raise ScenarioError("hedge's plan finishes early")
    z = np.array([[n["waypoints"][name] for n in chain]
                  for name in problem.names], dtype=float)
    return z.ravel()


def evaluate_hedge(problem, plan):
    z = hedge_chain(problem, plan) if problem.k else np.zeros(0)
    ours = problem.value(z)
    return {"hedge_expected_reward": plan["expected_reward"],
            "reference_at_hedge_plan": ours,
            "difference": ours - plan["expected_reward"],
            "max_step_violation": problem.max_violation(z)}


def run_hedge(binary, path):
    t0 = time.perf_counter()
    out = subprocess.run([binary, "plan", "--json", path], check=True,
                         capture_output=True, text=True)
    return json.loads(out.stdout), time.perf_counter() - t0


def compare(raw, args):
    rows = []
    skip = False
    for k in [int(s) for s in args.ks.split(",")]:
        scenario = with_even_checkpoints(raw, k)
        problem = TwoRobotProblem(scenario)
        with tempfile.NamedTemporaryFile("w", suffix=".yaml",
                                         delete=False) as f:
            yaml.safe_dump(scenario, f, sort_keys=False)
            path = f.name
        try:
            plan, wall = run_hedge(args.compare_hedge, path)
        finally:
            os.unlink(path)
        check = evaluate_hedge(problem, plan)
        row = {"k": k, "nodes": len(plan["nodes"]), "hedge_wall": wall,
               "hedge_total": plan["summary"].get("total_seconds"),
               "hedge": plan["expected_reward"],
               "check": check["difference"],
               "hedge_violation": check["max_step_violation"]}
        if not skip and k <= args.scipy_max_k:
            res = solve(problem, args.starts, args.seed, args.ftol,
                        args.maxiter, args.max_scipy_seconds, args.gradient)
            res.pop("_z")
            row["scipy"] = res
            skip = res["seconds"] > args.max_scipy_seconds
        print(json.dumps(row), file=sys.stderr, flush=True)
        rows.append(row)
    print_table(rows)


def print_table(rows):
    print("| k | tree nodes | hedge s (wall) | hedge E | SciPy SLSQP s "
          "| SciPy iters | SciPy E | SciPy E - hedge E "
          "| ref(hedge plan) - hedge E |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        s = r.get("scipy")
        if s is None:
            scipy_cells = "not run | | not run | "
        else:
            flag = "" if s["success"] else " (no success)"
            scipy_cells = (f"{s['seconds']:.3f} | {s['iterations']} | "
                           f"{s['expected_reward']:.9f}{flag} | "
                           f"{s['expected_reward'] - r['hedge']:+.2e}")
        print(f"| {r['k']} | {r['nodes']} | {r['hedge_wall']:.3f} | "
              f"{r['hedge']:.9f} | {scipy_cells} | {r['check']:+.1e} |")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario")
    parser.add_argument("--k", type=int,
                        help="replace checkpoints by K evenly spaced")
    parser.add_argument("--starts", type=int, default=1)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--gradient", choices=("analytic", "numeric"),
                        default="analytic")
    parser.add_argument("--ftol", type=float, default=1e-10)
    parser.add_argument("--maxiter", type=int, default=5000)
    parser.add_argument("--hedge-json", metavar="PLAN",
                        help="evaluate the objective at hedge's plan")
    parser.add_argument("--compare-hedge", metavar="HEDGE_BINARY")
    parser.add_argument("--ks", default="1,2,4,8,16,32,64")
    parser.add_argument("--max-scipy-seconds", type=float, default=600.0)
    parser.add_argument("--scipy-max-k", type=int, default=1 << 30,
                        help="time only hedge above this k (SLSQP grows ~k^4)")
    parser.add_argument("--print-waypoints", action="store_true")
    args = parser.parse_args()

    try:
        raw = load_raw(args.scenario)
        if args.compare_hedge:
            compare(raw, args)
            return 0
        if args.k is not None:
            raw = with_even_checkpoints(raw, args.k)
        problem = TwoRobotProblem(raw)
        if args.hedge_json:
            with open(args.hedge_json, encoding="utf-8") as f:
                print(json.dumps(evaluate_hedge(problem, json.load(f))))
            return 0
        res = solve(problem, args.starts, args.seed, args.ftol, args.maxiter,
                    args.max_scipy_seconds, args.gradient)
        z = res.pop("_z")
        if args.print_waypoints:
            res["waypoints"] = z.reshape(2, problem.k, 2).tolist()
        print(json.dumps(res))
    except ScenarioError as e:
        print(f"{args.scenario}: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
