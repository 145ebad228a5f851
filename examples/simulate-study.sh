#!/usr/bin/env bash
# Reproduces the `nartplan simulate` study of README.md ("Flying the plans:
# Monte Carlo"): environments A and B; Baseline A, MUG, S-EE and M-EE1; links
# with no shadowing and with 6 dB of log-normal shadowing; no loss and UAV 1
# lost at step 30. One plan per environment and use case (seed 1, the paper's
# whole schedule: 15 chains; BUDGET=200000 for a quick run), then 10,000
# flights per cell (seed 0; TRIALS=... to change).
#
#   examples/simulate-study.sh [OUT_DIR]     (default: docs/simulate-study)
#
# Writes the missions, the plans and one JSON result per cell into OUT_DIR
# (existing plans and results are kept), and prints the README's table.
# Needs `nartplan` on PATH (or NARTPLAN=...) and `jq`.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-docs/simulate-study}
nartplan=${NARTPLAN:-nartplan}
trials=${TRIALS:-10000}
budget=()
[ -z "${BUDGET:-}" ] || budget=(--budget "$BUDGET")
mkdir -p "$out"

mission() { # env case -> mission file on stdout
    sed -e "s/^use_case = .*/use_case = \"$2\"/" -e '/^w1 =/d' -e '/^w2 =/d' \
        -e '/^role_based =/d' "examples/env-$1.toml"
    case $2 in
        s-ee) printf '[[agent]]\nkind = "static-ee"\ncell = [8, 8]\n' ;;
        m-ee1) printf '[[agent]]\nkind = "mobile-ee"\n' ;;
    esac
}

cases="baseline-a mug s-ee m-ee1"
for env in a b; do
    for case in $cases; do
        m="$out/env-$env-$case.toml"
        p="$out/env-$env-$case.plan.json"
        mission "$env" "$case" >"$m"
        [ -s "$p" ] || "$nartplan" plan "$m" --seed 1 "${budget[@]}" --quiet -o "$p" >/dev/null
    done
done

row='
def pc(x): if x == null then "-" else "\(x * 1000 | round / 10)%" end;
def r1(x): if x == null then "-" else "\(x * 10 | round / 10)" end;
def n(x): if x == null then "-" else "\(x)" end;
"| \($env) | \($case) | \($s) | \($l) | \($tpoc) | \(pc(.detected)) | \(r1(.detection_step.mean)) / \(n(.detection_step.p50)) / \(n(.detection_step.p90)) | \(pc(.reported)) | \(pc(.reported_given_detected)) | \(r1(.report_delay.mean)) / \(n(.report_delay.p90)) | \(r1(.exchanges)) |"'
printf '| env | case | shadowing | loss | plan TPOC | detected | detection step mean / p50 / p90 | reported | reported if detected | report delay mean / p90 | exchanges |\n'
printf '|---|---|---|---|---|---|---|---|---|---|---|\n'
for env in a b; do
    for case in $cases; do
        m="$out/env-$env-$case.toml"
        p="$out/env-$env-$case.plan.json"
        tpoc=$(jq -r '.metrics.TPOC * 10 | round / 10' "$p")%
        for sigma in 0 6; do
            for loss in none 1@30; do
                r="$out/env-$env-$case-s$sigma-lose-${loss/@/at}.json"
                lose=()
                [ "$loss" = none ] || lose=(--lose "$loss")
                [ -s "$r" ] || "$nartplan" simulate "$m" "$p" --trials "$trials" --seed 0 \
                    --shadowing-sigma "$sigma" "${lose[@]}" --quiet --json >"$r"
                jq -r --arg env "$env" --arg case "$case" --arg s "$sigma dB" --arg l "$loss" \
                    --arg tpoc "$tpoc" "$row" "$r"
            done
        done
    done
done

# The curves of one cell: environment A, MUG against Baseline A, no shadowing, no loss.
"$nartplan" simulate "$out/env-a-mug.toml" "$out/env-a-mug.plan.json" --trials "$trials" --seed 0 \
    --quiet --label "env A, MUG" --plot docs/simulate-env-a-mug-vs-baseline-a.svg \
    --compare "$out/env-a-baseline-a-s0-lose-none.json" "$out/env-a-s-ee-s0-lose-none.json" >/dev/null
