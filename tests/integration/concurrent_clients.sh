#!/usr/bin/env bash
# 16 concurrent clients, interactive and batch, through `tessera render --server`: every output
# equals the local render byte for byte.
BIN=$1 SAMPLES=$2 WORK=$3
source "$(dirname "$0")/lib.sh"
rm -rf "$WORK" && mkdir -p "$WORK"
start_daemon concurrent --workers 2
inputs=("$SAMPLES/sample.svg" "$SAMPLES/sample.json")
pids=()
for i in $(seq 0 15); do
    input=${inputs[$((i % 2))]}
    size=$((128 + 32 * i))
    priority=interactive; [ $((i % 3)) -eq 0 ] && priority=batch
    ( "$BIN/tessera" render "$input" -o "$WORK/remote-$i.png" --width "$size" --height "$size" \
          --server "unix:$SOCK" --priority "$priority" --tile 64 >/dev/null &&
      "$BIN/tessera" render "$input" -o "$WORK/local-$i.png" --width "$size" --height "$size" \
          --tile 64 >/dev/null &&
      cmp -s "$WORK/remote-$i.png" "$WORK/local-$i.png" || { echo "client $i differs" >&2; exit 1; } ) &
    pids+=($!)
done
failed=0
for pid in "${pids[@]}"; do wait "$pid" || failed=$((failed + 1)); done
stop_daemon concurrent
[ "$failed" -eq 0 ] || fail "$failed of 16 clients failed"
echo "PASS: 16 concurrent clients, all outputs equal to the local render"
