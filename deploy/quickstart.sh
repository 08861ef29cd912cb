#!/usr/bin/env bash
# Quick start: install what is missing, build, start tesserad with its embedded default config,
# render the bundled samples through it with `tessera render --server`, stop it, say where the
# images are.
set -euo pipefail
TESSERA_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$TESSERA_ROOT/deploy/lib.sh"

tessera_install_packages
tessera_build

bin="$TESSERA_ROOT/build/bin"
out="$TESSERA_ROOT/build/quickstart"
mkdir -p "$out"
socket=/tmp/tesserad.sock # the embedded default config's Unix listener

tessera_log "starting tesserad (embedded default config; log in $out/tesserad.log)"
"$bin/tesserad" >"$out/tesserad.log" 2>&1 &
daemon=$!
trap 'kill -TERM $daemon 2>/dev/null || true' EXIT
for _ in $(seq 1 100); do
    [ -S "$socket" ] && break
    kill -0 "$daemon" 2>/dev/null || { cat "$out/tesserad.log"; exit 1; }
    sleep 0.1
done
[ -S "$socket" ] || { cat "$out/tesserad.log"; echo "tesserad did not come up" >&2; exit 1; }

tessera_log "rendering deploy/samples/sample.svg through tesserad"
"$bin/tessera" render "$TESSERA_ROOT/deploy/samples/sample.svg" -o "$out/sample.png" \
    --width 800 --height 600 --server "unix:$socket"
tessera_log "rendering deploy/samples/sample.json (a hand-written display list) through tesserad"
"$bin/tessera" render "$TESSERA_ROOT/deploy/samples/sample.json" -o "$out/sample-json.png" \
    --dpi 144 --server "unix:$socket"

tessera_log "stopping tesserad"
kill -TERM "$daemon"
wait "$daemon"
trap - EXIT
tessera_log "done: $out/sample.png and $out/sample-json.png"
