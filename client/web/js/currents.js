// The currents view: arrows of a mission's forecast at a chosen time, block-averaged on the
// server (GET .../missions/*:currents), coloured by speed.
import {$, clear, el, missionByName, safely, state, tz} from './core.js';
import * as f from './format.js';

let curTimer = 0;
export function onCurSlider() {
  $('cur-time').textContent = f.formatTime(Number($('cur-slider').value) * 1000, tz());
  clearTimeout(curTimer);
  curTimer = setTimeout(() => safely('currents', loadCurrents)(), 250);
}

export async function loadCurrents() {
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

export function drawCurrents(c) {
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
