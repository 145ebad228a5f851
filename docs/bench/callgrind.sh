#!/usr/bin/env bash
# Issue 12's instruction counts: x86 instructions per candidate inside
# Chain::run, one chain of 95 x 105 candidates (the whole temperature
# range), seed 1, for each benchmark mission and both builds.
#
#   bash docs/bench/callgrind.sh OLD_NARTPLAN NEW_NARTPLAN
#
# Run from the repository's root; needs valgrind. Prints the collected
# instructions, the figure per candidate, and whether both builds wrote
# the same plan.
set -euo pipefail
old="$1"; new="$2"
tmp="$(mktemp -d)"
for c in examples/env-a docs/bench/baseline-a docs/bench/uavs2 docs/bench/uavs3 docs/bench/uavs5 docs/bench/uavs8; do
    name="$(basename "$c")"
    for b in old new; do
        bin="$old"; [ "$b" = new ] && bin="$new"
        valgrind --tool=callgrind --callgrind-out-file="$tmp/$name-$b.out" \
            --toggle-collect='*Chain::run*' "$bin" plan "$c.toml" --chains 1 --per-level 105 \
            --seed 1 --quiet --threads 1 -o "$tmp/$name-$b.json" > /dev/null 2> "$tmp/$name-$b.err"
        ir="$(grep -a 'Collected' "$tmp/$name-$b.err" | awk '{print $4}' | tr -d ,)"
        echo "$name $b $ir instructions, $((ir / 9975)) per candidate"
    done
    if cmp -s "$tmp/$name-old.json" "$tmp/$name-new.json"; then echo "$name: the same plan"; else echo "$name: the plans DIFFER"; fi
done
rm -rf "$tmp"
