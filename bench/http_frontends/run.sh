#!/usr/bin/env bash
# The issue-13 comparison of HTTP front ends (docs/performance.md, "REST front end"): builds the
# evhttp and libmicrohttpd prototypes (needs libevent-dev and libmicrohttpd-dev, which the project
# itself does not use), then runs measure.py (5000 idle connections; 1000 slowloris tricklers
# against a 2 s timeout) and wrk on each, and on hitchhiked binaries given as arguments
# (e.g. one built at main with cpp-httplib and one with the Beast front end). Loopback only.
# Usage: bench/http_frontends/run.sh [HITCHHIKED...]
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
TMP=$(mktemp -d /tmp/hh-frontends.XXXXXX)
PID=
cleanup() {
  if [[ -n $PID ]]; then kill "$PID" 2>/dev/null || true; wait "$PID" 2>/dev/null || true; fi
  rm -rf "$TMP"
}
trap cleanup EXIT
ulimit -n "$(ulimit -Hn)"
PORT=18391
run() {  # $1 = label, then the server command line
  local label=$1; shift
  "$@" 2>"$TMP/server.log" & PID=$!
  for _ in $(seq 100); do curl -s -o /dev/null "localhost:$PORT/v1/health" && break; sleep 0.1; done
  echo "== $label"
  python3 "$HERE/measure.py" "$PID" "$PORT"
  wrk -t2 -c64 -d5s --latency "http://127.0.0.1:$PORT/v1/health" 2>/dev/null |
    grep -E "Requests/sec|99%|Non-2xx|Socket errors" || true
  kill "$PID"; wait "$PID" 2>/dev/null || true; PID=
}
gcc -O2 -o "$TMP/evhttp_health" "$HERE/evhttp_health.c" -levent
gcc -O2 -o "$TMP/mhd_health" "$HERE/mhd_health.c" -lmicrohttpd
run "libevent evhttp 2.1.12" "$TMP/evhttp_health" $PORT
run "libmicrohttpd 0.9.75" "$TMP/mhd_health" $PORT
for bin in "$@"; do
  mkdir -p "$TMP/data"
  # The Beast front end's flags; an httplib build rejects them, so try without on failure.
  if "$bin" --help | grep -q -- --http-header-timeout-s; then
    run "$bin" "$bin" --data-dir "$TMP/data" --grpc-listen 127.0.0.1:0 \
      --http-listen 127.0.0.1:$PORT --http-header-timeout-s 2 --http-max-connections-per-ip 20000
  else
    run "$bin" "$bin" --data-dir "$TMP/data" --grpc-listen 127.0.0.1:0 --http-listen 127.0.0.1:$PORT
  fi
  rm -rf "$TMP/data"
done
