#!/usr/bin/env bash
# hedge next as a user runs it: the orders at a checkpoint from a saved plan and by planning
# again, the JSON shape, the remaining mission as a scenario file, and bad input (exit 1 naming
# the value with nothing on stdout; usage errors exit 2). Then, for every shipped scenario,
# `next --plan` at every node of its plan gives that node's orders as the plan JSON lists them.
# Needs $HEDGE and $SCENARIOS.
source "$(dirname "${BASH_SOURCE[0]}")/cli_expect.sh"

exp3="$SCENARIOS/thesis_exp3.yaml"
"$HEDGE" plan "$exp3" --json >"$tmp/exp3.json" || fail "plan exp3 exited $?"

# Text at the start: one line per robot, the value, the method.
"$HEDGE" next "$exp3" >"$tmp/text" 2>"$tmp/err" || fail "next at the start exited $?"
for pattern in '^Orders for thesis-experiment-3 at checkpoint 0 \(t = 0\), method exact:' \
               '^  r1  waypoint \(' '^  r2  waypoint \(' '^Expected reward from here: '; do
  grep -qE -- "$pattern" "$tmp/text" || fail "text output lacks /$pattern/: $(cat "$tmp/text")"
done
# Only the line saying which method planned the remaining mission, and why.
grep -qv '^hedge next: method ' "$tmp/err" && fail "stderr not empty: $(head -c 200 "$tmp/err")"

# The same state, the same orders.
"$HEDGE" next "$exp3" --json >"$tmp/a.json" && "$HEDGE" next "$exp3" --json >"$tmp/b.json" &&
  cmp -s "$tmp/a.json" "$tmp/b.json" || fail "two runs on the same state differ"

# JSON: the documented members; at the start, the plan's root waypoints and value.
"$HEDGE" next --plan "$tmp/exp3.json" --json >"$tmp/root.json" || fail "next --plan exited $?"
python3 - "$tmp/root.json" "$tmp/a.json" "$tmp/exp3.json" <<'PY' || fail "root JSON"
import json, sys
looked, replanned, plan = (json.load(open(p)) for p in sys.argv[1:])
for d in (looked, replanned):
    assert set(d) == {"checkpoint", "time", "expected_reward", "method", "orders"}, set(d)
    assert d["checkpoint"] == 0 and d["time"] == 0.0
    assert set(d["orders"]) == {"r1", "r2"}
    for r, order in d["orders"].items():
        assert order == {"kind": "waypoint", "position": plan["nodes"][0]["waypoints"][r]}, (r, order)
    assert abs(d["expected_reward"] - plan["expected_reward"]) < 1e-9 * max(1, abs(plan["expected_reward"]))
assert looked["method"] == "plan" and replanned["method"] == "exact"
PY

# r2 dies before tau_1 = 3: r1 alone, its route fixed. From the plan and by planning again
# from r1's position there, the same destination, worth the plan's outcome there.
"$HEDGE" next --plan "$tmp/exp3.json" --at 1 --alive r1 --json >"$tmp/lone_plan.json" ||
  fail "next --plan --at 1 exited $?"
position=$(python3 -c "import json,sys; p=json.load(open(sys.argv[1]))['nodes'][0]['waypoints']['r1']; print('%r,%r' % tuple(p))" "$tmp/exp3.json")
"$HEDGE" next "$exp3" --at 1 --alive r1 --position "r1=$position" --json \
  --remaining-scenario "$tmp/rest.yaml" >"$tmp/lone_exact.json" || fail "next --at 1 exited $?"
python3 - "$tmp/lone_plan.json" "$tmp/lone_exact.json" "$tmp/exp3.json" <<'PY' || fail "lone survivor"
import json, sys
looked, replanned, plan = (json.load(open(p)) for p in sys.argv[1:])
node = next(n for n in plan["nodes"] if n["checkpoint"] == 1 and n["alive"] == ["r1"])
outcome = next(o for o in plan["outcomes"] if o["node"] == node["id"])
(route,) = outcome["routes"]
for d in (looked, replanned):
    assert d["checkpoint"] == 1 and d["time"] == 3.0, d
    assert d["orders"] == {"r1": {"kind": "destination", "destination": route["destination"]}}, d
    value = outcome["contribution"] / node["probability"]
    assert abs(d["expected_reward"] - value) < 1e-9, (d["expected_reward"], value)
