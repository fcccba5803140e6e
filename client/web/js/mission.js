// The mission panel: value state and provenance, TTR isochrones (ExportValue GeoJSON) with a
// start-time slider, the TTR-against-start-time chart (GetTimeToReach) and the selected vessel's
// heading schedule; also the land outline of the mission (GET .../missions/*:land).
import {decodeBase64Utf8} from './api.js';
import {$, clear, definitionList, el, missionByName, now, safely, shortName, state, svg,
  tooltipNode, tz} from './core.js';
import {loadCurrents} from './currents.js';
import * as f from './format.js';
import {listWhatIfs} from './whatif.js';

export function renderMissionState(m) {
  const d = $('mission-state');
  clear(d);
  if (!m) return;
  const p = m.value_provenance || {};
  const issue = f.parseRfc3339(p.forecast_issue_time);
  const rows = [
    ['Mission', m.name, 'name'],
    ['Target', `${f.formatLonLat(m.target.lon_deg, m.target.lat_deg)}, radius ` +
        `${f.formatDistance(m.target_radius_m)}`, 'target'],
    ['Vessel speed', f.formatSpeed(m.u_max_mps), 'speed'],
    ['Value state', `${m.value_state}${m.value_version ? ` (version ${m.value_version})` : ''}`,
      'value-state'],
  ];
  if (m.value_error) rows.push(['Error', m.value_error, 'error']);
  if (m.value_state === 'READY') {
    rows.push(['Forecast', p.forecast_id, 'forecast']);
    rows.push(['Issued', f.formatTime(issue, tz()), 'issue']);
    rows.push(['Forecast age', f.formatDuration((now() - issue) / 1000), 'forecast-age']);
    rows.push(['Computed', f.formatTime(f.parseRfc3339(p.computed_time), tz()), 'computed']);
    rows.push(['Stale', p.stale ? `yes: ${p.stale_reason}` : 'no', 'stale']);
    rows.push(['Obstacles', p.obstacles || m.obstacles || 'land', 'obstacles']);
    rows.push(['Planning grid', p.planning_grid || '–', 'grid']);
  }
  d.appendChild(definitionList(rows));
  if (p.stale) d.appendChild(el('p', {class: 'stale', text: `Stale: ${p.stale_reason}`}));
}

export function selectMission(name) {
  state.selectedMission = name;
  $('mission-select').value = name;
  const m = missionByName(name);
  renderMissionState(m);
  state.ttrRange = null;
  state.layers.iso.clearLayers();
  state.layers.tracks.clearLayers();
  clear($('ttr-chart'));
  if (!m || m.value_state !== 'READY') {
    $('iso-note').textContent = m ? `No value function yet (${m.value_state}).` : '';
    return;
  }
  safely('land', loadLand)(m);
  loadMissionExtras();
  safely('whatif', listWhatIfs)();
}

export function loadMissionExtras() {
  const m = missionByName(state.selectedMission);
  if (!m || m.value_state !== 'READY') return;
  safely('ttr', loadTtr)(m).then(() => safely('iso', loadIsochrones)());
  safely('schedule', loadSchedule)(m);
  if (!$('view-currents').hidden) safely('currents', loadCurrents)();
}

export async function loadLand(m) {
  const p = m.value_provenance || {};
  const key = `${p.forecast_id}|${m.obstacles}|${m.name}`;
  if (key === state.landKey) return;
  const res = await state.api.get(`/v1/${m.name}:land`);
  state.landKey = key;
  state.layers.land.clearLayers();
  state.layers.land.addData(res.geojson);
  document.body.dataset.landPolygons = String(res.polygons);
}

export function ttrStartPosition(m) {
  const v = state.vessels.find((x) => x.name === state.selectedVessel && x.mission === m.name &&
      x.last_position) || state.vessels.find((x) => x.mission === m.name && x.last_position);
  if (v) return {pos: v.last_position, label: `from vessel ${shortName(v.name)}'s last fix`};
  return {pos: m.target, label: 'at the target (no vessel of this mission has a fix)'};
}

export async function loadTtr(m) {
  const {pos, label} = ttrStartPosition(m);
  const res = await state.api.post(`/v1/${m.name}:timeToReach`, {
    position: {lon_deg: pos.lon_deg, lat_deg: pos.lat_deg},
    window_step_s: 3600,
  });
  const win = res.window || [];
  if (!win.length) return;
  const t0 = f.parseRfc3339(win[0].start_time), t1 = f.parseRfc3339(win[win.length - 1].start_time);
  state.ttrRange = [t0, t1];
  $('ttr-from').textContent = `Starts every hour ${label}.`;
  drawTtrChart(win);
  const s = $('iso-slider');
  s.min = String(t0 / 1000);
  s.max = String(t1 / 1000);
  const nowS = Math.round(now() / 3600000) * 3600;
  if (!s.dataset.mission || s.dataset.mission !== m.name) {
    s.value = String(Math.min(t1 / 1000, Math.max(t0 / 1000, nowS)));
    s.dataset.mission = m.name;
  }
  $('iso-time').textContent = f.formatTime(Number(s.value) * 1000, tz());
}

