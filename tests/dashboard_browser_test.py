#!/usr/bin/env python3
"""The operator dashboard in a real headless Chromium, against a real hitchhiked on loopback.

Sets up a synthetic forecast (hitchhike synth ocean, ingested before the start), two operators
with keys, missions (one listing a forbidden zone whose display name holds markup), vessels
reporting positions; then drives the page with Selenium (Debian's chromium, chromium-driver and
python3-selenium) and checks: the security headers; a wrong key shows an error; sign-in; only the
operator's own missions and vessels; a vessel's heading equals `hitchhike heading --vessel`'s;
the operator's strings rendered as text; moving the start-time slider changes the isochrones;
currents arrows from the strided endpoint; a what-if with starts picked on the map runs to 100 %
and its tracks are drawn; no console errors; the key never in the URL or localStorage; the page
over the server's TLS. Screenshots of each view go to --artifacts. With --perf it also loads the
page with 50 missions and 200 vessels and reports paint times and page weight (bench mode).

Exit codes: 0 pass, 1 fail, 77 skipped (ctest SKIP_RETURN_CODE), e.g. in a sanitizer tree.
"""
import argparse
import datetime as dt
import json
import math
import os
import shutil
import signal
import ssl
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request

SKIP = 77
XSS_NAME = '<script>document.body.dataset.xss="1"</script><img src=x onerror="document.body.dataset.xss=2">'
failures = []


def check(cond, what):
    if cond:
        print(f"ok: {what}")
    else:
        print(f"FAIL: {what}")
        failures.append(what)


def run(cmd, **kw):
    r = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({r.returncode}): {r.stderr[-2000:]}")
    return r.stdout


class Rest:
    def __init__(self, base, key, insecure=False):
        self.base, self.key = base, key
        self.ctx = ssl._create_unverified_context() if insecure else None

    def call(self, method, path, body=None, key=None, headers=None):
        data = None if body is None else json.dumps(body).encode()
        req = urllib.request.Request(self.base + path, data=data, method=method)
        if (key or self.key):
            req.add_header("authorization", f"Bearer {key or self.key}")
        if data is not None:
            req.add_header("content-type", "application/json")
        for k, v in (headers or {}).items():
            req.add_header(k, v)
        try:
            with urllib.request.urlopen(req, timeout=30, context=self.ctx) as r:
                raw = r.read()
                return r.status, dict(r.headers), raw
        except urllib.error.HTTPError as e:
            return e.code, dict(e.headers), e.read()

    def json(self, method, path, body=None, key=None):
        st, _, raw = self.call(method, path, body, key)
        if st != 200:
            raise RuntimeError(f"{method} {path}: {st} {raw[:500]!r}")
        return json.loads(raw)


