#!/usr/bin/env bash
# The CLI as a user runs it: exit statuses and messages. Needs $HEDGE and $SCENARIOS.
source "$(dirname "${BASH_SOURCE[0]}")/cli_expect.sh"

expect 0 "Expected reward: 0.6598" -- "$HEDGE" plan "$SCENARIOS/thesis_exp1.yaml"
expect 0 "22.61%" -- "$HEDGE" plan "$SCENARIOS/thesis_exp3.yaml"
expect 0 '"expected_reward"' -- "$HEDGE" plan "$SCENARIOS/thesis_fig14.yaml" --json
expect 0 "4 decision nodes" -- "$HEDGE" plan "$SCENARIOS/thesis_fig14.yaml" --dry-run
# --max-seconds 0 means no limit (the project's convention for budgets); a negative budget is a usage error.
expect 0 "Expected reward: 0.6598" -- "$HEDGE" plan "$SCENARIOS/thesis_exp1.yaml" --max-seconds 0
expect 2 "max-seconds" -- "$HEDGE" plan "$SCENARIOS/thesis_exp1.yaml" --max-seconds -1

# The JSON on stdout parses and stderr stays out of it.
"$HEDGE" plan "$SCENARIOS/thesis_exp1.yaml" --json >"$tmp/plan.json" 2>/dev/null
if [ "$(head -c1 "$tmp/plan.json")" != "{" ] || ! grep -qE '"expected_reward": 0\.6598' "$tmp/plan.json"; then
  fail "--json output is not the plan's JSON object"
fi

cat >"$tmp/negative_rate.yaml" <<'YAML'
checkpoints: [5.0]
robots:
  - {name: r1, start: [0, 10], failure_rate: -0.2}
  - {name: r2, start: [10, 10], failure_rate: 0.1}
destinations:
  - {name: d1, position: [-10, 0], reward: 10}
YAML
expect 1 "robots\[0\]\.failure_rate = -0.2" -- "$HEDGE" plan "$tmp/negative_rate.yaml"

# A failure-rate schedule (docs/file-formats.md): the wear-out example plans and simulates;
# each bad schedule is exit 1 naming the piece and the value, with nothing on stdout.
expect 0 "Expected reward: 0\.692" -- "$HEDGE" plan "$SCENARIOS/wear_out.yaml"
expect 0 "exact expected reward   0\.692" -- "$HEDGE" simulate "$SCENARIOS/wear_out.yaml" --trials 20000
bad_schedule() {
  local rate=$1 pattern=$2
  printf 'checkpoints: [10, 30]\nrobots:\n  - {name: r1, start: [0, 0], failure_rate: %s}\ndestinations:\n  - {name: d1, position: [5, 0], reward: 10}\n' "$rate" >"$tmp/schedule.yaml"
  expect 1 "$pattern" -- "$HEDGE" plan "$tmp/schedule.yaml"
  if [ -n "$("$HEDGE" plan "$tmp/schedule.yaml" 2>/dev/null)" ]; then
    echo "FAIL: a bad schedule ($rate) wrote to stdout"; failures=$((failures + 1))
  fi
}
bad_schedule "[]" "robots\[0\]\.failure_rate = \[\]: the schedule must not be empty"
bad_schedule "[{until: 20, rate: 0.01}, {until: 10, rate: 0.02}, {rate: 0.05}]" "failure_rate\[1\]\.until = 10: must be greater than robots\[0\]\.failure_rate\[0\]\.until = 20"
bad_schedule "[{until: 0, rate: 0.01}, {rate: 0.05}]" "failure_rate\[0\]\.until = 0: must be > 0"
bad_schedule "[{until: 20, rate: -0.01}, {rate: 0.05}]" "failure_rate\[0\]\.rate = -0.01: must be >= 0"
bad_schedule "[{until: 20}, {rate: 0.05}]" "failure_rate\[0\]\.rate: missing"
bad_schedule "[{until: 20, rate: 0.01}, {until: 30, rate: 0.05}]" "failure_rate\[1\]\.until = 30: the last piece runs to the end"

