#!/usr/bin/env bash
# A queue far smaller than the load: clients get Busy (and retry), no job is lost, and the
# daemon's resident memory stops growing once warm (sampled from /proc while the load runs).
BIN=$1 SAMPLES=$2 WORK=$3
source "$(dirname "$0")/lib.sh"
rm -rf "$WORK" && mkdir -p "$WORK"
start_daemon busy --workers 1 --queue-interactive-jobs 2
rss_kib() { awk '/^VmRSS:/ {print $2}' "/proc/$DAEMON_PID/status"; }
"$BIN/tessera-load" --server "unix:$SOCK" --scene "$SAMPLES/sample.svg" --concurrency 8 \
    --duration 8 --width 256 --height 256 --json "$WORK/load.json" >"$WORK/load.txt" 2>&1 &
load_pid=$!
: >"$WORK/rss.txt"
while kill -0 "$load_pid" 2>/dev/null; do rss_kib >>"$WORK/rss.txt"; sleep 0.5; done
wait "$load_pid" || fail "tessera-load failed: $(cat "$WORK/load.txt")"
stop_daemon busy
cat "$WORK/load.txt"
field() { grep -E "^  \"$1\": " "$WORK/load.json" | grep -oE '[0-9.]+' | head -1; }
[ "$(field busy)" -gt 0 ] || fail "no Busy answers with a 2-job queue and 8 clients"
[ "$(field lost)" -eq 0 ] || fail "$(field lost) jobs lost"
[ "$(field errors)" -eq 0 ] || fail "$(field errors) errors"
[ "$(field jobs)" -gt 0 ] || fail "no job finished"
# Resident memory: the last sample may exceed the one at 25% of the run by at most 32 MiB.
samples=$(wc -l <"$WORK/rss.txt")
[ "$samples" -ge 8 ] || fail "only $samples RSS samples"
early=$(sed -n "$((samples / 4))p" "$WORK/rss.txt")
late=$(tail -1 "$WORK/rss.txt")
echo "RSS: $early KiB at 25% of the run, $late KiB at the end ($samples samples)"
[ $((late - early)) -le 32768 ] || fail "RSS grew from $early to $late KiB under steady load"
echo "PASS: Busy under overload, nothing lost, memory flat"