def rfc3339(t):
    return dt.datetime.fromtimestamp(t, dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")


class Server:
    def __init__(self, binary, data, extra=()):
        self.ports_file = os.path.join(data, "ports")
        if os.path.exists(self.ports_file):
            os.remove(self.ports_file)
        self.log = open(os.path.join(data, "hitchhiked.log"), "a")
        self.proc = subprocess.Popen(
            [binary, "--data-dir", data, "--grpc-listen", "127.0.0.1:0", "--http-listen",
             "127.0.0.1:0", "--ports-file", self.ports_file, "--solve-threads", "2",
             "--inbox-poll-s", "3600", *extra], stdout=self.log, stderr=self.log)
        for _ in range(300):
            if os.path.exists(self.ports_file):
                txt = open(self.ports_file).read().split()
                if len(txt) == 2:
                    self.grpc, self.http = int(txt[0]), int(txt[1])
                    return
            if self.proc.poll() is not None:
                raise RuntimeError("hitchhiked exited at start; see its log")
            time.sleep(0.05)
        raise RuntimeError("hitchhiked did not write its ports file")

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.proc.kill()
        self.log.close()


def setup_data(args, tmp, day0):
    data = os.path.join(tmp, "data")
    os.makedirs(data)
    synth = [args.hitchhike, "synth", "ocean", "--region", args.region, "--start", rfc3339(day0),
             "--days", "1", "--resolution-deg", str(args.resolution_deg), "--out-dir",
             os.path.join(tmp, "synth")]
    if args.bathymetry and os.path.exists(args.bathymetry):
        synth += ["--bathymetry", args.bathymetry]
    run(synth)
    files = []
    for root, _, names in os.walk(os.path.join(tmp, "synth", "forecasts")):
        files += [os.path.join(root, n) for n in names if n.endswith(".nc")]
    run([args.hitchhike, "ingest", "--data-dir", data, *sorted(files)])
    keys = {}
    for op in ("alpha", "beta"):
        keys[op] = run([args.hitchhike, "admin", "create-key", "--data-dir", data, "--operator",
                        op]).strip().split()[-1]
    return data, keys


def wait_ready(rest, names, key, timeout_s):
    t0 = time.time()
    pending = set(names)
    while pending and time.time() - t0 < timeout_s:
        for n in list(pending):
            m = rest.json("GET", f"/v1/{n}", key=key)
            if m.get("value_state") == "READY":
                pending.discard(n)
            elif m.get("value_state") == "FAILED":
                raise RuntimeError(f"{n} failed to solve: {m.get('value_error')}")
        time.sleep(0.3)
    if pending:
        raise RuntimeError(f"missions not READY after {timeout_s} s: {sorted(pending)}")


def populate(rest, keys, lon0, lat0, lon1, lat1, missions_per_op=2, vessels_per_mission=2,
             with_zone=True):
    """Missions, vessels and a zone; returns {op: {"missions": [...], "vessels": [...]}}."""
    out = {}
    now = time.time()
    clon, clat = (lon0 + lon1) / 2, (lat0 + lat1) / 2
    for oi, op in enumerate(("alpha", "beta")):
        k = keys[op]
        n_missions = missions_per_op if op == "alpha" else min(2, missions_per_op)
        missions, vessels = [], []
        zones = []
        if op == "alpha" and with_zone:
            # A small reef south-west of the centre, away from every target.
            z = [[clon - 0.6, clat - 0.6], [clon - 0.4, clat - 0.6], [clon - 0.4, clat - 0.4],
                 [clon - 0.6, clat - 0.4], [clon - 0.6, clat - 0.6]]
            rest.json("POST", f"/v1/operators/{op}/zones?zone_id=reef",
                      {"display_name": XSS_NAME,
                       "geometry": {"type": "Polygon", "coordinates": [z]}}, key=k)
            zones = [f"operators/{op}/zones/reef"]
        for mi in range(n_missions):
            mid = f"{op[0]}m{mi + 1}"
            # Targets on a small circle around the centre, different per operator.
            frac = (mi + 0.5) / n_missions
            tlon = clon + 0.5 * (frac - 0.5) + (0.3 if oi else 0)
            tlat = clat + 0.3 * (frac - 0.5) + (0.2 if oi else -0.1)
            body = {"mission_id": mid, "target": {"lon_deg": tlon, "lat_deg": tlat},
                    "target_radius_m": 15000, "u_max_mps": 0.5}
            if zones and mi == 0:
                body["zones"] = zones
            m = rest.json("POST", f"/v1/operators/{op}/missions", body, key=k)
            missions.append(m["name"])
            for vi in range(vessels_per_mission):
                vid = f"{op[0]}v{mi + 1}-{vi + 1}"
                v = rest.json("POST", f"/v1/operators/{op}/vessels",
                              {"vessel_id": vid, "mission": m["name"]}, key=k)
                ang = 2 * 3.14159 * (vi + 1) / (vessels_per_mission + 1)
                plon = tlon + 0.6 * math.cos(ang + mi)
                plat = tlat + 0.4 * math.sin(ang + mi)
                rest.json("POST", f"/v1/{v['name']}:reportPosition",
                          {"position": {"lon_deg": plon, "lat_deg": plat},
                           "time": rfc3339(now - 120 - 30 * vi), "sog_mps": 0.4}, key=k)
                vessels.append(v["name"])
        out[op] = {"missions": missions, "vessels": vessels}
    return out


def make_driver(artifacts):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    opts = webdriver.ChromeOptions()
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
              "--window-size=1280,900", "--ignore-certificate-errors", "--no-first-run",
              "--disable-extensions", "--disable-background-networking"):
        opts.add_argument(a)
    chromium = shutil.which("chromium") or "/usr/bin/chromium"
    opts.binary_location = chromium
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    service = Service(executable_path=shutil.which("chromedriver") or "/usr/bin/chromedriver",
                      log_output=os.path.join(artifacts, "chromedriver.log")) \
        if "log_output" in Service.__init__.__code__.co_varnames else \
        Service(executable_path=shutil.which("chromedriver") or "/usr/bin/chromedriver")
    return webdriver.Chrome(service=service, options=opts)