# A robot forced to a losing destination: a warning on stderr naming it and robots_may_idle,
# none once idling is allowed (issue 22, item 4).
cat >"$tmp/unreach.yaml" <<'YAML'
checkpoints: [5.0]
robots:
  - {name: r1, start: [0, 0], failure_rate: 0.2}
  - {name: r2, start: [1, 0], failure_rate: 0.2}
destinations:
  - {name: far, position: [1000000000, 0], reward: 10}
  - {name: d2, position: [3, 0], reward: 10}
YAML
"$HEDGE" plan "$tmp/unreach.yaml" >"$tmp/unreach.out" 2>"$tmp/unreach.err"
if [ $? -ne 0 ] || ! grep -qE "^hedge plan: warning: r1 is sent to far at a loss in every branch .*robots_may_idle: true" "$tmp/unreach.err" ||
   grep -q warning "$tmp/unreach.out"; then
  echo "FAIL: no forced-loss warning on stderr"; cat "$tmp/unreach.err"; failures=$((failures + 1))
fi
{ echo "robots_may_idle: true"; cat "$tmp/unreach.yaml"; } >"$tmp/unreach_idle.yaml"
if "$HEDGE" plan "$tmp/unreach_idle.yaml" 2>&1 >/dev/null | grep -q warning; then
  echo "FAIL: a forced-loss warning although robots may idle"; failures=$((failures + 1))
fi
# --dry-run over a size limit: a report on stdout, exit 0, naming the limit and by how much.
expect 0 "too large to plan: .*more than the limit of 2 by 2" -- "$HEDGE" plan "$SCENARIOS/thesis_fig14.yaml" --dry-run --max-decision-nodes 2

cat >"$tmp/unsorted.yaml" <<'YAML'
checkpoints: [5.0, 3.0]
robots:
  - {name: r1, start: [0, 10], failure_rate: 0.1}
destinations:
  - {name: d1, position: [-10, 0], reward: 10}
YAML
expect 1 "checkpoints\[1\]" -- "$HEDGE" plan "$tmp/unsorted.yaml"

cat >"$tmp/missing.yaml" <<'YAML'
checkpoints: [5.0]
robots:
  - {name: r1, failure_rate: 0.1}
destinations:
  - {name: d1, position: [-10, 0], reward: 10}
YAML
expect 1 "robots\[0\]\.start" -- "$HEDGE" plan "$tmp/missing.yaml"

printf 'robots: [\n  - {name: r1' >"$tmp/malformed.yaml"
expect 1 "malformed.yaml" -- "$HEDGE" plan "$tmp/malformed.yaml"
expect 1 "does-not-exist.yaml" -- "$HEDGE" plan "$tmp/does-not-exist.yaml"

cat >"$tmp/early.yaml" <<'YAML'
checkpoints: [5.0, 10.0]
robots:
  - {name: r1, start: [0, 0], failure_rate: 0.1}
  - {name: r2, start: [0, 30], failure_rate: 0.1}
destinations:
  - {name: d1, position: [3, 0], reward: 10}
YAML
expect 0 "r1 +-> d1 .*completes with probability  60.65%" -- "$HEDGE" plan "$tmp/early.yaml"
expect 1 "more than the limit of 2" -- "$HEDGE" plan "$SCENARIOS/thesis_fig14.yaml" --method exact --max-decision-nodes 2
# --method (issue 19): auto says which and why; every plan reports the bound and the gap.
expect 0 "^hedge plan: method exact: 2 robots x 1 checkpoint fit" -- "$HEDGE" plan "$SCENARIOS/thesis_exp1.yaml"
# Plurals (issue 22): one robot, one checkpoint, one node are singular.
cat > "$tmp/one.yaml" <<'YAML'
checkpoints: [5]
robots:
  - {name: r1, start: [0, 0], failure_rate: 0.1}
