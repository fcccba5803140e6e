#!/usr/bin/env bash
# Load benchmark of hitchhiked (issue 4) on the synthetic Gulf of Mexico (as scripts/demo.sh):
# two synthetic forecast cycles (2024-01-01 and 2024-01-02, 5-day horizon each) on the ~216x156
# 1/12-degree GoM grid with ETOPO5 land. The first cycle is ingested before the server starts.
#   1. gRPC ComputeHeading via bench/load_gen at concurrency 1/16/64
#   1b. the same gRPC load at concurrency 16/64 with a what-if running (CreateWhatIf: classic HJ,
#      8 starts x 8 ensemble members near m1), p99 next to the baseline; each what-if is cancelled
#      after its load run
#   2. REST computeHeading via wrk -t2 at 16/64 connections, then again with the polling of
#      DASHBOARDS (10) open dashboards running (scripts/dashboard_poller.py, DASH_VESSELS (200)
#      vessels on m1, risk every DASH_RISK_S (300) s, 0 = never; DASHBOARDS=0 skips it)
#   2b. flooder plus victim (issue 13): operator acme floods (wrk -t2 -c200 REST and load_gen
#      c64 gRPC, together) while operator "victim" runs ComputeHeading on its own mission at
#      concurrency 1, over gRPC (load_gen) and then REST (wrk -t1 -c1); the victim's p99 is
#      printed next to the victim alone. Run once with --max-in-flight-per-key 0 (no budget, as
#      before issue 13), then the server is restarted on the same data dir with the default
#      budget (16) and it runs again, then with a budget of 2 (which binds), and once more with
#      the default budget and hitchhiked's default query rate (200/s, burst 400: the flooder is
#      mostly answered 429, and so is a victim above 200/s); the sections
#      after it run on a server with the default budget and --rate-query-per-s 0.
#   3. hot swap: import the second cycle during gRPC load at concurrency 16, wait for the
#      mission's value_version 2 (the query time is valid in both cycles: expect 0 errors)
#   4. VmRSS of the server with 50 READY GoM missions (a water lattice) and the size of values/
# Mission m1: target (-86.5, 25.5), radius 25 km, u_max 0.3 m/s (the demo mission); queries at
# (-87.3, 25.9) +- 0.01 deg jitter, 2024-01-02T06:00Z. The server runs --rate-query-per-s 0
# --rate-vessel-per-s 0 (until 2b)
# --solve-threads 2 and the default --http-threads (64), with --max-in-flight-per-key 0 until 2b. Everything lives in a temp dir that is
# removed (and the server stopped) on exit. Load generators share the machine's cores with the
# server. Takes about 2-3 minutes.
#
# Usage: scripts/bench_server.sh [BUILD_DIR]
# Env: DURATION_S (10), WARMUP_S (2), CHANNELS (2), RSS_MISSIONS (50), KEEP_TMP (unset);
# ONLY_REST=1: just the REST section (for before/after runs of the REST front end, issue 13);
# FLOOD_ONLY=1: just flooder plus victim in rounds, victim p50/p99 medians on REST and gRPC with
# and without a flooder, optionally against a second binary (scripts/bench_flood.sh, issue 13 §2;
# HITCHHIKED_BEFORE=PATH, FLOOD_ROUNDS, FLOOD_RATES, FLOOD_NICE, VICTIM_S, AFTER_FLAGS);
# HITCHHIKED=PATH: that server binary instead of BUILD_DIR's (e.g. a copy built at main);
# SERVER_CPUS: a taskset CPU list for the server (with FLOOD_CPUS, bench_flood.sh).
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/.." && pwd)
B=${1:-$ROOT/build}
H=$B/bin/hitchhike
D_BIN=${HITCHHIKED:-$B/bin/hitchhiked}
LG=$B/bench/load_gen
ETOPO=$ROOT/../shared/data/bathymetry/etopo5_gulf-of-mexico.nc
DURATION_S=${DURATION_S:-10}
WARMUP_S=${WARMUP_S:-2}
CHANNELS=${CHANNELS:-2}
RSS_MISSIONS=${RSS_MISSIONS:-50}
LON=-87.3 LAT=25.9 TIME=2024-01-02T06:00:00Z JITTER=0.01
for f in "$H" "$D_BIN" "$LG" "$ETOPO"; do
  [[ -e $f ]] || { echo "bench_server: $f is missing" >&2; exit 2; }
