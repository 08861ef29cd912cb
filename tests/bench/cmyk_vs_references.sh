#!/usr/bin/env bash
# Issue 4's second acceptance figure: an A4 CMYK page at 600 dpi (4961 x 7016), separations
# written, by Tessera (`tessera render --color cmyk --spots all --separations`) against
# Ghostscript (`gs -sDEVICE=tiffsep`, which writes the same gray plates; and `pamcmyk32`, a CMYK
# PAM as Tessera's) and MuPDF (`mutool draw -c cmyk`, a CMYK PAM), end to end (process start,
# parse, render, write), best of ROUNDS on this machine. Also the import and the render alone
# (`tessera-bench`, in process). Speed is measured here, never asserted.
#
# The corpus's CMYK test page is US Letter; the A4 page is that page with its MediaBox set to A4
# (595.276 x 841.89 pt, `mutool run`), so all three renderers draw the same A4 page.
#
# Usage: tests/bench/cmyk_vs_references.sh [BUILD_DIR]     (default: build)
# Environment: FILE (default ../shared/corpus/ghostscript-examples/text_graph_image_cmyk_rgb.pdf),
#              A4 (1: give FILE's first page an A4 MediaBox; 0: FILE as it is), DPI (600),
#              ROUNDS (3).
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$repo/build}"
file="${FILE:-$repo/../shared/corpus/ghostscript-examples/text_graph_image_cmyk_rgb.pdf}"
dpi="${DPI:-600}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

if [[ "${A4:-1}" == 1 ]]; then
    cat >"$work/a4.js" <<'JS'
var doc = new PDFDocument(scriptArgs[0]);
var page = doc.findPage(0);
page.put("MediaBox", [0, 0, 595.276, 841.89]);
page.delete("CropBox");
doc.save(scriptArgs[1]);
JS
    mutool run "$work/a4.js" "$file" "$work/a4.pdf"
    file="$work/a4.pdf"
fi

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
gsPam=$(best gs -q -dNOPAUSE -dBATCH -dSAFER -sDEVICE=pamcmyk32 -r"$dpi" -sOutputFile="$work/g.pam" \
    "$file")
mutool=$(best mutool draw -q -r "$dpi" -c cmyk -o "$work/m.pam" "$file" 1)
tesseraPam=$(best "$build/bin/tessera" render "$file" --dpi "$dpi" --color cmyk -o "$work/t.pam")
# tessera-bench fits the page into WIDTH x HEIGHT: the first page's MediaBox at DPI.
read -r width height < <(mutool info "$file" 2>/dev/null | grep -A1 -i mediaboxes | tail -1 |
    sed 's/.*\[ *//; s/ *\].*//' |
    awk -v d="$dpi" '{printf "%d %d\n", ($3 - $1) * d / 72 + 0.5, ($4 - $2) * d / 72 + 0.5}')
median() { "$build/bin/tessera-bench" --scene "$file" --width "$width" --height "$height" \
    --color cmyk --iterations 3 "$@" 2>&1 | tail -1 | grep -o "median [0-9.]*" | awk '{print $2}'; }
import=$(median --import-only)
render=$(median)
prepared=$(median --prepare-each)
echo "$(basename "${FILE:-text_graph_image_cmyk_rgb.pdf}")$([[ "${A4:-1}" == 1 ]] && echo ", A4 page,") at $dpi dpi, CMYK (best of ${ROUNDS:-3}):"
awk -v t="$tessera" -v g="$gs" -v m="$mutool" -v tp="$tesseraPam" -v gp="$gsPam" \
    -v i="$import" -v r="$render" -v p="$prepared" -v size="${width}x$height" 'BEGIN {
    print  "  process start to files written:"
    printf "    separations: tessera render %6d ms   gs -sDEVICE=tiffsep  %6d ms = %.1fx\n", t, g, g / t
    printf "    CMYK PAM:    tessera render %6d ms   gs -sDEVICE=pamcmyk32 %5d ms = %.1fx\n", tp, gp, gp / tp
    printf "                                          mutool draw -c cmyk  %6d ms = %.1fx\n", m, m / tp
    printf "  in process (tessera-bench, %s, median of 3):\n", size
    printf "    import %.1f ms, render %.1f ms, render with its preparation %.1f ms\n", i, r, p
    printf "    the render against gs tiffsep %.1fx, gs pamcmyk32 %.1fx, mutool draw -c cmyk %.1fx\n",
           g / r, gp / r, m / r }'