destinations:
  - {name: d1, position: [3, 0], reward: 10}
YAML
expect 0 "one.yaml: 1 robot, 1 checkpoint: 1 tree node, 0 decision nodes \(limit" -- "$HEDGE" plan "$tmp/one.yaml" --dry-run
expect 0 "\(1 robot, 1 destination, 1 checkpoint: 1 tree node, 0 decision nodes; model" -- "$HEDGE" plan "$tmp/one.yaml" --dry-run
expect 0 "Upper bound on any policy: [0-9.]+ \(clairvoyant-exact\); gap" -- "$HEDGE" plan "$SCENARIOS/thesis_exp1.yaml"
expect 0 '"bound": \{"confidence":null,"method":"clairvoyant-exact"' -- "$HEDGE" plan "$SCENARIOS/thesis_exp1.yaml" --json
expect 0 '"method":"approximate"' -- "$HEDGE" plan "$SCENARIOS/four_robots.yaml" --method approximate --json
expect 0 "Expected reward: [0-9.]+ \(approximate method\)" -- "$HEDGE" plan "$SCENARIOS/three_robots.yaml" --method approximate
expect 2 "method: greedy not in" -- "$HEDGE" plan "$SCENARIOS/thesis_exp1.yaml" --method greedy
expect 0 '"method": "approximate"' -- "$HEDGE" compare "$SCENARIOS/three_robots.yaml" --method approximate --trials 200 --json
# A geodetic team too large for the whole approximate tree: its orders in [lat, lon], as the
# rest of the output (not the plane's metres).
{
  echo "name: geodetic-eight"
  echo "frame: {type: geodetic, origin: [38.40640, -110.79190]}"
  echo "checkpoints: [600.0, 1200.0, 1800.0]"
  echo "robots:"
  for i in 1 2 3 4 5 6 7 8; do
    echo "  - {name: rover_$i, start: [38.406$i, -110.79$i], speed: 1.0, survival: {probability: 0.8, time: 1800.0}}"
  done
  echo "destinations:"
  for i in 1 2 3 4 5 6 7 8; do
    echo "  - {name: site_$i, position: [38.41$i, -110.78$i], reward: 4000.0}"
  done
} > "$tmp/geodetic_eight.yaml"
expect 0 "rover_1 +waypoint \( *38\.[0-9]{7}, -110\.[0-9]{7}\)" -- "$HEDGE" plan "$tmp/geodetic_eight.yaml" --method approximate
expect 0 '^ +38\.[0-9]+,$' -- "$HEDGE" plan "$tmp/geodetic_eight.yaml" --method approximate --json
# -o writes that output to the file (stdout says so), with how the branch ended.
expect 0 "^wrote $tmp/eight.json$" -- "$HEDGE" plan "$tmp/geodetic_eight.yaml" --method approximate --json -o "$tmp/eight.json"
python3 -c "
import json, sys
d = json.load(open(sys.argv[1]))
assert d['summary']['termination'] == 'converged' and len(d['all_alive_branch']) >= 1, d['summary']
" "$tmp/eight.json" || fail "large-team plan -o: $(head -c 300 "$tmp/eight.json")"
expect 0 "^wrote $tmp/eight.txt$" -- "$HEDGE" plan "$tmp/geodetic_eight.yaml" --method approximate -o "$tmp/eight.txt"
grep -q "^Decided in .* (converged)$" "$tmp/eight.txt" || fail "large-team plan -o text: $(tail -c 200 "$tmp/eight.txt")"

expect 2 "" -- "$HEDGE"
expect 2 "" -- "$HEDGE" plan
expect 2 "" -- "$HEDGE" plan "$SCENARIOS/thesis_exp1.yaml" --no-such-flag
expect 0 "plan" -- "$HEDGE" --help

