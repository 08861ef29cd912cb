# Shared by the integration tests: start and stop a real tesserad. Sourced.
# Uses: BIN (build/bin), WORK (a scratch folder for this test).
set -euo pipefail

fail() { echo "FAIL: $*" >&2; exit 1; }

# A free loopback TCP port (nothing answers on it right now).
free_port() {
    local port
    for _ in $(seq 1 50); do
        port=$((20000 + RANDOM % 20000))
        (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null || { echo "$port"; return 0; }
    done
    fail "no free port"
}

# start_daemon NAME [tesserad flags...]: starts tesserad on $WORK/NAME.sock with its ops port
# on a free port; sets SOCK, HTTP, DAEMON_PID. Waits until /readyz answers 200.
start_daemon() {
    local name=$1; shift
    SOCK="$WORK/$name.sock"
    HTTP="127.0.0.1:$(free_port)"
    "$BIN/tesserad" --listen "unix:$SOCK" --http "$HTTP" --log-format text "$@" \
        >"$WORK/$name.log" 2>&1 &
    DAEMON_PID=$!
    for _ in $(seq 1 200); do
        if curl -fs "http://$HTTP/readyz" >/dev/null 2>&1; then return 0; fi
        kill -0 "$DAEMON_PID" 2>/dev/null || { cat "$WORK/$name.log" >&2; fail "tesserad exited at start"; }
        sleep 0.05
    done
    cat "$WORK/$name.log" >&2
    fail "tesserad not ready after 10 s"
}

# stop_daemon: SIGTERM, expect a clean exit (0) within 30 s.
stop_daemon() {
    kill -TERM "$DAEMON_PID"
    local status=0
    for _ in $(seq 1 300); do
        kill -0 "$DAEMON_PID" 2>/dev/null || break
        sleep 0.1
    done
    kill -0 "$DAEMON_PID" 2>/dev/null && { kill -KILL "$DAEMON_PID"; fail "tesserad did not exit after SIGTERM"; }
    wait "$DAEMON_PID" || status=$?
    [ "$status" -eq 0 ] || { cat "$WORK/$1.log" >&2; fail "tesserad exited with $status after SIGTERM"; }
}
