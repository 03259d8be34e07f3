#!/usr/bin/env bash
# Issue 20's limits through the CLI: --max-seconds stops the plan (in plan, render, sweep,
# simulate and compare) with one line on stderr and exit 0, --dry-run estimates, plan (render,
# sweep) refuses a tree estimated far past the limit, -o writes the plan to a file, Ctrl-C
# (SIGINT) in plan (exact and approximate), schedule, sweep, simulate, compare, render and a
# toward baseline prints the best so far and exits 130, and the schedule does not depend on
# asking for a figure. No timing asserts beyond a generous sanity bound (the machine may be
# loaded). Needs $HEDGE and $DATA.
source "$(dirname "${BASH_SOURCE[0]}")/cli_expect.sh"

# bench/families.h ManyRobots(n, k): n robots on y = 12 above n destinations on y = 0.
many_robots() {
  local n=$1 k=$2 i j
  echo "name: n$n-k$k"
  printf 'checkpoints: ['
  for ((j = 1; j <= k; ++j)); do printf '%s%s' "$([ $j -gt 1 ] && echo ', ')" "$(python3 -c "print(6.0*$j/$k)")"; done
  echo ']'
  echo 'robots:'
  for ((i = 0; i < n; ++i)); do
    echo "  - {name: r$((i + 1)), start: [$((7 * i)).0, 12.0], speed: 1.0, failure_rate: $(python3 -c "print(0.05+0.03*$i)")}"
  done
  echo 'destinations:'
  for ((i = 0; i < n; ++i)); do
    echo "  - {name: d$((i + 1)), position: [$((9 * i - 4)).0, 0.0], reward: $(python3 -c "print(10.0+2.5*$i)")}"
  done
}
many_robots 12 1 >"$tmp/n12k1.yaml"
many_robots 10 2 >"$tmp/n10k2.yaml"
many_robots 8 2 >"$tmp/n8k2.yaml"

termination() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['summary']['termination'])" "$1"; }

# The time limit on a 12 x 1 and a 10 x 2 tree: termination time_limit, the plan written (JSON
# to a file, and 10 x 2's 26 MB of text to stdout as well), one line on stderr, exit 0.
# (12 x 1 plans in about 0.3 s now with the default 24 starts, too close to any limit to stop at
# it reliably; with 1,000 starts it takes about 9 s, so --max-seconds 2 stops it.)
for case in "n12k1 2 json --max-starts=1000" "n10k2 2 json" "n10k2 2 text"; do
  set -- $case
  if [ "$3" = json ]; then
    output=("--json" "-o" "$tmp/$1.json")
  else
    output=()
  fi
  start=$(date +%s.%N)
  "$HEDGE" plan "$tmp/$1.yaml" --method exact --max-seconds "$2" "${@:4}" "${output[@]}" >"$tmp/out" 2>"$tmp/err"
  status=$?
  elapsed=$(python3 -c "import sys; print(float(sys.argv[2]) - float(sys.argv[1]))" "$start" "$(date +%s.%N)")
  [ "$status" -eq 0 ] || fail "$1 --max-seconds $2 exited $status: $(head -c 300 "$tmp/err")"
  grep -qE "^hedge: stopped at the $2 s limit after [0-9.]+ s; the plan is the best found so far$" "$tmp/err" ||
    fail "$1 $3: stderr lacks the stop line: $(head -c 300 "$tmp/err")"
  # Besides the stop line, only the method line (issue 19: stderr says which method and why).
  [ "$(grep -vc '^hedge plan: method ' "$tmp/err")" -eq 1 ] || fail "$1 $3: stderr has more than one line"
  if [ "$3" = text ]; then
    tail -1 "$tmp/out" | grep -q "^hedge: time_limit, expected reward " || fail "$1 text: last line $(tail -1 "$tmp/out")"
    solve=$(tail -1 "$tmp/out" | sed -E 's/.*, ([0-9.]+) s$/\1/')
  else
    [ "$(termination "$tmp/$1.json")" = time_limit ] || fail "$1: termination $(termination "$tmp/$1.json")"
    grep -q "^wrote $tmp/$1.json$" "$tmp/out" || fail "$1: stdout: $(head -c 200 "$tmp/out")"
    # The bound's own 0.5 s budget starts after the plan: 2^12 and 3^10 patterns, each a few
    # microseconds, are enumerated to the end (a budget spent by the plan would cut it short).
    method=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['bound']['method'])" "$tmp/$1.json")
    [ "$method" = clairvoyant-exact ] || fail "$1: bound method $method"
    solve=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['summary']['total_seconds'])" "$tmp/$1.json")
  fi
  # The bounds are S + max(0.05 S, 0.1 s) for the solve and S + 1 s for the whole command (tree
  # building and output included); a loaded machine gets the file's 5 s of room on top.
  python3 -c "
