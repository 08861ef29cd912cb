#!/usr/bin/env bash
# The GPU backend on a real GPU (issue #5 "Device check"), in two steps, because the device
# machine has none of this project's Debian libraries and cannot install any (ENVIRONMENT.md):
#
#   tests/bench/gpu-check.sh bundle [BUILD_DIR]   here: gpu-bundle/ (git-ignored, ~10 MB, carried
#                                                 to the device) = the device build
#                                                 (TESSERA_DEVICE_CHECK: renderers, GPU unit tests,
#                                                 tessera-gpu-check; no MuPDF, no OpenImageIO) in
#                                                 build-device/, the shared libraries it loads but
#                                                 glibc's (the glvnd EGL loader included), and the
#                                                 scenes and a corpus subset imported to JSON by
#                                                 BUILD_DIR's `tessera render --dump-json`
#   tests/bench/gpu-check.sh run                  there (or here, with GPU_DEVICE=software): the
#                                                 GPU unit tests and the GPU-vs-CPU comparison on
#                                                 the device, then tiger, boston and mcseem2 at
#                                                 1920x1080 and 3840x2160, RGB and CMYK, GPU
#                                                 (SAMPLES× MSAA) against the CPU backend on the
#                                                 same machine, as a Markdown table
#
# Environment (run): GPU_DEVICE (hardware; software = llvmpipe), SAMPLES (8), ITERATIONS (10),
# BUDGET_S (360: no new bench run starts past this many seconds; the whole run stays < 8 min).
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bundle="$repo/gpu-bundle"
mode="${1:-}"

bundle_step() {
    local build="${1:-$repo/build}" shared="${SHARED_DIR:-$repo/../shared}"
    local device_build="$repo/build-device" tessera="$build/bin/tessera"
    [[ -x "$tessera" ]] || { echo "gpu-check: no $tessera (build the full tree first)" >&2; exit 1; }
    cmake -S "$repo" -B "$device_build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
        -DTESSERA_DEVICE_CHECK=ON >/dev/null
    cmake --build "$device_build" -j "${TESSERA_JOBS:-2}" --target tessera_gpu_tests tessera-gpu-check
    rm -rf "$bundle" && mkdir -p "$bundle/bin" "$bundle/lib" "$bundle/scenes" "$bundle/cases"
    local bins=(tessera_gpu_tests tessera-gpu-check)
    for b in "${bins[@]}"; do cp "$device_build/bin/$b" "$bundle/bin/"; done
    # Every library ldd resolves except the C library's own (the image has a glibc, and another
    # one would not load with its dynamic loader). libEGL.so.1 and libGLdispatch.so.0 are
    # glvnd's loader: the NVIDIA driver supplies the vendor library it dispatches to.
    for b in "${bins[@]}"; do ldd "$bundle/bin/$b"; done | awk '/=> \// {print $3}' | sort -u |
        grep -vE '/(libc|libm|libpthread|libdl|librt|ld-linux[^/]*)\.so' |
        while read -r lib; do cp -L "$lib" "$bundle/lib/"; done
    for scene in tiger boston mcseem2; do
        "$tessera" render "$shared/scenes/$scene.svg" --width 64 -o "$bundle/scenes/$scene.png" \
            --dump-json "$bundle/scenes/$scene.json" >/dev/null
        rm -f "$bundle/scenes/$scene.png"
    done
    # The conformance subset as JSON lists, each with its expected image's size (the runner's
    # render size), in a manifest: resvg shapes/ structure/ painting/, PDFium's listed cases.
    python3 - "$shared/corpus" "$repo/tests/conformance/pdfium_paths.txt" "$bundle/cases" "$tessera" <<'PY'
import fnmatch, os, struct, subprocess, sys
corpus, paths_file, out, tessera = sys.argv[1:5]
def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    return struct.unpack(">II", head[16:24])
cases = []
resvg = os.path.join(corpus, "resvg", "tests")
for area in ("shapes", "structure", "painting"):
    for root, _, files in os.walk(os.path.join(resvg, area)):
        for name in sorted(files):
            if name.endswith(".svg") and os.path.exists(os.path.join(root, name[:-4] + ".png")):
                rel = os.path.relpath(os.path.join(root, name[:-4]), resvg)
                cases.append(("resvg/" + rel, os.path.join(root, name),
                              os.path.join(root, name[:-4] + ".png")))
patterns = [l.split("#")[0].strip() for l in open(paths_file)]
patterns = [p for p in patterns if p]
pdf_dir = os.path.join(corpus, "pdfium-pixel", "pdf")
pixel_dir = os.path.join(corpus, "pdfium-pixel", "pixel")
if os.path.isdir(pdf_dir):
    for name in sorted(os.listdir(pdf_dir)):
        stem = name[:-4]
        expected = os.path.join(pixel_dir, stem + "_expected.pdf.0.png")
        if name.endswith(".pdf") and any(fnmatch.fnmatch(stem, p) for p in patterns) \
                and os.path.exists(expected):
            cases.append(("pdfium/" + stem, os.path.join(pdf_dir, name), expected))
skipped = 0
with open(os.path.join(out, "manifest.tsv"), "w") as manifest:
    for i, (case_id, doc, expected) in enumerate(cases):
        w, h = png_size(expected)
        json_path = os.path.join(out, f"{i:04d}.json")
        r = subprocess.run([tessera, "render", doc, "--width", str(w), "--height", str(h),
                            "-o", os.path.join(out, "x.png"), "--dump-json", json_path],
                           capture_output=True)
        if not os.path.exists(json_path):
            continue  # the import failed: the full runner reports it
        if os.path.getsize(json_path) > 2_000_000:
            os.remove(json_path)  # a few image-heavy lists: the bundle must stay small
            skipped += 1
            continue
        manifest.write(f"{case_id}\t{os.path.basename(json_path)}\t{w}\t{h}\n")
    if os.path.exists(os.path.join(out, "x.png")): os.remove(os.path.join(out, "x.png"))
print(f"gpu-check: {len(cases)} conformance cases, {skipped} left out as over 2 MB of JSON")
PY
    echo "gpu-check: bundle in $bundle ($(du -sh "$bundle" | cut -f1))"
}

