#!/usr/bin/env bash
# The dashboard's paint times and page weight (issue 17): a real hitchhiked on loopback with a
# synthetic forecast, operator alpha with 50 READY missions and 200 vessels (4 per mission, each
# with a fix), and headless Chromium loading the signed-in page PERF_LOADS times
# (tests/dashboard_browser_test.py --perf). Prints, and writes to
# BUILD_DIR/artifacts/dashboard-perf/perf.json: the time from navigation start to the fleet drawn
# (table and markers of all 200 vessels: performance.mark 'hh-fleet-drawn'), first contentful
# paint, and the bytes transferred with an empty cache (page files gzipped; API answers apart).
#
# Usage: scripts/bench_dashboard.sh [BUILD_DIR]   Env: PERF_LOADS (5)
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
B=${1:-$ROOT/build}
exec /usr/bin/python3 "$ROOT/tests/dashboard_browser_test.py" --perf \
  --perf-loads "${PERF_LOADS:-5}" --hitchhiked "$B/bin/hitchhiked" --hitchhike "$B/bin/hitchhike" \
  --artifacts "$B/artifacts/dashboard-perf" \
  --bathymetry "$ROOT/../shared/data/bathymetry/etopo5_gulf-of-mexico.nc"
