#!/usr/bin/env bash
# hedge render / sweep / --plot options of issue 13 (items 4 and 5) as a user runs them: exit
# statuses, messages and the sweep's JSON document. Needs $HEDGE and $SCENARIOS.
source "$(dirname "${BASH_SOURCE[0]}")/cli_expect.sh"

# Both of thesis_fig14's jumps, in the text and in the JSON document.
expect 0 "jumps .* at survival = 0\.5175.*" -- "$HEDGE" sweep "$SCENARIOS/thesis_fig14.yaml" --robot r2 --survival 0:1:101 -o "$tmp/sweep.svg"
expect 0 "at survival = 0\.6797" -- "$HEDGE" sweep "$SCENARIOS/thesis_fig14.yaml" --robot r2 --survival 0:1:101 -o "$tmp/sweep.svg"
"$HEDGE" sweep "$SCENARIOS/thesis_fig14.yaml" --robot r2 --survival 0:1:101 --json >"$tmp/sweep.json" 2>/dev/null
if [ "$(head -c1 "$tmp/sweep.json")" != "{" ] || [ "$(grep -cE '"parameter": 0\.(5175|6797)' "$tmp/sweep.json")" -ne 2 ] ||
   ! grep -qE '"jumps": \[' "$tmp/sweep.json" || ! grep -qE '"watched": "r1"' "$tmp/sweep.json"; then
  fail "sweep --json lacks the two jumps"
fi

# Checkpoint sweeps: a value that breaks the strict increase is named, exit 1.
expect 0 "^2\.5,0\.46" -- "$HEDGE" sweep "$SCENARIOS/thesis_fig14.yaml" --checkpoint 2:2.5:4.5:3
expect 1 "tau_2 = 4\.8 breaks the strict increase" -- "$HEDGE" sweep "$SCENARIOS/thesis_fig14.yaml" --checkpoint 2:2.5:4.8:3
expect 1 "J = 9 must name a checkpoint in \[1, 4\]" -- "$HEDGE" sweep "$SCENARIOS/thesis_fig14.yaml" --checkpoint 9:2.5:4.8:3
expect 1 "J = 'x'" -- "$HEDGE" sweep "$SCENARIOS/thesis_fig14.yaml" --checkpoint x:1:2:3
expect 2 "excludes" -- "$HEDGE" sweep "$SCENARIOS/thesis_fig14.yaml" --checkpoint 2:2.5:4.5:3 --reward d1:1:2:3

# Figure options: no title, small sizes, a one-column PDF, thresholds.
expect 0 "wrote" -- "$HEDGE" render "$SCENARIOS/thesis_exp1.yaml" -o "$tmp/untitled.png" --title "" --width 480 --height 360
expect 0 "wrote" -- "$HEDGE" render "$SCENARIOS/thesis_exp1.yaml" -o "$tmp/column.pdf" --width 252 --height 180 --font-scale 0.5
if ! grep -qa "/MediaBox \[ 0 0 252 180 \]" "$tmp/column.pdf"; then
  fail "the PDF is not 252 x 180 pt"
fi
expect 2 "width = 252 must be in \[480" -- "$HEDGE" render "$SCENARIOS/thesis_exp1.yaml" -o "$tmp/never.pdf" --width 252 --height 180
expect 2 "min_probability = 2" -- "$HEDGE" render "$SCENARIOS/thesis_exp1.yaml" -o "$tmp/never.png" --min-probability 2
expect 0 "wrote" -- "$HEDGE" render "$SCENARIOS/thesis_fig14.yaml" -o "$tmp/some.svg" --min-probability 0.1 --label-every 2
if [ -e "$tmp/never.pdf" ] || [ -e "$tmp/never.png" ]; then
  fail "a refused figure left a file"
fi

