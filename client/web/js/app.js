// The operator dashboard: sign-in, fleet map, mission panel, currents, what-ifs and risk, all on
// the public REST API (api.js). Operator-provided strings only ever reach the page through
// textContent or DOM nodes built here (never innerHTML), so a name holding "<script>" is text.
import {Api, ApiError, decodeBase64Utf8, storedKey, storeKey} from './api.js';
import * as f from './format.js';

const POLL_FLEET_MS = 5000;
const POLL_ZONES_MS = 60000;
const POLL_RISK_MS = 300000;
const RISK_BATCH = 100;

const $ = (id) => document.getElementById(id);
const tz = () => new Date().getTimezoneOffset();

const state = {
  api: null,
  config: {tile_url: ''},
  operator: '',
  skewMs: 0,  // server clock - local clock
  missions: [],
  vessels: [],
  zones: [],
  risk: new Map(),  // vessel name -> {level, risk, error}
  selectedVessel: '',
  selectedMission: '',
  timers: [],
  map: null,
  layers: {},
  landKey: '',
  picking: false,
  starts: [],
  whatif: null,  // {name, timer}
  ttrRange: null,  // [t0_ms, t1_ms]
  drawnVessels: null,
  firstFleet: false,
};

function now() {
  return Date.now() + state.skewMs;
}

// ---- DOM helpers (text only) ----

function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'class') e.className = v;
    else if (k === 'text') e.textContent = v;
    else if (k.startsWith('data-')) e.setAttribute(k, v);
    else if (k === 'onclick') e.addEventListener('click', v);
    else e.setAttribute(k, v);
  }
  for (const c of children) {
    if (c === null || c === undefined) continue;
    e.appendChild(typeof c === 'string' ? document.createTextNode(c) : c);
  }
  return e;
}

function clear(node) {
  while (node.firstChild) node.removeChild(node.firstChild);
}

function definitionList(rows) {
  const dl = el('dl');
  for (const [k, v, field] of rows) {
    dl.appendChild(el('dt', {text: k}));
    const dd = el('dd', field ? {'data-field': field} : {});
    if (v instanceof Node) dd.appendChild(v);
    else dd.textContent = v;
    dl.appendChild(dd);
  }
  return dl;
}

function shortName(name) {
  const parts = String(name || '').split('/');
  return parts[parts.length - 1] || '';
}

let bannerSources = new Map();
function setBanner(source, message, bad) {
  if (message) bannerSources.set(source, {message, bad});
  else bannerSources.delete(source);
  const b = $('banner');
  if (bannerSources.size === 0) {
    b.hidden = true;
    clear(b);
    return;
  }
  const all = [...bannerSources.values()];
  b.hidden = false;
  b.className = all.some((x) => x.bad) ? 'banner bad' : 'banner';
  b.textContent = all.map((x) => x.message).join(' · ');
}

function setConnection(ok) {
  const c = $('conn');
  c.textContent = ok ? 'connected' : 'offline';
  c.className = ok ? 'badge ok' : 'badge down';
}

// Errors of background work: shown, never thrown (no unhandled rejections, no console noise).
function report(source, e) {
  if (e instanceof ApiError) {
    if (e.kind === 'auth') return signOut(`The server refused the API key: ${e.message}`);
    if (e.kind === 'down') {
      setConnection(false);
      return setBanner('conn', `Cannot reach the server at ${location.host}: retrying.`, true);
    }
    return setBanner(source, `${e.message}`, e.kind === 'server');
  }
  setBanner(source, `Unexpected error: ${e && e.message ? e.message : e}`, true);
}

function safely(source, fn) {
  return async (...args) => {
    try {
      await fn(...args);
      if (source !== 'conn') setBanner(source, '');
    } catch (e) {
      report(source, e);
    }
  };
}

// ---- Sign-in ----

async function signIn(key) {
  const api = new Api(key);
  const caller = await api.get('/v1/caller');
  if (!caller || !caller.operator) {
    throw new ApiError('client', 403, 'This key belongs to no operator (an admin key): ' +
        'sign in with an operator\'s key.');
  }
  state.api = api;
  state.operator = caller.operator;
  const serverMs = f.parseRfc3339(caller.server_time);
  if (Number.isFinite(serverMs)) state.skewMs = serverMs - Date.now();
  storeKey(sessionStorage, key);
  return caller;
}

function signOut(message) {
  for (const t of state.timers) clearInterval(t);
  state.timers = [];
  if (state.whatif && state.whatif.timer) clearTimeout(state.whatif.timer);
  storeKey(sessionStorage, '');
  state.api = null;
  location.hash = '';
  $('app').hidden = true;
  $('signout').hidden = true;
  $('operator').textContent = '';
  bannerSources = new Map();
  setBanner('x', '');
  $('signin').hidden = false;
  $('signin-error').textContent = message || '';
  $('key').value = '';
  $('key').focus();
}