def wait_for(driver, js, timeout_s=20, what=""):
    t0 = time.time()
    last = None
    while time.time() - t0 < timeout_s:
        last = driver.execute_script(js)
        if last:
            return last
        time.sleep(0.1)
    raise RuntimeError(f"timed out ({timeout_s} s) waiting for {what or js}; last {last!r}")


def console_errors(driver):
    out = []
    for e in driver.get_log("browser"):
        if e.get("level") == "SEVERE":
            out.append(e.get("message", ""))
    return out


def sign_in(driver, key):
    from selenium.webdriver.common.by import By
    box = driver.find_element(By.ID, "key")
    box.clear()
    box.send_keys(key)
    driver.find_element(By.ID, "signin-button").click()


def browser_checks(args, driver, base, rest, keys, fleet, server):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys
    art = args.artifacts
    shot = lambda name: driver.save_screenshot(os.path.join(art, f"{name}.png"))

    # Security headers of the page itself.
    st, headers, body = rest.call("GET", "/", key="")
    h = {k.lower(): v for k, v in headers.items()}
    csp = h.get("content-security-policy", "")
    check(st == 200 and b"<script" in body, "GET / serves the page")
    check(csp != "" and "unsafe-inline" not in csp and "unsafe-eval" not in csp and
          "script-src 'self'" in csp, f"CSP without unsafe-inline: {csp}")
    check(h.get("x-content-type-options") == "nosniff", "X-Content-Type-Options: nosniff")
    check(h.get("referrer-policy") == "no-referrer", "Referrer-Policy: no-referrer")
    check(b"<script>" not in body.replace(b'<script src=', b'').replace(b'<script type=', b''),
          "no inline script in index.html")
    check("access-control-allow-origin" not in h, "no CORS header by default")

    # Wrong key.
    driver.get(base + "/")
    wait_for(driver, "return !document.getElementById('signin').hidden", what="sign-in form")
    shot("signin")
    sign_in(driver, "definitely-not-a-key")
    err = wait_for(driver, "return document.getElementById('signin-error').textContent",
                   what="wrong-key error")
    check("refused" in err, f"a wrong key shows an error: {err!r}")
    check(driver.execute_script("return sessionStorage.length") == 0,
          "a refused key is not stored")
    # The browser logs the refused call itself (401 of /v1/caller) as an error: that one, and
    # only that one, is expected here. Reading the log empties it.
    expected = console_errors(driver)
    check(all("/v1/caller" in e and "401" in e for e in expected),
          f"only the refused sign-in call in the console: {expected}")
    shot("signin-wrong-key")

    # Sign in as alpha.
    sign_in(driver, keys["alpha"])
    wait_for(driver, "return document.body.dataset.fleetDrawn === '1'", what="fleet drawn")
    check(keys["alpha"] not in driver.current_url, "the key is not in the URL")
    check(driver.execute_script("return localStorage.length") == 0, "nothing in localStorage")
    check(driver.execute_script("return sessionStorage.getItem('hitchhike.apiKey')") ==
          keys["alpha"], "the key is in sessionStorage")
    shown = set(driver.execute_script(
        "return [...document.querySelectorAll('#vessels tbody tr')].map(r => r.dataset.vessel)"))
    check(shown == set(fleet["alpha"]["vessels"]),
          f"the vessel list is alpha's own: {sorted(shown)}")
    missions_shown = set(driver.execute_script(
        "return [...document.querySelectorAll('#missions button')].map(b => b.dataset.mission)"))
    check(missions_shown == set(fleet["alpha"]["missions"]), "the mission list is alpha's own")
    text = driver.execute_script("return document.body.innerText")
    check(not any(n.split("/")[-1] in text for n in fleet["beta"]["vessels"] +
                  fleet["beta"]["missions"]), "no name of operator beta anywhere on the page")
    markers = driver.execute_script(
        "return document.querySelectorAll('path.vessel-marker').length")
    check(markers == len(fleet["alpha"]["vessels"]), f"{markers} vessel markers on the map")
    # Operator strings as text.
    zname = wait_for(driver, "return document.querySelector('#zones .zone-name') && "
                     "document.querySelector('#zones .zone-name').textContent", what="zone list")
    check(zname == XSS_NAME, "a zone display name with markup is rendered as text")
    check(driver.execute_script("return document.body.dataset.xss === undefined && "
                                "document.querySelectorAll('#zones img, #zones script').length"
                                " === 0"), "the markup did not run or become elements")
    shot("fleet")

    # A vessel's heading equals `hitchhike heading --vessel`'s.
    v1 = fleet["alpha"]["vessels"][0]
    # Clicked in the page (one step: the table may be redrawn by a poll between find and click).
    driver.execute_script(f"document.querySelector(\"button[data-vessel='{v1}']\").click()")
    page_heading = wait_for(driver, "const e = document.querySelector("
                            "'#vessel-detail [data-field=heading]'); return e && e.textContent",
                            what="vessel heading")
    cli = json.loads(run([args.hitchhike, "--server", f"127.0.0.1:{server.grpc}", "--api-key",
                          keys["alpha"], "heading", "--vessel", v1, "--json"]))
    want = f"{cli['heading_deg'] % 360:.1f}°"
    check(page_heading == want, f"vessel heading on the page {page_heading} == CLI {want}")
    shot("vessel")
    # A smaller copy for docs/dashboard.png (Chromium scales it: 60 %).
    import base64
    small = driver.execute_cdp_cmd("Page.captureScreenshot", {
        "format": "png", "clip": {"x": 0, "y": 0, "width": 1280, "height": 760, "scale": 0.6}})
    with open(os.path.join(art, "docs-vessel.png"), "wb") as f:
        f.write(base64.b64decode(small["data"]))

    # Mission panel: isochrones follow the start-time slider.
    driver.find_element(By.ID, "tab-mission").click()
    sig0 = wait_for(driver, "return document.body.dataset.isoSig", what="isochrones drawn")
    n_iso = driver.execute_script("return document.querySelectorAll('path.isochrone').length")
    check(n_iso > 0, f"{n_iso} isochrone paths drawn")
    samples = driver.execute_script("return document.getElementById('ttr-chart').dataset.samples")
    check(samples is not None and int(samples) > 1, f"TTR chart with {samples} starts")
    rows = driver.execute_script("return document.querySelectorAll('#schedule tbody tr').length")
    check(rows > 0, f"heading schedule with {rows} steps")
    shot("mission")
    slider = driver.find_element(By.ID, "iso-slider")
    lo, hi, val = (float(slider.get_attribute(a)) for a in ("min", "max", "value"))
    # Keyboard: the slider is reachable and moves by its 1 h step per key press: 12 h on.
    slider.send_keys(*([Keys.ARROW_RIGHT if val < hi - 12 * 3600 else Keys.ARROW_LEFT] * 12))
    sig1 = wait_for(driver, f"const s = document.body.dataset.isoSig; return s !== '{sig0}' && s",
                    what="isochrones after the slider moved")
    moved = float(slider.get_attribute("value"))
    check(sig1 != sig0 and abs(moved - val) == 12 * 3600,
          f"moving the slider 12 h ({val:.0f} -> {moved:.0f} in {lo:.0f}..{hi:.0f}) changed the"
          " isochrones")
    n_iso2 = driver.execute_script("return Number(document.body.dataset.isoCount)")
    check(n_iso2 > 0, f"{n_iso2} isochrones 12 h later")
    shot("mission-slider")

    # Currents.
    driver.find_element(By.ID, "tab-currents").click()
    arrows = wait_for(driver, "return Number(document.body.dataset.currentArrows || 0)",
                      what="current arrows")
    check(arrows > 0, f"{arrows} current arrows from the strided endpoint")
    land = driver.execute_script("return Number(document.body.dataset.landPolygons || -1)")
    check(land > 0, f"land/obstacle outline with {land} polygons (the zone at least)")
    shot("currents")

    # The regional risk overlay: the server computes the map after the solve (it may still be
    # running: the page then says so, and asking again later draws it).
    toggle = driver.find_element(By.ID, "show-risk-map")
    note = ""
    deadline = time.time() + 60
    while time.time() < deadline:
        driver.execute_script("delete document.body.dataset.riskMapSegments")
        if toggle.is_selected():
            toggle.click()
        toggle.click()
        wait_for(driver, "return document.body.dataset.riskMapSegments !== undefined",
                 what="the risk overlay's answer")
        note = driver.find_element(By.ID, "risk-map-note").text
        if "members" in note:
            break
        time.sleep(1)
    check("members" in note, f"the risk overlay drew the mission's map: {note!r}")
    segments = driver.execute_script("return Number(document.body.dataset.riskMapSegments)")
    drawn = driver.execute_script("return document.querySelectorAll('path.risk-contour').length")
    check(segments == 0 or drawn > 0, f"{segments} risk contour segments, {drawn} paths drawn")
    shot("risk-map")

    # What-if: pick two starts on the map, run, watch the progress reach 100 %, tracks drawn.
    driver.find_element(By.ID, "tab-whatif").click()
    driver.find_element(By.ID, "wi-pick").click()
    # Click near the first vessel's marker (it is in the water and on the grid).
    marker = driver.find_elements(By.CSS_SELECTOR, "path.vessel-marker")[0]
    for dx in (12, -12):
        ActionChains(driver).move_to_element_with_offset(marker, dx, 10).click().perform()
    n_starts = driver.execute_script(
        "return document.querySelectorAll('path.whatif-start').length")
    check(n_starts == 2, f"{n_starts} what-if starts picked on the map")
    driver.find_element(By.ID, "wi-run").click()
    wait_for(driver, "return document.getElementById('wi-progress').dataset.percent === '100'",
             timeout_s=60, what="what-if progress 100 %")
    tracks = wait_for(driver, "return Number(document.body.dataset.whatifTracks || 0)",
                      what="what-if tracks")
    check(tracks == 2, f"{tracks} what-if tracks drawn")
    paths = driver.execute_script("return document.querySelectorAll('path.whatif-track').length")
    check(paths == 2, f"{paths} track paths on the map, coloured by status")
    listed = wait_for(driver, "return document.querySelectorAll('#wi-list li[data-operation]')"
                      ".length", what="what-if list")
    check(listed >= 1, f"{listed} what-if(s) listed")
    shot("whatif")
    # A long what-if (2 starts x 32 members, the default limits) is listed with "cancel", and
    # cancelling it works.
    members = driver.find_element(By.ID, "wi-members")
    members.clear()
    members.send_keys("32")
    driver.find_element(By.ID, "wi-run").click()
    wait_for(driver, "return [...document.querySelectorAll('#wi-list li button')]"
             ".some(b => b.textContent === 'cancel')", what="a cancel button")
    driver.execute_script("[...document.querySelectorAll('#wi-list li button')]"
                          ".find(b => b.textContent === 'cancel').click()")
    state = wait_for(driver, "const li = [...document.querySelectorAll('#wi-list li')]"
                     ".find(l => l.textContent.includes('CANCELLED')); return li && li.textContent",
                     timeout_s=30, what="a cancelled what-if in the list")
    check("CANCELLED" in state, f"the what-if was cancelled from the page: {state!r}")

    errs = console_errors(driver)
    check(not errs, f"no console errors: {errs}")


