#!/usr/bin/env bash
# Issue 7 through the CLI: every broken scenario exits 1 with one "error: " line per problem
# naming the field, prints nothing on stdout and writes no file; resource limits name the size
# and the limit; degenerate but valid scenarios plan. Needs $HEDGE and $SCENARIOS.
source "$(dirname "${BASH_SOURCE[0]}")/cli_expect.sh"

# Subcommands that read a scenario, when this build has them (others are added over time).
readers=(plan)
for sub in simulate render; do
  if "$HEDGE" "$sub" --help >/dev/null 2>&1; then readers+=("$sub"); fi
done

# broken NAME PATTERN...: $tmp/NAME.yaml (from stdin) makes every reader exit 1, with nothing
# on stdout, no output file, only "error: " lines on stderr, one matching each PATTERN.
broken() {
  local name=$1
  shift
  local file="$tmp/$name.yaml" before=$failures
  cat >"$file"
  for sub in "${readers[@]}"; do
    local args=("$sub" "$file")
    local image="$tmp/$name.$sub.svg"
    if [ "$sub" = render ]; then args+=(-o "$image"); fi
    "$HEDGE" "${args[@]}" >"$tmp/out" 2>"$tmp/err"
    local status=$?
    if [ "$status" -ne 1 ]; then
      fail "$sub $name: status $status (want 1)"; head -5 "$tmp/err"; continue
    fi
    if [ -s "$tmp/out" ]; then fail "$sub $name: wrote to stdout on error"; fi
    if [ -e "$image" ] || ls -A "$tmp" | grep -q '\.tmp'; then fail "$sub $name: left a file behind"; fi
    if grep -qv '^error: ' "$tmp/err"; then
      fail "$sub $name: stderr has lines that are not 'error: ...'"; head -5 "$tmp/err"
    fi
    for pattern in "$@"; do
      if ! grep -qE -- "$pattern" "$tmp/err"; then
        fail "$sub $name: no line matches '$pattern'"; head -5 "$tmp/err"
      fi
    done
  done
  if [ "$failures" -eq "$before" ]; then echo "ok: broken $name (${readers[*]})"; fi
}

# valid NAME PATTERN: `hedge plan` on $tmp/NAME.yaml (from stdin) exits 0 within 10 seconds
# and prints PATTERN; simulate and render (when built) succeed on it too.
valid() {
  local name=$1 pattern=$2
  local file="$tmp/$name.yaml" before=$failures
  cat >"$file"
  local out status
  out=$(timeout 10 "$HEDGE" plan "$file" 2>&1)
  status=$?
  if [ "$status" -ne 0 ] || ! grep -qE -- "$pattern" <<<"$out"; then
    fail "plan $name: status $status, output:"; echo "$out" | head -10
  fi
  for sub in "${readers[@]}"; do
    local args=()
    case $sub in
      simulate) args=(simulate "$file" --trials 20000) ;;
      render) args=(render "$file" -o "$tmp/$name.svg") ;;
      *) continue ;;
    esac
    out=$(timeout 20 "$HEDGE" "${args[@]}" 2>&1)
    status=$?
    if [ "$status" -ne 0 ]; then fail "$sub $name: status $status"; echo "$out" | head -5; fi
    if [ "$sub" = render ] && [ ! -s "$tmp/$name.svg" ]; then fail "render $name: no image"; fi
  done
  if [ "$failures" -eq "$before" ]; then echo "ok: valid $name (${readers[*]})"; fi
}

broken every_problem_once 'time_cost = -1: must be > 0' 'checkpoints\[1\] = 2: must be greater than checkpoints\[0\] = 3' \
  'robots\[0\]\.speed = 0: must be > 0' 'robots\[1\]\.name = r1: duplicate of robots\[0\]\.name' \
  'robots\[1\]\.survival\.probability = 1\.5: must be in \(0, 1\]' \
  'destinations\[0\]\.reward = nan: must be finite' "destinations\[0\]\.postion: unknown key \(did you mean 'position'\?\)" \
  'destinations\[0\]\.position: missing' <<'YAML'
time_cost: -1
checkpoints: [3, 2]
robots:
  - {name: r1, start: [0, 0], failure_rate: 0.1, speed: 0}
  - {name: r1, start: [1, 0], survival: {probability: 1.5, time: 2}}
destinations:
  - {name: d1, postion: [0, 0], reward: .nan}
