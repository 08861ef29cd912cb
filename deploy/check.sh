#!/usr/bin/env bash
# Check: install what is missing, build, run every test (unit, conformance, acceptance).
set -euo pipefail
TESSERA_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$TESSERA_ROOT/deploy/lib.sh"

tessera_install_packages
TESSERA_PRESET="${TESSERA_PRESET:-ci}" tessera_build

tessera_log "running tests"
cd "$TESSERA_ROOT/build"
ctest --output-on-failure -j "${TESSERA_JOBS:-$(nproc)}" "$@"
tessera_log "all tests passed"
