#!/usr/bin/env python3
"""Issue-13 front-end comparison client: loopback only, bounded in count and time.

measure.py PID PORT: prints one line per measure for the server PID listening on 127.0.0.1:PORT.
  idle:      5000 idle connections: server threads and VmRSS growth, then health latency.
  slowloris: 1000 connections send 'GET /v1/health HTTP/1.1\\r\\n' then one byte per 0.5 s for
             6 s; health latency meanwhile (3 s timeout) and how many tricklers are still open.
"""
import socket, sys, threading, time

PID, PORT = int(sys.argv[1]), int(sys.argv[2])
REQ = b"GET /v1/health HTTP/1.1\r\nHost: t\r\nConnection: close\r\n\r\n"

def status():
    out = {}
    for line in open(f"/proc/{PID}/status"):
        k, v = line.split(":", 1)
        out[k] = v.strip()
    return int(out["Threads"]), int(out["VmRSS"].split()[0])

def health(timeout=3.0):
    t0 = time.monotonic()
    try:
        s = socket.create_connection(("127.0.0.1", PORT), timeout=timeout)
        s.settimeout(max(0.01, timeout - (time.monotonic() - t0)))
        s.sendall(REQ)
        data = b""
        while b"SERVING" not in data:
            chunk = s.recv(4096)
            if not chunk:
                break
            data += chunk
        s.close()
        return time.monotonic() - t0 if b" 200 " in data[:20] else None
    except OSError:
        return None

def fmt(lat):
    ok = sorted(x for x in lat if x is not None)
    if not ok:
        return f"health: 0/{len(lat)} answered within 3 s"
    return (f"health: {len(ok)}/{len(lat)} answered, median {1000*ok[len(ok)//2]:.1f} ms, "
            f"max {1000*ok[-1]:.1f} ms")

def idle(n=5000):
    t0, r0 = status()
    socks = []
    for _ in range(n):
        try:
            socks.append(socket.create_connection(("127.0.0.1", PORT), timeout=5))
        except OSError:
            break
    time.sleep(1.0)
    t1, r1 = status()
    lat = [health() for _ in range(10)]
    print(f"idle: {len(socks)} connections open; threads {t0} -> {t1}; VmRSS +{(r1 - r0)/1024:.1f} MB "
          f"({(r1 - r0)*1024/max(1, len(socks)):.0f} B/connection); {fmt(lat)}")
    for s in socks:
        s.close()

def slowloris(n=1000, seconds=6.0):
    socks = []
    for _ in range(n):
        s = socket.create_connection(("127.0.0.1", PORT), timeout=5)
        s.sendall(b"GET /v1/health HTTP/1.1\r\n")
        s.setblocking(False)
        socks.append(s)
    lat, stop = [], threading.Event()
    def prober():
        while not stop.is_set():
            lat.append(health())
            time.sleep(0.3)
    th = threading.Thread(target=prober)
    th.start()
    end = time.monotonic() + seconds
    open_ = set(range(n))
    while time.monotonic() < end:
        for i in list(open_):
            try:
                if socks[i].recv(1) == b"":
                    open_.discard(i)
                    continue
            except BlockingIOError:
                pass
            except OSError:
                open_.discard(i)
                continue
            try:
                socks[i].send(b"X")
            except OSError:
                open_.discard(i)
        time.sleep(0.5)
    stop.set()
    th.join()
    print(f"slowloris: {n} tricklers, {len(open_)} still open after {seconds:.0f} s; {fmt(lat)}")
    for s in socks:
        s.close()

idle()
time.sleep(1)
slowloris()
