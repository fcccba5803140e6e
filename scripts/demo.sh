#!/usr/bin/env bash
# README command (a): installs what is missing, builds, and runs the planning server `hitchhiked`
# on the embedded demo region: a synthetic Gulf of Mexico ocean (server/sim/synth, issue 3) issued
# today at 00Z, on the real ETOPO5 land mask from ../shared/data, with one demo mission. Prints
# the demo API key, a curl line that returns a heading and the dashboard's URL; Ctrl-C stops the
# server (it drains).
#
# Environment: HH_DEMO_DIR (data dir, default build/demo-data, recreated), HH_DEMO_GRPC
# (default 127.0.0.1:50051), HH_DEMO_HTTP (default 127.0.0.1:8080).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
./scripts/build.sh build >/dev/null

DATA=${HH_DEMO_DIR:-build/demo-data}
GRPC=${HH_DEMO_GRPC:-127.0.0.1:50051}
HTTP=${HH_DEMO_HTTP:-127.0.0.1:8080}
ETOPO=../shared/data/bathymetry/etopo5_gulf-of-mexico.nc
H=build/bin/hitchhike
if [[ ! -f $ETOPO ]]; then
  echo "demo: $ETOPO is missing (the shared data extracts sit beside the repository)" >&2
  exit 2
fi
today=$(date -u +%Y-%m-%dT00:00:00Z)
rm -rf "$DATA"
mkdir -p "$DATA"

# One synthetic forecast cycle (5-day horizon) over the Gulf, land from ETOPO5, catalogued
# before the server starts.
$H synth ocean --region -98,18,-80,31 --start "$today" --days 1 --bathymetry "$ETOPO" \
  --out-dir "$DATA/synth" >/dev/null
$H ingest --data-dir "$DATA" "$DATA"/synth/forecasts/*/*.nc >/dev/null
KEY=$($H admin create-key --data-dir "$DATA" --operator demo)

build/bin/hitchhiked --data-dir "$DATA" --grpc-listen "$GRPC" --http-listen "$HTTP" \
  --ports-file "$DATA/ports" 2>"$DATA/hitchhiked.log" &
server=$!
trap 'kill -TERM $server 2>/dev/null; wait $server' INT TERM
for _ in $(seq 1 100); do
  [[ -f $DATA/ports ]] && break
  if ! kill -0 $server 2>/dev/null; then cat "$DATA/hitchhiked.log" >&2; exit 1; fi
  sleep 0.1
done

# The demo mission: reach a 25 km disk in the eastern Gulf at 0.3 m/s.
$H --server "$GRPC" --api-key "$KEY" missions create --operator demo --id eastern-gulf \
  --target=-86.5,25.5 --target-radius-m 25000 --u-max 0.3 --wait >/dev/null

now=$(date -u +%Y-%m-%dT%H:%M:%SZ)
# Three demo vessels on the mission, each with a position fix now (the dashboard's fleet).
for v in "v1 -87.3 25.9" "v2 -88.0 26.4" "v3 -85.6 24.8"; do
  read -r id lon lat <<<"$v"
  curl -sf -X POST "http://$HTTP/v1/operators/demo/vessels" -H "authorization: Bearer $KEY" \
    -d "{\"vessel_id\": \"$id\", \"mission\": \"operators/demo/missions/eastern-gulf\"}" >/dev/null &&
  curl -sf -X POST "http://$HTTP/v1/operators/demo/vessels/$id:reportPosition" \
    -H "authorization: Bearer $KEY" \
    -d "{\"position\": {\"lon_deg\": $lon, \"lat_deg\": $lat}, \"time\": \"$now\"}" >/dev/null ||
    echo "demo: vessel $id was not added (see $DATA/hitchhiked.log)" >&2
done
cat <<MSG
hitchhiked is serving the demo (gRPC $GRPC, REST http://$HTTP; log: $DATA/hitchhiked.log).
Demo API key (operator "demo"): $KEY

Heading for a vessel at 87.3 W, 25.9 N now:
  curl -s -X POST http://$HTTP/v1/operators/demo/missions/eastern-gulf:computeHeading \\
    -H "authorization: Bearer $KEY" \\
    -d '{"position": {"lon_deg": -87.3, "lat_deg": 25.9}, "time": "$now"}'
The same over gRPC:
  $H --server $GRPC --api-key $KEY heading --mission operators/demo/missions/eastern-gulf \\
    --lon -87.3 --lat 25.9 --time $now --json

The operator dashboard (open it in a browser on this machine, then paste the demo key above
into its sign-in box; the key is never put in a URL):
  http://$HTTP/
  API key: $KEY

Press Ctrl-C to stop the server.
MSG
curl -s -X POST "http://$HTTP/v1/operators/demo/missions/eastern-gulf:computeHeading" \
  -H "authorization: Bearer $KEY" \
  -d "{\"position\": {\"lon_deg\": -87.3, \"lat_deg\": 25.9}, \"time\": \"$now\"}"
echo
wait $server