async function onSignInSubmit(ev) {
  ev.preventDefault();
  const key = $('key').value.trim();
  $('signin-error').textContent = '';
  $('signin-button').disabled = true;
  try {
    await signIn(key);
    await startApp();
  } catch (e) {
    if (e instanceof ApiError && e.kind === 'auth') {
      $('signin-error').textContent = `The server refused this API key (${e.message}).`;
    } else if (e instanceof ApiError && e.kind === 'down') {
      $('signin-error').textContent = 'The server does not answer: is hitchhiked running?';
    } else {
      $('signin-error').textContent = e && e.message ? e.message : String(e);
    }
  } finally {
    $('signin-button').disabled = false;
  }
}

// ---- Map ----

function initMap() {
  if (state.map) return;
  const map = L.map('map', {zoomControl: true, worldCopyJump: false, attributionControl: true});
  map.attributionControl.setPrefix('Leaflet');
  if (state.config.tile_url) {
    L.tileLayer(state.config.tile_url, {maxZoom: 18, attribution: 'tiles: operator server'})
        .addTo(map);
  }
  const canvas = L.canvas({padding: 0.2});
  state.layers = {
    land: L.geoJSON(null, {
      style: {stroke: false, fillColor: '#d9cfb4', fillOpacity: 1},
      interactive: false,
    }).addTo(map),
    zones: L.layerGroup().addTo(map),
    riskMap: L.layerGroup(),  // the regional risk overlay slots in here
    currents: L.layerGroup().addTo(map),
    currentsRenderer: canvas,
    iso: L.layerGroup().addTo(map),
    targets: L.layerGroup().addTo(map),
    schedule: L.layerGroup().addTo(map),
    tracks: L.layerGroup().addTo(map),
    starts: L.layerGroup().addTo(map),
    vessels: L.layerGroup().addTo(map),
  };
  map.setView([0, 0], 2);
  map.on('click', (ev) => {
    if (!state.picking) return;
    addStart(ev.latlng.lng, ev.latlng.lat);
  });
  state.map = map;
}

function tooltipNode(...lines) {
  const d = el('div');
  lines.forEach((line, i) => {
    if (i) d.appendChild(el('br'));
    d.appendChild(document.createTextNode(line));
  });
  return d;
}

function fitFleet() {
  const pts = [];
  for (const v of state.vessels) {
    if (v.last_position) pts.push([v.last_position.lat_deg, v.last_position.lon_deg]);
  }
  for (const m of state.missions) {
    if (m.target) pts.push([m.target.lat_deg, m.target.lon_deg]);
  }
  if (pts.length) state.map.fitBounds(L.latLngBounds(pts).pad(0.3), {maxZoom: 9});
}

// ---- Fleet ----

function vesselPlan(v) {
  return {
    reachable: v.reachable,
    ttr_s: v.ttr_s,
    from_ms: f.parseRfc3339(v.last_position_time),
    in_target: false,
  };
}

function riskBadgeNode(name) {
  const r = state.risk.get(name);
  const level = r && r.level ? r.level : 'NONE';
  const b = f.riskBadge(level);
  const span = el('span', {class: `risk ${level}`, text: b.label, 'data-risk': level});
  if (r && r.error) span.title = r.error;
  if (r && r.risk) {
    span.title = `stranding probability ${f.formatPercent(r.risk.probability)} within ` +
        `${r.risk.horizon_hours} h (${r.risk.members} members)`;
  }
  return span;
}

// The table shows the countdown; the full ETA (with its UTC time) is the cell's title and in the
// vessel's detail.
function etaCell(v, has, t) {
  if (!has || v.plan_note) {
    return el('td', {text: has ? v.plan_note || '–' : '–', title: v.plan_note || ''});
  }
  const full = f.formatEta(vesselPlan(v), t, tz());
  return el('td', {text: full.split(' · ')[0], title: full});
}