# hedge render / hedge sweep: the format comes from the extension; failures leave no file.
expect 0 "wrote .*plan.svg" -- "$HEDGE" render "$SCENARIOS/thesis_exp1.yaml" -o "$tmp/plan.svg"
expect 0 "wrote .*plan.png" -- "$HEDGE" render "$SCENARIOS/thesis_fig14.yaml" -o "$tmp/plan.png" --width 640 --height 480
expect 0 "wrote .*plan.pdf" -- "$HEDGE" render "$SCENARIOS/thesis_exp3.yaml" -o "$tmp/plan.pdf"
if [ "$(head -c5 "$tmp/plan.svg")" != "<?xml" ] || [ "$(head -c4 "$tmp/plan.png" | tail -c3)" != "PNG" ] ||
   [ "$(head -c5 "$tmp/plan.pdf")" != "%PDF-" ]; then
  fail "render wrote files that are not SVG, PNG and PDF"
fi
expect 1 "unknown image extension '.jpg'" -- "$HEDGE" render "$SCENARIOS/thesis_exp1.yaml" -o "$tmp/plan.jpg"
expect 1 "cannot write .*no-such-dir/plan.svg" -- "$HEDGE" render "$SCENARIOS/thesis_exp1.yaml" -o "$tmp/no-such-dir/plan.svg"
expect 1 "robots\[0\]\.failure_rate = -0.2" -- "$HEDGE" render "$tmp/negative_rate.yaml" -o "$tmp/bad.svg"
expect 2 "" -- "$HEDGE" render "$SCENARIOS/thesis_exp1.yaml"
expect 2 "" -- "$HEDGE" render "$SCENARIOS/thesis_exp1.yaml" -o "$tmp/small.png" --width 10
if [ -e "$tmp/plan.jpg" ] || [ -e "$tmp/bad.svg" ] || [ -e "$tmp/small.png" ] || ls -A "$tmp" | grep -q '^\.'; then
  fail "a failed render left a file behind"
fi

expect 0 "r1's first waypoint jumps .* at survival = 0\.65" -- "$HEDGE" sweep "$SCENARIOS/thesis_exp1.yaml" --robot r2 --survival 0:1:11 -o "$tmp/sweep.svg" --csv "$tmp/sweep.csv"
if [ "$(head -1 "$tmp/sweep.csv")" != "parameter,expected_reward,waypoint_x,waypoint_y" ] ||
   [ "$(wc -l <"$tmp/sweep.csv")" -ne 12 ] || [ "$(head -c5 "$tmp/sweep.svg")" != "<?xml" ]; then
  fail "sweep CSV or SVG malformed"
fi
expect 0 "^0\.5,0\.6598" -- "$HEDGE" sweep "$SCENARIOS/thesis_exp1.yaml" --robot r2 --survival 0:1:3
expect 0 "wrote .*rate.csv" -- "$HEDGE" sweep "$SCENARIOS/thesis_exp1.yaml" --robot r1 --rate 0:0.5:3 --csv "$tmp/rate.csv"
expect 0 "wrote .*reward.png" -- "$HEDGE" sweep "$SCENARIOS/thesis_exp1.yaml" --reward d2:10:20:3 -o "$tmp/reward.png"
expect 1 "survival range 0:2" -- "$HEDGE" sweep "$SCENARIOS/thesis_exp1.yaml" --robot r2 --survival 0:2:11
expect 1 "range '0:1'" -- "$HEDGE" sweep "$SCENARIOS/thesis_exp1.yaml" --robot r2 --survival 0:1
expect 1 "N 'x'" -- "$HEDGE" sweep "$SCENARIOS/thesis_exp1.yaml" --robot r2 --survival 0:1:x
expect 1 "sweep robot 'r9'" -- "$HEDGE" sweep "$SCENARIOS/thesis_exp1.yaml" --robot r9 --survival 0:1:5
expect 1 "sweep destination 'd9'" -- "$HEDGE" sweep "$SCENARIOS/thesis_exp1.yaml" --reward d9:0:1:5
expect 1 "unknown image extension '.gif'" -- "$HEDGE" sweep "$SCENARIOS/thesis_exp1.yaml" --robot r2 --survival 0:1:5 -o "$tmp/sweep.gif" --csv "$tmp/never.csv"
if [ -e "$tmp/sweep.gif" ] || [ -e "$tmp/never.csv" ]; then
  fail "a failed sweep left a file behind"
