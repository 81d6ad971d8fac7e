// The local history: every generation is kept in IndexedDB with a thumbnail, listed newest first,
// survives a reload, reopens as the same sequence, can be deleted, and keeps only the last 50.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { startServer, launchBrowser, openPage, waitForFrame } from './harness.mjs';

let server;
let browser;
before(async () => { server = await startServer(); browser = await launchBrowser('webgl2'); });
after(async () => { await browser?.close(); await server?.stop(); });

const HOSTILE = 'a person kicks the ball <img src=x onerror="window.__pwned=true"> with the left foot';

/** Generates `prompt` with `seed`; resolves once the entry is in the history, with its fingerprint and id. */
async function generate(page, prompt, seed) {
  const before = await page.evaluate(() => document.body.dataset.historyLast ?? '');
  await page.evaluate(() => { delete document.body.dataset.sequenceFingerprint; });
  await page.fill('#prompt-text', prompt);
  await page.fill('#seed', String(seed));
  await page.click('#generate');
  await page.waitForFunction(
    (b) => document.body.dataset.motionError || document.body.dataset.historyError
      || (document.body.dataset.sequenceFingerprint && (document.body.dataset.historyLast ?? '') !== b),
    before,
    { timeout: 120_000 },
  );
  const d = await page.evaluate(() => ({ ...document.body.dataset }));
  assert.equal(d.motionError, undefined);
  assert.equal(d.historyError, undefined);
  return { fingerprint: d.sequenceFingerprint, id: Number(d.historyLast) };
}

const items = (page) => page.$$eval('#history-list li', (lis) => lis.map((li) => ({
  id: Number(li.dataset.historyId),
  prompt: li.querySelector('.prompt-text').textContent,
  meta: li.querySelector('.meta').textContent,
  thumbnail: li.querySelector('img')?.getAttribute('src') ?? '',
})));

/** Mean and spread of a thumbnail's luminance, decoded by the browser. */
const thumbnailStats = (page, src) => page.evaluate(async (url) => {
  const img = new Image();
  img.src = url;
  await img.decode();
  const canvas = document.createElement('canvas');
  canvas.width = img.naturalWidth; canvas.height = img.naturalHeight;
  const ctx = canvas.getContext('2d');
  ctx.drawImage(img, 0, 0);
  const { data } = ctx.getImageData(0, 0, canvas.width, canvas.height);
  let sum = 0; let sq = 0; const n = data.length / 4;
  for (let i = 0; i < data.length; i += 4) {
    const l = 0.299 * data[i] + 0.587 * data[i + 1] + 0.114 * data[i + 2];
    sum += l; sq += l * l;
  }
  const mean = sum / n;
  return { width: img.naturalWidth, height: img.naturalHeight, mean, std: Math.sqrt(Math.max(sq / n - mean * mean, 0)) };
}, src);

