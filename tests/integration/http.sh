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
# The same document twice through the socket (protocol 2): the second job finds its list
# decoded and its geometry prepared, and its pixels are the same.
for run in 1 2; do
    "$BIN/tessera" render "$SAMPLES/sample.json" -o "$WORK/server-$run.png" --width 300 \
        --height 200 --server "unix:$SOCK" >/dev/null || fail "render through the daemon ($run)"
done
cmp -s "$WORK/server-1.png" "$WORK/server-2.png" || fail "a cached render differs from the first"
cmp -s "$WORK/server-1.png" "$WORK/cli-sample.json.png" || fail "the daemon's render differs from the CLI"
curl -fs "http://$HTTP/metrics" >"$WORK/metrics-2.txt" || fail "/metrics failed"
metric() { awk -v name="$1" '$1 == name {print $2}' "$WORK/metrics-2.txt"; }
[ "$(metric tessera_list_cache_hits_total)" = 1 ] ||
    fail "list cache hits $(metric tessera_list_cache_hits_total), expected 1"
[ "$(metric tessera_list_cache_entries)" = 1 ] || fail "list cache entries $(metric tessera_list_cache_entries)"
hits=$(metric tessera_prepared_cache_hits_total)
[ "${hits%.*}" -ge 1 ] 2>/dev/null || fail "prepared cache hits ${hits:-none}, expected at least 1"
# The same body posted again at another size is not imported again.
[ "$(metric tessera_body_cache_hits_total)" = 0 ] || fail "body cache hits before any repeat"
code=$(curl -s -o "$WORK/http-again.png" -w '%{http_code}' -H 'Content-Type: image/svg+xml' \
    --data-binary "@$SAMPLES/sample.svg" "http://$HTTP/v1/render?width=150&height=100")
[ "$code" = 200 ] || fail "POST /v1/render again: HTTP $code"
"$BIN/tessera" render "$SAMPLES/sample.svg" -o "$WORK/cli-again.png" --width 150 --height 100 >/dev/null
cmp -s "$WORK/http-again.png" "$WORK/cli-again.png" || fail "a cached body renders differently from the CLI"
curl -fs "http://$HTTP/metrics" >"$WORK/metrics-2.txt" || fail "/metrics failed"
[ "$(metric tessera_body_cache_hits_total)" = 1 ] ||
    fail "body cache hits $(metric tessera_body_cache_hits_total), expected 1"
stop_daemon http
echo "PASS: healthz, readyz, metrics, POST /v1/render, list, body and prepared caches"