fi
expect 2 "one of --survival, --rate or --reward" -- "$HEDGE" sweep "$SCENARIOS/thesis_exp1.yaml" --robot r2
expect 2 "need --robot" -- "$HEDGE" sweep "$SCENARIOS/thesis_exp1.yaml" --survival 0:1:5
expect 2 "" -- "$HEDGE" sweep "$SCENARIOS/thesis_exp1.yaml" --robot r2 --survival 0:1:5 --rate 0:1:5

# hedge simulate and hedge compare (issue 4).
expect 0 "exact expected reward +0\.65983" -- "$HEDGE" simulate "$SCENARIOS/thesis_exp1.yaml" --trials 200000
expect 0 "straight:r1=d2" -- "$HEDGE" simulate "$SCENARIOS/thesis_exp1.yaml" --trials 20000 --policy straight:r1=d2
expect 0 "policy fixed" -- "$HEDGE" simulate "$SCENARIOS/thesis_exp3.yaml" --trials 20000 --policy fixed
expect 1 "--policy straight:r9=d1: no robot named 'r9'" -- "$HEDGE" simulate "$SCENARIOS/thesis_exp1.yaml" --policy straight:r9=d1
expect 1 "no destination named 'd9'" -- "$HEDGE" simulate "$SCENARIOS/thesis_exp1.yaml" --policy straight:r1=d9
expect 1 "--policy bogus: unknown policy" -- "$HEDGE" simulate "$SCENARIOS/thesis_exp1.yaml" --policy bogus
expect 1 "robots\[0\]\.failure_rate = -0.2" -- "$HEDGE" simulate "$tmp/negative_rate.yaml"
expect 2 "" -- "$HEDGE" simulate "$SCENARIOS/thesis_exp1.yaml" --trials 0
expect 2 "" -- "$HEDGE" simulate "$SCENARIOS/thesis_exp1.yaml" --threads -1
expect 2 "" -- "$HEDGE" simulate
# JSON keys; the same seed gives the same numbers on 1 and 2 threads; no progress bar in a pipe.
for threads in 1 2; do
  "$HEDGE" simulate "$SCENARIOS/thesis_fig14.yaml" --trials 100001 --seed 9 --num-threads "$threads" --json \
    >"$tmp/simulate$threads.json" 2>"$tmp/simulate$threads.err"
done
for key in policy trials seed mean standard_error ci95 exact_expected_reward z trials_per_second num_threads; do
  if ! grep -q "\"$key\":" "$tmp/simulate1.json"; then
    fail "simulate --json lacks \"$key\""
  fi
done
if [ "$(grep -E '"(mean|standard_error)"' "$tmp/simulate1.json")" != "$(grep -E '"(mean|standard_error)"' "$tmp/simulate2.json")" ]; then
  fail "simulate gives different numbers on 1 and 2 threads"
fi
if [ -s "$tmp/simulate1.err" ]; then
  echo "FAIL: simulate wrote to stderr in a pipe:"; head -3 "$tmp/simulate1.err"; failures=$((failures + 1))
fi
expect 0 "running average" -- "$HEDGE" simulate "$SCENARIOS/thesis_exp1.yaml" --trials 50000 --running-average "$tmp/running.csv"
if [ "$(head -1 "$tmp/running.csv")" != "trial,mean" ] || ! tail -1 "$tmp/running.csv" | grep -q "^50000,"; then
  fail "--running-average CSV is not trial,mean ending at trial 50000"