test('generations are kept with thumbnails, survive a reload, reopen as the same sequence, and can be deleted', async (t) => {
  const { page, context, errors } = await openPage(browser, server.url + '/?autoplay=0');
  await waitForFrame(page);
  await page.evaluate(() => { window.__pwned = false; });
  assert.equal(await page.evaluate(() => document.body.dataset.historyCount), '0');
  const first = await generate(page, 'a person picks up the small box with both hands and carries it to the left', 4);
  const second = await generate(page, HOSTILE, 9);
  assert.ok(second.id > first.id);

  await page.click('#history-toggle');
  assert.equal(await page.getAttribute('#history-toggle', 'aria-expanded'), 'true');
  await page.waitForSelector('#history:not([hidden])');
  let listed = await items(page);
  assert.deepEqual(listed.map((i) => i.id), [second.id, first.id], 'newest first');
  assert.equal(listed[0].prompt, HOSTILE, 'the prompt is shown as typed, as text');
  assert.match(listed[0].meta, /seed 9 · basketball · \d+\.\d s · just now/);
  assert.match(listed[1].meta, /seed 4 · boxsmall/);
  for (const item of listed) {
    assert.match(item.thumbnail, /^data:image\/jpeg;base64,/);
    const stats = await thumbnailStats(page, item.thumbnail);
    t.diagnostic(JSON.stringify(stats));
    assert.equal(stats.width, 160);
    assert.ok(stats.std > 8, `the thumbnail is blank: ${JSON.stringify(stats)}`);
  }
  assert.equal(await page.locator('#history-list img[src="x"]').count(), 0);
  assert.equal(await page.evaluate(() => window.__pwned), false);

  // A reload keeps the history; opening the older entry plays that very sequence.
  await page.reload();
  await waitForFrame(page);
  await page.waitForFunction(() => document.body.dataset.historyCount === '2', null, { timeout: 10_000 });
  await page.click('#history-toggle');
  await page.click(`#history-list li[data-history-id="${first.id}"] button[data-action="open"]`);
  await page.waitForFunction((id) => document.body.dataset.historyOpened === String(id), first.id, { timeout: 30_000 });
  assert.equal(await page.evaluate(() => document.body.dataset.sequenceFingerprint), first.fingerprint);
  assert.equal(await page.inputValue('#seed'), '4');
  assert.match(await page.inputValue('#prompt-text'), /small box/);
  assert.ok(Number(await page.evaluate(() => document.body.dataset.motionFrames)) > 0);

  // Delete the newer one: the list and the store lose it, and stay so after a reload.
  await page.click(`#history-list li[data-history-id="${second.id}"] button[data-action="delete"]`);
  await page.waitForFunction(() => document.body.dataset.historyCount === '1', null, { timeout: 10_000 });
  listed = await items(page);
  assert.deepEqual(listed.map((i) => i.id), [first.id]);
  await page.reload();
  await waitForFrame(page);
  await page.waitForFunction(() => document.body.dataset.historyCount === '1', null, { timeout: 10_000 });
  assert.deepEqual(errors, []);
  await context.close();
});

test('the history keeps the last 50 generations: a new one pushes the oldest out', async () => {
  const { page, context, errors } = await openPage(browser, server.url + '/?autoplay=0');
  await waitForFrame(page);
  await page.waitForFunction(() => document.body.dataset.historyCount === '0', null, { timeout: 10_000 });
  // Fifty older entries, written straight into the page's store (as 50 earlier generations would).
  await page.evaluate(() => new Promise((resolve, reject) => {
    const open = indexedDB.open('interdreamer', 1);
    open.onerror = () => reject(open.error);
    open.onsuccess = () => {
      const db = open.result;
      const tx = db.transaction(['summaries', 'sequences'], 'readwrite');
      for (let i = 1; i <= 50; i++) {
        tx.objectStore('summaries').put({ id: i, prompt: `old ${i}`, seed: i, object: 'boxsmall', frames: 30, createdMs: Date.now() - 3_600_000, thumbnail: '' });
        tx.objectStore('sequences').put('{}', i);
      }
      tx.oncomplete = () => { db.close(); resolve(); };
      tx.onerror = () => reject(tx.error);
    };
  }));
  const fresh = await generate(page, 'a person kicks the ball', 2);
  assert.equal(fresh.id, 51);
  await page.click('#history-toggle');
  await page.waitForFunction(() => document.body.dataset.historyCount === '50', null, { timeout: 10_000 });
  const listed = await items(page);
  assert.equal(listed.length, 50);
  assert.equal(listed[0].id, 51);
  assert.equal(listed.at(-1).id, 2, 'the oldest entry was not the one removed');
  assert.ok(!listed.some((i) => i.id === 1));
  assert.match(listed.at(-1).meta, /1 h ago/);
  // Its sequence went with it.
  const gone = await page.evaluate(() => new Promise((resolve) => {
    const open = indexedDB.open('interdreamer', 1);
    open.onsuccess = () => {
      const get = open.result.transaction('sequences').objectStore('sequences').get(1);
      get.onsuccess = () => { resolve(get.result === undefined); open.result.close(); };
    };
  }));
  assert.equal(gone, true);
  // A broken entry (its sequence is not a sequence) says so when opened, without breaking the page.
  await page.click('#history-list li[data-history-id="2"] button[data-action="open"]');
  await page.waitForFunction(() => document.body.dataset.historyError, null, { timeout: 10_000 });
  assert.match(await page.textContent('#status'), /cannot be opened/);
  assert.deepEqual(errors, []);
  await context.close();
});
