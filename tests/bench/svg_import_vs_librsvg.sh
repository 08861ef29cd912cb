#!/usr/bin/env bash
# SVG import speed (issue 7's figure): Tessera's front end (file → validated display list)
# against librsvg's parse (rsvg_handle_new_from_file → its tree) of every scene, ROUNDS
# alternating rounds of ITERATIONS timed runs each after a warm-up; prints each engine's best
# median, the ratio librsvg / Tessera (above 1: Tessera is faster) and one JSON line per scene.
# Speed is measured here, never asserted.
#
# Usage: tests/bench/svg_import_vs_librsvg.sh [BUILD_DIR]     (default: build)
# Environment: SCENES_DIR (default ../shared/scenes), ROUNDS (3), ITERATIONS (15).
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$repo/build}"
bench="$build/bin/tessera-bench"
scenes_dir="${SCENES_DIR:-$repo/../shared/scenes}"
[[ -x "$bench" ]] || { echo "svg_import_vs_librsvg.sh: no $bench" >&2; exit 1; }

median_of() { # engine scene → median ms of one run
    "$bench" --scene "$2" --import-only --engine "$1" --iterations "${ITERATIONS:-15}" --json |
        sed -n 's/.*"median_ms":\([0-9.]*\).*/\1/p'
}

for scene in "$scenes_dir"/*.svg; do
    best_t="" best_r=""
    for _ in $(seq "${ROUNDS:-3}"); do
        t=$(median_of tessera "$scene")
        r=$(median_of librsvg "$scene")
        best_t=$(awk -v a="$t" -v b="${best_t:-$t}" 'BEGIN { print (a < b ? a : b) }')
        best_r=$(awk -v a="$r" -v b="${best_r:-$r}" 'BEGIN { print (a < b ? a : b) }')
    done
    name=$(basename "$scene")
    ratio=$(awk -v t="$best_t" -v r="$best_r" 'BEGIN { printf "%.2f", r / t }')
    printf '%-28s tessera %8.2f ms   librsvg %8.2f ms   librsvg/tessera %sx\n' \
        "$name" "$best_t" "$best_r" "$ratio"
    printf '{"scene":"%s","tessera_import_ms":%s,"librsvg_parse_ms":%s,"ratio":%s}\n' \
        "$name" "$best_t" "$best_r" "$ratio"
done