# Convergence plots: chosen curves; an unknown name is named with the ones there are.
expect 0 "reactive" -- "$HEDGE" compare "$SCENARIOS/thesis_exp1.yaml" --trials 2000 --plot "$tmp/two.png" --policies plan,reactive
expect 1 "unknown policy 'nope'" -- "$HEDGE" compare "$SCENARIOS/thesis_exp1.yaml" --trials 2000 --plot "$tmp/bad.png" --policies plan,nope
if [ ! -s "$tmp/two.png" ] || [ -e "$tmp/bad.png" ]; then
  fail "compare --policies wrote the wrong files"
fi

# One set of figure options for every command that draws (issue 21): compare --plot and
# schedule -o take --width, --height, --font-scale and --title like render.
expect 0 "plan" -- "$HEDGE" compare "$SCENARIOS/thesis_exp1.yaml" --trials 2000 --plot "$tmp/c.pdf" --width 252 --height 180 --font-scale 0.5 --title ""
if ! grep -qa "/MediaBox \[ 0 0 252 180 \]" "$tmp/c.pdf"; then
  fail "compare --plot is not 252 x 180 pt"
fi
expect 0 "best" -- "$HEDGE" schedule "$SCENARIOS/thesis_exp1.yaml" --checkpoints 2 -o "$tmp/s.pdf" --width 252 --height 180 --font-scale 0.5 --title ""
if ! grep -qa "/MediaBox \[ 0 0 252 180 \]" "$tmp/s.pdf"; then
  fail "schedule -o is not 252 x 180 pt"
fi
expect 2 "width = 252 must be in \[480" -- "$HEDGE" schedule "$SCENARIOS/thesis_exp1.yaml" --checkpoints 2 -o "$tmp/never.svg" --width 252
expect 2 "width = 252 must be in \[480" -- "$HEDGE" simulate "$SCENARIOS/thesis_exp1.yaml" --plot "$tmp/never.svg" --width 252
# --running-average gives the points it documents: 100 (issue 21: 89).
expect 0 "running average \(100 points\)" -- "$HEDGE" simulate "$SCENARIOS/thesis_exp1.yaml" --trials 5000 --running-average "$tmp/ra.csv"

# hedge view: a page from a saved plan; a scenario, a truncated plan or an unwritable path
# exits 1 naming the problem and leaves no page behind.
"$HEDGE" plan "$SCENARIOS/thesis_exp1.yaml" --json >"$tmp/plan.json" 2>/dev/null
expect 0 "wrote .*view.html" -- "$HEDGE" view "$tmp/plan.json" -o "$tmp/view.html"
if ! grep -q '"expected_reward"' "$tmp/view.html" || grep -q 'HEDGE_PLAN_JSON' "$tmp/view.html" ||
   grep -qiE '(src|href)="https?:' "$tmp/view.html"; then
  fail "the page does not embed the plan, or links outside itself"
fi
expect 1 "thesis_exp1.yaml: not JSON.*is this a scenario file" -- "$HEDGE" view "$SCENARIOS/thesis_exp1.yaml" -o "$tmp/scenario.html"
head -c 1500 "$tmp/plan.json" >"$tmp/truncated.json"
expect 1 "truncated.json: not JSON" -- "$HEDGE" view "$tmp/truncated.json" -o "$tmp/truncated.html"
expect 1 "no/such/dir/view.html" -- "$HEDGE" view "$tmp/plan.json" -o "$tmp/no/such/dir/view.html"
expect 1 "missing.json: cannot read plan file" -- "$HEDGE" view "$tmp/missing.json" -o "$tmp/missing.html"
expect 2 "required" -- "$HEDGE" view "$tmp/plan.json"
if [ -e "$tmp/scenario.html" ] || [ -e "$tmp/truncated.html" ] || [ -e "$tmp/missing.html" ] ||
   [ -n "$(ls "$tmp" | grep -E '\.tmp|view\.html\.' || true)" ]; then
  fail "a refused page left a file"
fi

finish figure_cli_test
