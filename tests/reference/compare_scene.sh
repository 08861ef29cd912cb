#!/usr/bin/env bash
# compare_scene.sh TESSERA RSVG_REF IMGDIFF SCENE.svg OUT_DIR [WIDTH HEIGHT]
#
# Acceptance check of one SVG scene against librsvg: renders SCENE with `tessera render`, renders
# the reference with tessera-rsvg-ref (fitted and centred the same way), compares both over white
# and passes iff mean |Δ| <= 1/255 and at most 0.5% of pixels differ by more than 32/255 in some
# channel. Prints the numbers; on failure exits non-zero with a one-line reason.
set -u -o pipefail

if [[ $# -ne 5 && $# -ne 7 ]]; then
    echo "usage: compare_scene.sh TESSERA RSVG_REF IMGDIFF SCENE.svg OUT_DIR [WIDTH HEIGHT]" >&2
    exit 2
fi
tessera=$1 rsvgRef=$2 imgdiff=$3 scene=$4 outDir=$5
width=${6:-1920} height=${7:-1080}
readonly kMaxMeanAbs=1.0 kMaxFractionOver=0.005 kThreshold=32

name=$(basename "$scene" .svg)
actual="$outDir/$name.tessera.png"
expected="$outDir/$name.rsvg.png"
diff="$outDir/$name.diff.png"
mkdir -p "$outDir" || { echo "FAIL $name: cannot create $outDir"; exit 1; }

fail() { echo "FAIL $name: $*"; exit 1; }

"$tessera" render "$scene" -o "$actual" --width "$width" --height "$height" \
    || fail "tessera render exited with status $?"
"$rsvgRef" "$scene" "$expected" "$width" "$height" \
    || fail "tessera-rsvg-ref exited with status $?"
stats=$("$imgdiff" "$actual" "$expected" --over-white --threshold "$kThreshold" --diff "$diff") \
    || fail "tessera-imgdiff exited with status $?"
echo "$name: $stats (actual $actual, reference $expected, diff $diff)"

# stats: mean_abs=M max_delta=D fraction_over=F pixels_over=N pixels=P threshold=T
field() { tr ' ' '\n' <<<"$stats" | sed -n "s/^$1=//p"; }
meanAbs=$(field mean_abs)
fractionOver=$(field fraction_over)
[[ -n $meanAbs && -n $fractionOver ]] || fail "cannot parse tessera-imgdiff output: $stats"

verdict=$(awk -v m="$meanAbs" -v f="$fractionOver" -v mm="$kMaxMeanAbs" \
    -v mf="$kMaxFractionOver" -v t="$kThreshold" 'BEGIN {
        sep = "";
        if (m > mm) { printf "mean |delta| %.4f/255 > %.1f/255", m, mm; sep = "; "; }
        if (f > mf) printf "%s%.3f%% of pixels over %d/255 > %.1f%%", sep, f * 100, t, mf * 100;
    }')
[[ -z $verdict ]] || fail "$verdict"
echo "PASS $name"
