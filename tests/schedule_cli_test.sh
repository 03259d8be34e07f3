#!/usr/bin/env bash
# hedge schedule as a user runs it: output, JSON shape, figures, and bad input (exit 1 naming
# the value with nothing on stdout; usage errors exit 2). Needs $HEDGE and $SCENARIOS.
source "$(dirname "${BASH_SOURCE[0]}")/cli_expect.sh"

exp3="$SCENARIOS/thesis_exp3.yaml"

# Text: the best schedule beside the scenario's own and evenly spaced, the plan, the summary.
"$HEDGE" schedule "$exp3" --checkpoints 2 >"$tmp/text" 2>"$tmp/err" || fail "schedule --checkpoints 2 exited $?"
for pattern in '^  best ' "scenario's own .*\[3, 6\]" '^  evenly spaced' '^Expected reward: ' \
               '^Decision nodes' '^Schedule search: (converged|time_limit|evaluation_limit)'; do
  grep -qE -- "$pattern" "$tmp/text" || fail "text output lacks /$pattern/"
done
[ -s "$tmp/err" ] && fail "stderr not empty when piped: $(head -c 200 "$tmp/err")"

# JSON: exactly the documented members; best ends with H; the landscape for K = 2.
"$HEDGE" schedule "$exp3" --checkpoints 2 --json >"$tmp/json" || fail "--json exited $?"
python3 - "$tmp/json" <<'PY' || fail "JSON shape"
import json, sys
d = json.load(open(sys.argv[1]))
assert set(d) == {"scenario", "horizon", "best", "given", "evenly_spaced", "best_count", "landscape", "summary"}, set(d)
assert d["best"]["checkpoints"][-1] == d["horizon"] == 6.0
assert d["given"]["checkpoints"] == [3.0, 6.0]
assert d["best"]["expected_reward"] >= d["given"]["expected_reward"]
assert all(len(p) == 2 for p in d["landscape"]) and len(d["landscape"]) >= 399
assert set(d["summary"]) == {"evaluations", "seconds", "termination"}
PY

"$HEDGE" schedule "$SCENARIOS/thesis_exp1.yaml" --max-checkpoints 3 --cost 0.01 --json >"$tmp/table" ||
  fail "--max-checkpoints exited $?"
python3 - "$tmp/table" <<'PY' || fail "by_count JSON"
import json, sys
d = json.load(open(sys.argv[1]))
rows = d["by_count"]
assert [r["count"] for r in rows] == [1, 2, 3]
for a, b in zip(rows, rows[1:]):
    assert b["expected_reward"] >= a["expected_reward"]
for r in rows:
    assert abs(r["net_reward"] - (r["expected_reward"] - 0.01 * (r["count"] - 1))) < 1e-12
best = max(rows, key=lambda r: r["net_reward"])
assert d["best_count"] == best["count"]
PY

# A time limit stops the search with the best schedule so far, and says so.
"$HEDGE" schedule "$exp3" --checkpoints 2 --max-seconds 0.001 --json >"$tmp/limited" || fail "--max-seconds exited $?"
grep -q '"termination": "time_limit"' "$tmp/limited" || fail "--max-seconds 0.001 did not report time_limit"

# Figures for K = 2, K = 3 and the per-count curve.
"$HEDGE" schedule "$exp3" --checkpoints 2 -o "$tmp/landscape.svg" >/dev/null && [ -s "$tmp/landscape.svg" ] ||
  fail "K = 2 figure"
"$HEDGE" schedule "$SCENARIOS/thesis_exp1.yaml" --max-checkpoints 3 -o "$tmp/counts.png" >/dev/null &&
  [ -s "$tmp/counts.png" ] || fail "per-count figure"

# Bad values: exit 1, the value named, nothing on stdout.
expect_error 1 "--checkpoints 0" -- "$HEDGE" schedule "$exp3" --checkpoints 0
expect_error 1 "--horizon -1" -- "$HEDGE" schedule "$exp3" --checkpoints 2 --horizon -1
expect_error 1 "--horizon 0" -- "$HEDGE" schedule "$exp3" --checkpoints 2 --horizon 0
expect_error 1 "min_gap = 4" -- "$HEDGE" schedule "$exp3" --checkpoints 2 --min-gap 4
expect_error 1 "--max-checkpoints 0" -- "$HEDGE" schedule "$exp3" --max-checkpoints 0
cat >"$tmp/none.yaml" <<'YAML'
checkpoints: []
robots:
  - {name: r1, start: [0, 10], failure_rate: 0.1}
  - {name: r2, start: [10, 10], failure_rate: 0.1}
destinations:
  - {name: d1, position: [-10, 0], reward: 10}
  - {name: d2, position: [10, 0], reward: 15}
YAML
expect_error 1 "no checkpoints and no horizon" -- "$HEDGE" schedule "$tmp/none.yaml" --checkpoints 2
expect_error 1 "extension" -- "$HEDGE" schedule "$exp3" --checkpoints 2 -o "$tmp/figure.bmp"
[ -e "$tmp/figure.bmp" ] && fail "a refused figure was written"
expect_error 1 "no such file|cannot|No such" -- "$HEDGE" schedule "$tmp/missing.yaml" --checkpoints 2
# With --horizon a scenario without checkpoints is fine.
"$HEDGE" schedule "$tmp/none.yaml" --checkpoints 2 --horizon 5 --json >"$tmp/h.json" || fail "--horizon 5 exited $?"
grep -q '"horizon": 5.0' "$tmp/h.json" || fail "--horizon 5 not used"

# Usage errors: exit 2.
expect_error 2 "checkpoints" -- "$HEDGE" schedule "$exp3"
expect_error 2 "" -- "$HEDGE" schedule "$exp3" --checkpoints two
expect_error 2 "" -- "$HEDGE" schedule "$exp3" --checkpoints 2 --max-checkpoints 3
expect_error 2 "" -- "$HEDGE" schedule "$exp3" --checkpoints 2 --cost 1

finish schedule_cli_test
