// The regional stranding-risk overlay: contours of the selected mission's map (GET
// .../missions/*:exportRiskMap?format=GEOJSON), the probability of stranding while floating
// within the chosen horizon, at 1, 5, 20 and 50 %. The server computes the map after each solve;
// until then it answers NOT_FOUND and the note says so.
import {ApiError, decodeBase64Utf8} from './api.js';
import {$, missionByName, state, tz} from './core.js';
import * as f from './format.js';

export async function loadRiskMap() {
  const g = state.layers.riskMap;
  const m = missionByName(state.selectedMission);
  if (!m || m.value_state !== 'READY') {
    g.clearLayers();
    $('risk-map-note').textContent = 'Select a mission with a value function.';
    return;
  }
  const hours = Number($('risk-map-hours').value);
  let res;
  try {
    res = await state.api.get(`/v1/${m.name}:exportRiskMap`,
        {format: 'GEOJSON', horizon_hours: hours});
  } catch (e) {
    if (e instanceof ApiError && e.status === 404) {
      g.clearLayers();
      document.body.dataset.riskMapSegments = '0';
      $('risk-map-note').textContent =
          'No regional risk map for this mission yet: the server computes one after each solve.';
      return;
    }
    throw e;
  }
  if (state.selectedMission !== m.name) return;
  const fc = JSON.parse(decodeBase64Utf8(res.data || ''));
  const feats = (fc && fc.features) || [];
  const layer = L.geoJSON(fc, {
    style: (feat) => ({
      color: f.riskContourColour(feat.properties ? feat.properties.probability : NaN),
      weight: 2, fill: false, className: 'risk-contour',
    }),
    onEachFeature: (feat, l) => {
      const text = `P(strand within ${hours} h) = ${f.formatPercent(feat.properties.probability)}`;
      const tip = document.createElement('span');
      tip.textContent = text;  // numbers only, but never HTML
      l.bindTooltip(tip);
    },
  });
  g.clearLayers();
  g.addLayer(layer);
  let segments = 0;
  for (const x of feats) segments += ((x.geometry && x.geometry.coordinates) || []).length;
  document.body.dataset.riskMapSegments = String(segments);
  const info = res.map || {};
  const start = info.starts && info.starts.length ? f.formatTime(f.parseRfc3339(info.starts[0]), tz()) : '';
  $('risk-map-note').textContent =
      `Floating from each ${info.spacing_deg}° cell, ${info.members} members, drifts starting ` +
      `${start}: contours at ${feats.map((x) => f.formatPercent(x.properties.probability)).join(', ')} ` +
      `within ${hours} h (${segments} segments).`;
}
