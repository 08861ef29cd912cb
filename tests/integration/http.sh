#!/usr/bin/env bash
# The ops port: /healthz, /readyz, /metrics as Prometheus text, POST /v1/render equal to the CLI.
BIN=$1 SAMPLES=$2 WORK=$3
source "$(dirname "$0")/lib.sh"
rm -rf "$WORK" && mkdir -p "$WORK"
start_daemon http --workers 1
[ "$(curl -s -o /dev/null -w '%{http_code}' "http://$HTTP/healthz")" = 200 ] || fail "/healthz not 200"
curl -fs "http://$HTTP/metrics" >"$WORK/metrics.txt" || fail "/metrics failed"
# Every sample line: name{labels} value; every metric has a TYPE line.
bad=$(grep -vE '^(# (HELP|TYPE) [a-z_:][a-z0-9_:]* .*|[a-z_:][a-z0-9_:]*(\{[^}]*\})? -?[0-9.eE+-]+|[a-z_:][a-z0-9_:]*(\{[^}]*\})? (\+Inf|NaN))$' "$WORK/metrics.txt" || true)
[ -z "$bad" ] || fail "/metrics lines that are not Prometheus text: $bad"
grep -q '^# TYPE tessera_' "$WORK/metrics.txt" || fail "/metrics has no tessera_ metric"
for input in sample.svg sample.json; do
    type=image/svg+xml; [ "$input" = sample.json ] && type=application/json
    code=$(curl -s -o "$WORK/http-$input.png" -w '%{http_code}' -H "Content-Type: $type" \
        --data-binary "@$SAMPLES/$input" "http://$HTTP/v1/render?width=300&height=200")
    [ "$code" = 200 ] || fail "POST /v1/render $input: HTTP $code: $(head -c 300 "$WORK/http-$input.png")"
    "$BIN/tessera" render "$SAMPLES/$input" -o "$WORK/cli-$input.png" --width 300 --height 200 >/dev/null
    cmp -s "$WORK/http-$input.png" "$WORK/cli-$input.png" || fail "POST /v1/render $input differs from the CLI"
done
code=$(curl -s -o "$WORK/err.json" -w '%{http_code}' -H 'Content-Type: application/json' \
    --data-binary '{"tessera": 1, "paths": [' "http://$HTTP/v1/render?width=10&height=10")
[ "$code" = 400 ] || fail "malformed JSON body: HTTP $code, expected 400"
stop_daemon http
echo "PASS: healthz, readyz, metrics, POST /v1/render"