PY
# The remaining mission is a scenario of its own: r1 at its position, rewards M_d - c tau_1,
# one checkpoint left at 6 - 3; planned, worth what next said.
grep -qF "name: \"thesis-experiment-3@3\"" "$tmp/rest.yaml" || fail "remaining name: $(cat "$tmp/rest.yaml")"
grep -qF "checkpoints: [3]" "$tmp/rest.yaml" || fail "remaining checkpoints: $(cat "$tmp/rest.yaml")"
grep -qF "reward: 7}" "$tmp/rest.yaml" && grep -qF "reward: 12}" "$tmp/rest.yaml" ||
  fail "remaining rewards 10 - 3 and 15 - 3: $(cat "$tmp/rest.yaml")"
"$HEDGE" plan "$tmp/rest.yaml" --json >"$tmp/rest.json" || fail "plan of the remaining mission exited $?"
python3 - "$tmp/rest.json" "$tmp/lone_exact.json" <<'PY' || fail "remaining plan value"
import json, sys
rest, said = (json.load(open(p)) for p in sys.argv[1:])
assert abs(rest["expected_reward"] - said["expected_reward"]) < 1e-12, (rest["expected_reward"], said)
assert [r["name"] for r in rest["input"]["robots"]] == ["r1"]
PY

# Both alive at tau_1: the plan's waypoints for node 1; a finished robot leaves the orders.
"$HEDGE" next --plan "$tmp/exp3.json" --at 1 --alive r1,r2 >"$tmp/both" || fail "--alive r1,r2 exited $?"
grep -qE '^  r1  waypoint \(0\.75' "$tmp/both" || fail "node 1 waypoint: $(cat "$tmp/both")"
"$HEDGE" next "$exp3" --at 2 --alive r1 --finished r2=d2 --position r1=0,4 --json >"$tmp/fin.json" ||
  fail "--finished exited $?"
python3 - "$tmp/fin.json" <<'PY' || fail "finished robot"
import json, sys
d = json.load(open(sys.argv[1]))
# d2 is closed: r1 drives to d1 from (0, 4) at t = 6, arriving at 6 + sqrt(116); no failure after
# tau_k, so it counts 10 - (6 + sqrt(116)).
assert d["orders"] == {"r1": {"kind": "destination", "destination": "d1"}}, d
assert abs(d["expected_reward"] - (10 - 6 - 116 ** 0.5)) < 1e-9, d
PY
# Nobody left: nothing to do.
"$HEDGE" next "$exp3" --at 1 --alive - >"$tmp/none" || fail "--alive - exited $?"
grep -qF "nobody is alive and unfinished" "$tmp/none" || fail "nobody alive: $(cat "$tmp/none")"

# Bad input: exit 1 naming the value, nothing on stdout, no remaining file.
expect_error 1 "--alive r9: unknown robot 'r9'" -- "$HEDGE" next "$exp3" --at 1 --alive r1,r9 --position r1=0,0
expect_error 1 "--finished r2=d7: unknown destination 'd7'" -- "$HEDGE" next "$exp3" --at 1 --alive r1 --finished r2=d7 --position r1=0,0
expect_error 1 "--finished rr2=d1: unknown robot 'rr2', did you mean 'r2'" -- "$HEDGE" next "$exp3" --at 1 --alive r1 --finished rr2=d1 --position r1=0,0
expect_error 1 "--closed east: unknown destination 'east'" -- "$HEDGE" next "$exp3" --at 1 --alive r1 --closed east --position r1=0,0
expect_error 1 "--finished r1=d1: r1 is also in --alive" -- "$HEDGE" next "$exp3" --at 1 --alive r1 --finished r1=d1 --position r1=0,0
expect_error 1 "--at 3: past the last checkpoint" -- "$HEDGE" next "$exp3" --at 3 --alive r1 --position r1=0,0
expect_error 1 "--position r1=1,x: '1,x' is not X,Y" -- "$HEDGE" next "$exp3" --at 1 --alive r1 --position r1=1,x
expect_error 1 "--position r1=1: '1' is not X,Y" -- "$HEDGE" next "$exp3" --at 1 --alive r1 --position r1=1
expect_error 1 "--position r2=1,2: r2 is not in --alive" -- "$HEDGE" next "$exp3" --at 1 --alive r1 --position r1=0,0 --position r2=1,2
expect_error 1 "--position r1=X,Y is required" -- "$HEDGE" next "$exp3" --at 1 --alive r1
expect_error 1 "position of r1 = \(5, 5\): the plan has \(1.45" -- "$HEDGE" next --plan "$tmp/exp3.json" --at 1 --alive r1,r2 --position r1=5,5
expect_error 1 "r2: finished at d2 in the state, (alive|dead) in the plan" -- "$HEDGE" next --plan "$tmp/exp3.json" --at 1 --alive r1 --finished r2=d2
expect_error 1 "--remaining-scenario .*: nothing remains to plan \(no robot is alive\)" -- "$HEDGE" next "$exp3" --at 1 --alive - --remaining-scenario "$tmp/never.yaml"
expect_error 1 "nothing remains to plan \(every destination is closed\)" -- "$HEDGE" next "$exp3" --at 2 --alive r1 --closed d1,d2 --position r1=0,0 --remaining-scenario "$tmp/never.yaml"
[ -e "$tmp/never.yaml" ] && fail "--remaining-scenario written on an error"
expect_error 1 "missing.yaml" -- "$HEDGE" next "$tmp/missing.yaml"
# Usage errors exit 2.
expect_error 2 "give a scenario FILE or --plan" -- "$HEDGE" next
expect_error 2 "excludes" -- "$HEDGE" next "$exp3" --plan "$tmp/exp3.json"
expect_error 2 "--at" -- "$HEDGE" next "$exp3" --at -1
expect_error 2 "--bogus" -- "$HEDGE" next "$exp3" --bogus

