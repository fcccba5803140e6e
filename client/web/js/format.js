// Pure formatting and colour helpers of the dashboard (no DOM, no network): units (km, km/h, h),
// times (UTC with the viewer's local offset), durations, ETAs, and the colour scales of the map.
// Tested by test/format.test.js with Node's built-in runner.

export const KMH_PER_MPS = 3.6;

function finite(x) {
  return typeof x === 'number' && Number.isFinite(x);
}

// "3.6 km/h" from m/s (one decimal); "–" when unknown or negative (not reported).
export function formatSpeed(mps) {
  if (!finite(mps) || mps < 0) return '–';
  return `${(mps * KMH_PER_MPS).toFixed(1)} km/h`;
}

// "12.3 km" (one decimal below 100 km, none above); "850 m" under 1 km.
export function formatDistance(m) {
  if (!finite(m) || m < 0) return '–';
  if (m < 1000) return `${Math.round(m)} m`;
  const km = m / 1000;
  return km < 100 ? `${km.toFixed(1)} km` : `${Math.round(km)} km`;
}

// Durations: "45 min", "3 h 20 min", "2 d 4 h"; "0 min" for 0; "–" when unknown.
export function formatDuration(s) {
  if (!finite(s) || s < 0) return '–';
  const min = Math.round(s / 60);
  if (min < 60) return `${min} min`;
  const h = Math.floor(min / 60);
  if (h < 48) {
    const m = min - h * 60;
    return m === 0 ? `${h} h` : `${h} h ${m} min`;
  }
  const d = Math.floor(h / 24);
  const rh = h - d * 24;
  return rh === 0 ? `${d} d` : `${d} d ${rh} h`;
}

// Age of a report: "just now" under a minute, else "<duration> ago".
export function formatAge(s) {
  if (!finite(s)) return '–';
  if (s < 60) return 'just now';
  return `${formatDuration(s)} ago`;
}

function pad(n) {
  return String(n).padStart(2, '0');
}

// "UTC+01:00", "UTC−05:30", "UTC±00:00" from a getTimezoneOffset()-style value (minutes WEST of
// UTC, so UTC+1 is -60).
export function formatOffset(tzOffsetMin) {
  const east = -tzOffsetMin;
  if (east === 0) return 'UTC±00:00';
  const sign = east > 0 ? '+' : '−';
  const a = Math.abs(east);
  return `UTC${sign}${pad(Math.floor(a / 60))}:${pad(a % 60)}`;
}

// "2026-12-18 17:23 UTC" from unix milliseconds.
export function formatUtc(ms) {
  if (!finite(ms)) return '–';
  const d = new Date(ms);
  return `${d.getUTCFullYear()}-${pad(d.getUTCMonth() + 1)}-${pad(d.getUTCDate())} ` +
      `${pad(d.getUTCHours())}:${pad(d.getUTCMinutes())} UTC`;
}

// The same instant as local wall-clock time "18:23" (with "+1 d"/"−1 d" when the local date
// differs from the UTC date), for a viewer whose getTimezoneOffset() is tzOffsetMin.
export function formatLocalClock(ms, tzOffsetMin) {
  if (!finite(ms)) return '–';
  const localMs = ms - tzOffsetMin * 60000;
  const l = new Date(localMs);
  const u = new Date(ms);
  const dayDiff = Math.round(
      (Date.UTC(l.getUTCFullYear(), l.getUTCMonth(), l.getUTCDate()) -
       Date.UTC(u.getUTCFullYear(), u.getUTCMonth(), u.getUTCDate())) / 86400000);
  const day = dayDiff === 0 ? '' : dayDiff > 0 ? ` +${dayDiff} d` : ` −${-dayDiff} d`;
  return `${pad(l.getUTCHours())}:${pad(l.getUTCMinutes())}${day}`;
}

// "2026-12-18 17:23 UTC (18:23 UTC+01:00)"; the local part is left out when the offset is 0.
export function formatTime(ms, tzOffsetMin) {
  if (!finite(ms)) return '–';
  if (tzOffsetMin === 0) return formatUtc(ms);
  return `${formatUtc(ms)} (${formatLocalClock(ms, tzOffsetMin)} ${formatOffset(tzOffsetMin)})`;
}

// Unix ms from an RFC 3339 string as the API prints it; NaN when absent or malformed.
export function parseRfc3339(s) {
  if (typeof s !== 'string' || s === '') return NaN;
  if (!/^\d{4}-\d{2}-\d{2}T\d{2}:\d{2}:\d{2}(\.\d+)?(Z|[+-]\d{2}:\d{2})$/.test(s)) return NaN;
  return Date.parse(s);
}

// RFC 3339 UTC with whole seconds ("2026-12-18T17:23:00Z"), as requests carry times.
export function toRfc3339(ms) {
  return new Date(Math.round(ms / 1000) * 1000).toISOString().replace('.000Z', 'Z');
}

// ETA of a plan: "in 3 h 20 min · 2026-12-18 20:43 UTC (...)", "unreachable", "arrived".
export function formatEta(plan, nowMs, tzOffsetMin) {
  if (!plan || plan.reachable === false) return 'unreachable';
  if (plan.in_target) return 'arrived (in the target)';
  const ttr = plan.ttr_s;
  if (!finite(ttr) || ttr <= 0) return 'unreachable';
  const fixMs = finite(plan.from_ms) ? plan.from_ms : nowMs;
  const eta = fixMs + ttr * 1000;
  const left = (eta - nowMs) / 1000;
  const when = formatTime(eta, tzOffsetMin);
  if (left < 0) return `due ${formatDuration(-left)} ago · ${when}`;
  return `in ${formatDuration(left)} · ${when}`;
}

