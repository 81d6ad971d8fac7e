// Share links: a sequence stored with POST /api/share opens at /s/{id} and plays, with its prompt
// and seed in the form; text from a shared sequence is never turned into HTML.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { startServer, launchBrowser, openPage, waitForFrame } from './harness.mjs';

let server;
let browser;
let dir;
before(async () => {
  dir = mkdtempSync(join(tmpdir(), 'interdreamer-share-'));
  server = await startServer(['--database-url', `sqlite://${join(dir, 'shares.db')}`]);
  browser = await launchBrowser('webgl2');
});
after(async () => {
  await browser?.close();
  await server?.stop();
  if (dir) rmSync(dir, { recursive: true, force: true });
});

const PROMPT = 'a person walks forward 2 meters and sits on the chair';

/** A sequence made natively by the CLI, as JSON text. */
function nativeSequence(seed) {
  const out = join(dir, `seq-${seed}.json`);
  execFileSync(process.env.INTERDREAMER_BIN, [
    'motion', '--seed', String(seed), '--out', out,
    '--objects', `${process.env.INTERDREAMER_WEB_ROOT}/assets/objects`, PROMPT,
  ], { encoding: 'utf8' });
  return readFileSync(out, 'utf8');
}

async function share(json) {
  const response = await fetch(`${server.url}/api/share`, {
    method: 'POST', headers: { 'content-type': 'application/json' }, body: json,
  });
  assert.equal(response.status, 201, await response.clone().text());
  return response.json();
}

async function openShared(url) {
  const opened = await openPage(browser, `${server.url}${url}?autoplay=0`);
  await waitForFrame(opened.page);
  await opened.page.waitForFunction(
    () => document.body.dataset.sharedSequence || document.body.dataset.motionError,
    null,
    { timeout: 60_000 },
  );
  return opened;
}

test('a shared sequence opens at its link and plays with its prompt and seed', async () => {
  const json = nativeSequence(3);
  const sequence = JSON.parse(json);
  const { id, url } = await share(json);
  assert.equal(url, `/s/${id}`);
  // The stored document comes back byte for byte.
  assert.equal(await (await fetch(`${server.url}/api/share/${id}`)).text(), json);

  const { context, page, errors } = await openShared(url);
  const data = await page.evaluate(() => ({ ...document.body.dataset }));
  assert.equal(data.motionError, undefined, data.motionError);
  assert.equal(data.sharedSequence, id);
  assert.equal(Number(data.motionFrames), sequence.human.length);
  assert.equal(data.planObject, 'chairwood');
  assert.equal(await page.inputValue('#prompt-text'), PROMPT);
  assert.equal(await page.inputValue('#seed'), '3');
  // It plays: scrubbing shows another frame.
  await page.evaluate(() => {
    const slider = document.getElementById('scrub');
    slider.value = '100';
    slider.dispatchEvent(new Event('input', { bubbles: true }));
  });
  await page.waitForFunction(() => document.body.dataset.motionFrame === '100', null, { timeout: 20_000 });
  assert.deepEqual(errors, []);
  await context.close();
});

test('text in a shared sequence is shown as text: markup in it never runs', async () => {
  const sequence = JSON.parse(nativeSequence(4));
  const attack = '<img src=x onerror="window.__pwned = 1"><script>window.__pwned = 2</script>';
  sequence.prompt = attack;
  sequence.plan.rewritten = `${attack} walks`;
  sequence.plan.reasoning = [attack];
  const { url } = await share(JSON.stringify(sequence));
  const { context, page, errors } = await openShared(url);
  const data = await page.evaluate(() => ({ ...document.body.dataset }));
  assert.equal(data.motionError, undefined, data.motionError);
  await page.waitForTimeout(500);
  assert.equal(await page.evaluate(() => window.__pwned), undefined, 'markup from the sequence ran');
  assert.equal(await page.evaluate(() => document.querySelectorAll('img[src="x"], main script').length), 0);
  assert.equal(await page.inputValue('#prompt-text'), attack);
  // The plan card shows the markup as literal text.
  assert.ok((await page.textContent('body')).includes('<img src=x'), 'the rewritten text is not shown');
  assert.deepEqual(errors, []);
  await context.close();
});

test('a share link that does not exist says so instead of breaking', async () => {
  const { context, page, errors } = await openShared('/s/zzzzzzzzzzzzzzzzzzzzzzzzzz');
  const data = await page.evaluate(() => ({ ...document.body.dataset }));
  assert.match(data.motionError ?? '', /shared sequence/);
  assert.match(data.motionError, /404/);
  assert.equal(data.sharedSequence, undefined);
  // A console error for the failed request is expected; no script errors.
  assert.deepEqual(errors.filter((e) => !e.startsWith('console:')), []);
  await context.close();
});

test('the Share button stores the generated sequence and its link opens the same sequence', async () => {
  const { context, page, errors } = await openPage(browser, `${server.url}/?autoplay=0&seed=5`);
  await context.grantPermissions(['clipboard-read', 'clipboard-write'], { origin: server.url });
  await waitForFrame(page);
  assert.equal(await page.locator('#share').isDisabled(), true, 'nothing to share yet');
  await page.fill('#prompt-text', 'a person picks up the small box with both hands and carries it to the left');
  await page.click('#generate');
  await page.waitForFunction(() => document.body.dataset.motionFrames || document.body.dataset.motionError,
    null, { timeout: 120_000 });
  const made = await page.evaluate(() => ({ ...document.body.dataset, json: window.interdreamerSequence }));
  assert.equal(made.motionError, undefined, made.motionError);
  assert.equal(await page.locator('#share').isDisabled(), false);
  await page.click('#share');
  await page.waitForFunction(() => document.body.dataset.shareUrl, null, { timeout: 30_000 });
  const link = await page.evaluate(() => document.body.dataset.shareUrl);
  assert.match(link, new RegExp(`^${server.url}/s/[A-Za-z0-9]+$`));
  const status = await page.locator('#status').textContent();
  assert.ok(status.includes(link), status);
  if (status.startsWith('Link copied')) {
    assert.equal(await page.evaluate(() => navigator.clipboard.readText()), link);
  }
  // The server holds the page's document byte for byte.
  const id = link.split('/s/')[1];
  assert.equal(await (await fetch(`${server.url}/api/share/${id}`)).text(), made.json);
  await context.close();

  // A fresh context opens the link and shows the same sequence (same fingerprint).
  const opened = await openShared(`/s/${id}`);
  const data = await opened.page.evaluate(() => ({ ...document.body.dataset }));
  assert.equal(data.motionError, undefined, data.motionError);
  assert.equal(data.sharedSequence, id);
  assert.equal(data.sequenceFingerprint, made.sequenceFingerprint);
  assert.equal(Number(data.motionFrames), JSON.parse(made.json).human.length);
  assert.equal(await opened.page.inputValue('#seed'), '5');
  assert.equal(await opened.page.locator('#share').isDisabled(), false, 'a shared sequence can be shared on');
  assert.deepEqual(errors, []);
  assert.deepEqual(opened.errors, []);
  await opened.context.close();
});
