// Simulated interaction data in the web app: `interdreamer-train gen` makes a few physics-simulated
// sequences, `interdreamer-train export` turns them into Sequence documents, and each one is shared
// and played at its /s/{id} link. The object is drawn where the simulation put it: it moves with the
// person while held, and sits next to the body, not away from it, in the frames labelled as contact.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, readdirSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { startServer, launchBrowser, openPage, waitForFrame, captureCanvas } from './harness.mjs';

let server;
let browser;
let dir;
before(async () => {
  dir = mkdtempSync(join(tmpdir(), 'interdreamer-dataset-'));
  server = await startServer(['--database-url', `sqlite://${join(dir, 'shares.db')}`]);
  browser = await launchBrowser('webgl2');
});
after(async () => {
  await browser?.close();
  await server?.stop();
  if (dir) rmSync(dir, { recursive: true, force: true });
});

const train = (args) => {
  const bin = process.env.INTERDREAMER_TRAIN_BIN;
  if (!bin) throw new Error('INTERDREAMER_TRAIN_BIN is not set; run the e2e tests through `cargo xtask e2e`');
  return execFileSync(bin, args, { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });
};

const isObjectBlue = (r, g, b) => b > 90 && b - r > 45 && b - g > 10;
const isBody = (r, g, b) => r > 110 && r - b > 60 && r - g > 25;

/** Pixel count, bounding box and centroid of the pixels matching `predicate`. */
function silhouette(image, predicate) {
  const { width: w, height: h, data: px } = image;
  let n = 0; let sx = 0; let sy = 0;
  let left = w; let right = -1; let top = h; let bottom = -1;
  for (let y = 0; y < h; y++) {
    for (let x = 0; x < w; x++) {
      const i = (y * w + x) * 4;
      if (predicate(px[i], px[i + 1], px[i + 2])) {
        n++; sx += x; sy += y;
        left = Math.min(left, x); right = Math.max(right, x); top = Math.min(top, y); bottom = Math.max(bottom, y);
      }
    }
  }
  return n ? { count: n, cx: sx / n, cy: sy / n, left, right, top, bottom } : { count: 0 };
}

async function showFrame(page, frame) {
  await page.evaluate((f) => {
    const slider = document.getElementById('scrub');
    slider.value = String(f);
    slider.dispatchEvent(new Event('input', { bubbles: true }));
  }, frame);
  await page.waitForFunction((x) => document.body.dataset.motionFrame === String(x), frame, { timeout: 20_000 });
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
}

test('simulated sequences play in the web app with the object where the physics put it', async () => {
  const data = join(dir, 'data');
  // Seed 0's first 24 sequences hold a carry, lifts, pulls, a put-down and a throw, among others.
  train(['gen', '--out', data, '--sequences', '24', '--seed', '0', '--threads', '2']);
  const index = readFileSync(join(data, 'index.jsonl'), 'utf8').trim().split('\n').map((l) => JSON.parse(l));
  assert.equal(index.length, 24);
  const wanted = ['carry', 'lift', 'pull', 'put_down'];
  const picked = wanted.map((action) => {
    const entry = index.find((e) => e.action === action && e.contact_frames > 0);
    assert.ok(entry, `no ${action} sequence with contact among the first 24`);
    return entry;
  });
  assert.equal(readdirSync(data).filter((d) => /^\d{6}$/.test(d)).length, 24);

  for (const entry of picked) {
    const out = join(dir, `${entry.id}.json`);
    train(['export', join(data, entry.id), '--out', out]);
    const json = readFileSync(out, 'utf8');
    const sequence = JSON.parse(json);
    assert.equal(sequence.object, entry.category);
    const frames = sequence.human.length;
    assert.equal(frames, entry.frames);
    const contactFrames = sequence.contacts
      .map((c, f) => (c.human_vertices.length > 0 ? f : -1))
      .filter((f) => f >= 0);
    assert.ok(contactFrames.length > 0, `${entry.id}: no labelled contact`);

    const response = await fetch(`${server.url}/api/share`, {
      method: 'POST', headers: { 'content-type': 'application/json' }, body: json,
    });
    assert.equal(response.status, 201, await response.clone().text());
    const { url } = await response.json();

    const { context, page, errors } = await openPage(browser, `${server.url}${url}?autoplay=0`);
    await waitForFrame(page);
    await page.waitForFunction(
      () => document.body.dataset.sharedSequence || document.body.dataset.motionError,
      null,
      { timeout: 60_000 },
    );
    const d = await page.evaluate(() => ({ ...document.body.dataset }));
    assert.equal(d.motionError, undefined, d.motionError);
    assert.equal(Number(d.motionFrames), frames);
    assert.equal(d.planObject, entry.category);

    // It plays: the frame counter advances on its own after Play.
    await page.click('#play-pause');
    await page.waitForFunction(() => Number(document.body.dataset.motionFrame) > 5, null, { timeout: 20_000 });
    await page.click('#play-pause');

    // Before contact, in the middle of the contact and at the end.
    const mid = contactFrames[Math.floor(contactFrames.length / 2)];
    const shots = {};
    for (const [name, frame] of [['start', 0], ['contact', mid], ['end', frames - 1]]) {
      await showFrame(page, frame);
      const image = await captureCanvas(page, `dataset-${entry.action}-${entry.category}-${name}`);
      shots[name] = { object: silhouette(image, isObjectBlue), body: silhouette(image, isBody), width: image.width };
      assert.ok(shots[name].body.count > 500, `${entry.id} ${name}: body pixels ${shots[name].body.count}`);
      assert.ok(shots[name].object.count > 100, `${entry.id} ${name}: object pixels ${shots[name].object.count}`);
    }
    // In contact, the object touches the body on screen: their boxes overlap or nearly so.
    const { object: o, body: b, width } = shots.contact;
    const gap = Math.max(o.left - b.right, b.left - o.right, o.top - b.bottom, b.top - o.bottom, 0);
    assert.ok(gap < width * 0.03, `${entry.id}: the object is ${gap}px away from the body in contact`);
    // The simulated object moved: the carry, lift, pull and put-down all displace it.
    const moved = Math.hypot(shots.end.object.cx - shots.start.object.cx, shots.end.object.cy - shots.start.object.cy);
    assert.ok(moved > 3, `${entry.id}: the object did not move on screen (${moved.toFixed(1)}px)`);
    assert.deepEqual(errors, []);
    await context.close();
  }
});