// Heading "123.4°" (one decimal, clockwise from true north in [0, 360)).
export function formatHeading(deg) {
  if (!finite(deg)) return '–';
  let d = deg % 360;
  if (d < 0) d += 360;
  return `${d.toFixed(1)}°`;
}

export function formatPercent(fraction) {
  if (!finite(fraction)) return '–';
  return `${Math.round(fraction * 100)} %`;
}

export function formatLonLat(lon, lat) {
  if (!finite(lon) || !finite(lat)) return '–';
  const ns = lat >= 0 ? 'N' : 'S';
  let l = lon;
  if (l > 180) l -= 360;
  const ew = l >= 0 ? 'E' : 'W';
  return `${Math.abs(lat).toFixed(3)}° ${ns}, ${Math.abs(l).toFixed(3)}° ${ew}`;
}

// ---- Colour scales ----

// Viridis-like ramp (perceptually ordered, colour-blind safe): 0 -> dark purple, 1 -> yellow.
const RAMP = [
  [68, 1, 84], [72, 40, 120], [62, 74, 137], [49, 104, 142], [38, 130, 142],
  [31, 158, 137], [53, 183, 121], [110, 206, 88], [181, 222, 43], [253, 231, 37],
];

function hex2(n) {
  return Math.round(n).toString(16).padStart(2, '0');
}

// The ramp at t in [0, 1] (clamped; NaN -> grey), as "#rrggbb", linear between stops.
export function rampColour(t) {
  if (!finite(t)) return '#808080';
  const x = Math.min(1, Math.max(0, t)) * (RAMP.length - 1);
  const i = Math.min(RAMP.length - 2, Math.floor(x));
  const w = x - i;
  const c = RAMP[i].map((v, k) => v + (RAMP[i + 1][k] - v) * w);
  return `#${hex2(c[0])}${hex2(c[1])}${hex2(c[2])}`;
}

// Isochrone colour: early (near 0 h) bright, late dark, on [0, maxHours].
export function ttrColour(hours, maxHours) {
  if (!finite(hours) || !(maxHours > 0)) return '#808080';
  return rampColour(1 - hours / maxHours);
}

// Current speed colour on [0, maxMps].
export function speedColour(mps, maxMps) {
  if (!finite(mps) || !(maxMps > 0)) return '#808080';
  return rampColour(mps / maxMps);
}

// The bin (0..n-1) of a speed on [0, maxMps], for drawing arrows in a few colours.
export function speedBin(mps, maxMps, n) {
  if (!(maxMps > 0) || !finite(mps)) return 0;
  return Math.min(n - 1, Math.max(0, Math.floor((mps / maxMps) * n)));
}

export const STATUS_COLOURS = Object.freeze({
  'success': '#1a9850',
  'timeout': '#f39c12',
  'stranded': '#d73027',
  'out-of-domain': '#7f3c8d',
});

export function statusColour(status) {
  return STATUS_COLOURS[status] || '#808080';
}

export const RISK_LEVELS = Object.freeze({
  LOW: {label: 'low', colour: '#1a9850'},
  ELEVATED: {label: 'elevated', colour: '#f39c12'},
  HIGH: {label: 'high', colour: '#d73027'},
});

export function riskBadge(level) {
  return RISK_LEVELS[level] || {label: 'not assessed', colour: '#808080'};
}

// Colour of a stranding-probability contour: the risk badges' scale, by the level it is at or
// above (0.5 and up high, 0.05 and up elevated, below that low); grey for no number.
export function riskContourColour(p) {
  if (!finite(p)) return '#808080';
  if (p >= 0.5) return RISK_LEVELS.HIGH.colour;
  if (p >= 0.05) return RISK_LEVELS.ELEVATED.colour;
  return RISK_LEVELS.LOW.colour;
}

// Arrow of a current (u east, v north, m/s) at (lon, lat): the segment [start, tip] and the two
// barbs, in lon/lat degrees, for a length of `degPerMps` degrees of latitude per m/s.
export function arrowLines(lon, lat, u, v, degPerMps) {
  const c = Math.cos((lat * Math.PI) / 180) || 1e-6;
  const dx = (u * degPerMps) / c;
  const dy = v * degPerMps;
  const tip = [lat + dy, lon + dx];
  const ang = Math.atan2(dy, dx * c);
  const len = Math.hypot(dx * c, dy) * 0.35;
  const barb = (a) => [tip[0] - len * Math.sin(a), tip[1] - (len * Math.cos(a)) / c];
  return [[[lat, lon], tip], [barb(ang + 0.5), tip, barb(ang - 0.5)]];
}

// A point `km` away along `bearingDeg` (clockwise from north), flat-earth (for short arrows).
export function offsetPoint(lon, lat, bearingDeg, km) {
  const b = (bearingDeg * Math.PI) / 180;
  const dLat = (km * Math.cos(b)) / 111.195;
  const dLon = (km * Math.sin(b)) / (111.195 * (Math.cos((lat * Math.PI) / 180) || 1e-6));
  return [lat + dLat, lon + dLon];
}