run_step() {
    [[ -d "$bundle/bin" ]] || { echo "gpu-check: no $bundle (run '$0 bundle' first)" >&2; exit 1; }
    export LD_LIBRARY_PATH="$bundle/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
    local device="${GPU_DEVICE:-hardware}" samples="${SAMPLES:-8}" iterations="${ITERATIONS:-10}"
    local budget="${BUDGET_S:-360}" start=$SECONDS
    command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,driver_version --format=csv,noheader || true

    echo "## GPU unit tests (TESSERA_GPU_TEST_DEVICE=$device)"
    TESSERA_GPU_TEST_DEVICE="$device" timeout 120 "$bundle/bin/tessera_gpu_tests" 2>&1 |
        grep -E "^\[  (PASSED|FAILED|SKIPPED) |Failure|^\[==========\]" | head -n 30 || true

    echo "## GPU against the CPU reference ($(wc -l <"$bundle/cases/manifest.tsv") cases)"
    local manifest
    manifest="$(mktemp)"
    sed "s|\t\([0-9]*\.json\)\t|\t$bundle/cases/\1\t|" "$bundle/cases/manifest.tsv" >"$manifest"
    timeout 180 "$bundle/bin/tessera-gpu-check" compare --manifest "$manifest" --device "$device" \
        --samples 4 | tail -n 15 || true
    rm -f "$manifest"

    echo "## Frame times: GPU ($samples× MSAA, device $device) vs CPU backend, same machine"
    local raw
    raw="$(mktemp)"
    for scene in tiger boston mcseem2; do
        for size in 1920x1080 3840x2160; do
            for color in rgb cmyk; do
                if (( SECONDS - start > budget )); then echo "gpu-check: time budget spent" >&2; break 3; fi
                timeout 120 "$bundle/bin/tessera-gpu-check" bench --list "$bundle/scenes/$scene.json" \
                    --width "${size%x*}" --height "${size#*x}" --iterations "$iterations" \
                    --color "$color" --device "$device" --samples "$samples" --tile 1024 >>"$raw" || true
            done
        done
    done
    python3 - "$raw" <<'PY' || cat "$raw"
import json, os, sys
runs = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
table, device = {}, ""
for r in runs:
    if "error" in r:
        print(f'{r["backend"]}: {r["error"]}')
        continue
    key = (os.path.basename(r["scene"]), f'{r["width"]}x{r["height"]}', r["color"])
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
    *) sed -n '2,22p' "$0" >&2; exit 2 ;;
esac
