#!/usr/bin/env bash
# Reproduces the `--policy replan` study of README.md ("The study: does
# replanning in flight help?"): environments A and B, MUG and M-EE1 (the
# plans of examples/simulate-study.sh, in docs/simulate-study/), shadowing 0
# and 6 dB, no loss and UAV 1 lost at step 30, replans of 350 and 3,500
# candidates (designed as about 0.1 s and 1 s on a 168 MHz Cortex-M4; about
# 0.05 s and 0.5 s since its replan got cheaper), seed 0. Each
# replan cell is flown with `--policy static` on the same trials too
# (paired: the same targets, detections and link draws until a replan
# moves a UAV).
#
#   examples/simulate-replan-study.sh [OUT_DIR]   (default: docs/simulate-replan-study)
#
# TRIALS_350 and TRIALS_3500 set the trials per cell (default 1000 each).
# Writes one JSON result per cell into OUT_DIR (existing ones are kept, with
# their trial count, and the static run of as many trials beside) and
# prints the README's table. Needs `nartplan` on PATH (or NARTPLAN=...) and `jq`.
set -euo pipefail
cd "$(dirname "$0")/.."
plans=docs/simulate-study
out=${1:-docs/simulate-replan-study}
nartplan=${NARTPLAN:-nartplan}
mkdir -p "$out"
declare -A trials=([350]=${TRIALS_350:-1000} [3500]=${TRIALS_3500:-1000})

row='
def pc(x): if x == null then "-" else "\(x * 1000 | round / 10)%" end;
def r1(x): if x == null then "-" else "\(x * 10 | round / 10)" end;
def r2(x): if x == null then "-" else "\(x * 100 | round / 100)" end;
def n(x): if x == null then "-" else "\(x)" end;
"| \($env) | \($case) | \($s) | \($l) | \($p) | \(.trials) | \(pc(.detected)) | \(r1(.detection_step.mean)) / \(n(.detection_step.p50)) / \(n(.detection_step.p90)) | \(pc(.reported)) | \(pc(.reported_given_detected)) | \(r1(.report_delay.mean)) / \(n(.report_delay.p90)) | \(r1(.exchanges)) | \(r2(.replans)) | \(.plans_agree) |"'
printf '| env | case | shadowing | loss | policy | trials | detected | detection step mean / p50 / p90 | reported | reported if detected | report delay mean / p90 | exchanges | replans | plans agree |\n'
printf '|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n'
for env in a b; do
    for case in mug m-ee1; do
        m="$plans/env-$env-$case.toml"
        p="$plans/env-$env-$case.plan.json"
        for sigma in 0 6; do
            for loss in none 1@30; do
                lose=()
                [ "$loss" = none ] || lose=(--lose "$loss")
                for budget in 350 3500; do
                    n=${trials[$budget]}
                    base="$out/env-$env-$case-s$sigma-lose-${loss/@/at}"
                    old=$(ls "$base-replan-$budget"-*.json 2>/dev/null | head -1 || true)
                    [ -z "$old" ] || n=$(jq .trials "$old")
                    r="$base-static-$n.json"
                    [ -s "$r" ] || "$nartplan" simulate "$m" "$p" --trials "$n" --seed 0 \
                        --shadowing-sigma "$sigma" "${lose[@]}" --quiet --json >"$r"
                    # The static row once per trial count.
                    [ "$r" = "${shown:-}" ] || jq -r --arg env "$env" --arg case "$case" \
                        --arg s "$sigma dB" --arg l "$loss" --arg p "static" "$row" "$r"
                    shown=$r
                    r="$base-replan-$budget-$n.json"
                    [ -s "$r" ] || "$nartplan" simulate "$m" "$p" --trials "$n" --seed 0 \
                        --shadowing-sigma "$sigma" "${lose[@]}" --policy replan --budget "$budget" \
                        --quiet --json >"$r"
                    jq -r --arg env "$env" --arg case "$case" --arg s "$sigma dB" --arg l "$loss" \
                        --arg p "replan $budget" "$row" "$r"
                done
            done
        done
    done
done