import sys
limit, solve, whole = map(float, sys.argv[1:])
sys.exit(0 if solve < limit + max(0.05 * limit, 0.1) + 5 and whole < limit + 1 + 5 else 1)" "$2" "$solve" "$elapsed" ||
    fail "$1 $3: solve $solve s, command $elapsed s, against --max-seconds $2"
  echo "ok: $1 --max-seconds $2 $3 (solve $solve s, command $elapsed s)"
done

# The commands that plan on the way to something else stop at the same limit, with the same
# line: render (the figure of the best plan so far), sweep (the values planned so far: the limit
# is the whole sweep's), simulate and compare (their plan and the rows after it). Exit 0, and the
# whole command within S + 1 s (plus the room above).
for case in "render|-o|$tmp/limit.svg" "sweep|--robot|r1|--survival|0:1:61" \
            "simulate|--method|exact|--trials|1000" "compare|--method|exact|--trials|1000|--policies|plan,reactive"; do
  IFS='|' read -r -a words <<<"$case"
  command=${words[0]}
  starts=(--max-starts 1000)
  [ "$command" = sweep ] && starts=()
  start=$(date +%s.%N)
  "$HEDGE" "$command" "$tmp/n12k1.yaml" "${words[@]:1}" "${starts[@]}" --max-seconds 2 >"$tmp/out" 2>"$tmp/err"
  status=$?
  elapsed=$(python3 -c "import sys; print(float(sys.argv[2]) - float(sys.argv[1]))" "$start" "$(date +%s.%N)")
  if [ "$status" -ne 0 ]; then
    fail "$command --max-seconds 2 exited $status: $(head -c 300 "$tmp/err")"
    continue
  fi
  if [ "$command" = sweep ]; then
    line="^hedge: stopped at the 2 s limit after [0-9]+ of 61 values; the sweep so far follows$"
  else
    line="^hedge: stopped at the 2 s limit after [0-9.]+ s; the plan is the best found so far$"
  fi
  grep -qE "$line" "$tmp/err" || fail "$command: stderr lacks the stop line: $(head -c 300 "$tmp/err")"
  python3 -c "import sys; sys.exit(0 if float(sys.argv[1]) < 2 + 1 + 5 else 1)" "$elapsed" ||
    fail "$command: $elapsed s against --max-seconds 2"
  echo "ok: $command --max-seconds 2 (command $elapsed s)"
done
[ -s "$tmp/limit.svg" ] || fail "render --max-seconds: no figure"
# A toward baseline is an optimisation too (8 x 2: several CPU seconds unstopped): it stops at
# the limit and keeps its best policy so far, with its own line.
"$HEDGE" simulate "$tmp/n8k2.yaml" --method exact --policy toward:r1=d1 --max-seconds 0.5 --trials 1000 --json >"$tmp/out" 2>"$tmp/err" ||
  fail "simulate toward --max-seconds exited $?"
grep -qE "^hedge: stopped at the 0.5 s limit after [0-9.]+ s of toward:r1=d1; it is the best found so far$" "$tmp/err" ||
  fail "toward --max-seconds: no stop line: $(head -c 300 "$tmp/err")"
# compare's toward rows share the limit: two rows get half of it each (each about 4.6 s unstopped).
"$HEDGE" compare "$tmp/n8k2.yaml" --method exact --trials 1000 --policies plan,toward:r1=d1,toward:r1=d2 --max-seconds 1 >"$tmp/out" 2>"$tmp/err" ||
  fail "compare toward --max-seconds exited $?"
[ "$(grep -cE "^hedge: stopped at the 0.5 s limit after [0-9.]+ s of toward:r1=d[12]; it is the best found so far$" "$tmp/err")" -eq 2 ] ||
  fail "compare toward rows: not two half-limit stop lines: $(head -c 400 "$tmp/err")"
