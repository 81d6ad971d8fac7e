// Local-first: after the first visit the service worker keeps the app and its assets, so that the
// page loads and generates with the server gone (killed, not emulated), while LLM planning and
// sharing say they are unavailable. Also measured here: page load to first frame on loopback and
// the bytes a first visit transfers.

import { test, after } from 'node:test';
import assert from 'node:assert/strict';
import { writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { startServer, launchBrowser, waitForFrame, artifactsDir } from './harness.mjs';

let server;
let browser;
after(async () => { await browser?.close(); await server?.stop(); });

const CARRY = 'a person picks up the small box with both hands and carries it to the left';
const KICK = 'a person kicks the ball';

/** Types a prompt and seed, presses Generate, and returns the sequence's fingerprint and object. */
async function generate(page, prompt, seed = 3) {
  await page.evaluate(() => { delete document.body.dataset.sequenceFingerprint; delete document.body.dataset.motionError; });
  await page.fill('#prompt-text', prompt);
  await page.fill('#seed', String(seed));
  await page.click('#generate');
  await page.waitForFunction(
    () => document.body.dataset.sequenceFingerprint || document.body.dataset.motionError,
    null,
    { timeout: 120_000 },
  );
  const d = await page.evaluate(() => ({ ...document.body.dataset }));
  assert.equal(d.motionError, undefined, `generation failed: ${d.motionError}`);
  return { fingerprint: d.sequenceFingerprint, object: d.planObject };
}

/** The URLs in the page's service-worker caches. */
const cachedPaths = (page) => page.evaluate(async () => {
  const paths = [];
  for (const name of await caches.keys()) {
    const cache = await caches.open(name);
    for (const request of await cache.keys()) paths.push(new URL(request.url).pathname);
  }
  return paths;
});

/** Sums the bytes on the wire (CDP's encodedDataLength) of every response the page gets. */
async function countTransfer(context, page) {
  const cdp = await context.newCDPSession(page);
  await cdp.send('Network.enable');
  const responses = new Map();
  cdp.on('Network.responseReceived', (e) => responses.set(e.requestId, {
    url: e.response.url,
    encoding: e.response.headers['content-encoding'] ?? e.response.headers['Content-Encoding'] ?? '',
  }));
  const bytes = new Map();
  cdp.on('Network.loadingFinished', (e) => bytes.set(e.requestId, e.encodedDataLength));
  return {
    total: () => [...bytes.values()].reduce((a, b) => a + b, 0),
    encodingOf: (suffix) => [...responses.values()].find((r) => r.url.endsWith(suffix))?.encoding,
    count: () => responses.size,
  };
}

// The time to first frame is a benchmark figure (target: under 2 s), printed and written to
// `first-visit.json`, not asserted: it measures the machine as much as the page (2,223 ms once
// with the data generator using both cores, 1,159 ms idle). The bytes are asserted.
test('a first visit transfers at most 4 MB brotli, with a generation, and reports its time to first frame', async (t) => {
  server = await startServer();
  browser = await launchBrowser('webgl2');
  // No service worker here, so that every byte goes through the page (a worker's own fetches
  // are not the page's); the worker changes nothing of what a first visit downloads.
  const context = await browser.newContext({ viewport: { width: 1280, height: 720 }, serviceWorkers: 'block' });
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (error) => errors.push(String(error)));
  const transfer = await countTransfer(context, page);
  const started = Date.now();
  await page.goto(server.url + '/');
  await waitForFrame(page);
  const firstFrameMs = Date.now() - started;
  const loadBytes = transfer.total();
  const loadRequests = transfer.count();
  const generation = await generate(page, CARRY);
  const withGenerationBytes = transfer.total();
  const figures = {
    firstFrameMs, firstFrameTargetMs: 2000, loadBytes, loadRequests, withGenerationBytes,
    requests: transfer.count(), wasmEncoding: transfer.encodingOf('.wasm'), fingerprint: generation.fingerprint,
  };
  t.diagnostic(JSON.stringify(figures));
  t.diagnostic(`first frame after ${firstFrameMs} ms (target under 2000 ms: ${firstFrameMs < 2000 ? 'met' : 'missed'})`);
  writeFileSync(join(artifactsDir(), 'first-visit.json'), JSON.stringify(figures, null, 2));
  assert.equal(figures.wasmEncoding, 'br', 'the wasm was not sent brotli-compressed');
  assert.ok(Number.isFinite(firstFrameMs) && firstFrameMs > 0, `no time to first frame (${firstFrameMs})`);
  assert.ok(loadBytes <= 4_000_000, `the first visit transferred ${loadBytes} bytes before its first frame`);
  assert.ok(withGenerationBytes <= 4_000_000, `the first visit with a generation transferred ${withGenerationBytes} bytes`);
  assert.deepEqual(errors, []);
  await context.close();
});

test('after the first visit the app loads and generates with the server gone; sharing says it is unavailable', async (t) => {
  server ??= await startServer();
  browser ??= await launchBrowser('webgl2');
  const context = await browser.newContext({ viewport: { width: 1280, height: 720 } });
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (error) => errors.push(String(error)));
  await page.goto(server.url + '/');
  await waitForFrame(page);
  await page.waitForFunction(() => navigator.serviceWorker.controller !== null, null, { timeout: 30_000 });
  assert.equal(await page.evaluate(() => document.body.dataset.server), 'online');
  const online = await generate(page, CARRY);

  // After the first generation the page asks the worker to keep every object and its maps.
  await page.waitForFunction(() => /^(\d+)\/\1$/.test(document.body.dataset.offlineWarm ?? ''), null, { timeout: 60_000 });
  const cached = await cachedPaths(page);
  const warm = await page.evaluate(() => document.body.dataset.offlineWarm);
  t.diagnostic(`${cached.length} cached URLs; warm-up kept ${warm}`);
  assert.ok(cached.filter((p) => p.startsWith('/assets/objects/')).length >= 30, 'the object catalogue is not cached');
  assert.ok(cached.filter((p) => p.startsWith('/api/retrieval/')).length >= 30, 'the contact maps are not cached');
  assert.ok(!cached.some((p) => p.startsWith('/api/config') || p.startsWith('/api/plan')), 'config or planning was cached');

  // The server is gone: killed, and nothing listens on its port any more.
  await server.stop();
  assert.equal((await fetch(server.url + '/healthz').then(() => 'up', () => 'down')), 'down');
  await page.reload();
  await waitForFrame(page);
  await page.waitForFunction(() => document.body.dataset.server === 'offline', null, { timeout: 10_000 });

  // The same prompt and seed give the same sequence offline (models, object and maps from the cache).
  const offline = await generate(page, CARRY);
  assert.equal(offline.fingerprint, online.fingerprint);
  // An object never generated with online works too.
  const kick = await generate(page, KICK);
  assert.equal(kick.object, 'basketball');

  // Sharing says it is unavailable, and the page keeps the sequence.
  await page.click('#share');
  await page.waitForFunction(() => /unavailable/.test(document.getElementById('status').textContent), null, { timeout: 10_000 });
  assert.match(await page.textContent('#status'), /sharing is unavailable: the server cannot be reached/);
  assert.equal(await page.isEnabled('#share'), true);
  assert.deepEqual(errors, []);
  await context.close();
});
