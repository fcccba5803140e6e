#!/usr/bin/env python3
"""N open dashboards' polling, as client/web/js/app.js does it, against a hitchhiked REST port.

Each dashboard keeps one keep-alive connection and, like the page, signs in (within the first
second: lists and risk), then every 5 s lists the operator's missions and vessels (GET,
page_size 1000, If-None-Match with the last ETag); every 60 s its zones; every 300 s the batch
stranding risk of its vessels (POST, at most 100 per call). Runs until killed or --seconds pass, then
prints requests, 304s, errors and the p50/p99 latency of its calls.

Usage: dashboard_poller.py --port P --key KEY --operator OP [--dashboards 10] [--seconds 0]
       [--risk-period-s 300] [--ready-file PATH]
"""
import argparse
import gzip
import http.client
import json
import random
import signal
import statistics
import sys
import threading
import time

stop = threading.Event()
lock = threading.Lock()
stats = {"requests": 0, "not_modified": 0, "errors": 0, "latencies_ms": [], "codes": {}, "signed_in": 0}


def dashboard(args, seed):
    rnd = random.Random(seed)
    conn = http.client.HTTPConnection("127.0.0.1", args.port, timeout=30)
    etags = {}
    # As a browser: gzip accepted (the server gzips JSON answers of 1 KiB or more).
    auth = {"authorization": f"Bearer {args.key}", "accept-encoding": "gzip, deflate, br"}
    op = f"operators/{args.operator}"
    # As the page: everything at sign-in (here within the first second), then periodically.
    t0 = time.time()
    nxt = {"fleet": t0 + rnd.uniform(0, 1), "zones": t0 + rnd.uniform(0, 1),
           "risk": t0 + rnd.uniform(0, 1) if args.risk_period_s > 0 else float("inf")}
    first_round = True
    did = {"fleet": False, "risk": args.risk_period_s <= 0}
    vessels = []

    def call(method, path, body=None):
        nonlocal conn
        h = dict(auth)
        if method == "GET" and path in etags:
            h["if-none-match"] = etags[path][0]
        if body is not None:
            h["content-type"] = "application/json"
        t0 = time.perf_counter()
        for attempt in (0, 1):
            try:
                conn.request(method, path, body=None if body is None else json.dumps(body),
                             headers=h)
                r = conn.getresponse()
                data = r.read()
                break
            except (OSError, http.client.HTTPException):
                # A kept-alive connection the server closed while idle (its keep-alive timeout):
                # retried once on a new one, as browsers do.
                conn.close()
                conn = http.client.HTTPConnection("127.0.0.1", args.port, timeout=30)
                if attempt == 1:
                    with lock:
                        stats["errors"] += 1
                    return None
                t0 = time.perf_counter()
        ms = (time.perf_counter() - t0) * 1000
        with lock:
            stats["requests"] += 1
            stats["latencies_ms"].append(ms)
            if r.status == 304:
                stats["not_modified"] += 1
            elif r.status != 200:
                stats["errors"] += 1
                stats["codes"][f"{method} {path.split('?')[0]} {r.status}"] = stats["codes"].get(
                    f"{method} {path.split('?')[0]} {r.status}", 0) + 1
        if r.status == 304:
            return etags[path][1]
        if r.status != 200:
            return None
        if r.getheader("content-encoding") == "gzip":
            data = gzip.decompress(data)
        parsed = json.loads(data) if data else {}
        if method == "GET" and r.getheader("etag"):
            etags[path] = (r.getheader("etag"), parsed)
        return parsed

    while not stop.is_set():
        now = time.time()
        if now >= nxt["fleet"]:
            call("GET", f"/v1/{op}/missions?page_size=1000")
            v = call("GET", f"/v1/{op}/vessels?page_size=1000")
            if v:
                vessels = [x["name"] for x in v.get("vessels", []) if x.get("last_position")]
            nxt["fleet"] = max(nxt["fleet"] + 5, time.time())  # no catch-up burst after a pause
            did["fleet"] = True
        if now >= nxt["zones"]:
            call("GET", f"/v1/{op}/zones?page_size=1000")
            nxt["zones"] = max(nxt["zones"] + 60, time.time())
        if now >= nxt["risk"]:
            for i in range(0, len(vessels), 100):
                call("POST", f"/v1/{op}/vessels:batchStrandingRisk", {"vessels": vessels[i:i + 100]})
            nxt["risk"] = max(nxt["risk"] + args.risk_period_s, time.time())
            did["risk"] = True
        if first_round and did["fleet"] and did["risk"]:
            first_round = False
            with lock:
                stats["signed_in"] += 1
                if stats["signed_in"] == args.dashboards and args.ready_file:
                    with open(args.ready_file, "w") as f:
                        f.write(f"{time.time() - t0:.1f}\n")
        stop.wait(max(0.01, min(nxt.values()) - time.time()))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--port", type=int, required=True)
    ap.add_argument("--key", required=True)
    ap.add_argument("--operator", required=True)
    ap.add_argument("--dashboards", type=int, default=10)
    ap.add_argument("--seconds", type=float, default=0)
    ap.add_argument("--risk-period-s", type=float, default=300,
                    help="batch stranding risk at sign-in and then this often (0: never)")
    ap.add_argument("--ready-file", default="",
                    help="written (with the seconds it took) once every dashboard has made its "
                         "sign-in round (lists and risk)")
    args = ap.parse_args()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    threads = [threading.Thread(target=dashboard, args=(args, i), daemon=True)
               for i in range(args.dashboards)]
    t0 = time.time()
    for t in threads:
        t.start()
    if args.seconds > 0:
        stop.wait(args.seconds)
        stop.set()
    else:
        while not stop.is_set():
            stop.wait(0.5)
    for t in threads:
        t.join(timeout=35)
    lat = sorted(stats["latencies_ms"])
    p = lambda q: lat[min(len(lat) - 1, int(q * len(lat)))] if lat else 0
    print(f"dashboards={args.dashboards} seconds={time.time() - t0:.1f} "
          f"requests={stats['requests']} not_modified={stats['not_modified']} "
          f"errors={stats['errors']} p50_ms={p(0.5):.2f} p99_ms={p(0.99):.2f}"
          f" median_ms={statistics.median(lat) if lat else 0:.2f}"
          + (f" error_codes={json.dumps(stats['codes'])}" if stats["codes"] else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
