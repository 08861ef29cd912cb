#!/usr/bin/env bash
# Issue 6's group-cost figure: tiger with every paint (or run of SIZE paints) in a transparency
# group of its own (opacity, Multiply, knockout, non-isolated Multiply) against the same page
# flat and the page with each group's bounds rendered once more (the goal: a non-trivial group
# costs no more than rendering its bounds once more). ROUNDS rounds, each one tessera-bench
# rendering the six variants in turn (a frame of each per iteration); best median per variant,
# on one thread. Speed is measured here, never asserted.
#
# Usage: tests/bench/group_cost.sh [BUILD_DIR]     (default: build)
# Environment: SCENE (default ../shared/scenes/tiger.svg), WIDTH x HEIGHT (1920 x 1080),
#              ROUNDS (3), ITERATIONS (9), COLOR (rgb; or cmyk), SIZE (1: the paints each
#              group holds; a group of one is folded into its paint, so SIZE=4 measures
#              layers).
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$repo/build}"
scene="${SCENE:-$repo/../shared/scenes/tiger.svg}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

"$build/bin/tessera" render "$scene" -o "$work/page.png" --width 64 --height 64 \
    --dump-json "$work/page.json" >/dev/null
python3 "$repo/tests/bench/group_cost.py" "$work/page.json" "$work" "${SIZE:-1}"
variants=(flat bounds opacity multiply knockout nonisolated)
# One process a round renders the variants in turn, a frame of each per iteration, so that a
# slow spell of the machine falls on all of them alike.
scenes=()
for v in "${variants[@]}"; do scenes+=(--scene "$work/$v.json"); done
for ((round = 0; round < ${ROUNDS:-3}; ++round)); do
    "$build/bin/tessera-bench" "${scenes[@]}" --width "${WIDTH:-1920}" \
        --height "${HEIGHT:-1080}" --threads 1 --iterations "${ITERATIONS:-9}" \
        --color "${COLOR:-rgb}" 2>&1 |
        awk '{v = $1; sub(/\.json$/, "", v)
              for (k = 1; k <= NF; k++) if ($k == "median") print v, $(k + 1)}'
done | awk '{if (!($1 in best) || $2 < best[$1]) best[$1] = $2}
            END {extra = best["bounds"] - best["flat"]
                 split("flat bounds opacity multiply knockout nonisolated", order, " ")
                 for (i = 1; i <= 6; i++) { v = order[i]
                     printf "%-12s best median %8.2f ms", v, best[v]
                     if (i > 2) printf "   group cost %6.2f ms = %.2fx the bounds once more",
                                       best[v] - best["flat"], (best[v] - best["flat"]) / extra
                     printf "\n" }}'