# Far past the limit, render and sweep refuse up front as plan does (a sweep counts its plans),
# naming no --method they do not have, and write nothing.
"$HEDGE" render "$tmp/n10k2.yaml" -o "$tmp/refused.svg" --max-seconds 0.001 >"$tmp/out" 2>"$tmp/err"
status=$?
[ "$status" -eq 1 ] && [ ! -e "$tmp/refused.svg" ] && grep -q "is far past --max-seconds 0.001" "$tmp/err" &&
  ! grep -q -- "--method" "$tmp/err" || fail "render refusal: status $status, stderr $(head -c 300 "$tmp/err")"
"$HEDGE" sweep "$tmp/n10k2.yaml" --robot r1 --survival 0:1:21 --max-seconds 0.1 >"$tmp/out" 2>"$tmp/err"
status=$?
[ "$status" -eq 1 ] && [ ! -s "$tmp/out" ] && grep -qE "the estimated time of 21 exact plans, .* is far past --max-seconds 0.1" "$tmp/err" ||
  fail "sweep refusal: status $status, stderr $(head -c 300 "$tmp/err")"

# --dry-run: the size and the estimate on stdout, exit 0, and how far past the limit it is.
"$HEDGE" plan "$tmp/n10k2.yaml" --dry-run --max-seconds 1 >"$tmp/out" 2>"$tmp/err" || fail "--dry-run exited $?"
grep -qE "60053 tree nodes, 1014 decision nodes" "$tmp/out" || fail "--dry-run size: $(cat "$tmp/out")"
grep -qE "^estimated solve time: [0-9.e+]+ s, past --max-seconds 1 by " "$tmp/out" || fail "--dry-run estimate: $(cat "$tmp/out")"
"$HEDGE" plan "$tmp/n10k2.yaml" --dry-run --json >"$tmp/out" || fail "--dry-run --json exited $?"
python3 -c "
import json, sys
d = json.load(open(sys.argv[1]))
assert d['nodes'] == 60053 and d['estimated_seconds'] > 0 and 'estimate_basis' in d, d
" "$tmp/out" || fail "--dry-run --json: $(head -c 300 "$tmp/out")"

# A tree estimated far past --max-seconds is refused up front: exit 1, naming the estimate, the
# limit and what would help, nothing on stdout.
"$HEDGE" plan "$tmp/n10k2.yaml" --method exact --max-seconds 0.001 >"$tmp/out" 2>"$tmp/err"
status=$?
if [ "$status" -ne 1 ] || [ -s "$tmp/out" ] ||
   ! grep -qE "estimated solve time, .* is far past --max-seconds 0.001 .*raise --max-seconds.*--method approximate" "$tmp/err"; then
  fail "refusal: status $status, stdout $(head -c 100 "$tmp/out"), stderr $(head -c 300 "$tmp/err")"
else
  echo "ok: refused far past the limit"
fi

# -o writes the same text as stdout would hold.
"$HEDGE" plan "$DATA/field3.yaml" >"$tmp/stdout.txt" || fail "plan field3 exited $?"
"$HEDGE" plan "$DATA/field3.yaml" -o "$tmp/file.txt" >/dev/null || fail "plan -o exited $?"
# The brief report's seconds differ between runs.
diff <(grep -v '^hedge: ' "$tmp/stdout.txt") <(grep -v '^hedge: ' "$tmp/file.txt") >/dev/null ||
  fail "plan -o FILE differs from stdout"
# An -o file that cannot be written: exit 1, no file left.
"$HEDGE" plan "$DATA/field3.yaml" -o "$tmp/no/such/dir/p.txt" >"$tmp/out" 2>"$tmp/err"
[ "$?" -eq 1 ] && [ ! -e "$tmp/no/such/dir/p.txt" ] || fail "plan -o into a missing directory"

# interrupt NAME SECONDS -- command...: SIGINT after SECONDS; want exit 130 and the stderr line.
interrupt() {
  local name=$1 after=$2
  shift 3
  "$@" >"$tmp/$name.out" 2>"$tmp/$name.err" &
  local pid=$!
  sleep "$after"
  kill -INT "$pid"
  wait "$pid"
  local status=$?
  if [ "$status" -ne 130 ] || ! grep -q "^hedge: interrupted after" "$tmp/$name.err"; then
    fail "$name: SIGINT -> status $status (want 130); stderr: $(head -c 300 "$tmp/$name.err")"
    return 1
  fi
  echo "ok: $name interrupted"
}

