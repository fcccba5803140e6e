// The fleet view: vessels (last fix and age, heading arrow, thrust, ETA and TTR, mission, risk
// badge) on the map and in a table, polled every 5 s; missions, forbidden zones; the vessel detail.
import {ApiError} from './api.js';
import {$, clear, definitionList, el, now, report, safely, setBanner, setConnection, shortName,
  stableKey, state, tooltipNode, tz} from './core.js';
import * as f from './format.js';
import {loadMissionExtras, selectMission} from './mission.js';

const RISK_BATCH = 100;  // vessels per batchStrandingRisk call (the server's default limit)

export function fitFleet() {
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

export function vesselPlan(v) {
  return {
    reachable: v.reachable,
    ttr_s: v.ttr_s,
    from_ms: f.parseRfc3339(v.last_position_time),
    in_target: false,
  };
}

export function riskBadgeNode(name) {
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
export function etaCell(v, has, t) {
  if (!has || v.plan_note) {
    return el('td', {text: has ? v.plan_note || '–' : '–', title: v.plan_note || ''});
  }
  const full = f.formatEta(vesselPlan(v), t, tz());
  return el('td', {text: full.split(' · ')[0], title: full});
}

export function renderVesselTable() {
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

export function updateAges() {
  const t = now();
  for (const td of document.querySelectorAll('#vessels td[data-age]')) {
    const fixMs = Number(td.dataset.age);
    if (td.dataset.age !== '') td.textContent = f.formatAge((t - fixMs) / 1000);
  }
}

export function renderVesselsOnMap() {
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

export function renderTargets() {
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

export function renderMissionList() {
  const ul = $('missions');
  clear(ul);
  for (const m of state.missions) {
    const p = m.value_provenance || {};
    const b = el('button', {class: 'link', type: 'button', text: shortName(m.name),
      'data-mission': m.name});
    b.addEventListener('click', () => {
      selectMission(m.name);
      state.showTab('mission');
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

export function renderZones() {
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

export async function pollFleet() {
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

export async function pollZones() {
  state.zones = await state.api.listAll(`/v1/${state.operator}/zones`, 'zones');
  renderZones();
}

export async function pollRisk() {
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

export function renderVesselDetailFromList() {
  const v = state.vessels.find((x) => x.name === state.selectedVessel);
  if (v) renderVesselDetail(v, state.vesselAnswer);
}

export function renderVesselDetail(v, answer) {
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

export async function selectVessel(name) {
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