fi
expect 1 "cannot write" -- "$HEDGE" simulate "$SCENARIOS/thesis_exp1.yaml" --trials 1000 --running-average "$tmp/no-such-dir/running.csv"
expect 0 "gain over reactive" -- "$HEDGE" compare "$SCENARIOS/thesis_exp1.yaml" --trials 50000
expect 0 "committed:r2=d1" -- "$HEDGE" compare "$SCENARIOS/thesis_exp1.yaml" --trials 20000
expect 0 "toward:r1=d2" -- "$HEDGE" compare "$SCENARIOS/thesis_exp2.yaml" --trials 20000
expect 0 "toward:r1=d2" -- "$HEDGE" compare "$SCENARIOS/thesis_exp2.yaml" --trials 20000 --policies plan,toward:r1=d1,toward:r1=d2
expect 1 "--policy toward:r9=d1: no robot named 'r9'" -- "$HEDGE" compare "$SCENARIOS/thesis_exp2.yaml" --trials 1000 --policies plan,toward:r9=d1
expect 0 "'straight' is deprecated" -- "$HEDGE" simulate "$SCENARIOS/thesis_exp1.yaml" --trials 1000 --policy straight:r1=d2
expect 0 "z = \(mean - exact\)/se +undefined" -- "$HEDGE" simulate "$SCENARIOS/thesis_exp1.yaml" --trials 1
expect 0 '"standard_error": null' -- "$HEDGE" simulate "$SCENARIOS/thesis_exp1.yaml" --trials 1 --json
expect 0 '"gain_over_reactive"' -- "$HEDGE" compare "$SCENARIOS/thesis_exp1.yaml" --trials 20000 --json
expect 2 "" -- "$HEDGE" compare "$SCENARIOS/thesis_exp1.yaml" --trials -5

# Convergence plot (thesis Figs. 6, 8, 10): written whole, or not at all.
expect 0 "exact expected reward" -- "$HEDGE" simulate "$SCENARIOS/thesis_exp1.yaml" --trials 20000 --plot "$tmp/convergence.png"
if [ "$(head -c 8 "$tmp/convergence.png" | od -An -tx1 | tr -d ' \n')" != "89504e470d0a1a0a" ]; then
  fail "simulate --plot did not write a PNG"
fi
expect 1 "unknown image extension" -- "$HEDGE" compare "$SCENARIOS/thesis_exp1.yaml" --trials 1000 --plot "$tmp/convergence.bmp"
if [ -e "$tmp/convergence.bmp" ]; then fail "a rejected --plot left a file"; fi

# Issue 13 item 6: text output. The completion table of experiment 1 from the model: r1 and r2
# each die before tau_1 = 5 with probability 1/2 (survival 0.5 over 5); both alive (1/4): r1 takes
# d1, r2 d2; r2 alone (1/4): d2; r1 alone (1/4): d2 (thesis: 25.0%). No failures after tau_k.
expect 0 "r1 +25\.00% +25\.00% +50\.00%" -- "$HEDGE" plan "$SCENARIOS/thesis_exp1.yaml"
expect 0 "r2 +0\.00% +50\.00% +50\.00%" -- "$HEDGE" plan "$SCENARIOS/thesis_exp1.yaml"
# Every row of the table sums to at most 100% (the "none" column is what is left).
"$HEDGE" plan "$SCENARIOS/four_robots.yaml" >"$tmp/four.txt" 2>&1
if ! awk '/^Chance that each robot/ {t = 1; getline; next} t && /%/ {s = 0; for (i = 2; i < NF; ++i) s += $i; if (s > 100.005 || s + $NF < 99.99 || s + $NF > 100.01) bad = 1; rows++}
          t && !/%/ {t = 0} END {exit bad || rows != 4}' "$tmp/four.txt"; then
  fail "completion table rows of four_robots.yaml do not sum to 100%"