# plan --json: the best plan so far, as JSON, termination cancelled.
if interrupt plan 1.5 -- "$HEDGE" plan "$tmp/n10k2.yaml" --method exact --max-seconds 0 --json; then
  [ "$(termination "$tmp/plan.out")" = cancelled ] || fail "plan SIGINT: termination $(termination "$tmp/plan.out")"
fi
# plan --method approximate, and auto when it chooses approximate: the rest of the tree follows
# the reactive rule, so the plan is whole, printed as asked (termination cancelled; time_limit
# with --max-seconds, exit 0 and the stop line).
if interrupt plan_approximate 1.5 -- "$HEDGE" plan "$tmp/n10k2.yaml" --method approximate --json; then
  [ "$(termination "$tmp/plan_approximate.out")" = cancelled ] ||
    fail "plan --method approximate SIGINT: termination $(termination "$tmp/plan_approximate.out")"
fi
for method in approximate auto; do
  "$HEDGE" plan "$tmp/n10k2.yaml" --method $method --max-seconds 0.5 --json -o "$tmp/approximate.json" >"$tmp/out" 2>"$tmp/err"
  status=$?
  if [ "$status" -ne 0 ] || ! grep -q "^hedge plan: method approximate" "$tmp/err" ||
     ! grep -qE "^hedge: stopped at the 0.5 s limit after [0-9.]+ s; the plan is the best found so far$" "$tmp/err" ||
     [ "$(termination "$tmp/approximate.json")" != time_limit ]; then
    fail "plan --method $method --max-seconds 0.5: status $status, stderr $(head -c 300 "$tmp/err")"
  else
    echo "ok: plan --method $method stopped at its limit"
  fi
done
# schedule: the best schedule so far, in text.
if interrupt schedule 1.5 -- "$HEDGE" schedule "$tmp/n10k2.yaml" --checkpoints 2; then
  grep -qE '^  best +[0-9.]+  \[' "$tmp/schedule.out" || fail "schedule SIGINT: no best schedule printed"
  grep -q '^Schedule search: cancelled' "$tmp/schedule.out" || fail "schedule SIGINT: not reported cancelled"
fi
# sweep: the points so far, as CSV.
if interrupt sweep 1.5 -- "$HEDGE" sweep "$tmp/n10k2.yaml" --robot r1 --survival 0:1:51; then
  head -1 "$tmp/sweep.out" | grep -q '^parameter,expected_reward,waypoint_x,waypoint_y$' ||
    fail "sweep SIGINT: no CSV header"
  rows=$(($(wc -l <"$tmp/sweep.out") - 1))
  [ "$rows" -ge 1 ] && [ "$rows" -lt 51 ] || fail "sweep SIGINT: $rows rows"
fi

# simulate, compare and render plan on the way: Ctrl-C stops the plan (its line on stderr),
# the Monte Carlo stops too, what they have is printed, and they exit 130.
if interrupt simulate 1.5 -- "$HEDGE" simulate "$tmp/n10k2.yaml" --method exact --trials 100000000 --json; then
  python3 -c "
import json, sys
d = json.load(open(sys.argv[1]))
assert 0 < d['trials'] < 100000000, d['trials']
" "$tmp/simulate.out" || fail "simulate SIGINT: $(head -c 300 "$tmp/simulate.out")"
fi
# simulate --method approximate (online): its trials stop too, and the baselines it is paired
# with run on the same trials. A signal before the first trial ended leaves none (the case
# below): the first trial of 10 x 2 takes 0.15 s here and over a second under the sanitizers,
# so the signal comes later until one trial has ended.
for after in 1.5 4 10; do
  interrupt simulate_approximate "$after" -- "$HEDGE" simulate "$tmp/n10k2.yaml" --method approximate --trials 1000000 --json || break
  trials=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['trials'])" "$tmp/simulate_approximate.out")
  [ "$trials" = 0 ] && [ "$after" != 10 ] && continue
  python3 -c "
import json, sys
d = json.load(open(sys.argv[1]))
assert d['termination'] == 'cancelled' and 0 < d['trials'] < 1000000, (d['termination'], d['trials'])
assert [c['trials'] for c in d['comparison']] == [d['trials']] * 2, d['comparison']
" "$tmp/simulate_approximate.out" || fail "simulate --method approximate SIGINT: $(head -c 300 "$tmp/simulate_approximate.out")"
  break