export function drawTtrChart(win) {
  const box = $('ttr-chart');
  clear(box);
  const W = 400, H = 180, L0 = 40, R0 = 8, T0 = 8, B0 = 28;
  const pts = win.map((w) => ({t: f.parseRfc3339(w.start_time), h: w.reachable ? w.ttr_s / 3600 :
                                                                                  NaN}));
  const t0 = pts[0].t, t1 = pts[pts.length - 1].t || t0 + 1;
  const hs = pts.map((p) => p.h).filter(Number.isFinite);
  const hMax = Math.max(1, ...hs) * 1.1;
  const x = (t) => L0 + ((t - t0) / Math.max(1, t1 - t0)) * (W - L0 - R0);
  const y = (h) => H - B0 - (h / hMax) * (H - T0 - B0);
  const s = svg('svg', {viewBox: `0 0 ${W} ${H}`, preserveAspectRatio: 'none'});
  s.appendChild(svg('line', {class: 'axis', x1: L0, y1: H - B0, x2: W - R0, y2: H - B0}));
  s.appendChild(svg('line', {class: 'axis', x1: L0, y1: T0, x2: L0, y2: H - B0}));
  let d = '';
  let pen = false;
  for (const p of pts) {
    if (!Number.isFinite(p.h)) {
      pen = false;
      continue;
    }
    d += `${pen ? 'L' : 'M'}${x(p.t).toFixed(1)},${y(p.h).toFixed(1)} `;
    pen = true;
  }
  if (d) s.appendChild(svg('path', {class: 'line', d}));
  const n = now();
  if (n >= t0 && n <= t1) {
    s.appendChild(svg('line', {class: 'now', x1: x(n), y1: T0, x2: x(n), y2: H - B0}));
  }
  const label = (tx, ty, text, anchor) => {
    const e = svg('text', {x: tx, y: ty, 'text-anchor': anchor || 'start'});
    e.textContent = text;
    s.appendChild(e);
  };
  label(2, T0 + 8, `${hMax.toFixed(0)} h`);
  label(2, H - B0, '0 h');
  label(L0, H - 8, f.formatUtc(t0));
  label(W - R0, H - 8, f.formatUtc(t1), 'end');
  const unreachable = pts.filter((p) => !Number.isFinite(p.h)).length;
  const title = svg('title', {});
  title.textContent = `time to reach (h) against start time; ${unreachable} of ${pts.length} ` +
      'starts unreachable';
  s.appendChild(title);
  box.appendChild(s);
  box.dataset.samples = String(pts.length);
}

let isoTimer = 0;
export function onIsoSlider() {
  $('iso-time').textContent = f.formatTime(Number($('iso-slider').value) * 1000, tz());
  clearTimeout(isoTimer);
  isoTimer = setTimeout(() => safely('iso', loadIsochrones)(), 250);
}

export async function loadIsochrones() {
  const m = missionByName(state.selectedMission);
  if (!m || m.value_state !== 'READY' || !state.ttrRange) return;
  const t = Number($('iso-slider').value) * 1000;
  const interval = Number($('iso-interval').value);
  const res = await state.api.get(`/v1/${m.name}:export`, {
    format: 'GEOJSON', time: f.toRfc3339(t), isochrone_interval_s: interval,
  });
  if (state.selectedMission !== m.name) return;
  const text = decodeBase64Utf8(res.data || '');
  const fc = JSON.parse(text);
  const feats = (fc && fc.features) || [];
  const maxH = Math.max(1, ...feats.map((x) => (x.properties && x.properties.ttr_hours) || 0));
  const layer = L.geoJSON(fc, {
    style: (feat) => ({
      color: f.ttrColour(feat.properties ? feat.properties.ttr_hours : NaN, maxH),
      weight: 2, fill: false, className: 'isochrone',
    }),
    onEachFeature: (feat, l) => {
      l.bindTooltip(tooltipNode(`reach within ${feat.properties.ttr_hours} h`,
          `starting ${f.formatUtc(t)}`));
    },
  });
  state.layers.iso.clearLayers();
  state.layers.iso.addLayer(layer);
  let sig = 0;
  for (let i = 0; i < text.length; ++i) sig = (sig * 31 + text.charCodeAt(i)) | 0;
  document.body.dataset.isoSig = String(sig >>> 0);
  document.body.dataset.isoCount = String(feats.length);
  $('iso-note').textContent = `${feats.length} isochrone(s) every ${f.formatDuration(interval)} ` +
      `for a start at ${f.formatTime(t, tz())}.`;
}

export async function loadSchedule(m) {
  const tbody = $('schedule').querySelector('tbody');
  const v = state.vessels.find((x) => x.name === state.selectedVessel && x.mission === m.name &&
      x.last_position);
  clear(tbody);
  state.layers.schedule.clearLayers();
  if (!v) {
    $('schedule-note').textContent = 'Select a vessel of this mission in the Fleet view.';
    return;
  }
  const s = await state.api.post(`/v1/${v.name}:headingSchedule`, {vessel: v.name, omit_risk: true});
  const path = [[v.last_position.lat_deg, v.last_position.lon_deg]];
  for (const step of s.steps || []) {
    tbody.appendChild(el('tr', {},
        el('td', {text: f.formatUtc(f.parseRfc3339(step.time))}),
        el('td', {text: f.formatHeading(step.heading_deg)}),
        el('td', {text: f.formatPercent(step.thrust_fraction)})));
    if (step.predicted_position) {
      path.push([step.predicted_position.lat_deg, step.predicted_position.lon_deg]);
    }
  }
  state.layers.schedule.addLayer(L.polyline(path, {color: '#0b2e59', weight: 2,
    dashArray: '6 4', className: 'schedule-track'}));
  $('schedule-note').textContent = `Schedule ${s.sequence} for ${shortName(v.name)}: ` +
      `${(s.steps || []).length} steps, expires ${f.formatTime(f.parseRfc3339(s.expiry_time),
          tz())}, then ${s.fallback}; ${s.reachable ? `reach in ${f.formatDuration(s.ttr_s)}` :
                                                      'target unreachable'}.`;
}
