#!/usr/bin/env bash
# Quick start: install what is missing, build, render the bundled sample, say where it is.
set -euo pipefail
TESSERA_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$TESSERA_ROOT/deploy/lib.sh"

tessera_install_packages
tessera_build

out="$TESSERA_ROOT/build/quickstart"
mkdir -p "$out"
tessera_log "rendering deploy/samples/sample.svg through tessera render"
"$TESSERA_ROOT/build/bin/tessera" render "$TESSERA_ROOT/deploy/samples/sample.svg" \
    -o "$out/sample.png" --width 800 --height 600
tessera_log "rendering deploy/samples/sample.json (a hand-written display list)"
"$TESSERA_ROOT/build/bin/tessera" render "$TESSERA_ROOT/deploy/samples/sample.json" \
    -o "$out/sample-json.png" --dpi 144
tessera_log "done: $out/sample.png and $out/sample-json.png"