function renderVesselTable() {
  const tbody = $('vessels').querySelector('tbody');
  clear(tbody);
  const t = now();
  for (const v of state.vessels) {
    const fixMs = f.parseRfc3339(v.last_position_time);
    const has = !!v.last_position;
    const select = el('button', {class: 'link', type: 'button', 'data-vessel': v.name,
      text: shortName(v.name)});
    select.addEventListener('click', () => selectVessel(v.name));
    const tr = el('tr', {'data-vessel': v.name},
        el('td', {}, select),
        el('td', {}, riskBadgeNode(v.name)),
        el('td', {'data-age': has ? String(fixMs) : '',
          text: has ? f.formatAge((t - fixMs) / 1000) : 'no fix'}),
        el('td', {text: has && !v.plan_note ? f.formatHeading(v.heading_deg) : '–'}),
        el('td', {text: has && !v.plan_note ? f.formatPercent(v.thrust_fraction) : '–'}),
        etaCell(v, has, t),
        el('td', {text: shortName(v.mission)}));
    if (v.name === state.selectedVessel) tr.className = 'selected';
    tbody.appendChild(tr);
  }
  $('fleet-count').textContent = `(${state.vessels.length})`;
}

function updateAges() {
  const t = now();
  for (const td of document.querySelectorAll('#vessels td[data-age]')) {
    const fixMs = Number(td.dataset.age);
    if (td.dataset.age !== '') td.textContent = f.formatAge((t - fixMs) / 1000);
  }
}

function renderVesselsOnMap() {
  const g = state.layers.vessels;
  g.clearLayers();
  for (const v of state.vessels) {
    if (!v.last_position) continue;
    const lat = v.last_position.lat_deg, lon = v.last_position.lon_deg;
    const r = state.risk.get(v.name);
    const colour = r && r.level ? f.riskBadge(r.level).colour : '#0b5cad';
    const selected = v.name === state.selectedVessel;
    const m = L.circleMarker([lat, lon], {
      radius: selected ? 8 : 6, color: selected ? '#000' : '#fff', weight: 2, fillColor: colour,
      fillOpacity: 1, className: 'vessel-marker',
    });
    const fixMs = f.parseRfc3339(v.last_position_time);
    m.bindTooltip(v.plan_note ?
        tooltipNode(shortName(v.name), `mission ${shortName(v.mission)}`, v.plan_note) :
        tooltipNode(shortName(v.name), `mission ${shortName(v.mission)}`,
            `fix ${f.formatAge((now() - fixMs) / 1000)}`,
            `heading ${f.formatHeading(v.heading_deg)}, thrust ${f.formatPercent(v.thrust_fraction)}`,
            `TTR ${v.reachable ? f.formatDuration(v.ttr_s) : 'unreachable'} from the fix`,
            `ETA ${f.formatEta(vesselPlan(v), now(), tz())}`));
    m.on('click', () => selectVessel(v.name));
    g.addLayer(m);
    if (!v.plan_note && Number.isFinite(v.heading_deg)) {
      const km = 4 + 16 * Math.max(0, Math.min(1, v.thrust_fraction || 0));
      const tip = f.offsetPoint(lon, lat, v.heading_deg, km);
      g.addLayer(L.polyline([[lat, lon], tip], {color: '#0b2e59', weight: 2,
        interactive: false, className: 'heading-arrow'}));
    }
  }
}

function renderTargets() {
  const g = state.layers.targets;
  g.clearLayers();
  for (const m of state.missions) {
    if (!m.target) continue;
    const c = L.circle([m.target.lat_deg, m.target.lon_deg], {
      radius: Math.max(500, m.target_radius_m || 0), color: '#1a9850', weight: 2, fillOpacity: 0.1,
    });
    c.bindTooltip(tooltipNode(`mission ${shortName(m.name)}`, `state ${m.value_state}`));
    g.addLayer(c);
  }
}

function renderMissionList() {
  const ul = $('missions');
  clear(ul);
  for (const m of state.missions) {
    const p = m.value_provenance || {};
    const b = el('button', {class: 'link', type: 'button', text: shortName(m.name),
      'data-mission': m.name});
    b.addEventListener('click', () => {
      selectMission(m.name);
      showTab('mission');
    });
    const li = el('li', {}, b, ` · ${m.value_state} v${m.value_version || 0}`,
        p.stale ? el('span', {class: 'stale', text: ' · stale forecast'}) : null);
    ul.appendChild(li);
  }
  $('mission-count').textContent = `(${state.missions.length})`;
  const sel = $('mission-select');
  const keep = state.selectedMission;
  clear(sel);
  for (const m of state.missions) {
    sel.appendChild(el('option', {value: m.name, text: shortName(m.name)}));
  }
  if (keep) sel.value = keep;
  const stale = state.missions.filter((m) => m.value_provenance && m.value_provenance.stale);
  setBanner('stale', stale.length ?
      `Stale forecast for ${stale.length} mission(s): ${stale[0].value_provenance.stale_reason}` :
      '');
}