# Every node (up to 60) of every shipped scenario's plan: next --plan gives the node's orders as the plan
# JSON lists them (waypoints, finish orders, the outcome's routes), from the state the JSON
# describes (positions given, so that deaths at other times are told apart).
for file in "$SCENARIOS"/*.yaml; do
  name=$(basename "$file" .yaml)
  "$HEDGE" plan "$file" --json >"$tmp/$name.json" || { fail "plan $name exited $?"; continue; }
  python3 - "$HEDGE" "$tmp/$name.json" <<'PY' || fail "next --plan at every node of $name"
import json, subprocess, sys
hedge, path = sys.argv[1:]
plan = json.load(open(path))
outcomes = {o["node"]: o for o in plan["outcomes"]}
checked = 0
# Large plans: every node would be a process each; a fixed spread of 60 of them (mission_test
# walks every node of every shipped plan in the library).
nodes = plan["nodes"]
if len(nodes) > 60:
    nodes = [nodes[i * len(nodes) // 60] for i in range(60)]
for node in nodes:
    args = [hedge, "next", "--plan", path, "--json", "--at", str(node["checkpoint"]),
            "--alive", ",".join(node["alive"]) or "-"]
    for robot, destination in node["finished"].items():
        args += ["--finished", f"{robot}={destination}"]
    if node["closed"]:
        args += ["--closed", ",".join(node["closed"])]
    for robot in node["alive"]:
        x, y = node["positions"][robot]
        args += ["--position", f"{robot}={x!r},{y!r}"]
    got = json.loads(subprocess.run(args, check=True, capture_output=True, text=True).stdout)
    assert got["checkpoint"] == node["checkpoint"] and got["method"] == "plan", got
    want = {}
    if node["kind"] == "decision":
        for robot in node["alive"]:
            if robot in node["finishing"]:
                want[robot] = {"kind": "finish", "destination": node["finishing"][robot]}
            else:
                want[robot] = {"kind": "waypoint", "position": node["waypoints"][robot]}
    else:
        routes = {r["robot"]: r["destination"] for r in outcomes.get(node["id"], {"routes": []})["routes"]}
        for robot in node["alive"]:
            want[robot] = ({"kind": "destination", "destination": routes[robot]} if robot in routes
                           else {"kind": "idle"})
    # Positions to 1e-12 relative: a geodetic plan's degrees go through the projection twice
    # (the JSON's and next's), which may move the last digit.
    def same(a, b):
        if a.keys() != b.keys():
            return False
        for robot, order in a.items():
            other = dict(b[robot])
            if "position" in order:
                p, q = order["position"], other.pop("position", None)
                if q is None or any(abs(u - v) > 1e-12 * max(1.0, abs(v)) for u, v in zip(p, q)):
                    return False
            if {k: v for k, v in order.items() if k != "position"} != other:
                return False
        return True
    assert same(got["orders"], want), (node["id"], got["orders"], want)
    checked += 1
print(f"{path}: {checked} nodes")
PY
done

# --method approximate without --plan (issue 19 item 3): the approximate orders, said on stderr.
"$HEDGE" next "$SCENARIOS/four_robots.yaml" --method approximate --json >"$tmp/out" 2>"$tmp/err"
if [ $? -ne 0 ] || ! grep -q '"method": "approximate"' "$tmp/out" ||
   ! grep -q '^hedge next: method approximate: as requested' "$tmp/err"; then
  fail "next --method approximate: $(head -c 300 "$tmp/err")"
else
  echo "ok: next --method approximate"
fi
expect_error 2 "greedy not in" -- "$HEDGE" next "$SCENARIOS/four_robots.yaml" --method greedy

finish next_cli_test
