#!/usr/bin/env bash
# Issue 3's acceptance figure: tesserad under tessera-load (16 closed-loop clients, 512x512
# tiger previews) against tessera-bench rendering the same image offline, in ROUNDS alternating
# rounds on this machine. Prints, per round, the offline median (plain, and --prepare-each: the
# list prepared every time), then the daemon's jobs/s, both ratios and the first-tile latency,
# with its list and prepared-geometry caches on (the default: every job after the first finds
# the tiger decoded and prepared) and off (every job decodes and prepares, as distinct documents
# would). Speed is measured here, never asserted.
#
# Usage: tests/bench/daemon_vs_offline.sh [BUILD_DIR]     (default: build)
# Environment: SCENES_DIR (default ../shared/scenes), ROUNDS (3), DURATION (10 s per load run),
#              CONCURRENCY (16).
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$repo/build}"
bin="$build/bin"
scene="${SCENES_DIR:-$repo/../shared/scenes}/tiger.svg"
work="$(mktemp -d)"
trap 'kill "${daemon:-}" 2>/dev/null || true; rm -rf "$work"' EXIT

median() { "$bin/tessera-bench" --scene "$scene" --width 512 --height 512 --threads 2 \
               --iterations 2000 "$@" 2>&1 | grep -o "median [0-9.]*" | awk '{print $2}'; }

# One load run against a fresh daemon with extra flags $2.., JSON report to $1.
load() {
    local json="$1"; shift
    "$bin/tesserad" --listen "unix:$work/t.sock" --http "" --workers 2 "$@" >"$work/d.log" 2>&1 &
    daemon=$!
    for _ in $(seq 50); do [[ -S "$work/t.sock" ]] && break; sleep 0.1; done
    "$bin/tessera-load" --server "unix:$work/t.sock" --scene "$scene" \
        --concurrency "${CONCURRENCY:-16}" --duration "${DURATION:-10}" --width 512 --height 512 \
        --json "$json" >/dev/null
    kill "$daemon"; wait "$daemon" 2>/dev/null || true; daemon=
    rm -f "$work/t.sock"
}

for ((round = 1; round <= ${ROUNDS:-3}; ++round)); do
    offline=$(median)
    prepared=$(median --prepare-each)
    load "$work/cached.json"
    # The same jobs with the caches off: every job decodes and prepares its list.
    load "$work/uncached.json" --server-list-cache-mib 0 --server-prepared-cache-mib 0
    python3 - "$work/cached.json" "$work/uncached.json" "$offline" "$prepared" <<'PY'
import json, sys
offline, prepared = float(sys.argv[3]), float(sys.argv[4])
print(f"offline {offline:.2f} ms ({1000 / offline:.0f}/s), prepared each {prepared:.2f} ms")
for name, path in (("caches on ", sys.argv[1]), ("caches off", sys.argv[2])):
    d = json.load(open(path)); t = d["throughput"]; f = d["interactive"]["first_tile_ms"]
    print(f"  daemon, {name}: {t:.0f} jobs/s = {t * offline / 1000:.2f}x offline, "
          f"{t * prepared / 1000:.2f}x prepared-each; first tile p50 {f['p50']:.1f} "
          f"p99 {f['p99']:.1f} ms")
PY
done