function renderZones() {
  const ul = $('zones');
  clear(ul);
  const g = state.layers.zones;
  g.clearLayers();
  for (const z of state.zones) {
    ul.appendChild(el('li', {'data-zone': z.name},
        el('span', {class: 'zone-name', text: z.display_name || shortName(z.name)}),
        el('span', {class: 'muted', text: ` (${shortName(z.name)})`})));
    if (z.geometry) {
      const layer = L.geoJSON(z.geometry, {style: {color: '#b3261e', weight: 1,
        fillColor: '#b3261e', fillOpacity: 0.15, dashArray: '4 3'}});
      layer.bindTooltip(tooltipNode(z.display_name || shortName(z.name), 'forbidden zone'));
      g.addLayer(layer);
    }
  }
  if (!state.zones.length) ul.appendChild(el('li', {class: 'muted', text: 'none'}));
}

async function pollFleet() {
  const api = state.api;
  if (!api) return;
  const op = state.operator;
  const [missions, vessels] = await Promise.all([
    api.listAll(`/v1/${op}/missions`, 'missions'),
    api.listAll(`/v1/${op}/vessels`, 'vessels'),
  ]);
  setConnection(true);
  setBanner('conn', '');
  const missionsChanged = stableKey(missions) !== stableKey(state.missions);
  state.missions = missions;
  state.vessels = vessels;
  if (missionsChanged) {
    renderMissionList();
    renderTargets();
  }
  // Unchanged but for the provenance's age (computed at every read): only the ages move, and the
  // table keeps its rows (and the keyboard focus).
  const key = stableKey(vessels);
  if (key !== state.drawnVessels) {
    state.drawnVessels = key;
    renderVesselTable();
    renderVesselsOnMap();
  } else {
    updateAges();
  }
  if (!state.firstFleet) {
    state.firstFleet = true;
    fitFleet();
    performance.mark('hh-fleet-drawn');
    document.body.dataset.fleetDrawn = '1';
    if (!state.selectedMission) {
      const ready = missions.find((m) => m.value_state === 'READY') || missions[0];
      if (ready) selectMission(ready.name);
    }
    safely('risk', pollRisk)();
  }
  if (state.selectedVessel) renderVesselDetailFromList();
}

function stableKey(x) {
  return JSON.stringify(x, (k, v) => (k === 'age_s' ? undefined : v));
}

async function pollZones() {
  state.zones = await state.api.listAll(`/v1/${state.operator}/zones`, 'zones');
  renderZones();
}

async function pollRisk() {
  const names = state.vessels.filter((v) => v.last_position).map((v) => v.name);
  for (let i = 0; i < names.length; i += RISK_BATCH) {
    const chunk = names.slice(i, i + RISK_BATCH);
    const res = await state.api.post(`/v1/${state.operator}/vessels:batchStrandingRisk`,
        {vessels: chunk});
    for (const r of (res && res.results) || []) {
      if (r.risk) state.risk.set(r.vessel, {level: r.risk.risk_level, risk: r.risk});
      else state.risk.set(r.vessel, {level: '', error: r.error_message});
    }
  }
  renderVesselTable();
  renderVesselsOnMap();
}

// ---- Vessel detail ----

function renderVesselDetailFromList() {
  const v = state.vessels.find((x) => x.name === state.selectedVessel);
  if (v) renderVesselDetail(v, state.vesselAnswer);
}

function renderVesselDetail(v, answer) {
  const d = $('vessel-detail');
  clear(d);
  d.hidden = false;
  const fixMs = f.parseRfc3339(v.last_position_time);
  const a = answer || {};
  const p = a.provenance || v.provenance || {};
  const rows = [
    ['Vessel', v.name, 'name'],
    ['Mission', v.mission, 'mission'],
    ['Position', v.last_position ? f.formatLonLat(v.last_position.lon_deg,
        v.last_position.lat_deg) : 'no fix yet', 'position'],
    ['Fix time', f.formatTime(fixMs, tz()), 'fix-time'],
    ['Fix age', f.formatAge((now() - fixMs) / 1000), 'age'],
    ['Speed over ground', f.formatSpeed(v.last_sog_mps), 'sog'],
  ];
  if (answer) {
    rows.push(['Heading', f.formatHeading(a.heading_deg), 'heading']);
    rows.push(['Thrust', f.formatPercent(a.thrust_fraction), 'thrust']);
    rows.push(['Time to reach', a.reachable ? f.formatDuration(a.ttr_s) : 'unreachable', 'ttr']);
    rows.push(['ETA', f.formatEta({reachable: a.reachable, ttr_s: a.ttr_s, from_ms: fixMs,
      in_target: a.in_target}, now(), tz()), 'eta']);
    if (!a.reachable) {
      rows.push(['Closest approach', f.formatDistance(a.closest_approach_m), 'closest']);
    }
    if (a.note) rows.push(['Note', a.note, 'note']);
    if (a.inevitable !== undefined) {
      rows.push(['Inevitable set', a.inevitable ? 'yes: no control avoids obstacles' : 'no',
        'inevitable']);
    }
  } else if (v.plan_note) {
    rows.push(['Plan', v.plan_note, 'note']);
  }
  const r = state.risk.get(v.name);
  rows.push(['Stranding risk', riskBadgeNode(v.name), 'risk']);
  if (r && r.risk) {
    rows.push(['Probability', `${f.formatPercent(r.risk.probability)} (95 %: ` +
        `${f.formatPercent(r.risk.probability_low)}–${f.formatPercent(r.risk.probability_high)})` +
        ` within ${r.risk.horizon_hours} h`, 'risk-probability']);
  }
  rows.push(['Forecast', p.forecast_id || '–', 'forecast']);
  rows.push(['Forecast issued', f.formatTime(f.parseRfc3339(p.forecast_issue_time), tz()),
    'issue']);
  if (p.stale) rows.push(['Stale', p.stale_reason || 'yes', 'stale']);
  d.appendChild(el('h3', {text: `Vessel ${shortName(v.name)}`}));
  d.appendChild(definitionList(rows));
}

