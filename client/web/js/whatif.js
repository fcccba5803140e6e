// The what-if view: starts picked on the map, a controller and an ensemble, the operation's
// progress, the tracks coloured by status with the summary, and the mission's what-ifs (cancel).
import {ApiError} from './api.js';
import {$, clear, definitionList, el, missionByName, report, safely, shortName, state,
  tooltipNode} from './core.js';
import * as f from './format.js';

export function addStart(lon, lat) {
  state.starts.push({lon_deg: lon, lat_deg: lat});
  state.layers.starts.addLayer(L.circleMarker([lat, lon], {radius: 5, color: '#000',
    fillColor: '#fff', fillOpacity: 1, weight: 2, className: 'whatif-start'}));
  renderStarts();
}

export function renderStarts() {
  $('wi-starts').textContent = state.starts.length ?
      `${state.starts.length} start(s): ` +
          state.starts.map((s) => f.formatLonLat(s.lon_deg, s.lat_deg)).join('; ') :
      'No starts yet: press "Pick starts on the map" and click the map.';
}

export function setPicking(on) {
  state.picking = on;
  $('wi-pick').setAttribute('aria-pressed', on ? 'true' : 'false');
  $('wi-pick').textContent = on ? 'Picking: click the map (press to stop)' : 'Pick starts on the map';
}

export function setProgress(pct, label) {
  const p = $('wi-progress');
  p.hidden = false;
  const v = Math.max(0, Math.min(100, pct || 0));
  p.setAttribute('aria-valuenow', String(Math.round(v)));
  p.querySelector('.bar').style.width = `${v}%`;
  p.querySelector('.label').textContent = label || `${Math.round(v)} %`;
  p.dataset.percent = String(Math.round(v));
}

export async function runWhatIf() {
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

export function watchWhatIf(name) {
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

export function showWhatIfResult(op) {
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

export async function listWhatIfs() {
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
