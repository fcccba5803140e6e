#!/usr/bin/env bash
# README command (a): installs what is missing, builds, and runs the demo mission (an analytic
# double gyre until the server exists): prints headings and time-to-reach along the track.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
./scripts/build.sh build >/dev/null
exec ./build/server/hitchhike demo --out-dir "${HH_DEMO_DIR:-build/demo}" "$@"
