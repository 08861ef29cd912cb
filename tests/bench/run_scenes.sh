#!/usr/bin/env bash
# Whole-scene comparison of Tessera (1 and 2 threads) against Cairo on the same display lists.
# Prints a Markdown table; the ratio columns are cairo_ms / tessera_ms (> 1: Tessera is faster).
# Speed is measured here, never asserted (STYLE.md: tests).
#
# Usage: tests/bench/run_scenes.sh [BUILD_DIR]     (default: build)
# Environment: SCENES_DIR (default ../shared/scenes beside the repository), ITERATIONS (15),
#              SIZES ("1920x1080 3840x2160"), SCENES ("tiger.svg ghostscript_tiger.svg
#              boston.svg mcseem2.svg"), JSON_OUT (also keep the raw JSON lines in this file).
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$repo/build}"
bench="$build/bin/tessera-bench"
scenes_dir="${SCENES_DIR:-$repo/../shared/scenes}"
iterations="${ITERATIONS:-15}"
sizes="${SIZES:-1920x1080 3840x2160}"
scenes="${SCENES:-tiger.svg ghostscript_tiger.svg boston.svg mcseem2.svg}"

[[ -x "$bench" ]] || { echo "run_scenes.sh: no $bench (build target tessera_bench_exe)" >&2; exit 1; }
[[ -d "$scenes_dir" ]] || { echo "run_scenes.sh: no scenes directory $scenes_dir" >&2; exit 1; }

raw="$(mktemp)"
trap 'rm -f "$raw"' EXIT

for scene in $scenes; do
  for size in $sizes; do
    w="${size%x*}" h="${size#*x}"
    common=(--scene "$scenes_dir/$scene" --width "$w" --height "$h" --iterations "$iterations" --json)
    "$bench" "${common[@]}" --engine tessera --threads 1 >>"$raw"
    "$bench" "${common[@]}" --engine tessera --threads 2 >>"$raw"
    "$bench" "${common[@]}" --engine cairo >>"$raw"
    echo "run_scenes.sh: $scene $size done" >&2
  done
done
[[ -n "${JSON_OUT:-}" ]] && cp "$raw" "$JSON_OUT"

python3 - "$raw" <<'PY'
import json, sys
runs = [json.loads(line) for line in open(sys.argv[1]) if line.strip()]
rows = {}
for r in runs:
    key = (r["scene"], r["width"], r["height"])
    name = "cairo" if r["engine"] == "cairo" else "t%d" % r["threads"]
    rows.setdefault(key, {})[name] = r
print("| scene | size | tessera 1T ms | tessera 2T ms | cairo ms | cairo/tessera 1T | cairo/tessera 2T | cairo skipped |")
print("|---|---|---:|---:|---:|---:|---:|---:|")
def ms(run):
    return "%.2f ± %.2f" % (run["median_ms"], run["mad_ms"]) if run else "-"
def ratio(cairo, tessera):
    return "%.2f×" % (cairo["median_ms"] / tessera["median_ms"]) if cairo and tessera and tessera["median_ms"] > 0 else "-"
for (scene, w, h), r in rows.items():
    t1, t2, c = r.get("t1"), r.get("t2"), r.get("cairo")
    print("| %s | %dx%d | %s | %s | %s | %s | %s | %s |" % (scene, w, h, ms(t1), ms(t2), ms(c),
          ratio(c, t1), ratio(c, t2), c.get("cairo_skipped", "-") if c else "-"))
print("\nmedian ± median absolute deviation over %d timed frames after one warm-up; cairo runs 1 thread."
      % (runs[0]["iterations"] if runs else 0))
PY
