#!/usr/bin/env bash
# Issue 4's second acceptance figure: an A4 CMYK page at 600 dpi, separations written, by
# Tessera (`tessera render --color cmyk --spots all --separations`) against Ghostscript
# (`gs -sDEVICE=tiffsep`, which writes the same gray plates) and MuPDF (`mutool draw -c cmyk`, a
# CMYK PAM), end to end (process start, parse, render, write), best of ROUNDS on this machine.
# Also the render alone (`tessera-bench`, the list imported once). Speed is measured here,
# never asserted.
#
# Usage: tests/bench/cmyk_vs_references.sh [BUILD_DIR]     (default: build)
# Environment: FILE (default ../shared/corpus/ghostscript-examples/text_graph_image_cmyk_rgb.pdf),
#              DPI (600), ROUNDS (3).
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$repo/build}"
file="${FILE:-$repo/../shared/corpus/ghostscript-examples/text_graph_image_cmyk_rgb.pdf}"
dpi="${DPI:-600}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

best() { # best wall time in ms of ROUNDS runs of "$@"
    local best=""
    for ((round = 0; round < ${ROUNDS:-3}; ++round)); do
        local start end
        start=$(date +%s%N)
        "$@" >/dev/null 2>&1
        end=$(date +%s%N)
        local ms=$(((end - start) / 1000000))
        if [[ -z "$best" || "$ms" -lt "$best" ]]; then best=$ms; fi
    done
    echo "$best"
}

tessera=$(best "$build/bin/tessera" render "$file" --dpi "$dpi" --color cmyk --spots all \
    --separations "$work/t" -o "$work/t.tif")
gs=$(best gs -q -dNOPAUSE -dBATCH -dSAFER -sDEVICE=tiffsep -r"$dpi" -sOutputFile="$work/g.tif" \
    "$file")
mutool=$(best mutool draw -q -r "$dpi" -c cmyk -o "$work/m.pam" "$file" 1)
tesseraPam=$(best "$build/bin/tessera" render "$file" --dpi "$dpi" --color cmyk -o "$work/t.pam")
# MuPDF's render alone, as near as its CLI gets: the page drawn and encoded, nothing written.
mutoolNull=$(best mutool draw -q -r "$dpi" -c cmyk -F pam -o /dev/null "$file" 1)
# tessera-bench fits the page into WIDTH x HEIGHT: the first page's MediaBox at DPI.
read -r width height < <(mutool info "$file" 2>/dev/null | grep -A1 -i mediaboxes | tail -1 |
    sed 's/.*\[ *//; s/ *\].*//' |
    awk -v d="$dpi" '{printf "%d %d\n", ($3 - $1) * d / 72 + 0.5, ($4 - $2) * d / 72 + 0.5}')
render=$("$build/bin/tessera-bench" --scene "$file" --width "$width" --height "$height" \
    --color cmyk --iterations 3 2>&1 | tail -1 | grep -o "median [0-9.]*" | awk '{print $2}')
echo "$(basename "$file") at $dpi dpi, CMYK, process start to files written (best of ${ROUNDS:-3}):"
awk -v t="$tessera" -v g="$gs" -v m="$mutool" -v tp="$tesseraPam" -v mn="$mutoolNull" \
    -v r="$render" -v size="${width}x$height" 'BEGIN {
    printf "  separations:  tessera render %6d ms   gs -sDEVICE=tiffsep %6d ms = %.1fx\n", t, g, g / t
    printf "  CMYK PAM:     tessera render %6d ms   mutool draw -c cmyk %6d ms = %.1fx\n", tp, m, m / tp
    printf "  render alone: tessera-bench  %6.1f ms   (%s)\n", r, size
    printf "                against gs tiffsep %.1fx, mutool draw to /dev/null (%d ms) %.1fx\n",
           g / r, mn, mn / r }'
