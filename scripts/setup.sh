#!/usr/bin/env bash
# Installs every Debian 12 package Hitchhike needs to build, test and benchmark.
# Idempotent and non-interactive: safe to run on every invocation of the README commands.
# Usage: scripts/setup.sh [--test]
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git clang-format
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler
  libeigen3-dev libnetcdf-c++4-dev libnetcdf-dev netcdf-bin libabsl-dev
  libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev
  libsqlite3-dev sqlite3 python3-xarray python3-netcdf4
  libcpp-httplib-dev libboost-dev golang-github-gogo-googleapis-dev libssl-dev openssl wrk clang libclang-rt-14-dev lld curl
  libjs-leaflet
)
# The test suite's extras (scripts/test.sh passes --test): Node for the dashboard's unit tests,
# headless Chromium and Selenium for its browser test. Not needed to build or run the server.
if [[ "${1:-}" == "--test" ]]; then
  PACKAGES+=(nodejs chromium chromium-driver python3-selenium)
fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]})); then
  SUDO=""
  if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
  echo "setup: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
