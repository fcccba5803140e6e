#!/usr/bin/env bash
# Builds docker/Dockerfile without a Docker engine (../shared/tools/container-build, buildah) and
# checks the image from the inside: hitchhiked answers /v1/health with 200, an admin key created
# with the image's CLI is accepted, a forecast imported over the API is catalogued, a mission on it
# becomes READY and ComputeHeading over REST returns a heading. Exits non-zero on the first failure,
# with the server log. Too slow for .ci/run (a full Release build in the image); run it when
# docker/ or the build changes. Needs root (buildah).
#
# Usage: scripts/check-container.sh [TAG]   (default hitchhike:check)
set -euo pipefail
cd "$(dirname "$0")/.."
tag=${1:-hitchhike:check}
tool=../shared/tools/container-build
if [[ ! -x $tool ]]; then
  echo "check-container: $tool is missing (the shared tools sit beside the repository)" >&2
  exit 2
fi

# Runs inside the container as its default user. No shared data there: the ocean is synthetic.
read -r -d '' inside <<'SH' || true
set -euo pipefail
d=$(mktemp -d)
fail() { echo "check-container: $*" >&2; cat "$d/server.log" >&2 2>/dev/null || true; exit 1; }
hitchhike synth ocean --region -90,24,-88,26 --start 2024-01-01T00:00:00Z --days 1 \
  --resolution-deg 0.1 --out-dir "$d/synth" >/dev/null || fail "synth ocean failed"
key=$(hitchhike admin create-key --data-dir "$d/data" --operator acme --admin) ||
  fail "admin create-key failed"
hitchhiked --data-dir "$d/data" --grpc-listen 127.0.0.1:15951 --http-listen 127.0.0.1:18951 \
  2>"$d/server.log" &
server=$!
for _ in $(seq 1 100); do
  code=$(curl -s -o /dev/null -w '%{http_code}' http://127.0.0.1:18951/v1/health || true)
  [[ $code == 200 ]] && break
  sleep 0.2
done
[[ $code == 200 ]] || fail "health answered $code, not 200"
echo "health: 200"
code=$(curl -s -o /dev/null -w '%{http_code}' -H "authorization: Bearer hhk_not-a-key" \
  http://127.0.0.1:18951/v1/operators/acme/missions)
[[ $code == 401 ]] || fail "a wrong key got $code, not 401"
echo "keys: a wrong key gets 401"
f=$(ls "$d"/synth/forecasts/*/*.nc | head -1)
hitchhike --server 127.0.0.1:15951 --api-key "$key" forecasts import --file "$f" --wait \
  >/dev/null || fail "forecasts import failed"
echo "import: $(basename "$f") catalogued"
hitchhike --server 127.0.0.1:15951 --api-key "$key" missions create --operator acme --id m1 \
  --target=-88.7,25.0 --target-radius-m 20000 --u-max 0.5 --wait >/dev/null ||
  fail "mission m1 did not become READY"
body=$(curl -s -w '\n%{http_code}' -X POST \
  http://127.0.0.1:18951/v1/operators/acme/missions/m1:computeHeading \
  -H "authorization: Bearer $key" \
  -d '{"position":{"lon_deg":-89.5,"lat_deg":25.2},"time":"2024-01-01T06:00:00Z"}')
[[ ${body##*$'\n'} == 200 ]] || fail "computeHeading answered: $body"
grep -q '"heading_deg"' <<<"$body" || fail "no heading_deg in: $body"
echo "heading: ${body%$'\n'*}"
kill -TERM "$server"
wait "$server" || fail "hitchhiked did not exit 0 on SIGTERM"
echo "sigterm: exit 0"
SH

"$tool" "$tag" -- bash -c "$inside"
echo "check-container: $tag passed"