async function selectVessel(name) {
  state.selectedVessel = name;
  state.vesselAnswer = null;
  const v = state.vessels.find((x) => x.name === name);
  if (!v) return;
  renderVesselTable();
  renderVesselsOnMap();
  renderVesselDetail(v, null);
  if (v.last_position) state.map.panTo([v.last_position.lat_deg, v.last_position.lon_deg]);
  if (v.mission && v.mission !== state.selectedMission) selectMission(v.mission);
  else loadMissionExtras();
  if (!v.last_position) return;
  try {
    const a = await state.api.post(`/v1/${name}:computeHeading`, {vessel: name});
    if (state.selectedVessel !== name) return;
    state.vesselAnswer = a;
    renderVesselDetail(v, a);
    setBanner('vessel', '');
  } catch (e) {
    if (e instanceof ApiError && e.kind === 'client') {
      renderVesselDetail(v, null);
      $('vessel-detail').appendChild(el('p', {class: 'error', text: e.message}));
    } else {
      report('vessel', e);
    }
  }
}

// ---- Mission panel ----

function missionByName(name) {
  return state.missions.find((m) => m.name === name);
}

function renderMissionState(m) {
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

function selectMission(name) {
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

function loadMissionExtras() {
  const m = missionByName(state.selectedMission);
  if (!m || m.value_state !== 'READY') return;
  safely('ttr', loadTtr)(m).then(() => safely('iso', loadIsochrones)());
  safely('schedule', loadSchedule)(m);
  if (!$('view-currents').hidden) safely('currents', loadCurrents)();
}

async function loadLand(m) {
  const p = m.value_provenance || {};
  const key = `${p.forecast_id}|${m.obstacles}|${m.name}`;
  if (key === state.landKey) return;
  const res = await state.api.get(`/v1/${m.name}:land`);
  state.landKey = key;
  state.layers.land.clearLayers();
  state.layers.land.addData(res.geojson);
  document.body.dataset.landPolygons = String(res.polygons);
}

function ttrStartPosition(m) {
  const v = state.vessels.find((x) => x.name === state.selectedVessel && x.mission === m.name &&
      x.last_position) || state.vessels.find((x) => x.mission === m.name && x.last_position);
  if (v) return {pos: v.last_position, label: `from vessel ${shortName(v.name)}'s last fix`};
  return {pos: m.target, label: 'at the target (no vessel of this mission has a fix)'};
}

async function loadTtr(m) {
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

const SVG = 'http://www.w3.org/2000/svg';
function svg(tag, attrs) {
  const e = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, String(v));
  return e;
}

function drawTtrChart(win) {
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
function onIsoSlider() {
  $('iso-time').textContent = f.formatTime(Number($('iso-slider').value) * 1000, tz());
  clearTimeout(isoTimer);
  isoTimer = setTimeout(() => safely('iso', loadIsochrones)(), 250);
}

async function loadIsochrones() {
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

async function loadSchedule(m) {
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

// ---- Currents ----

let curTimer = 0;
function onCurSlider() {
  $('cur-time').textContent = f.formatTime(Number($('cur-slider').value) * 1000, tz());
  clearTimeout(curTimer);
  curTimer = setTimeout(() => safely('currents', loadCurrents)(), 250);
}

async function loadCurrents() {
  const m = missionByName(state.selectedMission);
  if (!m || m.value_state !== 'READY') {
    $('cur-note').textContent = 'Select a mission with a value function.';
    return;
  }
  const s = $('cur-slider');
  const query = {max_points: $('cur-points').value};
  if (s.dataset.mission === m.name) query.time = f.toRfc3339(Number(s.value) * 1000);
  const c = await state.api.get(`/v1/${m.name}:currents`, query);
  if (state.selectedMission !== m.name) return;
  const t0 = f.parseRfc3339(c.valid_start) / 1000, t1 = f.parseRfc3339(c.valid_end) / 1000;
  s.min = String(t0);
  s.max = String(Math.max(t0, t1));
  s.value = String(f.parseRfc3339(c.time) / 1000);
  s.dataset.mission = m.name;
  $('cur-time').textContent = f.formatTime(f.parseRfc3339(c.time), tz());
  drawCurrents(c);
}

function drawCurrents(c) {
  const g = state.layers.currents;
  g.clearLayers();
  const nx = c.lon_deg.length, ny = c.lat_deg.length;
  const spacing = Math.min(
      nx > 1 ? Math.abs(c.lon_deg[1] - c.lon_deg[0]) : 1,
      ny > 1 ? Math.abs(c.lat_deg[1] - c.lat_deg[0]) : 1);
  const maxS = c.max_speed_mps > 0 ? c.max_speed_mps : 1;
  const degPerMps = (0.9 * spacing) / maxS;
  const bins = 5;
  const lines = Array.from({length: bins}, () => []);
  let n = 0;
  for (let j = 0; j < ny; ++j) {
    for (let i = 0; i < nx; ++i) {
      const k = j * nx + i;
      if (c.land[k]) continue;
      const u = c.u_mps[k], v = c.v_mps[k];
      const sp = Math.hypot(u, v);
      if (!(sp > 0)) continue;
      const b = f.speedBin(sp, maxS, bins);
      for (const seg of f.arrowLines(c.lon_deg[i], c.lat_deg[j], u, v, degPerMps)) {
        lines[b].push(seg);
      }
      ++n;
    }
  }
  const colours = ['#440154', '#3b528b', '#21918c', '#5ec962', '#fde725'];
  lines.forEach((segs, b) => {
    if (segs.length) {
      g.addLayer(L.polyline(segs, {color: colours[b], weight: 1.5, interactive: false,
        renderer: state.layers.currentsRenderer}));
    }
  });
  document.body.dataset.currentArrows = String(n);
  $('cur-note').textContent = `${n} arrows (every ${c.stride} grid node(s)); strongest ` +
      `${f.formatSpeed(c.max_speed_mps)}.`;
  const legend = $('cur-legend');
  clear(legend);
  for (let b = 0; b < bins; ++b) {
    legend.appendChild(el('span', {class: `swatch sw${b}`}));
    legend.appendChild(el('span', {text: `${f.formatSpeed((maxS * (b + 1)) / bins)} `}));
  }
}

// ---- What-if ----

function addStart(lon, lat) {
  state.starts.push({lon_deg: lon, lat_deg: lat});
  state.layers.starts.addLayer(L.circleMarker([lat, lon], {radius: 5, color: '#000',
    fillColor: '#fff', fillOpacity: 1, weight: 2, className: 'whatif-start'}));
  renderStarts();
}

function renderStarts() {
  $('wi-starts').textContent = state.starts.length ?
      `${state.starts.length} start(s): ` +
          state.starts.map((s) => f.formatLonLat(s.lon_deg, s.lat_deg)).join('; ') :
      'No starts yet: press "Pick starts on the map" and click the map.';
}

function setPicking(on) {
  state.picking = on;
  $('wi-pick').setAttribute('aria-pressed', on ? 'true' : 'false');
  $('wi-pick').textContent = on ? 'Picking: click the map (press to stop)' : 'Pick starts on the map';
}

function setProgress(pct, label) {
  const p = $('wi-progress');
  p.hidden = false;
  const v = Math.max(0, Math.min(100, pct || 0));
  p.setAttribute('aria-valuenow', String(Math.round(v)));
  p.querySelector('.bar').style.width = `${v}%`;
  p.querySelector('.label').textContent = label || `${Math.round(v)} %`;
  p.dataset.percent = String(Math.round(v));
}

async function runWhatIf() {
  const m = missionByName(state.selectedMission);
  if (!m) throw new ApiError('client', 0, 'Select a mission first (Mission view).');
  if (!state.starts.length) {
    throw new ApiError('client', 0, 'Pick at least one start on the map first.');
  }
  const members = Number($('wi-members').value) || 0;
  const body = {
    starts: state.starts,
    controller: $('wi-controller').value,
    t_max_hours: Number($('wi-hours').value) || 72,
  };
  if (members > 0) {
    body.ensemble = {members, error_rmse_mps: Number($('wi-rmse').value) || 0.2};
  }
  setPicking(false);
  const op = await state.api.post(`/v1/${m.name}:whatIf`, body);
  state.layers.tracks.clearLayers();
  clear($('wi-summary'));
  setProgress(0, 'queued');
  watchWhatIf(op.name);
  safely('whatif', listWhatIfs)();
}

function watchWhatIf(name) {
  if (state.whatif && state.whatif.timer) clearTimeout(state.whatif.timer);
  state.whatif = {name, timer: 0};
  const tick = async () => {
    if (!state.api || !state.whatif || state.whatif.name !== name) return;
    try {
      const op = await state.api.get(`/v1/${name}`);
      const md = op.metadata || {};
      setProgress(op.done ? 100 : md.progress_percent,
          `${op.done ? 100 : Math.round(md.progress_percent || 0)} % · ${md.state || ''} · ` +
              `${md.runs_done || 0}/${md.runs_total || 0} runs`);
      if (op.done) {
        showWhatIfResult(op);
        safely('whatif', listWhatIfs)();
        return;
      }
    } catch (e) {
      report('whatif', e);
    }
    state.whatif.timer = setTimeout(tick, 700);
  };
  tick();
}

function showWhatIfResult(op) {
  const box = $('wi-summary');
  clear(box);
  if (op.error) {
    const cancelled = (op.metadata && op.metadata.state === 'CANCELLED') || op.error.code === 1;
    box.appendChild(el('p', {class: cancelled ? 'muted' : 'error',
      text: cancelled ? `What-if ${shortName(op.name)} was cancelled.` :
                        `What-if failed: ${op.error.message}`}));
    return;
  }
  const r = op.response || {};
  const g = state.layers.tracks;
  g.clearLayers();
  let drawn = 0;
  const counts = {};
  for (const run of r.runs || []) {
    counts[run.status] = (counts[run.status] || 0) + 1;
    let feat = null;
    try {
      feat = JSON.parse(run.track_geojson);
    } catch (e) {
      feat = null;
    }
    if (!feat) continue;
    const layer = L.geoJSON(feat, {style: {color: f.statusColour(run.status), weight: 2,
      opacity: run.member > 0 ? 0.5 : 0.95, className: `whatif-track status-${run.status}`}});
    layer.bindTooltip(tooltipNode(`start ${run.start_index + 1}, member ${run.member}`,
        `${run.status}, ${f.formatDuration(run.duration_hours * 3600)}`));
    g.addLayer(layer);
    ++drawn;
  }
  document.body.dataset.whatifTracks = String(drawn);
  const s = r.summary || {};
  box.appendChild(el('h3', {text: 'Result'}));
  box.appendChild(definitionList([
    ['Operation', op.name, 'operation'],
    ['Controller', r.controller || '–', 'controller'],
    ['Truth forecast', r.truth_forecast_id || '–', 'truth'],
    ['Runs', String(s.runs || 0), 'runs'],
    ['Successes', `${s.successes || 0} (${f.formatPercent(s.success_fraction)})`, 'successes'],
    ['Mean duration of successes', s.successes ? f.formatDuration(
        s.mean_success_duration_hours * 3600) : '–', 'mean-duration'],
    ['By status', Object.entries(counts).map(([k, v]) => `${k} ${v}`).join(', ') || '–',
      'statuses'],
  ]));
  const legend = el('p', {class: 'small'});
  for (const [status, colour] of Object.entries(f.STATUS_COLOURS)) {
    const sw = el('span', {class: 'swatch', text: '■ '});
    sw.style.color = colour;
    legend.appendChild(sw);
    legend.appendChild(document.createTextNode(`${status}  `));
  }
  box.appendChild(legend);
}

async function listWhatIfs() {
  const m = missionByName(state.selectedMission);
  const ul = $('wi-list');
  if (!m) return;
  const res = await state.api.get('/v1/operations', {mission: m.name, page_size: 50});
  clear(ul);
  const ops = ((res && res.operations) || []).filter((op) =>
    op.metadata && String(op.metadata['@type'] || '').endsWith('WhatIfMetadata'));
  for (const op of ops) {
    const md = op.metadata;
    const li = el('li', {'data-operation': op.name},
        el('span', {text: `${shortName(op.name)} · ${md.state} · ` +
            `${Math.round(op.done ? 100 : md.progress_percent || 0)} % · ` +
            `${f.formatUtc(f.parseRfc3339(md.create_time))} `}));
    if (!op.done) {
      const b = el('button', {type: 'button', class: 'link', text: 'cancel'});
      b.addEventListener('click', safely('whatif', async () => {
        await state.api.post(`/v1/${op.name}:cancel`, {});
        await listWhatIfs();
      }));
      li.appendChild(b);
    } else if (!op.error) {
      const b = el('button', {type: 'button', class: 'link', text: 'show'});
      b.addEventListener('click', () => watchWhatIf(op.name));
      li.appendChild(b);
    }
    ul.appendChild(li);
  }
  if (!ops.length) ul.appendChild(el('li', {class: 'muted', text: 'none yet'}));
}

// ---- Tabs, clock, start ----

function showTab(name) {
  for (const t of ['fleet', 'mission', 'currents', 'whatif']) {
    const on = t === name;
    $(`tab-${t}`).setAttribute('aria-selected', on ? 'true' : 'false');
    $(`tab-${t}`).tabIndex = on ? 0 : -1;
    $(`view-${t}`).hidden = !on;
  }
  if (name === 'currents') safely('currents', loadCurrents)();
  if (name === 'whatif') {
    renderStarts();
    safely('whatif', listWhatIfs)();
  }
  if (name !== 'whatif') setPicking(false);
}

function tickClock() {
  const n = now();
  $('clock').textContent = f.formatTime(n, tz());
  $('tz-note').textContent = `your local offset is ${f.formatOffset(tz())}`;
}

async function startApp() {
  $('signin').hidden = true;
  $('app').hidden = false;
  $('signout').hidden = false;
  $('operator').textContent = state.operator;
  initMap();
  state.map.invalidateSize();
  tickClock();
  state.firstFleet = false;
  await safely('fleet', pollFleet)();
  safely('zones', pollZones)();
  state.timers.push(setInterval(safely('fleet', pollFleet), POLL_FLEET_MS));
  state.timers.push(setInterval(safely('zones', pollZones), POLL_ZONES_MS));
  state.timers.push(setInterval(safely('risk', pollRisk), POLL_RISK_MS));
  state.timers.push(setInterval(tickClock, 1000));
}

function wire() {
  $('signin-form').addEventListener('submit', onSignInSubmit);
  $('signout').addEventListener('click', () => signOut(''));
  for (const t of ['fleet', 'mission', 'currents', 'whatif']) {
    $(`tab-${t}`).addEventListener('click', () => showTab(t));
    $(`tab-${t}`).addEventListener('keydown', (ev) => {
      const order = ['fleet', 'mission', 'currents', 'whatif'];
      const i = order.indexOf(t);
      const next = ev.key === 'ArrowRight' ? order[(i + 1) % 4] :
          ev.key === 'ArrowLeft' ? order[(i + 3) % 4] : '';
      if (next) {
        showTab(next);
        $(`tab-${next}`).focus();
      }
    });
  }
  $('mission-select').addEventListener('change', (ev) => selectMission(ev.target.value));
  $('iso-slider').addEventListener('input', onIsoSlider);
  $('iso-interval').addEventListener('change', () => safely('iso', loadIsochrones)());
  $('cur-slider').addEventListener('input', onCurSlider);
  $('cur-points').addEventListener('change', () => safely('currents', loadCurrents)());
  $('show-land').addEventListener('change', (ev) => toggleLayer('land', ev.target.checked));
  $('show-currents').addEventListener('change', (ev) => toggleLayer('currents', ev.target.checked));
  $('show-risk-map').addEventListener('change', (ev) => toggleLayer('riskMap', ev.target.checked));
  $('wi-pick').addEventListener('click', () => setPicking(!state.picking));
  $('wi-clear').addEventListener('click', () => {
    state.starts = [];
    state.layers.starts.clearLayers();
    renderStarts();
  });
  $('wi-run').addEventListener('click', safely('whatif', runWhatIf));
  window.addEventListener('unhandledrejection', (ev) => {
    ev.preventDefault();
    report('app', ev.reason);
  });
}

function toggleLayer(name, on) {
  const layer = state.layers[name];
  if (!layer || !state.map) return;
  if (on) layer.addTo(state.map);
  else state.map.removeLayer(layer);
}

async function main() {
  wire();
  try {
    const res = await fetch('/config.json', {cache: 'no-store', credentials: 'omit'});
    if (res.ok) state.config = await res.json();
  } catch (e) {
    // The sign-in shows the server as down below if it is.
  }
  const key = storedKey(sessionStorage);
  if (!key) return signOut('');
  try {
    await signIn(key);
    await startApp();
  } catch (e) {
    signOut(e instanceof ApiError && e.kind === 'down' ?
                'The server does not answer: is hitchhiked running?' :
                e && e.message ? e.message : String(e));
  }
}

if (document.readyState === 'loading') {
  document.addEventListener('DOMContentLoaded', main);
} else {
  main();
}