fi
# Finished robots and closed destinations at each node (early.yaml above: r1 finishes d1 by t = 3).
expect 0 "alive: r2  dead: -  finished: r1->d1  closed: d1" -- "$HEDGE" plan "$tmp/early.yaml"
expect 0 "\(3 entries with probability below 0\.3 not shown\)" -- "$HEDGE" plan "$SCENARIOS/thesis_exp1.yaml" --min-probability 0.3
if "$HEDGE" plan "$SCENARIOS/thesis_exp1.yaml" --min-probability 0.3 | grep -q "probability 0\.250000"; then
  fail "--min-probability 0.3 still lists the 0.25 outcomes"
fi
expect 2 "" -- "$HEDGE" plan "$SCENARIOS/thesis_exp1.yaml" --min-probability 2
{ echo "checkpoints: [$(seq -s ', ' 1 40)]"
  echo "robots: [{name: r1, start: [0, 0], failure_rate: 0.01}]"
  echo "destinations: [{name: d1, position: [5, 0], reward: 10}]"; } >"$tmp/many.yaml"
expect 0 "checkpoints \[1, 2, 3, \.\.\., 39, 40\] \(40 checkpoints\)" -- "$HEDGE" plan "$tmp/many.yaml"
if "$HEDGE" plan "$tmp/many.yaml" | grep -q "20, 21"; then
  fail "a long checkpoint list is printed whole"
fi
# No progress bar when stderr is not a terminal: only the line saying which method (issue 19).
"$HEDGE" plan "$SCENARIOS/thesis_fig14.yaml" >/dev/null 2>"$tmp/plan.err"
if grep -qv '^hedge plan: method ' "$tmp/plan.err"; then fail "plan wrote to stderr in a pipe"; fi

# Issue 13 item 7: the command line.
expect 2 "unknown command 'plna' \(did you mean 'plan'\?\)" -- "$HEDGE" plna x
expect 2 "unknown command 'smiulate' \(did you mean 'simulate'\?\)" -- "$HEDGE" smiulate x
expect 2 "commands \(plan, simulate" -- "$HEDGE" frobnicate
expect 0 "Expected reward: 0.6598" -- "$HEDGE" plan "$SCENARIOS/thesis_exp1.yaml" --max-starts 1e1 --max-nodes 1e6
expect 2 "" -- "$HEDGE" plan "$SCENARIOS/thesis_exp1.yaml" --max-starts 1.5
# --interior-point reaches the planner (its report says so) and plans the thesis' 0.6598 too.
expect 0 "interior point +first, L-BFGS where it does not finish" -- \
  "$HEDGE" plan "$SCENARIOS/thesis_exp1.yaml" --interior-point --report
expect 0 "Expected reward: 0.6598" -- "$HEDGE" plan "$SCENARIOS/thesis_exp1.yaml" --interior-point
# Unset, it is off for two robots and for teams that cannot finish early, on for teams that can
# (field_mdrs); --no-interior-point turns it off, and the two flags together are a usage error.
expect 0 "interior point +off \(L-BFGS only\)" -- "$HEDGE" plan "$SCENARIOS/thesis_exp1.yaml" --report
expect 0 "interior point +off \(L-BFGS only\)" -- "$HEDGE" plan "$SCENARIOS/three_robots.yaml" --report
expect 0 "interior point +first, L-BFGS where it does not finish" -- \
  "$HEDGE" plan "$SCENARIOS/field_mdrs.yaml" --report
expect 0 "interior point +off \(L-BFGS only\)" -- \
  "$HEDGE" plan "$SCENARIOS/field_mdrs.yaml" --no-interior-point --report
