#!/usr/bin/env bash
# Check: install what is missing, build, run every test (unit, conformance, acceptance), then
# fuzz the wire decoders for a bounded time (TESSERA_FUZZ_SECONDS, default 60; 0 skips).
set -euo pipefail
TESSERA_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$TESSERA_ROOT/deploy/lib.sh"

tessera_install_packages
TESSERA_PRESET="${TESSERA_PRESET:-ci}" tessera_build

tessera_log "running tests"
(cd "$TESSERA_ROOT/build" && ctest --output-on-failure -j "${TESSERA_JOBS:-$(nproc)}" "$@")

fuzz_seconds="${TESSERA_FUZZ_SECONDS:-60}"
if [ "$fuzz_seconds" -gt 0 ]; then
    tessera_log "fuzzing the wire decoders for ${fuzz_seconds}s (preset fuzz, clang)"
    cmake --preset fuzz -S "$TESSERA_ROOT" >/dev/null
    cmake --build --preset fuzz -j "${TESSERA_JOBS:-$(nproc)}"
    fuzz_bin="$TESSERA_ROOT/build/fuzz/bin"
    corpus="$TESSERA_ROOT/build/fuzz/corpus"
    rm -rf "$corpus" && mkdir -p "$corpus"
    "$fuzz_bin/tessera_wire_fuzz_seeds" "$corpus"
    # Leaks inside OpenImageIO (tests/fuzz/lsan.supp) are not ours to fix; any other leak fails.
    (cd "$TESSERA_ROOT/build/fuzz" &&
        LSAN_OPTIONS="suppressions=$TESSERA_ROOT/tests/fuzz/lsan.supp" \
        "$fuzz_bin/tessera_wire_fuzz" -max_total_time="$fuzz_seconds" \
        -print_final_stats=1 "$corpus" 2>&1 | tail -n 15)
fi
tessera_log "all tests passed"
