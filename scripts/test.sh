#!/usr/bin/env bash
# README command (b): installs what is missing, builds, and runs the whole test suite with ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh --test
./scripts/build.sh build
cd build
ctest --output-on-failure -j "$(nproc 2>/dev/null || echo 2)"
