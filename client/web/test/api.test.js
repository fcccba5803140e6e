// The REST client (js/api.js) against a fake fetch: bearer header, conditional GETs with the last
// ETag (a 304 reuses the stored body), the key kept out of URLs, and errors by kind.
import assert from 'node:assert/strict';
import {test} from 'node:test';

import {Api, ApiError, storedKey, storeKey} from '../js/api.js';

function fakeServer() {
  const seen = [];
  const body = JSON.stringify({vessels: [{name: 'operators/a/vessels/v1'}]});
  const fetchFn = async (url, init) => {
    seen.push({url, init});
    const h = init.headers;
    if (h['if-none-match'] === '"e1"') {
      return {status: 304, ok: false, headers: new Map(), text: async () => ''};
    }
    return {status: 200, ok: true, headers: new Map([['etag', '"e1"']]), text: async () => body};
  };
  return {seen, fetchFn};
}

test('GETs carry the bearer key in a header and revalidate with the last ETag', async () => {
  const s = fakeServer();
  const api = new Api('secret-key', s.fetchFn);
  const a = await api.get('/v1/operators/a/vessels', {page_size: 10});
  const b = await api.get('/v1/operators/a/vessels', {page_size: 10});
  assert.equal(s.seen.length, 2);
  assert.equal(s.seen[0].init.headers.authorization, 'Bearer secret-key');
  assert.equal(s.seen[0].init.headers['if-none-match'], undefined);
  assert.equal(s.seen[1].init.headers['if-none-match'], '"e1"');
  assert.equal(s.seen[0].init.cache, 'no-store');
  assert.deepEqual(b, a);
  assert.equal(api.notModified, 1);
  for (const c of s.seen) assert.ok(!c.url.includes('secret-key'));
  assert.equal(s.seen[0].url, '/v1/operators/a/vessels?page_size=10');
});

test('a network failure is a "down" error, an HTTP error keeps its status', async () => {
  const down = new Api('k', async () => {
    throw new TypeError('Failed to fetch');
  });
  await assert.rejects(down.get('/v1/caller'), (e) => e instanceof ApiError && e.kind === 'down');
  const refused = new Api('k', async () => ({
    status: 401, ok: false, headers: new Map(),
    text: async () => JSON.stringify({error: {message: 'unknown API key'}}),
  }));
  await assert.rejects(refused.get('/v1/caller'),
      (e) => e.kind === 'auth' && e.status === 401 && e.message === 'unknown API key');
});

test('the key is stored in the given (session) storage and removed on sign-out', () => {
  const m = new Map();
  const storage = {getItem: (k) => (m.has(k) ? m.get(k) : null), setItem: (k, v) => m.set(k, v),
    removeItem: (k) => m.delete(k)};
  assert.equal(storedKey(storage), '');
  storeKey(storage, 'abc');
  assert.equal(storedKey(storage), 'abc');
  storeKey(storage, '');
  assert.equal(storedKey(storage), '');
  assert.equal(m.size, 0);
});

test('an unchanged list (every page 304) is the very same array, a changed one a new array',
    async () => {
      let version = 1;
      const fetchFn = async (url, init) => {
        const etag = `"v${version}"`;
        if (init.headers['if-none-match'] === etag) {
          return {status: 304, ok: false, headers: new Map(), text: async () => ''};
        }
        return {status: 200, ok: true, headers: new Map([['etag', etag]]),
          text: async () => JSON.stringify({missions: [{name: `m${version}`}]})};
      };
      const api = new Api('k', fetchFn);
      const a = await api.listAll('/v1/operators/a/missions', 'missions');
      const b = await api.listAll('/v1/operators/a/missions', 'missions');
      assert.equal(a, b);
      version = 2;
      const c = await api.listAll('/v1/operators/a/missions', 'missions');
      assert.notEqual(c, a);
      assert.deepEqual(c, [{name: 'm2'}]);
    });
