#!/usr/bin/env bash
# The GPU backend on a real GPU (issue #5 "Device check"), in two steps, because the device
# machine has none of this project's Debian libraries and cannot install any (ENVIRONMENT.md):
#
#   tests/bench/gpu-check.sh bundle [BUILD_DIR]   here: gpu-bundle/ = the test and bench binaries,
#                                                 every shared library they load except glibc's,
#                                                 the glvnd EGL loader, the scenes and a corpus
#                                                 subset (git-ignored; carried to the device)
#   tests/bench/gpu-check.sh run                  there (or here, with GPU_DEVICE=software):
#                                                 the GPU unit tests and the GPU-vs-CPU
#                                                 conformance subset on the device, then tiger,
#                                                 boston and mcseem2 at 1920x1080 and 3840x2160,
#                                                 RGB and CMYK, GPU (SAMPLES× MSAA) against the
#                                                 CPU backend, as a Markdown table
#
# Environment (run): GPU_DEVICE (hardware; software = llvmpipe), SAMPLES (8), ITERATIONS (10),
# BUDGET_S (420: the checks stop starting new work past this many seconds).
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bundle="$repo/gpu-bundle"
mode="${1:-}"

bundle_step() {
    local build="${1:-$repo/build}" shared="${SHARED_DIR:-$repo/../shared}"
    local bins=(tessera_gpu_tests tessera-bench tessera-conformance)
    rm -rf "$bundle" && mkdir -p "$bundle/bin" "$bundle/lib" "$bundle/scenes" "$bundle/corpus"
    for b in "${bins[@]}"; do
        [[ -x "$build/bin/$b" ]] || { echo "gpu-check: no $build/bin/$b (build first)" >&2; exit 1; }
        cp "$build/bin/$b" "$bundle/bin/"
        strip --strip-unneeded "$bundle/bin/$b" 2>/dev/null || true
    done
    # Every library ldd resolves, except the C library's own (the image has a glibc; a
    # different one in LD_LIBRARY_PATH would not load with its dynamic loader).
    for b in "${bins[@]}"; do ldd "$build/bin/$b"; done | awk '/=> \// {print $3}' | sort -u |
        grep -vE '/(libc|libm|libpthread|libdl|librt|ld-linux[^/]*)\.so' |
        while read -r lib; do cp -L "$lib" "$bundle/lib/"; done
    for scene in tiger.svg boston.svg mcseem2.svg; do cp "$shared/scenes/$scene" "$bundle/scenes/"; done
    if [[ -d "$shared/corpus/resvg/tests" ]]; then
        mkdir -p "$bundle/corpus/resvg/tests"
        for area in shapes structure painting/stroke-linejoin; do
            mkdir -p "$bundle/corpus/resvg/tests/$(dirname "$area")"
            cp -r "$shared/corpus/resvg/tests/$area" "$bundle/corpus/resvg/tests/$area"
        done
    fi
    [[ -d "$shared/corpus/pdfium-pixel" ]] && cp -r "$shared/corpus/pdfium-pixel" "$bundle/corpus/"
    cp "$repo/tests/conformance/gpu_tolerances.tsv" "$repo/tests/conformance/gpu_known_failures.tsv" \
        "$repo/tests/conformance/pdfium_paths.txt" "$bundle/"
    echo "gpu-check: bundle in $bundle ($(du -sh "$bundle" | cut -f1))"
}

run_step() {
    [[ -d "$bundle/bin" ]] || { echo "gpu-check: no $bundle (run '$0 bundle' first)" >&2; exit 1; }
    export LD_LIBRARY_PATH="$bundle/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
    local device="${GPU_DEVICE:-hardware}" samples="${SAMPLES:-8}" iterations="${ITERATIONS:-10}"
    local budget="${BUDGET_S:-420}" start=$SECONDS
    command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,driver_version --format=csv,noheader || true

    echo "## GPU unit tests (TESSERA_GPU_TEST_DEVICE=$device)"
    TESSERA_GPU_TEST_DEVICE="$device" "$bundle/bin/tessera_gpu_tests" --gtest_brief=1 2>&1 | tail -n 25 || true

    echo "## GPU against the CPU reference (conformance subset)"
    for suite in resvg pdfium; do
        local include=(--include "shapes/*" "structure/*" "painting/*")
        [[ $suite == pdfium ]] && include=(--include-from "$bundle/pdfium_paths.txt")
        [[ -d "$bundle/corpus/$([[ $suite == resvg ]] && echo resvg || echo pdfium-pixel)" ]] || continue
        "$bundle/bin/tessera-conformance" --suite "$suite" --corpus "$bundle/corpus" \
            --tolerances "$bundle/gpu_tolerances.tsv" --known-failures "$bundle/gpu_known_failures.tsv" \
            --backend gpu --against cpu --jobs 4 "${include[@]}" 2>&1 | tail -n 3 || true
    done

    echo "## Frame times: GPU ($samples× MSAA, device $device) vs CPU backend, same machine"
    local raw
    raw="$(mktemp)"
    for scene in tiger.svg boston.svg mcseem2.svg; do
        for size in 1920x1080 3840x2160; do
            for color in rgb cmyk; do
                if (( SECONDS - start > budget )); then echo "gpu-check: time budget spent" >&2; break 3; fi
                local w="${size%x*}" h="${size#*x}"
                local common=(--scene "$bundle/scenes/$scene" --width "$w" --height "$h"
                              --iterations "$iterations" --color "$color" --json)
                "$bundle/bin/tessera-bench" "${common[@]}" --backend gpu --gpu-device "$device" \
                    --samples "$samples" --tile 1024 >>"$raw" || echo "{\"scene\":\"$scene\",\"error\":\"gpu\"}" >>"$raw"
                "$bundle/bin/tessera-bench" "${common[@]}" --backend cpu >>"$raw" ||
                    echo "{\"scene\":\"$scene\",\"error\":\"cpu\"}" >>"$raw"
            done
        done
    done
    python3 - "$raw" <<'PY' || cat "$raw"
import json, sys
runs = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
table = {}
device = ""
for r in runs:
    if "error" in r: continue
    key = (r["scene"], f'{r["width"]}x{r["height"]}', r["color"])
    table.setdefault(key, {})[r["backend"]] = r
    if r["backend"] == "gpu": device = r.get("device", device)
print(f"GPU: {device}")
print("| scene | size | color | gpu median ms (mad) | cpu median ms (mad) | cpu/gpu |")
print("|---|---|---|---|---|---|")
for key, by in table.items():
    g, c = by.get("gpu"), by.get("cpu")
    cell = lambda r: f'{r["median_ms"]:.2f} ({r["mad_ms"]:.2f})' if r else "-"
    ratio = f'{c["median_ms"] / g["median_ms"]:.2f}' if g and c else "-"
    print(f"| {key[0]} | {key[1]} | {key[2]} | {cell(g)} | {cell(c)} | {ratio} |")
PY
    rm -f "$raw"
    echo "gpu-check: $((SECONDS - start)) s"
}

case "$mode" in
    bundle) shift; bundle_step "$@" ;;
    run) run_step ;;
    *) sed -n '2,17p' "$0" >&2; exit 2 ;;
esac
