// The dashboard's REST client: every call goes to the server's public REST API (/v1/...) with
// "authorization: Bearer KEY". The key lives in sessionStorage only (never in a URL, a log or
// localStorage). GETs are conditional (If-None-Match with the last ETag of that URL; a 304
// reuses the last body), so polling costs the server a hash, not a transfer.

const KEY_ITEM = 'hitchhike.apiKey';

export class ApiError extends Error {
  // kind: 'auth' (401/403 of the key), 'down' (no answer), 'client' (4xx), 'server' (5xx).
  constructor(kind, status, message, reason) {
    super(message);
    this.kind = kind;
    this.status = status;
    this.reason = reason || '';
  }
}

// The error of an HTTP answer from its status and AIP-193 body ({"error": {code, message,
// status, details: [{reason}]}}).
export function errorFromResponse(status, body) {
  let message = `HTTP ${status}`;
  let reason = '';
  const e = body && body.error;
  if (e && typeof e.message === 'string' && e.message !== '') message = e.message;
  if (e && Array.isArray(e.details)) {
    for (const d of e.details) {
      if (d && typeof d.reason === 'string') reason = d.reason;
    }
  }
  const kind = status === 401 ? 'auth' : status >= 500 ? 'server' : 'client';
  return new ApiError(kind, status, message, reason);
}

export function storedKey(storage) {
  try {
    return storage.getItem(KEY_ITEM) || '';
  } catch (e) {
    return '';
  }
}

export function storeKey(storage, key) {
  if (key) storage.setItem(KEY_ITEM, key);
  else storage.removeItem(KEY_ITEM);
}

// Base64 (as the proto JSON mapping prints bytes) to a UTF-8 string.
export function decodeBase64Utf8(b64) {
  const bin = atob(b64);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; ++i) bytes[i] = bin.charCodeAt(i);
  return new TextDecoder().decode(bytes);
}

export class Api {
  constructor(key, fetchFn) {
    this.key = key;
    this.fetch = fetchFn || ((...a) => fetch(...a));
    this.etags = new Map();  // url -> {etag, body}
    this.lists = new Map();  // path -> {pages, out}
    this.calls = 0;
    this.notModified = 0;
  }

  async request(method, path, {query, body} = {}) {
    let url = path;
    if (query) {
      const q = new URLSearchParams();
      for (const [k, v] of Object.entries(query)) {
        if (v !== undefined && v !== null && v !== '') q.set(k, String(v));
      }
      const s = q.toString();
      if (s) url += `?${s}`;
    }
    const headers = {'authorization': `Bearer ${this.key}`};
    const cached = method === 'GET' ? this.etags.get(url) : undefined;
    if (cached) headers['if-none-match'] = cached.etag;
    if (body !== undefined) headers['content-type'] = 'application/json';
    let res;
    this.calls++;
    try {
      res = await this.fetch(url, {
        method,
        headers,
        body: body === undefined ? undefined : JSON.stringify(body),
        cache: 'no-store',
        credentials: 'omit',
        referrerPolicy: 'no-referrer',
      });
    } catch (e) {
      throw new ApiError('down', 0, 'The server does not answer (is hitchhiked running?)');
    }
    if (res.status === 304 && cached) {
      this.notModified++;
      return cached.body;
    }
    let parsed = null;
    const text = await res.text();
    if (text) {
      try {
        parsed = JSON.parse(text);
      } catch (e) {
        parsed = null;
      }
    }
    if (!res.ok) throw errorFromResponse(res.status, parsed);
    const etag = res.headers.get('etag');
    if (method === 'GET' && etag) this.etags.set(url, {etag, body: parsed});
    return parsed;
  }

  get(path, query) {
    return this.request('GET', path, {query});
  }
  post(path, body) {
    return this.request('POST', path, {body: body || {}});
  }

  // Every item of a paginated list (AIP-158), at most `limit`. When every page came back
  // unchanged (304), the very same array as last time: callers may compare by identity.
  async listAll(path, field, limit = 5000) {
    const out = [];
    const pages = [];
    let token = '';
    do {
      const page = await this.get(path, {page_size: 1000, page_token: token});
      pages.push(page);
      for (const x of (page && page[field]) || []) out.push(x);
      token = (page && page.next_page_token) || '';
    } while (token && out.length < limit);
    const last = this.lists.get(path);
    if (last && last.pages.length === pages.length && last.pages.every((p, i) => p === pages[i])) {
      return last.out;
    }
    this.lists.set(path, {pages, out});
    return out;
  }
}
