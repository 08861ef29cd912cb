#!/usr/bin/env bash
# Check: install what is missing, build, run every test (unit, conformance, acceptance), then
# fuzz the wire decoders for a bounded time (TESSERA_FUZZ_SECONDS, default 60; 0 skips) and the
# SVG front end (TESSERA_SVG_FUZZ_SECONDS, default 30), seeded with the resvg corpus when present.
set -euo pipefail
TESSERA_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$TESSERA_ROOT/deploy/lib.sh"

tessera_install_packages
TESSERA_PRESET="${TESSERA_PRESET:-ci}" tessera_build

tessera_log "running tests"
(cd "$TESSERA_ROOT/build" && ctest --output-on-failure -j "${TESSERA_JOBS:-$(nproc)}" "$@")

# LeakSanitizer in the fuzz builds. Suppressions: leaks inside OpenImageIO (tests/fuzz/lsan.supp)
# are not ours to fix; any other leak fails. intercept_tls_get_addr=0: with its interception on,
# LSan takes a bogus dynamic-TLS range ("DTLS 13 at 0x1def-0x800002ef1") from the libraries the
# codec module dlopens (OpenImageIO's), and its tracer dies scanning it at every leak check
# ("Tracer caught signal 11"), the seeds program's exit included.
lsan_options="suppressions=$TESSERA_ROOT/tests/fuzz/lsan.supp:intercept_tls_get_addr=0"

# Runs a fuzzer (its arguments after NAME and TAIL) in build/fuzz and prints the last TAIL lines
# of its output. LeakSanitizer's own stop-the-world tracer sometimes crashes ("Tracer caught
# signal 11", google/sanitizers#1353, also for reasons other than the one above): that run found
# nothing and checked nothing, so it runs once more. Any finding, or a second failure, fails the
# check.
run_fuzzer() {
    local name="$1" tail_lines="$2"
    shift 2
    local log="$TESSERA_ROOT/build/fuzz/$name.log"
    for attempt in 1 2; do
        if (cd "$TESSERA_ROOT/build/fuzz" &&
            LSAN_OPTIONS="$lsan_options" "$@" >"$log" 2>&1); then
            tail -n "$tail_lines" "$log"
            return 0
        fi
        if [ "$attempt" = 1 ] && grep -q "Tracer caught signal" "$log" &&
            ! grep -q "ERROR: \(AddressSanitizer\|LeakSanitizer: detected\|libFuzzer\|UndefinedBehaviorSanitizer\)" "$log"; then
            tessera_log "$name: LeakSanitizer's tracer crashed (no finding); running it again"
            continue
        fi
        tail -n 40 "$log"
        return 1
    done
}

fuzz_seconds="${TESSERA_FUZZ_SECONDS:-60}"
if [ "$fuzz_seconds" -gt 0 ]; then
    tessera_log "fuzzing the wire decoders for ${fuzz_seconds}s (preset fuzz, clang)"
    cmake --preset fuzz -S "$TESSERA_ROOT" >/dev/null
    cmake --build --preset fuzz -j "${TESSERA_JOBS:-$(nproc)}"
    fuzz_bin="$TESSERA_ROOT/build/fuzz/bin"
    corpus="$TESSERA_ROOT/build/fuzz/corpus"
    rm -rf "$corpus" && mkdir -p "$corpus"
    LSAN_OPTIONS="$lsan_options" "$fuzz_bin/tessera_wire_fuzz_seeds" "$corpus"
    run_fuzzer wire_fuzz 15 "$fuzz_bin/tessera_wire_fuzz" -max_total_time="$fuzz_seconds" \
        -print_final_stats=1 "$corpus"
    svg_seconds="${TESSERA_SVG_FUZZ_SECONDS:-30}"
    svg_corpus="$TESSERA_ROOT/build/fuzz/svg-corpus"
    rm -rf "$svg_corpus" && mkdir -p "$svg_corpus"
    resvg="${TESSERA_SHARED_DIR:-$TESSERA_ROOT/../shared}/corpus/resvg/tests"
    if [ -d "$resvg" ]; then
        find "$resvg" -name '*.svg' -size -8k -exec cp {} "$svg_corpus/" \;
    fi
    cp "$TESSERA_ROOT/deploy/samples/"*.svg "$svg_corpus/" 2>/dev/null || true
    tessera_log "fuzzing the SVG front end for ${svg_seconds}s ($(ls "$svg_corpus" | wc -l) seeds)"
    run_fuzzer svg_fuzz 8 "$fuzz_bin/tessera_svg_fuzz" -max_total_time="$svg_seconds" \
        -rss_limit_mb=4096 -print_final_stats=1 "$svg_corpus"
fi
tessera_log "all tests passed"
