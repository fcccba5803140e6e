#!/usr/bin/env bash
# Fails on an #include that runs upward through the stages of docs/architecture.md. Every
# source file under server/, storage/ and client/ has a rank from its folder; it may include
# headers of its own rank or below, never above. Tests, benchmarks and generated protos are not
# ranked (protos: only planning may not include them).
set -euo pipefail
cd "$(dirname "$0")/.."
exec python3 - "$@" <<'PY'
import os, re, sys

# (folder prefix, rank, name); the longest matching prefix wins.
RANKS = [
    ("server/planning/common/", 0.0, "planning/common"),
    ("server/planning/geo/", 0.1, "planning/geo"),
    ("server/planning/flow/", 0.2, "planning/flow"),
    ("server/planning/growth/", 0.25, "planning/growth"),
    ("server/planning/hj/", 0.3, "planning/hj"),
    ("server/planning/risk/", 0.2, "planning/risk"),
    ("server/planning/fleet/", 0.3, "planning/fleet"),
    ("client/", 0.5, "client"),
    ("storage/", 1.0, "storage"),
    ("server/ingest/netcdf/", 2.0, "ingest/netcdf"),
    ("server/ingest/bathy/", 2.1, "ingest/bathy"),
    ("server/ingest/", 2.1, "ingest"),
    ("server/sim/synth/", 3.0, "sim/synth"),
    ("server/sim/eval/", 3.1, "sim/eval"),
    ("server/sim/", 3.0, "sim"),
    ("server/serving/errors", 4.0, "serving/errors"),
    ("server/serving/wire/", 4.0, "serving/wire"),
    ("server/serving/metrics/", 4.0, "serving/metrics"),
    ("server/serving/auth/", 4.0, "serving/auth"),
    ("server/serving/", 4.1, "serving"),
    ("server/transport/rest/", 5.0, "transport/rest"),
    ("server/transport/daemon/", 5.1, "transport/daemon"),
    ("server/tools/common/", 6.0, "tools/common"),
    ("server/tools/remote/", 6.1, "tools/remote"),
    ("server/tools/", 6.2, "tools/local"),
]
RANKS.sort(key=lambda r: -len(r[0]))

def rank(path):
    for prefix, r, name in RANKS:
        if path.startswith(prefix):
            return r, name
    return None

bad = []
checked = 0
for top in ("server", "storage", "client"):
    for dp, dn, fn in os.walk(top):
        for f in fn:
            if not f.endswith((".h", ".cc")):
                continue
            path = os.path.join(dp, f)
            own = rank(path)
            if own is None:
                bad.append(f"{path}: not in any stage folder (add it to scripts/check-layers.sh)")
                continue
            checked += 1
            for n, line in enumerate(open(path, encoding="utf-8"), 1):
                m = re.match(r'\s*#\s*include\s+"([^"]+)"', line)
                if not m:
                    continue
                inc = m.group(1)
                if inc.startswith("hitchhike/") and own[0] < 0.5:
                    bad.append(f"{path}:{n}: planning includes the API proto {inc}")
                    continue
                dep = rank(inc)
                if dep is not None and dep[0] > own[0]:
                    bad.append(f"{path}:{n}: {own[1]} includes {inc} from {dep[1]}, a stage above")
for b in bad:
    print(b)
sys.stdout.flush()
if bad:
    print(f"check-layers: {len(bad)} upward include(s)", file=sys.stderr)
    sys.exit(1)
print(f"check-layers: {checked} files, no upward include")
PY
