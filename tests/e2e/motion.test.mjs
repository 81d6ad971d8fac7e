// Text to motion in the page: Generate plans the prompt, synthesises the motion (wasm) and plays it
// on the skinned body. Three moments of a walk-then-sit are shown by scrubbing the timeline and
// checked from the pixels: the body moves the way the camera implies while walking, and its
// silhouette is clearly shorter, head lower, once seated.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { startServer, launchBrowser, openPage, waitForFrame, captureCanvas } from './harness.mjs';

let server;
let browser;
before(async () => { server = await startServer(); browser = await launchBrowser('webgl2'); });
after(async () => { await browser?.close(); await server?.stop(); });

// The built-in planner reads this as walk (forward, 2 m), approach, sit_on (chairwood).
const PROMPT = 'a person walks forward 2 meters and sits on the chair';

/** Types the prompt, presses Generate and waits for the motion signals; returns them. */
async function generate(page, text = PROMPT) {
  await page.fill('#prompt-text', text);
  await page.click('#generate');
  await page.waitForFunction(
    () => document.body.dataset.motionFrames || document.body.dataset.motionError,
    null,
    { timeout: 60_000 },
  );
  const data = await page.evaluate(() => ({ ...document.body.dataset }));
  assert.equal(data.motionError, undefined, `synthesis failed: ${data.motionError}`);
  const spans = data.motionSpans.split(',').map((s) => {
    const [kind, range] = s.split(':');
    const [start, end] = range.split('-').map(Number);
    return { kind, start, end };
  });
  return { frames: Number(data.motionFrames), steps: data.motionSteps.split(','), spans };
}

/** Scrubs to `frame` the way a user does (slider value + input event) and waits until it is presented. */
async function showFrame(page, frame) {
  await page.evaluate((f) => {
    const slider = document.getElementById('scrub');
    slider.value = String(f);
    slider.dispatchEvent(new Event('input', { bubbles: true }));
  }, frame);
  await page.waitForFunction((f) => document.body.dataset.motionFrame === String(f), frame, { timeout: 20_000 });
  // Let the compositor pick the presented frame up before the capture.
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  assert.equal(await page.evaluate(() => document.body.dataset.motionFrame), String(frame));
}

// The body is one warm skin tone; the sky, the ground grid and the (blue) object are not.
const isSkin = (r, g, b) => r > 90 && r - b > 35 && r - g > 15;
const isObjectBlue = (r, g, b) => b > 90 && b - r > 45 && b - g > 10;

/** Bounding box and centroid of the pixels matching `predicate` (rows and columns with at least
 * `minRun` hits, so stray anti-aliased pixels do not stretch it). */
function silhouette(image, predicate, minRun = 3) {
  const { width: w, height: h, data } = image;
  const rows = new Array(h).fill(0);
  const cols = new Array(w).fill(0);
  let n = 0; let sx = 0; let sy = 0;
  for (let y = 0; y < h; y++) {
    for (let x = 0; x < w; x++) {
      const i = (y * w + x) * 4;
      if (predicate(data[i], data[i + 1], data[i + 2])) {
        rows[y]++; cols[x]++; n++; sx += x; sy += y;
      }
    }
  }
  const first = (a) => a.findIndex((c) => c >= minRun);
  const last = (a) => a.length - 1 - [...a].reverse().findIndex((c) => c >= minRun);
  if (n === 0 || first(rows) < 0) return { count: 0 };
  return {
    count: n,
    top: first(rows), bottom: last(rows), left: first(cols), right: last(cols),
    cx: sx / n, cy: sy / n, height: last(rows) - first(rows),
  };
}

/** Fraction of pixels whose colour differs by more than `threshold` in some channel. */
function changedFraction(a, b, threshold = 40) {
  let changed = 0;
  for (let i = 0; i < a.data.length; i += 4) {
    if (Math.abs(a.data[i] - b.data[i]) > threshold || Math.abs(a.data[i + 1] - b.data[i + 1]) > threshold
      || Math.abs(a.data[i + 2] - b.data[i + 2]) > threshold) changed++;
  }
  return changed / (a.data.length / 4);
}

