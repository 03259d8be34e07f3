#!/usr/bin/env bash
# hedge simulate's --failure-times, --trace and --method (issue 19) as a user runs them.
source "$(dirname "${BASH_SOURCE[0]}")/cli_expect.sh"

# Hand-chosen failure times for thesis experiment 3 under fixed (docs/model.md): r1 heads for
# d1 ((-10,0), 10 + 10 = 14.14 away, reward 10), r2 for d2 ((10,0), 10 away, reward 15), c = 1,
# checkpoints 3 and 6; nobody fails after 6, so a robot alive at 6 counts:
#   trial 0: both survive: (10 - sqrt(200)) + (15 - 10)
#   trial 1: r1 dies at 2: r2 alone (lone survivor at tau_1 heads on to d2): 15 - 10
#   trial 2: r2 dies at 5.5 (after tau_1, before tau_2): r1 alone from tau_2: its best is d1
#            (it has driven 6 toward d1): 10 - sqrt(200)
cat >"$tmp/times.csv" <<'CSV'
trial,robot,time
0,r1,
0,r2,inf
1,r1,2
1,r2,
2,r1,
2,r2,5.5
CSV
expected=$(python3 -c "import math; print(f'{((10 - math.sqrt(200)) + 5 + 5 + (10 - math.sqrt(200))) / 3:.6f}')")
expect 0 "mean +$expected" -- "$HEDGE" simulate "$SCENARIOS/thesis_exp3.yaml" --policy fixed --failure-times "$tmp/times.csv"
expect 0 "mean +$expected" -- "$HEDGE" simulate "$SCENARIOS/thesis_exp3.yaml" --policy fixed --method approximate --failure-times "$tmp/times.csv"
expect 0 '"failure_times": ' -- "$HEDGE" simulate "$SCENARIOS/thesis_exp3.yaml" --failure-times "$tmp/times.csv" --json

# A malformed file: exit 1, the line and value named, nothing on stdout.
bad() {
  printf "$1" >"$tmp/bad.csv"
  expect 1 "$2" -- "$HEDGE" simulate "$SCENARIOS/thesis_exp3.yaml" --failure-times "$tmp/bad.csv"
  if [ -n "$("$HEDGE" simulate "$SCENARIOS/thesis_exp3.yaml" --failure-times "$tmp/bad.csv" 2>/dev/null)" ]; then
    fail "a bad failure-times file printed on stdout"
  fi
}
bad 'trial,robot,time\n0,r1,1\n' "bad.csv: trial 0 has no row for robot r2"
bad 'trial,robot,time\n0,r1,-1\n0,r2,\n' "bad.csv:2: time = -1: must be > 0"
bad 'trial,robot,time\n0,r1,nan\n0,r2,\n' "bad.csv:2: time = nan"
bad 'trial,robot,time\n0,r1,1\n0,r9,1\n' "bad.csv:3: robot = 'r9'"
bad 'trial,robot,time\n0,r1,1\n0,r2,1\n2,r1,1\n2,r2,1\n' "trial 1 is missing"
bad 'trial,robot,time\n0,r1,1\n0,r2,1\n0,r2,2\n' "bad.csv:4: trial 0, robot r2: a second row"
bad 'robot,trial,time\n' "bad.csv:1: header"
expect 1 "cannot read failure times" -- "$HEDGE" simulate "$SCENARIOS/thesis_exp3.yaml" --failure-times "$tmp/none.csv"

# --trace: one JSON object per trial whose counted rewards add up to the trial's reward, and
# whose mean is the summary's.
for method in exact approximate; do
  for policy in plan reactive; do
    "$HEDGE" simulate "$SCENARIOS/early_finish.yaml" --trials 3000 --seed 5 --policy "$policy" \
      --method "$method" --trace "$tmp/trace.jsonl" --json >"$tmp/summary.json" 2>/dev/null
    if ! python3 - "$tmp/trace.jsonl" "$tmp/summary.json" <<'PY'
import json, sys
lines = [json.loads(line) for line in open(sys.argv[1])]
summary = json.load(open(sys.argv[2]))
assert [l["trial"] for l in lines] == list(range(3000)), "trials 0..2999 in order"
for l in lines:
    counted = sum(c["reward"] for c in l["completions"] if c["counted"])
    assert abs(counted - l["reward"]) <= 1e-9, (l["trial"], counted, l["reward"])
    assert l["checkpoints"][0]["time"] == 0 and set(l["checkpoints"][0]["positions"]) == {"r1", "r2"}
mean = sum(l["reward"] for l in lines) / len(lines)
assert abs(mean - summary["mean"]) <= 1e-12 * max(1, abs(mean)), (mean, summary["mean"])
PY
    then
      fail "the $method/$policy trace does not add up"
    else
      echo "ok: $method/$policy trace adds up"
    fi
  done
done
# The approximate policy paired with the baselines on the same trials, and the bound.
expect 0 "fixed +[0-9.]+ +[0-9.-]+ +0\.[0-9]+" -- "$HEDGE" simulate "$SCENARIOS/three_robots.yaml" --trials 500 --method approximate
expect 0 '"difference_standard_error"' -- "$HEDGE" simulate "$SCENARIOS/three_robots.yaml" --trials 500 --method approximate --json
expect 1 "cannot write" -- "$HEDGE" simulate "$SCENARIOS/early_finish.yaml" --trials 10 --trace "$tmp/no-such-dir/t.jsonl"
expect 1 "no online form" -- "$HEDGE" simulate "$SCENARIOS/early_finish.yaml" --trials 10 --method approximate --policy committed:r1=near
expect 2 "" -- "$HEDGE" simulate "$SCENARIOS/early_finish.yaml" --method fast
finish simulate_cli_test
