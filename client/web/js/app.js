// The operator dashboard: sign-in, then the fleet map, mission panel, currents, what-ifs and risk
// (fleet.js, mission.js, currents.js, whatif.js; shared state in core.js), all on the public REST
// API (api.js).
import {Api, ApiError, storedKey, storeKey} from './api.js';
import {$, now, report, resetBanner, safely, state, tz} from './core.js';
import {loadCurrents, onCurSlider} from './currents.js';
import {pollFleet, pollRisk, pollZones} from './fleet.js';
import * as f from './format.js';
import {loadIsochrones, onIsoSlider, selectMission} from './mission.js';
import {loadRiskMap} from './riskmap.js';
import {addStart, listWhatIfs, renderStarts, runWhatIf, setPicking} from './whatif.js';

const POLL_FLEET_MS = 5000;
const POLL_ZONES_MS = 60000;
const POLL_RISK_MS = 300000;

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
  resetBanner();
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
    riskMap: L.layerGroup(),  // the regional risk overlay (riskmap.js), off until asked for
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
  state.onAuthError = signOut;
  state.showTab = showTab;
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
  $('mission-select').addEventListener('change', (ev) => {
    selectMission(ev.target.value);
    if ($('show-risk-map').checked) safely('riskmap', loadRiskMap)();
  });
  $('iso-slider').addEventListener('input', onIsoSlider);
  $('iso-interval').addEventListener('change', () => safely('iso', loadIsochrones)());
  $('cur-slider').addEventListener('input', onCurSlider);
  $('cur-points').addEventListener('change', () => safely('currents', loadCurrents)());
  $('show-land').addEventListener('change', (ev) => toggleLayer('land', ev.target.checked));
  $('show-currents').addEventListener('change', (ev) => toggleLayer('currents', ev.target.checked));
  $('show-risk-map').addEventListener('change', (ev) => {
    toggleLayer('riskMap', ev.target.checked);
    if (ev.target.checked) safely('riskmap', loadRiskMap)();
  });
  $('risk-map-hours').addEventListener('change', () => {
    if ($('show-risk-map').checked) safely('riskmap', loadRiskMap)();
  });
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