/** Hides the overlays above the canvas (plan card, status line) so that captures show only the 3D view. */
async function hideOverlays(page) {
  await page.evaluate(() => {
    for (const id of ['plan-card', 'status']) document.getElementById(id).hidden = true;
  });
}

test('a walk-then-sit plays on the body: it walks the way the camera implies, then sits', async (t) => {
  const { page, errors } = await openPage(browser, server.url + '/?autoplay=0&seed=1');
  await waitForFrame(page);
  const motion = await generate(page);
  const walk = motion.spans.find((s) => s.kind === 'walk');
  const sit = motion.spans.find((s) => s.kind === 'sit_on');
  assert.ok(walk && sit && walk.end <= sit.start, `steps: ${JSON.stringify(motion.spans)}`);
  assert.deepEqual(motion.steps, motion.spans.map((s) => s.kind));
  // 2 m of walking and a sit at 30 fps take seconds, not a handful of frames.
  assert.ok(motion.frames >= 90, `${motion.frames} frames`);
  assert.ok(sit.end <= motion.frames);
  // Paused by ?autoplay=0: still on frame 0 after a while.
  await page.waitForTimeout(400);
  assert.equal(await page.evaluate(() => document.body.dataset.motionFrame), '0');
  assert.equal(await page.locator('#play-pause').textContent(), 'Play');
  t.diagnostic(`${await page.locator('#status').textContent()}; spans ${JSON.stringify(motion.spans)}`);
  await hideOverlays(page);

  const moments = {
    start: 0,
    midWalk: Math.floor((walk.start + walk.end) / 2),
    seated: motion.frames - 1,
  };
  const shots = {};
  const shapes = {};
  for (const [name, frame] of Object.entries(moments)) {
    await showFrame(page, frame);
    assert.equal(Number(await page.inputValue('#scrub')), frame);
    assert.match(await page.locator('#time-readout').textContent(), new RegExp(`frame ${frame + 1} / ${motion.frames}`));
    shots[name] = await captureCanvas(page, `motion-${name}`);
    shapes[name] = silhouette(shots[name], isSkin);
    assert.ok(shapes[name].count > 1500, `${name}: body pixels ${shapes[name].count}`);
  }
  const { width: w, height: h } = shots.start;
  const { start, midWalk, seated } = shapes;
  const report = JSON.stringify({ w, h, moments, start, midWalk, seated });
  t.diagnostic(report);

  // The whole body is in view at every moment (the camera is framed on the motion and fixed).
  for (const s of [start, midWalk, seated]) {
    assert.ok(s.left > 2 && s.right < w - 3 && s.top > 2 && s.bottom < h - 3, `cut off: ${report}`);
  }
  // The person starts facing +z and walks forward; the page views motions from the person's right,
  // so forward is to the right of the screen. Mid-walk is about 1 m on: a clear shift.
  assert.ok(midWalk.cx - start.cx > w * 0.05, `mid-walk is not to the right of the start: ${report}`);
  assert.ok(seated.cx - start.cx > w * 0.08, `the seat is not further along: ${report}`);
  // Seated, the head is clearly lower than standing, and the silhouette squatter: thighs forward make
  // it wider and the bent hips and knees make it shorter. (A ratio, since the seat may be nearer the
  // camera than the start, which scales the whole silhouette up.)
  assert.ok(seated.top - start.top > start.height * 0.12, `the head is not lower when seated: ${report}`);
  const squat = (s) => s.height / (s.right - s.left);
  assert.ok(squat(seated) < squat(start) * 0.75, `the seated silhouette is not squatter: ${report}`);
  // Upright while walking: about as tall as at the start (within perspective and the stride).
  assert.ok(Math.abs(midWalk.height - start.height) < start.height * 0.2, `mid-walk height: ${report}`);
  // The chair is drawn in the seated frame.
  const chair = silhouette(shots.seated, isObjectBlue);
  assert.ok(chair.count > 300, `chair pixels ${chair.count}`);
  // Every pair of moments differs in a real share of the picture.
  for (const [a, b] of [['start', 'midWalk'], ['midWalk', 'seated'], ['start', 'seated']]) {
    const f = changedFraction(shots[a], shots[b]);
    assert.ok(f > 0.003, `${a} and ${b} look alike (${(f * 100).toFixed(2)}% changed)`);
  }
  // Scrubbing back shows the first frame again, pixel for pixel the same body.
  await showFrame(page, 0);
  const again = await captureCanvas(page, 'motion-start-again');
  assert.ok(changedFraction(shots.start, again) < 0.001, 'frame 0 looks different the second time');
  assert.deepEqual(errors, []);
});