YAML
if [ "$(wc -l <"$tmp/err")" -ne 8 ]; then fail "every_problem_once: want 8 lines"; cat "$tmp/err"; fi

broken malformed 'malformed YAML at line 4, column 1: end of sequence flow not found' <<'YAML'
checkpoints: [5]
robots:
  - {name: r1, start: [0, 0
YAML
broken not_a_map 'top level must be a map' <<'YAML'
- just a list
YAML
printf '' | broken empty_file 'empty document'
broken two_documents 'second YAML document starts at line 6' <<'YAML'
checkpoints: []
robots: [{name: r1, start: [0, 0], failure_rate: 0}]
destinations: [{name: d1, position: [1, 0], reward: 1}]
---
# pasted twice
checkpoints: []
YAML
broken wrong_types 'checkpoints = 5: must be a list' 'robots\[0\]\.start = \[0\]: must be a list of 2 numbers' \
  'destinations\[0\]\.reward = "10": must be a number' <<'YAML'
checkpoints: 5
robots: [{name: r1, start: [0], failure_rate: 0}]
destinations: [{name: d1, position: [1, 0], reward: "10"}]
YAML
broken empty_lists 'robots: must not be empty' 'destinations: must not be empty' <<'YAML'
checkpoints: [1]
robots: []
destinations: []
YAML
broken missing_keys '^error: .*missing_keys\.yaml: checkpoints: missing' 'robots\[0\]\.failure_rate: missing' <<'YAML'
robots: [{name: r1, start: [0, 0]}]
destinations: [{name: d1, position: [1, 0], reward: 1}]
YAML
broken non_finite 'robots\[0\]\.start = \[inf, 0\]: must be finite' 'checkpoints\[0\] = 1e400: must be finite' <<'YAML'
checkpoints: [1e400]
robots: [{name: r1, start: [.inf, 0], failure_rate: 0}]
destinations: [{name: d1, position: [1, 0], reward: 1}]
YAML
broken magnitudes 'destinations\[0\]\.position = .*: coordinates must be between -1e12 and 1e12' \
  'robots\[0\]\.speed = 1e-13: must be at least 1e-12' 'destinations\[0\]\.reward = .*: must be between -1e12 and 1e12' <<'YAML'
checkpoints: [1]
robots: [{name: r1, start: [0, 0], failure_rate: 0, speed: 1e-13}]
destinations: [{name: d1, position: [1e13, 0], reward: -2e12}]
YAML
broken duplicate_checkpoints 'checkpoints\[1\] = 1: must be greater than checkpoints\[0\] = 1' <<'YAML'
checkpoints: [1, 1]
robots: [{name: r1, start: [0, 0], failure_rate: 0}]
destinations: [{name: d1, position: [1, 0], reward: 1}]
YAML
broken survival_zero 'robots\[0\]\.survival\.probability = 0: must be in \(0, 1\]' <<'YAML'
checkpoints: [1]
robots: [{name: r1, start: [0, 0], survival: {probability: 0, time: 1}}]
destinations: [{name: d1, position: [1, 0], reward: 1}]
YAML
printf 'checkpoints: [1]\nrobots: [{name: "r\\x01", start: [0, 0], failure_rate: 0}]\ndestinations: [{name: d1, position: [1, 0], reward: 1}]\n' |
  broken control_in_name 'robots\[0\]\.name = "r\\x01": must be printable UTF-8'
python3 -c 'print("checkpoints: " + "[" * 5000 + "]" * 5000)' 2>/dev/null |
  broken deep_nesting 'nested more than 2000 levels deep'

# The tree-size limit names the size and the limit, in plan and in --dry-run.
"$HEDGE" plan "$SCENARIOS/thesis_fig14.yaml" --method exact --max-decision-nodes 3 >"$tmp/out" 2>"$tmp/err"
status=$?
if [ "$status" -ne 1 ] || [ -s "$tmp/out" ] ||
   ! grep -qE '^error: .*2 robots and 4 checkpoints give 4 decision nodes, more than the limit of 3 by 1$' "$tmp/err"; then
  fail "plan --max-decision-nodes 3: status $status"; cat "$tmp/err"
else
  echo "ok: tree-size limit"
fi
"$HEDGE" plan "$SCENARIOS/thesis_fig14.yaml" --dry-run --max-decision-nodes 3 >"$tmp/out" 2>&1
status=$?
if [ "$status" -ne 0 ] || ! grep -qE '4 decision nodes \(limit 3\): too large to plan: .*more than the limit of 3 by 1$' "$tmp/out"; then
  fail "plan --dry-run --max-decision-nodes 3: status $status"; cat "$tmp/out"
else
  echo "ok: dry-run over the limit"
fi
"$HEDGE" plan "$SCENARIOS/thesis_fig14.yaml" --method exact --max-nodes 10 >"$tmp/out" 2>"$tmp/err"
status=$?
if [ "$status" -ne 1 ] || [ -s "$tmp/out" ] ||
   ! grep -qE '^error: .*2 robots and 4 checkpoints give 17 nodes, more than the limit of 10 by 7$' "$tmp/err"; then
  fail "plan --max-nodes 10: status $status"; cat "$tmp/err"
else
  echo "ok: node limit"
fi
# 20 robots and one checkpoint: one decision node but 2^20 + 1 nodes, refused by default at once.
{
  echo "checkpoints: [5]"
  echo "robots:"
  for i in $(seq 1 20); do echo "  - {name: r$i, start: [0, $i], failure_rate: 0.1}"; done
  echo "destinations: [{name: d, position: [-10, 0], reward: 10}]"
} >"$tmp/twenty.yaml"
out=$(timeout 10 "$HEDGE" plan "$tmp/twenty.yaml" --method exact 2>&1)
status=$?
if [ "$status" -ne 1 ] || ! grep -qE '20 robots and 1 checkpoint give 1048577 nodes, more than the limit of' <<<"$out"; then
  fail "plan twenty.yaml: status $status (want 1 at once)"; echo "$out" | head -5
else
  echo "ok: 2^20 leaves refused"
fi
# ... and planned by the approximate method under auto (the default), which says so and why.
timeout 20 "$HEDGE" plan "$tmp/twenty.yaml" --json >"$tmp/out" 2>"$tmp/err"
status=$?
if [ "$status" -ne 0 ] || ! grep -qE '^hedge plan: method approximate: the exact belief tree does not fit: .*1048577 nodes' "$tmp/err" ||
   ! grep -q '"method": "approximate"' "$tmp/out" || ! grep -q '"bound"' "$tmp/out"; then
  fail "plan twenty.yaml (auto): status $status"; head -3 "$tmp/err"
else
  echo "ok: auto plans 2^20 leaves approximately"
fi
"$HEDGE" plan "$SCENARIOS/thesis_fig14.yaml" --max-decision-nodes 0 >/dev/null 2>&1
status=$?
if [ "$status" -ne 2 ]; then fail "plan --max-decision-nodes 0: status $status (want 2, usage)"; fi

valid on_destination 'Expected reward: 12\.13' <<'YAML'
checkpoints: [5]
robots:
  - {name: r1, start: [0, 0], failure_rate: 0.1}
  - {name: r2, start: [100, 10], failure_rate: 0.1}
destinations:
  - {name: d1, position: [0, 0], reward: 10}
  - {name: d2, position: [100, 0], reward: 20}
YAML
valid everyone_dies 'Expected reward: -?0\.000000' <<'YAML'
checkpoints: [5]
robots:
  - {name: r1, start: [0, 0], failure_rate: 1000}
  - {name: r2, start: [3, 4], failure_rate: 1000}
destinations:
  - {name: d1, position: [0, 0], reward: 10}
YAML
valid no_checkpoints_one_robot 'Expected reward: 3\.000000' <<'YAML'
checkpoints: []
robots: [{name: r, start: [1000000, 1000000], failure_rate: 5}]
destinations: [{name: d, position: [1000003, 1000004], reward: 8}]
YAML
valid same_point 'Expected reward' <<'YAML'
checkpoints: [5, 5.000000001]
robots:
  - {name: r1, start: [7, 10], failure_rate: 0.2}
  - {name: r2, start: [7, 10], failure_rate: 0.2}
destinations:
  - {name: d1, position: [0, 0], reward: 10}
  - {name: d2, position: [0, 0], reward: 15}
YAML

# A full disk (or a closed pipe) is an error, not a success with a truncated output.
if [ -w /dev/full ]; then
  for mode in "" --json; do
    "$HEDGE" plan $mode "$SCENARIOS/four_robots.yaml" >/dev/full 2>"$tmp/err"
    status=$?
    if [ "$status" -ne 1 ] || ! grep -q '^error: .*No space left' "$tmp/err"; then
      fail "plan $mode >/dev/full: status $status (want 1 and 'No space left')"; head -3 "$tmp/err"
    fi
  done
  "$HEDGE" simulate --json "$SCENARIOS/thesis_exp1.yaml" --trials 1000 >/dev/full 2>"$tmp/err"
  status=$?
  if [ "$status" -ne 1 ]; then fail "simulate --json >/dev/full: status $status (want 1)"; fi
fi

# Issue 24: a plan file (--plan) that cannot be used exits 1 from every command that reads one,
# with a message naming the file, the path in the document and the value; nothing on stdout,
# no image. Each broken file is a good `hedge plan --json` document with one edit.
"$HEDGE" plan --json "$SCENARIOS/thesis_exp1.yaml" >"$tmp/good.json" 2>/dev/null ||
  fail "plan --json thesis_exp1.yaml"
# broken_plan NAME EDIT PATTERN: EDIT is Python on the document `j`.
broken_plan() {
  local name=$1 edit=$2 pattern=$3 before=$failures
  local file="$tmp/$name.json"
  python3 - "$tmp/good.json" "$file" "$edit" <<'PY' || { fail "editing $name"; return; }
import json, sys
j = json.load(open(sys.argv[1]))
exec(sys.argv[3])
open(sys.argv[2], "w").write(j if isinstance(j, str) else json.dumps(j))
PY
  for sub in simulate render; do
    local args=("$sub" --plan "$file") image="$tmp/$name.$sub.svg"
    if [ "$sub" = render ]; then args+=(-o "$image"); else args+=(--trials 100); fi
    "$HEDGE" "${args[@]}" >"$tmp/out" 2>"$tmp/err"
    local status=$?
    if [ "$status" -ne 1 ]; then fail "$sub --plan $name: status $status (want 1)"; head -3 "$tmp/err"; fi
    if [ -s "$tmp/out" ]; then fail "$sub --plan $name: wrote to stdout on error"; fi
    if [ -e "$image" ] || ls -A "$tmp" | grep -q '\.tmp'; then fail "$sub --plan $name: left a file"; fi
    if [ "$(wc -l <"$tmp/err")" -ne 1 ] || ! grep -qF -- "error: $file: " "$tmp/err" ||
       ! grep -qE -- "$pattern" "$tmp/err"; then
      fail "$sub --plan $name: want one 'error: $file: ' line matching '$pattern'"; head -3 "$tmp/err"
    fi
  done
  if [ "$failures" -eq "$before" ]; then echo "ok: broken plan $name"; fi
}
broken_plan not_json 'j = "{\"nodes\": ["' 'not JSON: '
broken_plan top_level_list 'j = [j]' '\(top level\) = \[\{.*: must be an object'
broken_plan negative_speed 'j["input"]["robots"][0]["speed"] = -1' 'input\.robots\[0\]\.speed = -1: must be > 0'
broken_plan waypoint_text 'j["nodes"][0]["waypoints"]["r1"] = "x"' 'nodes\[0\]\.waypoints\.r1 = "x": must be a list of 2 numbers'
broken_plan stale_reward 'j["expected_reward"] = 1.5' 'expected_reward in file = 1\.5, recomputed = 0\.659'
broken_plan stale_rate 'j["input"]["robots"][1]["failure_rate"] = 0.3' 'expected_reward in file = 0\.659.*recomputed'
broken_plan node_probability 'j["nodes"][1]["probability"] = 0.5' 'nodes\[1\]\.probability = 0\.5: the input.s plan has 0\.'
broken_plan outcome_contribution 'j["outcomes"][0]["contribution"] = 7' 'outcomes\[0\]\.contribution = 7: the input.s plan has '
broken_plan route_arrival 'j["outcomes"][0]["routes"][0]["arrival"] = "soon"' 'outcomes\[0\]\.routes\[0\]\.arrival = "soon": the input.s plan has '
broken_plan number_overflow 'j = json.dumps(j).replace("\"reward\": 10.0", "\"reward\": 1e400")' 'not JSON: .*number overflow parsing .1e400.'
broken_plan missing_nodes 'del j["nodes"]' '(^|: )nodes: missing'

finish robustness_cli_test
