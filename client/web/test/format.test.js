// Unit tests of the dashboard's own logic (js/format.js, js/api.js): units, times and time zones,
// ETAs, colour scales. Run by ctest: node --test client/web/test/ (Node 18 or newer).
import assert from 'node:assert/strict';
import {test} from 'node:test';

import {ApiError, errorFromResponse} from '../js/api.js';
import * as f from '../js/format.js';

const T = Date.UTC(2026, 11, 18, 17, 23, 0);  // 2026-12-18T17:23:00Z

test('speeds are km/h with one decimal (1 m/s = 3.6 km/h)', () => {
  assert.equal(f.formatSpeed(1), '3.6 km/h');
  assert.equal(f.formatSpeed(0.5), '1.8 km/h');
  assert.equal(f.formatSpeed(0), '0.0 km/h');
  assert.equal(f.formatSpeed(-1), '–');  // not reported
  assert.equal(f.formatSpeed(NaN), '–');
  assert.equal(f.formatSpeed(undefined), '–');
});

test('distances: metres under 1 km, km with one decimal under 100 km, whole km above', () => {
  assert.equal(f.formatDistance(850), '850 m');
  assert.equal(f.formatDistance(12345), '12.3 km');
  assert.equal(f.formatDistance(250000), '250 km');
  assert.equal(f.formatDistance(-5), '–');
});

test('durations round to minutes and switch to days from 48 h', () => {
  assert.equal(f.formatDuration(0), '0 min');
  assert.equal(f.formatDuration(45 * 60), '45 min');
  assert.equal(f.formatDuration(3600), '1 h');
  assert.equal(f.formatDuration(3 * 3600 + 20 * 60), '3 h 20 min');
  assert.equal(f.formatDuration(47 * 3600 + 59 * 60), '47 h 59 min');
  assert.equal(f.formatDuration(52 * 3600), '2 d 4 h');
  assert.equal(f.formatDuration(72 * 3600), '3 d');
  assert.equal(f.formatDuration(-1), '–');
  assert.equal(f.formatAge(30), 'just now');
  assert.equal(f.formatAge(600), '10 min ago');
});

test('UTC offsets follow getTimezoneOffset (minutes west of UTC)', () => {
  assert.equal(f.formatOffset(-60), 'UTC+01:00');
  assert.equal(f.formatOffset(300), 'UTC−05:00');
  assert.equal(f.formatOffset(-330), 'UTC+05:30');  // India
  assert.equal(f.formatOffset(0), 'UTC±00:00');
});

test('times are UTC with the local wall clock and offset beside', () => {
  assert.equal(f.formatUtc(T), '2026-12-18 17:23 UTC');
  assert.equal(f.formatTime(T, 0), '2026-12-18 17:23 UTC');
  assert.equal(f.formatTime(T, -60), '2026-12-18 17:23 UTC (18:23 UTC+01:00)');
  assert.equal(f.formatTime(T, 300), '2026-12-18 17:23 UTC (12:23 UTC−05:00)');
  // Across midnight: Tokyo (UTC+9) is on the next day, Honolulu (UTC−10) on the same.
  assert.equal(f.formatLocalClock(T, -540), '02:23 +1 d');
  assert.equal(f.formatLocalClock(Date.UTC(2026, 11, 18, 5, 0, 0), 600), '19:00 −1 d');
});

test('RFC 3339 parse and print round-trip; malformed input is NaN', () => {
  assert.equal(f.parseRfc3339('2026-12-18T17:23:00Z'), T);
  assert.equal(f.parseRfc3339('2026-12-18T18:23:00+01:00'), T);
  assert.equal(f.parseRfc3339('2026-12-18T17:23:00.500Z'), T + 500);
  assert.ok(Number.isNaN(f.parseRfc3339('yesterday')));
  assert.ok(Number.isNaN(f.parseRfc3339('')));
  assert.ok(Number.isNaN(f.parseRfc3339(undefined)));
  assert.equal(f.toRfc3339(T + 400), '2026-12-18T17:23:00Z');
});

test('ETA is the fix time plus the time to reach, shown as a countdown and a UTC time', () => {
  const plan = {reachable: true, ttr_s: 5 * 3600, from_ms: T};
  // One hour after the fix: four hours left, arrival 22:23 UTC.
  assert.equal(f.formatEta(plan, T + 3600e3, 0), 'in 4 h · 2026-12-18 22:23 UTC');
  assert.equal(f.formatEta(plan, T + 6 * 3600e3, 0), 'due 1 h ago · 2026-12-18 22:23 UTC');
  assert.equal(f.formatEta({reachable: false, ttr_s: 0}, T, 0), 'unreachable');
  assert.equal(f.formatEta({reachable: true, in_target: true}, T, 0), 'arrived (in the target)');
  assert.equal(f.formatEta(null, T, 0), 'unreachable');
});