test('the motion autoplays, loops, and the play button pauses it', async () => {
  const { page, errors } = await openPage(browser, server.url + '/');
  await waitForFrame(page);
  const motion = await generate(page);
  const frameNow = () => page.evaluate(() => Number(document.body.dataset.motionFrame));
  await page.waitForFunction(() => Number(document.body.dataset.motionFrame) > 15, null, { timeout: 20_000 });
  assert.equal(await page.locator('#play-pause').textContent(), 'Pause');
  // It comes back round to the start: the frame shown later is smaller than one shown before.
  const seenHigh = await frameNow();
  await page.waitForFunction(
    (high) => Number(document.body.dataset.motionFrame) < high,
    seenHigh,
    { timeout: (motion.frames / 30) * 1000 + 20_000, polling: 50 },
  );
  await page.click('#play-pause');
  assert.equal(await page.locator('#play-pause').textContent(), 'Play');
  await page.waitForTimeout(200);
  const paused = await frameNow();
  await page.waitForTimeout(700);
  assert.equal(await frameNow(), paused, 'the frame moved while paused');
  await page.click('#play-pause');
  await page.waitForFunction((p) => Number(document.body.dataset.motionFrame) !== p, paused, { timeout: 10_000 });

  // A new prompt replaces the motion: new steps, new length, and the box is carried.
  const carry = await generate(page, 'a person picks up the small box and carries it to the left');
  assert.deepEqual(carry.steps, ['approach', 'pick_up', 'carry']);
  assert.notEqual(carry.frames, motion.frames);
  assert.match(await page.locator('#time-readout').textContent(), new RegExp(`/ ${carry.frames} `));
  assert.deepEqual(errors, []);
});

test('a prompt the planner cannot use leaves no motion and no crash', async () => {
  const { page, errors } = await openPage(browser, server.url + '/');
  await waitForFrame(page);
  await page.fill('#prompt-text', '   ');
  await page.click('#generate');
  await page.waitForSelector('#plan-card:not([hidden])');
  await page.waitForTimeout(300);
  const data = await page.evaluate(() => ({ ...document.body.dataset }));
  assert.equal(data.motionFrames, undefined);
  assert.equal(await page.locator('#scrub').isDisabled(), true);
  assert.deepEqual(errors, []);
});

// Reproducibility: the wasm synthesiser in the page and the native one in the CLI give the
// bit-identical motion (same fingerprint) for the same prompt and seed; another seed differs.
test('the page and the native CLI synthesise bit-identical motion for the same prompt and seed', async () => {
  const { execFileSync } = await import('node:child_process');
  const native = (seed) => JSON.parse(execFileSync(process.env.INTERDREAMER_BIN, [
    'motion', '--seed', String(seed), '--objects', `${process.env.INTERDREAMER_WEB_ROOT}/assets/objects`, PROMPT,
  ], { encoding: 'utf8' }));
  for (const seed of [1, 7]) {
    const { context, page, errors } = await openPage(browser, server.url + `/?autoplay=0&seed=${seed}`);
    await waitForFrame(page);
    const { frames } = await generate(page);
    const data = await page.evaluate(() => ({ ...document.body.dataset }));
    const cli = native(seed);
    assert.equal(frames, cli.frames, `seed ${seed}: frame counts differ`);
    assert.equal(data.motionSteps, cli.steps.join(','));
    assert.match(cli.fingerprint, /^[0-9a-f]{16}$/);
    assert.equal(data.motionFingerprint, cli.fingerprint, `seed ${seed}: wasm and native motions differ`);
    assert.deepEqual(errors, []);
    await context.close();
  }
  assert.notEqual(native(1).fingerprint, native(7).fingerprint, 'different seeds gave the same motion');
});