expect 2 "excludes" -- "$HEDGE" plan "$SCENARIOS/three_robots.yaml" --interior-point --no-interior-point
expect 0 "2000 trials" -- "$HEDGE" simulate "$SCENARIOS/thesis_exp1.yaml" --trials 2e3
expect 2 "" -- "$HEDGE" simulate "$SCENARIOS/thesis_exp1.yaml" --trials 2.5e0
expect 2 "" -- "$HEDGE" plan "$SCENARIOS/thesis_exp1.yaml" --max-starts 1e400
expect 0 "Expected reward: 0.6598" -- bash -c "\"$HEDGE\" plan - <\"$SCENARIOS/thesis_exp1.yaml\""
expect 1 "^error: <stdin>: robots\[0\]\.failure_rate = -0.2" -- bash -c "\"$HEDGE\" plan - <\"$tmp/negative_rate.yaml\""
expect 1 "^error: .*negative_rate\.yaml: robots\[0\]\.failure_rate = -0.2" -- "$HEDGE" plan "$tmp/negative_rate.yaml"
expect 1 "^error: .*negative_rate\.yaml: robots\[0\]\.failure_rate = -0.2" -- "$HEDGE" simulate "$tmp/negative_rate.yaml"

# Issue 13 item 2: plans are reusable. The JSON says what it was planned for ...
"$HEDGE" plan "$SCENARIOS/thesis_exp1.yaml" --json >"$tmp/exp1.json"
if ! grep -q '"input": {' "$tmp/exp1.json"; then fail "plan --json has no input"; fi
# ... and simulate and render use it without planning (the exact value is the file's).
expect 0 "exact expected reward +0\.65983" -- "$HEDGE" simulate --plan "$tmp/exp1.json" --trials 20000
expect 0 "wrote .*saved.svg .*expected reward 0\.65983" -- "$HEDGE" render --plan "$tmp/exp1.json" -o "$tmp/saved.svg"
expect 2 "give a scenario FILE or --plan" -- "$HEDGE" simulate --trials 10
expect 2 "" -- "$HEDGE" render "$SCENARIOS/thesis_exp1.yaml" --plan "$tmp/exp1.json" -o "$tmp/both.svg"
sed 's/"expected_reward": 0\.65983[0-9]*/"expected_reward": 0.7/' "$tmp/exp1.json" >"$tmp/tampered.json"
expect 1 "^error: .*tampered\.json: expected_reward in file = 0\.7, recomputed = 0\.65983" -- "$HEDGE" simulate --plan "$tmp/tampered.json"
expect 1 "tampered\.json: expected_reward in file = 0\.7" -- "$HEDGE" render --plan "$tmp/tampered.json" -o "$tmp/tampered.svg"
sed 's/"time_cost":1\.0/"time_cost":"one"/' "$tmp/exp1.json" >"$tmp/malformed.json"
expect 1 "malformed\.json: input\.time_cost = \"one\": must be a number" -- "$HEDGE" simulate --plan "$tmp/malformed.json"
expect 1 "no-plan\.json: cannot read plan file" -- "$HEDGE" simulate --plan "$tmp/no-plan.json"
if [ -e "$tmp/tampered.svg" ]; then fail "a refused plan was drawn"; fi

# The CSV of every leg: experiment 1 has 2 waypoints and 4 routes (1 + 1 + 2 in the outcomes).
expect 0 "Expected reward" -- "$HEDGE" plan "$SCENARIOS/thesis_exp1.yaml" --csv "$tmp/legs.csv"
if [ "$(head -1 "$tmp/legs.csv")" != "node,robot,kind,time,x,y,probability,from_time,from_x,from_y,destination,completion_probability,reward" ] ||
   [ "$(grep -c ',waypoint,' "$tmp/legs.csv")" -ne 2 ] || [ "$(grep -c ',route,' "$tmp/legs.csv")" -ne 4 ] ||
   ! grep -qE '^3,r1,route,16\.18[0-9]*,10,0,0\.25,5,' "$tmp/legs.csv"; then
  echo "FAIL: plan --csv rows:"; cat "$tmp/legs.csv"; failures=$((failures + 1))
fi
expect 1 "cannot write .*no-such-dir/legs.csv" -- "$HEDGE" plan "$SCENARIOS/thesis_exp1.yaml" --csv "$tmp/no-such-dir/legs.csv"
if ls -A "$tmp" | grep -q '\.tmp'; then fail "a failed --csv left a file"; fi

finish cli_test