done
# One online trial of 6 robots x 30 checkpoints takes about 13 s: a Ctrl-C before the first ends
# cuts it too, and the summary has no trials (mean null), at once rather than 13 s later.
many_robots 6 30 >"$tmp/n6k30.yaml"
started=$(date +%s.%N)
if interrupt simulate_first 1.5 -- "$HEDGE" simulate "$tmp/n6k30.yaml" --method approximate --trials 1000 --json; then
  python3 -c "import sys; sys.exit(float(sys.argv[2]) - float(sys.argv[1]) > 1.5 + 5)" "$started" "$(date +%s.%N)" ||
    fail "simulate_first SIGINT: did not stop within 5 s of the signal"
  python3 -c "
import json, sys
d = json.load(open(sys.argv[1]))
assert d['termination'] == 'cancelled' and d['trials'] == 0 and d['mean'] is None, d
assert 'comparison' not in d, d
" "$tmp/simulate_first.out" || fail "simulate_first SIGINT: $(head -c 300 "$tmp/simulate_first.out")"
  grep -q "none had ended, so the summary has none" "$tmp/simulate_first.err" ||
    fail "simulate_first SIGINT: stderr $(head -c 300 "$tmp/simulate_first.err")"
fi
interrupt compare 1.5 -- "$HEDGE" compare "$tmp/n10k2.yaml" --method exact --trials 1000
# A toward baseline's optimisation stops at Ctrl-C too (8 x 2: several CPU seconds unstopped),
# with its own stderr line, within a generous sanity bound of the signal.
started=$(date +%s.%N)
if interrupt toward 1.5 -- "$HEDGE" simulate "$tmp/n8k2.yaml" --method exact --policy toward:r1=d1 --trials 1000000 --json; then
  python3 -c "import sys; sys.exit(float(sys.argv[2]) - float(sys.argv[1]) > 1.5 + 5)" "$started" "$(date +%s.%N)" ||
    fail "toward SIGINT: did not stop within 5 s of the signal"
  grep -q "^hedge: interrupted after [0-9.]* s of toward:r1=d1; it is the best found so far" "$tmp/toward.err" ||
    fail "toward SIGINT: no line for the baseline: $(head -c 300 "$tmp/toward.err")"
  # The Monte Carlo after it stops at once too (before its second block of trials), cancelled.
  python3 -c "
import json, sys
d = json.load(open(sys.argv[1]))
assert d['termination'] == 'cancelled' and 0 < d['trials'] < 1000000, (d['termination'], d['trials'])
" "$tmp/toward.out" || fail "toward SIGINT: the trials went on: $(head -c 300 "$tmp/toward.out")"
fi
# compare --method approximate: Ctrl-C in its plan (or, on a fast machine, in the toward row)
# stops it with a line; the rows are printed with the best plan so far, as with --method exact.
if interrupt compare_approximate 1 -- "$HEDGE" compare "$tmp/n8k2.yaml" --method approximate --policies plan,toward:r1=d1; then
  grep -q "the plan is the best found so far\|toward:r1=d1; it is the best" "$tmp/compare_approximate.err" ||
    fail "compare --method approximate SIGINT: $(head -c 300 "$tmp/compare_approximate.err")"
  grep -q "^  plan " "$tmp/compare_approximate.out" ||
    fail "compare --method approximate SIGINT: no plan row: $(head -c 300 "$tmp/compare_approximate.out")"
fi
if interrupt render 1.5 -- "$HEDGE" render "$tmp/n10k2.yaml" -o "$tmp/render.svg"; then
  [ -s "$tmp/render.svg" ] || fail "render SIGINT: no figure"
fi

# The schedule is the same with and without a figure (issue 20's field3.yaml).
"$HEDGE" schedule "$DATA/field3.yaml" --checkpoints 3 --json >"$tmp/plain.json" || fail "schedule exited $?"
"$HEDGE" schedule "$DATA/field3.yaml" --checkpoints 3 --json -o "$tmp/heat.svg" >"$tmp/figure.json" ||
  fail "schedule -o exited $?"
python3 - "$tmp/plain.json" "$tmp/figure.json" <<'PY' || fail "schedule with and without a figure differ"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
assert a["best"] == b["best"], (a["best"], b["best"])
assert a["summary"]["evaluations"] == b["summary"]["evaluations"], (a["summary"], b["summary"])
PY
[ -s "$tmp/heat.svg" ] || fail "schedule -o wrote no figure"

finish limits_cli_test