def perf_checks(args, driver, base, keys):
    """Loads the signed-in page `args.perf_loads` times; returns the figures."""
    driver.get(base + "/")
    wait_for(driver, "return !document.getElementById('signin').hidden", what="sign-in")
    sign_in(driver, keys["alpha"])
    wait_for(driver, "return document.body.dataset.fleetDrawn === '1'", 30, "fleet drawn")
    fleet_ms, fcp_ms, weights = [], [], []
    for _ in range(args.perf_loads):
        driver.get(base + "/")  # sessionStorage keeps the key: straight to the fleet
        wait_for(driver, "return document.body.dataset.fleetDrawn === '1'", 30, "fleet drawn")
        t = driver.execute_script(
            "const m = performance.getEntriesByName('hh-fleet-drawn')[0];"
            "const p = performance.getEntriesByName('first-contentful-paint')[0];"
            "return [m ? m.startTime : -1, p ? p.startTime : -1]")
        fleet_ms.append(t[0])
        fcp_ms.append(t[1])
    # Page weight with an empty cache: every asset transferred, gzipped.
    driver.execute_cdp_cmd("Network.enable", {})
    driver.execute_cdp_cmd("Network.clearBrowserCache", {})
    driver.get(base + "/")
    wait_for(driver, "return document.body.dataset.fleetDrawn === '1'", 30, "fleet drawn")
    w = driver.execute_script(
        "const n = performance.getEntriesByType('navigation')[0];"
        "const r = performance.getEntriesByType('resource');"
        "const stat = r.filter(e => !e.name.includes('/v1/'));"
        "const api = r.filter(e => e.name.includes('/v1/'));"
        "return [n.transferSize + stat.reduce((a, e) => a + e.transferSize, 0),"
        "        api.reduce((a, e) => a + e.transferSize, 0), stat.length + 1]")
    return {"fleet_drawn_ms": fleet_ms, "first_contentful_paint_ms": fcp_ms,
            "page_bytes": w[0], "api_bytes_first_load": w[1], "page_files": w[2]}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--hitchhiked", required=True)
    ap.add_argument("--hitchhike", required=True)
    ap.add_argument("--artifacts", required=True)
    ap.add_argument("--bathymetry", default="")
    ap.add_argument("--region", default="-90,27.5,-87,30.5")
    ap.add_argument("--resolution-deg", type=float, default=0.1)
    ap.add_argument("--skip", default="", help="skip with this reason (exit 77)")
    ap.add_argument("--perf", action="store_true",
                    help="bench mode: 50 missions, 200 vessels, paint times and page weight")
    ap.add_argument("--perf-loads", type=int, default=5)
    ap.add_argument("--keep", action="store_true", help="keep the data directory")
    args = ap.parse_args()
    if args.skip:
        print(f"SKIP: {args.skip}")
        return SKIP
    try:
        import selenium  # noqa: F401
    except ImportError:
        print("FAIL: python3-selenium is not installed (scripts/setup.sh installs it)")
        return 1
    if not shutil.which("chromium") or not shutil.which("chromedriver"):
        print("FAIL: chromium and chromium-driver are needed (scripts/setup.sh installs them)")
        return 1
    os.makedirs(args.artifacts, exist_ok=True)
    t_start = time.time()
    tmp = tempfile.mkdtemp(prefix="hh-dashboard-")
    day0 = int(time.time() // 86400 * 86400)
    server = driver = None
    lon0, lat0, lon1, lat1 = (float(x) for x in args.region.split(","))
    try:
        data, keys = setup_data(args, tmp, day0)
        # Bench mode reports 200 fixes at once: above the default vessel-poll rate of one key.
        server = Server(args.hitchhiked, data,
                        ["--rate-vessel-per-s", "1000", "--rate-vessel-burst", "1000"]
                        if args.perf else [])
        base = f"http://127.0.0.1:{server.http}"
        rest = Rest(base, "")
        if args.perf:
            fleet = populate(rest, keys, lon0, lat0, lon1, lat1, missions_per_op=50,
                             vessels_per_mission=4, with_zone=False)
            names = fleet["alpha"]["missions"]
            wait_ready(rest, names, keys["alpha"], 900)
        else:
            fleet = populate(rest, keys, lon0, lat0, lon1, lat1)
            wait_ready(rest, fleet["alpha"]["missions"], keys["alpha"], 120)
            wait_ready(rest, fleet["beta"]["missions"], keys["beta"], 120)
        print(f"setup done in {time.time() - t_start:.1f} s")
        driver = make_driver(args.artifacts)
        driver.set_window_size(1280, 900)
        if args.perf:
            figures = perf_checks(args, driver, base, keys)
            figures["missions"] = len(fleet["alpha"]["missions"])
            figures["vessels"] = len(fleet["alpha"]["vessels"])
            figures["fleet_drawn_ms_median"] = statistics.median(figures["fleet_drawn_ms"])
            figures["first_contentful_paint_ms_median"] = statistics.median(
                figures["first_contentful_paint_ms"])
            print(json.dumps(figures, indent=1))
            with open(os.path.join(args.artifacts, "perf.json"), "w") as f:
                json.dump(figures, f, indent=1)
            check(figures["page_bytes"] <= 500 * 1024,
                  f"page weight {figures['page_bytes']} B <= 500 kB gzipped")
        else:
            browser_checks(args, driver, base, rest, keys, fleet, server)
            # Page weight (deterministic: the embedded files, gzipped).
            w = driver.execute_script(
                "const n = performance.getEntriesByType('navigation')[0];"
                "return n.transferSize + performance.getEntriesByType('resource')"
                ".filter(e => !e.name.includes('/v1/')).reduce((a, e) => a + e.encodedBodySize, 0)")
            check(0 < w <= 500 * 1024, f"page weight {w} B <= 500 kB gzipped")
            # Tablet width: the panel stacks under the map, both visible.
            driver.set_window_size(800, 1100)
            driver.find_element("id", "tab-fleet").click()
            time.sleep(0.3)
            cols = driver.execute_script(
                "return getComputedStyle(document.getElementById('app')).gridTemplateColumns")
            check(len(cols.split()) == 1, f"tablet width: one column ({cols})")
            driver.save_screenshot(os.path.join(args.artifacts, "tablet.png"))
            driver.set_window_size(1280, 900)
            # The same page over the server's TLS. Leave the plain page first, so that none of its
            # polls (a what-if's operation, the fleet) is still in flight when the server stops,
            # and drain the console log: only the TLS page's own errors count below.
            driver.get("about:blank")
            console_errors(driver)
            server.stop()
            cert, key = os.path.join(tmp, "cert.pem"), os.path.join(tmp, "key.pem")
            run(["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-keyout", key,
                 "-out", cert, "-days", "1", "-subj", "/CN=127.0.0.1"])
            # Over TLS, and with every forecast stale (older than 0.36 s): the page must say so.
            server = Server(args.hitchhiked, data, ["--tls-cert", cert, "--tls-key", key,
                                                    "--stale-after-hours", "0.0001"])
            tls_base = f"https://127.0.0.1:{server.http}"
            driver.get(tls_base + "/")
            wait_for(driver, "return !document.getElementById('signin').hidden", what="TLS page")
            sign_in(driver, keys["alpha"])
            wait_for(driver, "return document.body.dataset.fleetDrawn === '1'", 30,
                     "fleet drawn over TLS")
            rows = driver.execute_script("return document.querySelectorAll('#vessels tbody tr')"
                                         ".length")
            check(rows == len(fleet["alpha"]["vessels"]), f"over TLS: {rows} vessels listed")
            driver.save_screenshot(os.path.join(args.artifacts, "tls.png"))
            errs = console_errors(driver)
            check(not errs, f"no console errors over TLS: {errs}")
            banner = wait_for(driver, "const b = document.getElementById('banner');"
                              "return !b.hidden && b.textContent.includes('Stale forecast') &&"
                              " b.textContent", what="stale-forecast banner")
            check("Stale forecast" in banner, f"a stale forecast is shown: {banner!r}")
            driver.save_screenshot(os.path.join(args.artifacts, "stale.png"))
            # The server goes away: the page says so and keeps trying.
            server.stop()
            banner = wait_for(driver, "const b = document.getElementById('banner');"
                              "return b.textContent.includes('Cannot reach the server') &&"
                              " b.textContent", timeout_s=20, what="server-down banner")
            check("Cannot reach" in banner, f"a server that is down is shown: {banner!r}")
            check(driver.execute_script("return document.getElementById('conn').textContent")
                  == "offline", "the connection badge says offline")
            driver.save_screenshot(os.path.join(args.artifacts, "server-down.png"))
    except Exception as e:  # noqa: BLE001
        print(f"FAIL: {type(e).__name__}: {e}")
        failures.append(str(e))
        if driver is not None:
            try:
                driver.save_screenshot(os.path.join(args.artifacts, "failure.png"))
                print("console:", console_errors(driver))
            except Exception:  # noqa: BLE001
                pass
    finally:
        if driver is not None:
            driver.quit()
        if server is not None:
            server.stop()
        if failures and os.path.exists(os.path.join(tmp, "data", "hitchhiked.log")):
            shutil.copy(os.path.join(tmp, "data", "hitchhiked.log"), args.artifacts)
        if not args.keep:
            shutil.rmtree(tmp, ignore_errors=True)
    print(f"{'FAILED' if failures else 'passed'} in {time.time() - t_start:.1f} s; "
          f"screenshots in {args.artifacts}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