test('headings are normalised to [0, 360) with one decimal', () => {
  assert.equal(f.formatHeading(90), '90.0°');
  assert.equal(f.formatHeading(-90), '270.0°');
  assert.equal(f.formatHeading(360), '0.0°');
  assert.equal(f.formatHeading(123.456), '123.5°');
});

test('positions print hemispheres; longitudes past 180 wrap to the west', () => {
  assert.equal(f.formatLonLat(-70.5, 41.25), '41.250° N, 70.500° W');
  assert.equal(f.formatLonLat(290, -10), '10.000° S, 70.000° W');
});

test('the colour ramp runs from its first to its last stop, clamped, grey for NaN', () => {
  assert.equal(f.rampColour(0), '#440154');
  assert.equal(f.rampColour(1), '#fde725');
  assert.equal(f.rampColour(-3), '#440154');
  assert.equal(f.rampColour(7), '#fde725');
  assert.equal(f.rampColour(NaN), '#808080');
  // Half-way between stops 4 (38,130,142) and 5 (31,158,137), t = 4.5 / 9: (34.5, 144, 139.5),
  // rounded half up to (35, 144, 140) = #23908c.
  assert.equal(f.rampColour(0.5), '#23908c');
  // Isochrones: the earliest is the brightest, the last the darkest.
  assert.equal(f.ttrColour(0, 24), '#fde725');
  assert.equal(f.ttrColour(24, 24), '#440154');
  assert.equal(f.ttrColour(5, 0), '#808080');
});

test('speed bins split [0, max] evenly and clamp', () => {
  assert.equal(f.speedBin(0, 1, 5), 0);
  assert.equal(f.speedBin(0.19, 1, 5), 0);
  assert.equal(f.speedBin(0.21, 1, 5), 1);
  assert.equal(f.speedBin(1, 1, 5), 4);
  assert.equal(f.speedBin(9, 1, 5), 4);
  assert.equal(f.speedBin(0.5, 0, 5), 0);
});

test('what-if statuses and risk levels have distinct colours and a fallback', () => {
  const cs = Object.values(f.STATUS_COLOURS);
  assert.equal(new Set(cs).size, cs.length);
  assert.equal(f.statusColour('stranded'), '#d73027');
  assert.equal(f.statusColour('bogus'), '#808080');
  assert.equal(f.riskBadge('HIGH').label, 'high');
  assert.equal(f.riskBadge(undefined).label, 'not assessed');
});

test('a current arrow points along (u, v) with a length proportional to the speed', () => {
  // 1 m/s east at the equator, 0.1 degree per m/s: tip 0.1 degree east.
  const [shaft] = f.arrowLines(10, 0, 1, 0, 0.1);
  assert.deepEqual(shaft[0], [0, 10]);
  assert.ok(Math.abs(shaft[1][0] - 0) < 1e-12);
  assert.ok(Math.abs(shaft[1][1] - 10.1) < 1e-12);
  // North at 60° N: latitude grows by 0.1, longitude unchanged.
  const [north] = f.arrowLines(0, 60, 0, 1, 0.1);
  assert.ok(Math.abs(north[1][0] - 60.1) < 1e-12);
  assert.ok(Math.abs(north[1][1]) < 1e-12);
  // East at 60° N: the longitude step doubles (cos 60° = 1/2).
  const [east] = f.arrowLines(0, 60, 1, 0, 0.1);
  assert.ok(Math.abs(east[1][1] - 0.2) < 1e-9);
});

test('a heading arrow of 111.195 km due east at the equator spans one degree', () => {
  const [lat, lon] = f.offsetPoint(0, 0, 90, 111.195);
  assert.ok(Math.abs(lat) < 1e-9);
  assert.ok(Math.abs(lon - 1) < 1e-9);
});

test('API errors: 401 is an auth error, 5xx a server one, the AIP-193 message is kept', () => {
  const e = errorFromResponse(401, {error: {code: 401, message: 'unknown API key',
    details: [{reason: 'UNKNOWN_KEY'}]}});
  assert.ok(e instanceof ApiError);
  assert.equal(e.kind, 'auth');
  assert.equal(e.message, 'unknown API key');
  assert.equal(e.reason, 'UNKNOWN_KEY');
  assert.equal(errorFromResponse(503, null).kind, 'server');
  assert.equal(errorFromResponse(503, null).message, 'HTTP 503');
  assert.equal(errorFromResponse(403, {error: {message: 'permission denied'}}).kind, 'client');
});

test('risk contours take the badges\' colours by level', () => {
  assert.equal(f.riskContourColour(0.5), f.RISK_LEVELS.HIGH.colour);
  assert.equal(f.riskContourColour(0.2), f.RISK_LEVELS.ELEVATED.colour);
  assert.equal(f.riskContourColour(0.05), f.RISK_LEVELS.ELEVATED.colour);
  assert.equal(f.riskContourColour(0.01), f.RISK_LEVELS.LOW.colour);
  assert.equal(f.riskContourColour(NaN), '#808080');
  assert.equal(f.formatPercent(0.01), '1 %');
  assert.equal(f.formatPercent(0.2), '20 %');
});
