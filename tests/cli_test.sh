#!/usr/bin/env bash
# The CLI as a user runs it: exit statuses and messages. Needs $HEDGE and $SCENARIOS.
set -u
failures=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# expect STATUS PATTERN -- command...: the command exits with STATUS and its output matches.
expect() {
  local status=$1 pattern=$2
  shift 3
  local out
  out=$("$@" 2>&1)
  local got=$?
  if [ "$got" -ne "$status" ] || ! grep -qE -- "$pattern" <<<"$out"; then
    echo "FAIL: $* -> status $got (want $status), output:"
    echo "$out" | head -20
    failures=$((failures + 1))
  else
    echo "ok: $*"
  fi
}

expect 0 "Expected reward: 0.6598" -- "$HEDGE" plan "$SCENARIOS/thesis_exp1.yaml"
expect 0 "22.61%" -- "$HEDGE" plan "$SCENARIOS/thesis_exp3.yaml"
expect 0 '"expected_reward"' -- "$HEDGE" plan "$SCENARIOS/thesis_fig14.yaml" --json
expect 0 "4 decision nodes" -- "$HEDGE" plan "$SCENARIOS/thesis_fig14.yaml" --dry-run

# The JSON on stdout parses and stderr stays out of it.
"$HEDGE" plan "$SCENARIOS/thesis_exp1.yaml" --json >"$tmp/plan.json" 2>/dev/null
if [ "$(head -c1 "$tmp/plan.json")" != "{" ] || ! grep -qE '"expected_reward": 0\.6598' "$tmp/plan.json"; then
  echo "FAIL: --json output is not the plan's JSON object"; failures=$((failures + 1))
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
expect 1 "more than the limit of 2" -- "$HEDGE" plan "$SCENARIOS/thesis_fig14.yaml" --max-decision-nodes 2

expect 2 "" -- "$HEDGE"
expect 2 "" -- "$HEDGE" plan
expect 2 "" -- "$HEDGE" plan "$SCENARIOS/thesis_exp1.yaml" --no-such-flag
expect 0 "plan" -- "$HEDGE" --help

echo "cli_test: $failures failed"
[ "$failures" -eq 0 ]
