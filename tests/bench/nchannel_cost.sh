#!/usr/bin/env bash
# NChannel cost against RGB (issue 4's acceptance figure): each scene at 4K on each thread count
# of THREADS in rgb, cmyk, cmyk + 2 spots, cmyk/16 and cmyk + 2/16, ROUNDS alternating rounds
# (this machine's neighbours make single runs noisy); prints the best median per mode and its
# ratio to rgb at the same thread count.
# Speed is measured here, never asserted.
#
# Usage: tests/bench/nchannel_cost.sh [BUILD_DIR]     (default: build)
# Environment: SCENES_DIR (default ../shared/scenes), SCENES ("boston tiger"), ROUNDS (5),
#              ITERATIONS (9), THREADS ("1 2"; 0 = tessera-bench's default, a thread per core).
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$repo/build}"
bench="$build/bin/tessera-bench"
scenes_dir="${SCENES_DIR:-$repo/../shared/scenes}"
[[ -x "$bench" ]] || { echo "nchannel_cost.sh: no $bench" >&2; exit 1; }

modes=("" "--color cmyk" "--color cmyk --spots A,B" "--color cmyk --depth 16"
       "--color cmyk --spots A,B --depth 16")
for scene in ${SCENES:-boston tiger}; do
    for ((round = 0; round < ${ROUNDS:-5}; ++round)); do
        for threads in ${THREADS:-1 2}; do
            for i in "${!modes[@]}"; do
                # shellcheck disable=SC2086 # the mode is several arguments
                "$bench" --scene "$scenes_dir/$scene.svg" --width 3840 --height 2160 \
                    --threads "$threads" --iterations "${ITERATIONS:-9}" ${modes[$i]} 2>&1 |
                    tail -1 | awk -v s="$scene" -v i="$i" -v t="$threads" \
                        '{for (k = 1; k <= NF; k++) if ($k == "median") print s "/" t "T", i, $3, $(k + 1)}'
            done
        done
    done
done | awk '{key = $1 " " $3; if (!(key in best) || $4 < best[key]) best[key] = $4
             if ($2 == 0 && (!($1 in rgb) || $4 < rgb[$1])) rgb[$1] = $4}
            END {for (k in best) {split(k, a, " ")
                 printf "%-24s best median %7.2f ms  ratio %.2f\n", k, best[k], best[k] / rgb[a[1]]}}' |
    sort