done
command -v wrk >/dev/null || { echo "bench_server: wrk is not installed" >&2; exit 2; }

TMP=$(mktemp -d /tmp/hh-bench.XXXXXX)
SERVER_PID= LG_PID= POLL_PID=
cleanup() {
  if [[ -n $POLL_PID ]]; then kill -CONT "$POLL_PID" 2>/dev/null || true; kill "$POLL_PID" 2>/dev/null || true; wait "$POLL_PID" 2>/dev/null || true; fi
  if [[ -n $LG_PID ]]; then kill "$LG_PID" 2>/dev/null || true; wait "$LG_PID" 2>/dev/null || true; fi
  if [[ -n $SERVER_PID ]]; then kill "$SERVER_PID" 2>/dev/null || true; wait "$SERVER_PID" 2>/dev/null || true; fi
  if [[ -z ${KEEP_TMP:-} ]]; then rm -rf "$TMP"; else echo "kept $TMP"; fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM
now() { date +%s.%N; }
since() { printf '%.1f' "$(echo "$(now) - $1" | bc)"; }

# Synthetic GoM: two cycles; catalogue the first before the server starts (it holds the lock).
S=$TMP/synth D=$TMP/data
mkdir -p "$D"
"$H" synth ocean --region -98,18,-80,31 --start 2024-01-01T00:00:00Z --days 2 \
  --bathymetry "$ETOPO" --out-dir "$S" >/dev/null
CYCLE1=$(ls "$S"/forecasts/20240101/*.nc) CYCLE2=$(ls "$S"/forecasts/20240102/*.nc)
"$H" ingest --data-dir "$D" "$CYCLE1" >/dev/null
KEY=$("$H" admin create-key --data-dir "$D" --operator acme --admin)
VKEY=$("$H" admin create-key --data-dir "$D" --operator victim)

start_server() {  # extra hitchhiked flags
  rm -f "$D/ports"
  ${SERVER_CPUS:+taskset -c "$SERVER_CPUS"} "${SERVER_BIN:-$D_BIN}" --data-dir "$D" \
    --grpc-listen 127.0.0.1:0 --http-listen 127.0.0.1:0 \
    --ports-file "$D/ports" --rate-query-per-s "${RATE_QUERY:-0}" --solve-threads 2 "$@" \
    2>>"$TMP/server.log" &
  SERVER_PID=$!
  for _ in $(seq 300); do
    [[ -s $D/ports ]] && break
    kill -0 "$SERVER_PID" 2>/dev/null || { cat "$TMP/server.log" >&2; exit 1; }
    sleep 0.1
  done
  read -r G P <"$D/ports"
  echo "server pid $SERVER_PID grpc :$G http :$P (--rate-query-per-s ${RATE_QUERY:-0} $*);" \
    "$(nproc) cores shared by server and load generators"
}
# No vessel-poll rate (1/s by default): section 2 reports DASH_VESSELS fixes at once.
start_server --max-in-flight-per-key 0 --rate-vessel-per-s 0

rss() { awk '/VmRSS/ {print $2 " " $3}' "/proc/$SERVER_PID/status"; }
hh() { "$H" --server "127.0.0.1:$G" --api-key "$KEY" "$@"; }
api() { curl -sS -H "authorization: Bearer $KEY" "$@"; }
mission_json() { api "localhost:$P/v1/operators/acme/missions/$1"; }
field() { grep -o "\"$1\":\"*[A-Z0-9_]*" | head -1 | sed 's/.*[:"]//'; }  # field NAME < json

create_mission() {  # $1 = mission id, $2 = lon, $3 = lat
  api -XPOST "localhost:$P/v1/operators/acme/missions" -d "{\"mission_id\":\"$1\",\
\"target\":{\"lon_deg\":$2,\"lat_deg\":$3},\"target_radius_m\":25000,\"u_max_mps\":0.3,\
\"objective\":\"NAVIGATION\"}" >/dev/null
}
wait_settled() {  # $1 = mission id; prints READY, FAILED or the state it was left in after 120 s
  local s
  for _ in $(seq 480); do
    s=$(mission_json "$1" | field value_state)
    [[ $s == READY || $s == FAILED ]] && break
    sleep 0.25
  done
  echo "$s"
}

echo "RSS idle (cycle 1 catalogued): $(rss)"
t0=$(now)
create_mission m1 -86.5 25.5
[[ $(wait_settled m1) == READY ]] || { echo "mission m1 did not become READY" >&2; exit 1; }
echo "mission m1 READY after $(since "$t0") s; RSS $(rss)"
M=operators/acme/missions/m1
# The victim's own mission (same target) for 2b.
curl -sS -H "authorization: Bearer $VKEY" -XPOST "localhost:$P/v1/operators/victim/missions" \
  -d '{"mission_id":"m1","target":{"lon_deg":-86.5,"lat_deg":25.5},"target_radius_m":25000,
  "u_max_mps":0.3,"objective":"NAVIGATION"}' >/dev/null
for _ in $(seq 480); do
  s=$(curl -sS -H "authorization: Bearer $VKEY" "localhost:$P/v1/operators/victim/missions/m1" |
    field value_state)
  [[ $s == READY || $s == FAILED ]] && break
  sleep 0.25
done
[[ $s == READY ]] || { echo "mission victim/m1 did not become READY ($s)" >&2; exit 1; }
VM=operators/victim/missions/m1

load() {  # $1 = concurrency, $2 = warm-up s
  "$LG" --server "127.0.0.1:$G" --api-key "$KEY" --mission "$M" --lon $LON --lat $LAT \
    --time $TIME --jitter-deg $JITTER --concurrency "$1" --channels "$CHANNELS" \
    --duration-s "$DURATION_S" --warmup-s "$2"
}

cat >"$TMP/heading.lua" <<LUA
wrk.method = "POST"
wrk.headers["Content-Type"] = "application/json"
wrk.headers["authorization"] = "Bearer $KEY"
request = function()
  local lon = $LON + (2 * math.random() - 1) * $JITTER
  local lat = $LAT + (2 * math.random() - 1) * $JITTER
  return wrk.format(nil, nil, nil, string.format(
    '{"position":{"lon_deg":%.5f,"lat_deg":%.5f},"time":"$TIME"}', lon, lat))
end
LUA
URL="http://127.0.0.1:$P/v1/$M:computeHeading"
restart_server() {  # hitchhiked flags
  kill "$SERVER_PID"; wait "$SERVER_PID" 2>/dev/null || true; SERVER_PID=
  start_server "$@"
  URL="http://127.0.0.1:$P/v1/$M:computeHeading"
}
[[ -z ${FLOOD_ONLY:-} ]] || { source "$ROOT/scripts/bench_flood.sh"; exit 0; }

if [[ -z ${ONLY_REST:-} ]]; then
echo "== gRPC ComputeHeading (load_gen, $CHANNELS channels, ${WARMUP_S}s warm-up, ${DURATION_S}s)"
declare -A BASE_P99
for c in 1 16 64; do
  out=$(load $c "$WARMUP_S")
  echo "$out"
  BASE_P99[$c]=$(grep -o 'p99_ms=[0-9.]*' <<<"$out" | cut -d= -f2)
done

echo "== gRPC ComputeHeading with a what-if running (classic HJ, 8 starts x 8 members, t_max 120 h)"
whatif_progress() {  # $1 = operation name
  api "localhost:$P/v1/$1" | grep -o '"progressPercent":[0-9.]*\|"progress_percent":[0-9.]*\|"state":"[A-Z]*"' |
    tr '\n' ' '
}
# One fresh what-if per load level. Runs share their multi-time solves (one per forecast cycle),
# so the what-if is made heavy on purpose: classic HJ replans (two solves) whenever its T* passes
# on a perturbed ensemble member, and 64 runs keep the what-if worker busy through the load.
create_whatif() {
  local starts="" lon
  for lon in -88.5 -88.2 -87.9 -87.6 -87.3 -87.0 -86.7 -86.4; do
    starts+="{\"lon_deg\":$lon,\"lat_deg\":25.9,\"start_time\":\"2024-01-02T06:00:00Z\"},"
  done
  api -XPOST "localhost:$P/v1/$M:whatIf" -d "{\"starts\":[${starts%,}],\"controller\":\"classic\",
    \"t_max_hours\":120,\"ensemble\":{\"members\":8,\"error_rmse_mps\":0.2,\"seed\":\"1\"}}" |
    grep -o '"name":"operations/[^"]*"' | head -1 | cut -d'"' -f4
}
for c in 16 64; do
  WHATIF=$(create_whatif)
  [[ -n $WHATIF ]] || { echo "CreateWhatIf failed" >&2; exit 1; }
  sleep 1
  echo "-- what-if $WHATIF before: $(whatif_progress "$WHATIF")"
  out=$(load $c "$WARMUP_S")
  echo "$out"
  echo "-- what-if after:  $(whatif_progress "$WHATIF")"
  echo "concurrency=$c heading p99_ms baseline=${BASE_P99[$c]} with_whatif=$(grep -o 'p99_ms=[0-9.]*' <<<"$out" | cut -d= -f2)"
  api -XPOST "localhost:$P/v1/$WHATIF:cancel" -d '{}' >/dev/null
  echo "-- what-if cancelled: $(whatif_progress "$WHATIF")"
done
fi

echo "== REST computeHeading (wrk -t2, ${WARMUP_S}s warm-up, ${DURATION_S}s)"
for c in 16 64; do
  echo "-- wrk -t2 -c$c"
  wrk -t2 -c$c -d"${WARMUP_S}s" -s "$TMP/heading.lua" "$URL" >/dev/null
  wrk -t2 -c$c -d"${DURATION_S}s" --latency -s "$TMP/heading.lua" "$URL" |
    grep -E "Latency|50%|90%|99%|Requests/sec|requests in|Non-2xx|Socket errors" || true
done
if [[ ${DASHBOARDS:-10} -gt 0 ]]; then
  # The same REST load with the polling of open dashboards running (issue 17): DASH_VESSELS
  # vessels with a fix on m1, and scripts/dashboard_poller.py doing what client/web/js/app.js
  # does per dashboard (at sign-in, then missions + vessels every 5 s with If-None-Match, zones
  # every 60 s, batch stranding risk every 300 s).
  echo "== REST computeHeading with ${DASHBOARDS:-10} dashboards polling (${DASH_VESSELS:-200} vessels)"
  for i in $(seq 1 "${DASH_VESSELS:-200}"); do
    api -XPOST "localhost:$P/v1/operators/acme/vessels" \
      -d "{\"vessel_id\":\"d$i\",\"mission\":\"$M\"}" >/dev/null
    api -XPOST "localhost:$P/v1/operators/acme/vessels/d$i:reportPosition" -d "{\"position\":\
{\"lon_deg\":$(echo "$LON + ($i % 20 - 10) * 0.04" | bc),\"lat_deg\":\
$(echo "$LAT + ($i / 20 - 5) * 0.04" | bc)},\"time\":\"$TIME\"}" >/dev/null
  done
  echo "vessels with a fix: $(api "localhost:$P/v1/operators/acme/vessels?page_size=1000" |
    grep -o '"last_position_time"' | wc -l)"
  t0=$(now)
  /usr/bin/python3 "$ROOT/scripts/dashboard_poller.py" --port "$P" --key "$KEY" --operator acme \
    --dashboards "${DASHBOARDS:-10}" --risk-period-s "${DASH_RISK_S:-300}" \
    --ready-file "$TMP/poller.ready" >"$TMP/poller.txt" &
  POLL_PID=$!
  # Measure the dashboards open, not opening: wait until each has made its sign-in round (the
  # first batch stranding risk of 200 vessels is the expensive part; later ones are cached).
  for _ in $(seq 1200); do [[ -s $TMP/poller.ready ]] && break; sleep 0.1; done
  echo "dashboards signed in (lists and risk) after $(since "$t0") s"
  # Alternating rounds on the same server: the poller paused (SIGSTOP) or polling (SIGCONT), so
  # that the machine's drift does not pass for the dashboards' cost.
  wrk_line() {  # $1 = connections: "QPS p50 p99"
    wrk -t2 -c"$1" -d"${DURATION_S}s" --latency -s "$TMP/heading.lua" "$URL" | awk '
      /Requests\/sec/ {q=$2} / 50%/ {p50=$2} / 99%/ {p99=$2} END {print q, p50, p99}'
  }
  for r in $(seq 1 "${DASH_ROUNDS:-3}"); do
    for mode in paused polling; do
      if [[ $mode == paused ]]; then kill -STOP "$POLL_PID"; else kill -CONT "$POLL_PID"; fi
      for c in 16 64; do
        wrk -t2 -c$c -d"${WARMUP_S}s" -s "$TMP/heading.lua" "$URL" >/dev/null
        echo "round $r dashboards $mode wrk -c$c: QPS p50 p99 = $(wrk_line $c)"
      done
    done
  done
  kill -TERM "$POLL_PID"; wait "$POLL_PID" || true; POLL_PID=
  echo "-- the dashboards' own calls: $(cat "$TMP/poller.txt")"
fi
echo "-- one REST answer:"
api -XPOST "$URL" -d "{\"position\":{\"lon_deg\":$LON,\"lat_deg\":$LAT},\"time\":\"$TIME\"}" |
  head -c 400; echo

[[ -z ${ONLY_REST:-} ]] || exit 0
echo "== flooder plus victim: acme floods (wrk -t2 -c200 REST + load_gen c64 gRPC), victim at c1"
cat >"$TMP/victim.lua" <<LUA
wrk.method = "POST"
wrk.headers["Content-Type"] = "application/json"
wrk.headers["authorization"] = "Bearer $VKEY"
wrk.body = '{"position":{"lon_deg":$LON,"lat_deg":$LAT},"time":"$TIME"}'
LUA
victim_grpc() {
  "$LG" --server "127.0.0.1:$G" --api-key "$VKEY" --mission "$VM" --lon $LON --lat $LAT \
    --time $TIME --jitter-deg $JITTER --concurrency 1 --channels 1 --duration-s "$DURATION_S" \
    --warmup-s "$WARMUP_S"
}
victim_rest() {
  wrk -t1 -c1 -d"$((WARMUP_S + DURATION_S))s" --latency --timeout 10s -s "$TMP/victim.lua" \
    "http://127.0.0.1:$P/v1/$VM:computeHeading" | grep -E " 99%|Requests/sec|Non-2xx|Socket errors" | tr -s ' \n' ' '
  echo
}
flood_victim() {  # $1 = label
  local vg vr fl_pids flood_s=$((2 * (WARMUP_S + DURATION_S) + 6))
  vg=$(victim_grpc); vr=$(victim_rest)
  echo "-- $1, victim alone:    gRPC $vg"
  echo "-- $1, victim alone:    REST $vr"
  wrk -t2 -c200 -d"${flood_s}s" --timeout 10s -s "$TMP/heading.lua" "$URL" >"$TMP/flood_rest.txt" &
  fl_pids=$!
  "$LG" --server "127.0.0.1:$G" --api-key "$KEY" --mission "$M" --lon $LON --lat $LAT \
    --time $TIME --jitter-deg $JITTER --concurrency 64 --channels "$CHANNELS" \
    --duration-s "$((flood_s - 2))" --warmup-s 1 >"$TMP/flood_grpc.txt" 2>/dev/null &
  fl_pids="$fl_pids $!"
  sleep 2
  vg=$(victim_grpc); vr=$(victim_rest)
  echo "-- $1, victim + flooder: gRPC $vg"
  echo "-- $1, victim + flooder: REST $vr"
  # shellcheck disable=SC2086
  wait $fl_pids
  echo "-- $1, flooder gRPC: $(cat "$TMP/flood_grpc.txt")"
  echo "-- $1, flooder REST: $(grep -E "Requests/sec|Non-2xx|Socket errors" "$TMP/flood_rest.txt" | tr -s ' \n' ' ')"
  echo "-- $1, ComputeHeading answers by code: $(curl -s "localhost:$P/metrics" |
    grep '^hh_requests_total.*ComputeHeading' | sed 's/hh_requests_total//' | tr '\n' ' ')"
}
flood_victim "no budget (--max-in-flight-per-key 0)"
restart_server
flood_victim "default budget (16 per key)"
restart_server --max-in-flight-per-key 2
flood_victim "tight budget (2 per key)"
RATE_QUERY=200 restart_server --rate-query-burst 400
flood_victim "default budget and query rate 200/s"
restart_server

echo "== hot swap: import cycle 2024-01-02 during gRPC load at concurrency 16"
load 16 1 >"$TMP/swap.txt" &
LG_PID=$!
sleep 3
t0=$(now)
hh forecasts import --file "$CYCLE2" --wait >/dev/null
echo "import --wait took $(since "$t0") s"
v=
for _ in $(seq 240); do
  v=$(mission_json m1 | field value_version)
  [[ $v == 2 ]] && break
  sleep 0.05
done
echo "m1 value_version $v $(since "$t0") s after the import started"
wait "$LG_PID"; LG_PID=
cat "$TMP/swap.txt"
mission_json m1 | head -c 700; echo

echo "== RSS with $RSS_MISSIONS GoM missions (m1 + a lattice -93.5..-84.5 E x 23.5..27.5 N)"
t0=$(now)
ids=(m1)
for lat in 23.5 24.5 25.5 26.5 27.5 28.5 22.5; do
  for lon in -93.5 -92.5 -91.5 -90.5 -89.5 -88.5 -87.5 -86.5 -85.5 -84.5; do
    (( ${#ids[@]} < RSS_MISSIONS )) || break 2
    [[ $lon == -86.5 && $lat == 25.5 ]] && continue  # m1
    id=r${#ids[@]}
    create_mission "$id" "$lon" "$lat"
    ids+=("$id")
  done
done
ready=0 failed=0 other=0
for id in "${ids[@]}"; do
  case $(wait_settled "$id") in
    READY) ready=$((ready + 1)) ;;
    FAILED) failed=$((failed + 1)); echo "$id FAILED: $(mission_json "$id" | grep -o '"value_error":"[^"]*"')" ;;
    *) other=$((other + 1)); echo "$id not settled: $(mission_json "$id" | head -c 300)" ;;
  esac
done
echo "${#ids[@]} missions: $ready READY, $failed FAILED, $other unsettled after $(since "$t0") s"
sleep 1
echo "RSS with $ready READY missions: $(rss); $(grep VmHWM "/proc/$SERVER_PID/status" | tr -s ' \t' ' ')"
echo "values/ on disk: $(du -sh "$D/values" | cut -f1) ($(find "$D/values" -type f | wc -l) files);" \
  "whole data dir: $(du -sh "$D" | cut -f1)"
