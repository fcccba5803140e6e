// Shared by the dashboard's views (fleet.js, mission.js, currents.js, whatif.js, app.js): the
// page state, the server clock, text-only DOM helpers, the banner and the error handling.
// Operator-provided strings only ever reach the page through textContent or DOM nodes built
// here (never innerHTML), so a name holding "<script>" is text.
import {ApiError} from './api.js';

export const $ = (id) => document.getElementById(id);
export const tz = () => new Date().getTimezoneOffset();

export const state = {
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
  // Set by app.js: sign out with a message, and show a view.
  onAuthError: (message) => {},
  showTab: (name) => {},
};

export function now() {
  return Date.now() + state.skewMs;
}

// ---- DOM helpers (text only) ----

export function el(tag, attrs = {}, ...children) {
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

export function clear(node) {
  while (node.firstChild) node.removeChild(node.firstChild);
}

export function definitionList(rows) {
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

export function shortName(name) {
  const parts = String(name || '').split('/');
  return parts[parts.length - 1] || '';
}

let bannerSources = new Map();
// Forgets every message (at sign-out).
export function resetBanner() {
  bannerSources = new Map();
  setBanner('x', '');
}

export function setBanner(source, message, bad) {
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

export function setConnection(ok) {
  const c = $('conn');
  c.textContent = ok ? 'connected' : 'offline';
  c.className = ok ? 'badge ok' : 'badge down';
}

// Errors of background work: shown, never thrown (no unhandled rejections, no console noise).
export function report(source, e) {
  if (e instanceof ApiError) {
    if (e.kind === 'auth') return state.onAuthError(`The server refused the API key: ${e.message}`);
    if (e.kind === 'down') {
      setConnection(false);
      return setBanner('conn', `Cannot reach the server at ${location.host}: retrying.`, true);
    }
    return setBanner(source, `${e.message}`, e.kind === 'server');
  }
  setBanner(source, `Unexpected error: ${e && e.message ? e.message : e}`, true);
}

export function safely(source, fn) {
  return async (...args) => {
    try {
      await fn(...args);
      if (source !== 'conn') setBanner(source, '');
    } catch (e) {
      report(source, e);
    }
  };
}

export function tooltipNode(...lines) {
  const d = el('div');
  lines.forEach((line, i) => {
    if (i) d.appendChild(el('br'));
    d.appendChild(document.createTextNode(line));
  });
  return d;
}

export function missionByName(name) {
  return state.missions.find((m) => m.name === name);
}

export const SVG = 'http://www.w3.org/2000/svg';
export function svg(tag, attrs) {
  const e = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, String(v));
  return e;
}

export function stableKey(x) {
  return JSON.stringify(x, (k, v) => (k === 'age_s' ? undefined : v));
}
