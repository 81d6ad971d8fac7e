// Open text in the page: a sample of the wide development set (shared/src/plan/eval_wide.jsonl)
// generates in the browser exactly as `interdreamer generate` does natively, sentences about the
// body alone play without an object, and the plan card says what it read differently and what it
// left out.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { startServer, launchBrowser, openPage, waitForFrame, captureCanvas, nativeGenerate } from './harness.mjs';

let server;
let browser;
before(async () => { server = await startServer(); browser = await launchBrowser('webgl2'); });
after(async () => { await browser?.close(); await server?.stop(); });

// The core crate's wide set, inside this repository (tests/e2e is two folders below its root).
const REPO = join(dirname(fileURLToPath(import.meta.url)), '..', '..');
const WIDE = join(REPO, 'shared', 'src', 'plan', 'eval_wide.jsonl');
const lines = readFileSync(WIDE, 'utf8').split('\n').filter((l) => l.trim()).map((l) => JSON.parse(l));
// Every 37th line: a spread over the set's sections, the same lines on every run.
const SAMPLE = lines.filter((_, i) => i % 37 === 0);

async function generate(page, text) {
  await page.evaluate(() => { delete document.body.dataset.sequenceFingerprint; });
  await page.fill('#prompt-text', text);
  await page.click('#generate');
  await page.waitForFunction(
    () => document.body.dataset.sequenceFingerprint || document.body.dataset.motionError,
    null,
    { timeout: 180_000 },
  );
  const data = await page.evaluate(() => ({ ...document.body.dataset }));
  assert.equal(data.motionError, undefined, `${text}: ${data.motionError}`);
  return { data, sequence: JSON.parse(await page.evaluate(() => window.interdreamerSequence)) };
}

test('a sample of the wide set generates in the page as it does natively', async (t) => {
  assert.ok(SAMPLE.length >= 7, `${SAMPLE.length} lines sampled`);
  assert.ok(SAMPLE.some((l) => l.object.includes(null)), 'the sample has a sentence without an object');
  const { context, page, errors } = await openPage(browser, `${server.url}/?autoplay=0&seed=2`);
  try {
    await waitForFrame(page);
    for (const line of SAMPLE) {
      const web = await generate(page, line.text);
      const cli = nativeGenerate(line.text, 2);
      t.diagnostic(`${line.text} -> ${web.sequence.object} (${web.sequence.human.length} frames)`);
      assert.equal(web.data.sequenceFingerprint, cli.summary.sequence_fingerprint, line.text);
      assert.equal(web.sequence.object, cli.summary.object, line.text);
      assert.ok(web.sequence.human.length > 10, line.text);
    }
    assert.deepEqual(errors, []);
  } finally {
    await context.close();
  }
});

// The body is one warm skin tone; the (blue) object is not.
const isSkin = (r, g, b) => r > 90 && r - b > 35 && r - g > 15;
const isObjectBlue = (r, g, b) => b > 90 && b - r > 45 && b - g > 10;
const count = (image, predicate) => {
  let n = 0;
  for (let i = 0; i < image.data.length; i += 4) {
    if (predicate(image.data[i], image.data[i + 1], image.data[i + 2])) n++;
  }
  return n;
};

test('a dance plays with no object in the scene, and the card says there is none', async () => {
  const { context, page, errors } = await openPage(browser, `${server.url}/?autoplay=0&seed=1`);
  try {
    await waitForFrame(page);
    const { data, sequence } = await generate(page, 'a person is dancing happily');
    assert.equal(sequence.object, null);
    assert.deepEqual(sequence.object_poses, []);
    assert.equal(data.planObject, '');
    assert.equal(data.quality, 'ok', data.qualityFailures);
    const card = await page.locator('#plan-card').textContent();
    assert.match(card, /none \(the body moves alone\)/);
    assert.doesNotMatch(card, /First contact/);
    // Mid-dance: the body is drawn, no object is.
    const frames = Number(data.motionFrames);
    await page.evaluate(() => {
      for (const id of ['plan-card', 'status']) document.getElementById(id).hidden = true;
    });
    const frame = Math.floor(frames / 2);
    await page.evaluate((f) => {
      const slider = document.getElementById('scrub');
      slider.value = String(f);
      slider.dispatchEvent(new Event('input', { bubbles: true }));
    }, frame);
    await page.waitForFunction((f) => document.body.dataset.motionFrame === String(f), frame, { timeout: 20_000 });
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    const image = await captureCanvas(page, 'open-text-dance');
    assert.ok(count(image, isSkin) > 1500, 'the body is drawn');
    assert.ok(count(image, isObjectBlue) < 50, 'an object is drawn');
    assert.deepEqual(errors, []);
  } finally {
    await context.close();
  }
});

test('a verb read by meaning shows its similarity, and a plan without an object fetches no world model', async () => {
  const { context, page, errors } = await openPage(browser, `${server.url}/?autoplay=0&seed=1`);
  const models = [];
  page.on('request', (r) => {
    if (r.url().includes('/assets/models/')) models.push(r.url());
  });
  try {
    await waitForFrame(page);
    const { sequence } = await generate(page, 'a person waltzes around');
    assert.equal(sequence.object, null);
    const read = await page.locator('#plan-card ul.interpretations li').allTextContents();
    assert.ok(
      read.some((l) => /^"waltzes around" → dance \(similarity 0\.[7-9]\d\)$/.test(l)),
      JSON.stringify(read),
    );
    assert.deepEqual(models, [], 'world models fetched for a plan without an object');
    assert.deepEqual(errors, []);
  } finally {
    await context.close();
  }
});

test('the plan card lists what it read differently and what it left out', async () => {
  const { context, page, errors } = await openPage(browser, `${server.url}/?autoplay=0&seed=1`);
  try {
    await waitForFrame(page);
    await page.fill('#prompt-text', 'a person stacks the tiny box on the toolbox');
    await page.click('#generate');
    await page.waitForSelector('#plan-card:not([hidden]) ul.ignored');
    const read = await page.locator('#plan-card ul.interpretations li').allTextContents();
    const left = await page.locator('#plan-card ul.ignored li').allTextContents();
    assert.ok(read.some((l) => /"stacks" → put down/.test(l)), JSON.stringify(read));
    assert.ok(left.some((l) => /toolbox.*another object/.test(l)), JSON.stringify(left));
    // The card is text: the phrases a user typed never become markup.
    assert.equal(await page.locator('#plan-card ul.ignored img').count(), 0);
    await page.waitForFunction(
      () => document.body.dataset.sequenceFingerprint || document.body.dataset.motionError,
      null,
      { timeout: 180_000 },
    );
    assert.deepEqual(errors, []);
  } finally {
    await context.close();
  }
});
