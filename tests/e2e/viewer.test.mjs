// The viewer around a generated motion: timeline keys and buttons, playback speed, the seed field
// and "new seed", example prompts, stage timings, and the view toggles (skeleton, trajectories,
// contact points, follow camera), each checked from page signals or from the pixels of the canvas.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { startServer, launchBrowser, openPage, waitForFrame, captureCanvas } from './harness.mjs';

let server;
let browser;
before(async () => { server = await startServer(); browser = await launchBrowser('webgl2'); });
after(async () => { await browser?.close(); await server?.stop(); });

// The built-in planner reads this as walk (forward, 2 m), approach, sit_on (chairwood).
const PROMPT = 'a person walks forward 2 meters and sits on the chair';

const data = (page) => page.evaluate(() => ({ ...document.body.dataset }));
const frameNow = (page) => page.evaluate(() => Number(document.body.dataset.motionFrame));

/** Presses Generate (or runs `trigger`) and waits for the new motion; returns its signals. */
async function generate(page, text = PROMPT, trigger = () => page.click('#generate')) {
  if (text !== null) await page.fill('#prompt-text', text);
  await trigger();
  await page.waitForFunction(
    () => document.body.dataset.motionFrames || document.body.dataset.motionError,
    null,
    { timeout: 60_000 },
  );
  const d = await data(page);
  assert.equal(d.motionError, undefined, `synthesis failed: ${d.motionError}`);
  const spans = d.motionSpans.split(',').map((s) => {
    const [kind, range] = s.split(':');
    const [start, end] = range.split('-').map(Number);
    return { kind, start, end };
  });
  return { frames: Number(d.motionFrames), fingerprint: d.motionFingerprint, steps: d.motionSteps, spans };
}

/** Presses a key with the focus on the page itself (not a control), like a user who clicked the view. */
async function pressOnPage(page, key) {
  await page.evaluate(() => document.activeElement?.blur());
  await page.keyboard.press(key);
}

const waitFrame = (page, f) =>
  page.waitForFunction((x) => document.body.dataset.motionFrame === String(x), f, { timeout: 20_000 });

/** Scrubs to `frame` (slider value + input event) and waits until it is presented. */
async function showFrame(page, frame) {
  await page.evaluate((f) => {
    const slider = document.getElementById('scrub');
    slider.value = String(f);
    slider.dispatchEvent(new Event('input', { bubbles: true }));
  }, frame);
  await waitFrame(page, frame);
  await settle(page);
}

/** Lets the compositor pick the presented frame up before a capture. */
const settle = (page) => page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));

async function hideOverlays(page) {
  await page.evaluate(() => {
    for (const id of ['plan-card', 'status', 'progress']) document.getElementById(id).hidden = true;
  });
}

/** Clicks a view toggle and waits until a frame showing its new state is presented. */
async function toggleView(page, id, key, on) {
  await page.click(`#${id}`);
  assert.equal(await page.isChecked(`#${id}`), on);
  await page.waitForFunction(([k, v]) => document.body.dataset[k] === v, [key, on ? '1' : '0'], { timeout: 20_000 });
  await settle(page);
}

const isSkin = (r, g, b) => r > 90 && r - b > 35 && r - g > 15;
// The skeleton overlay is unlit green, the trajectory unlit yellow; nothing else in the scene is.
const isSkeletonGreen = (r, g, b) => g > 170 && g - r > 80 && g - b > 60;
const isTrajectoryYellow = (r, g, b) => r > 200 && g > 160 && b < 120 && r - b > 110;

/** Pixel count, bounding box and centroid of the pixels matching `predicate` in a region (whole image by default). */
function silhouette(image, predicate, region = null) {
  const { width: w, height: h, data: px } = image;
  const [x0, y0, x1, y1] = region ?? [0, 0, w, h];
  let n = 0; let sx = 0; let sy = 0;
  let left = w; let right = -1; let top = h; let bottom = -1;
  for (let y = Math.max(0, Math.floor(y0)); y < Math.min(h, Math.ceil(y1)); y++) {
    for (let x = Math.max(0, Math.floor(x0)); x < Math.min(w, Math.ceil(x1)); x++) {
      const i = (y * w + x) * 4;
      if (predicate(px[i], px[i + 1], px[i + 2])) {
        n++; sx += x; sy += y;
        left = Math.min(left, x); right = Math.max(right, x); top = Math.min(top, y); bottom = Math.max(bottom, y);
      }
    }
  }
  return n ? { count: n, cx: sx / n, cy: sy / n, left, right, top, bottom } : { count: 0 };
}

test('keyboard shortcuts and step buttons move the playhead; typing in the prompt box does not', async () => {
  const { page, errors } = await openPage(browser, server.url + '/?autoplay=0&seed=1');
  await waitForFrame(page);
  const motion = await generate(page);
  assert.ok(motion.frames >= 90, `${motion.frames} frames`);
  assert.equal(await frameNow(page), 0);
  const last = motion.frames - 1;

  await pressOnPage(page, 'End');
  await waitFrame(page, last);
  assert.equal(Number(await page.inputValue('#scrub')), last);
  await pressOnPage(page, 'Home');
  await waitFrame(page, 0);
  await pressOnPage(page, 'ArrowRight');
  await waitFrame(page, 1);
  await pressOnPage(page, 'ArrowRight');
  await waitFrame(page, 2);
  await pressOnPage(page, 'ArrowLeft');
  await waitFrame(page, 1);
  // Stepping back from the first frame stays there; forward from the last stays there.
  await pressOnPage(page, 'Home');
  await waitFrame(page, 0);
  await pressOnPage(page, 'ArrowLeft');
  await page.waitForTimeout(150);
  assert.equal(await frameNow(page), 0);
  // The step buttons do the same as the arrows.
  await page.click('#step-forward');
  await waitFrame(page, 1);
  await page.click('#step-forward');
  await waitFrame(page, 2);
  await page.click('#step-back');
  await waitFrame(page, 1);
  assert.equal(await page.locator('#play-pause').textContent(), 'Play');

  // Space plays; the frame moves on; Space again pauses and the frame holds.
  await pressOnPage(page, ' ');
  assert.equal(await page.locator('#play-pause').textContent(), 'Pause');
  await page.waitForFunction(() => Number(document.body.dataset.motionFrame) > 5, null, { timeout: 20_000 });
  await pressOnPage(page, ' ');
  assert.equal(await page.locator('#play-pause').textContent(), 'Play');
  await page.waitForTimeout(200);
  const held = await frameNow(page);
  await page.waitForTimeout(500);
  assert.equal(await frameNow(page), held, 'the frame moved while paused');
  // Right while paused: exactly one frame on.
  await pressOnPage(page, 'ArrowRight');
  await waitFrame(page, held + 1);

  // With the slider focused, Right moves it (by itself) one frame and Space still plays and pauses.
  await page.focus('#scrub');
  await page.keyboard.press('ArrowRight');
  await waitFrame(page, held + 2);
  await page.keyboard.press('Space');
  assert.equal(await page.locator('#play-pause').textContent(), 'Pause');
  await page.keyboard.press('Space');
  assert.equal(await page.locator('#play-pause').textContent(), 'Play');
  await pressOnPage(page, 'Home');
  await waitFrame(page, 0);
  for (let i = 0; i <= held; i++) await pressOnPage(page, 'ArrowRight');
  await waitFrame(page, held + 1);

  // Typing a space (and arrows, Home, End) in the prompt box edits the text and leaves playback alone.
  await page.fill('#prompt-text', 'a person');
  await page.focus('#prompt-text');
  await page.keyboard.press('End');
  await page.keyboard.type(' walks');
  await page.keyboard.press('Space');
  await page.keyboard.press('ArrowLeft');
  await page.keyboard.press('Home');
  await page.waitForTimeout(400);
  assert.equal(await page.inputValue('#prompt-text'), 'a person walks ');
  assert.equal(await page.locator('#play-pause').textContent(), 'Play');
  assert.equal(await frameNow(page), held + 1, 'keys typed in the prompt box moved the playhead');
  assert.deepEqual(errors, []);
});

test('at 2x the playhead advances about twice as fast as at 1x', async (t) => {
  const { page, errors } = await openPage(browser, server.url + '/?autoplay=0&seed=1');
  await waitForFrame(page);
  const motion = await generate(page);
  // No wrap-around in the middle of a measurement.
  await page.uncheck('#loop');
  const rateAt = async (speed) => {
    await page.selectOption('#speed', speed);
    await page.waitForFunction((s) => document.body.dataset.playbackSpeed === s, speed);
    await pressOnPage(page, 'Home');
    await waitFrame(page, 0);
    await pressOnPage(page, ' ');
    // Frames per second of wall time over 1.2 s, measured inside the page.
    const rate = await page.evaluate(async () => {
      const read = () => Number(document.body.dataset.motionFrame);
      const f0 = read();
      const t0 = performance.now();
      await new Promise((r) => setTimeout(r, 1200));
      return (read() - f0) / ((performance.now() - t0) / 1000);
    });
    await pressOnPage(page, ' ');
    assert.equal(await page.locator('#play-pause').textContent(), 'Play');
    return rate;
  };
  const normal = await rateAt('1');
  const double = await rateAt('2');
  const quarter = await rateAt('0.25');
  t.diagnostic(JSON.stringify({ frames: motion.frames, normal, double, quarter }));
  // 1x is 30 frames a second of wall time (loosely: slow software rendering drops frames, not time).
  assert.ok(normal > 18 && normal < 40, `1x: ${normal} frames/s`);
  const ratio = double / normal;
  assert.ok(ratio > 1.5 && ratio < 2.6, `2x is ${ratio.toFixed(2)} times 1x`);
  assert.ok(quarter / normal > 0.1 && quarter / normal < 0.45, `0.25x is ${(quarter / normal).toFixed(2)} times 1x`);
  // With looping off, playing to the end stops on the last frame.
  await page.selectOption('#speed', '2');
  await pressOnPage(page, 'End');
  await pressOnPage(page, 'ArrowLeft');
  await waitFrame(page, motion.frames - 2);
  await pressOnPage(page, ' ');
  await waitFrame(page, motion.frames - 1);
  await page.waitForFunction(() => document.getElementById('play-pause').textContent === 'Play', null, { timeout: 5_000 });
  await page.waitForTimeout(300);
  assert.equal(await frameNow(page), motion.frames - 1);
  assert.deepEqual(errors, []);
});

test('the seed field and "new seed" change the motion; the same seed gives the same motion', async (t) => {
  const { page, errors } = await openPage(browser, server.url + '/?autoplay=0');
  await waitForFrame(page);
  assert.equal(await page.inputValue('#seed'), '1');
  const one = await generate(page);
  assert.match(one.fingerprint, /^[0-9a-f]{16}$/);

  await page.fill('#seed', '5');
  const five = await generate(page, null);
  assert.notEqual(five.fingerprint, one.fingerprint, 'seed 5 gave the motion of seed 1');

  // "New seed" draws another seed and generates again at once.
  const drawn = await generate(page, null, () => page.click('#new-seed'));
  const newSeed = await page.inputValue('#seed');
  assert.match(newSeed, /^\d+$/);
  assert.notEqual(newSeed, '5');
  assert.notEqual(drawn.fingerprint, five.fingerprint, '"new seed" gave the same motion');
  assert.notEqual(drawn.fingerprint, one.fingerprint);

  // Back to seed 1: bit for bit the first motion again.
  await page.fill('#seed', '1');
  const again = await generate(page, null);
  assert.equal(again.fingerprint, one.fingerprint);

  // The drawn seed, opened in a fresh page, reproduces the drawn motion; drawing from 5 again gives the same seed.
  const { context, page: fresh } = await openPage(browser, server.url + `/?autoplay=0&seed=${newSeed}`);
  await waitForFrame(fresh);
  assert.equal(await fresh.inputValue('#seed'), newSeed);
  assert.equal((await generate(fresh)).fingerprint, drawn.fingerprint);
  await fresh.fill('#seed', '5');
  await generate(fresh, null, () => fresh.click('#new-seed'));
  assert.equal(await fresh.inputValue('#seed'), newSeed, '"new seed" is not reproducible from the same seed');
  await context.close();

  // A seed that is not a whole number is refused with a message, and nothing is generated.
  await page.fill('#seed', '');
  await page.click('#generate');
  await page.waitForTimeout(200);
  assert.match(await page.locator('#status').textContent(), /seed/);
  assert.equal((await data(page)).motionFingerprint, one.fingerprint);
  t.diagnostic(JSON.stringify({ one: one.fingerprint, five: five.fingerprint, newSeed, drawn: drawn.fingerprint }));
  assert.deepEqual(errors, []);
});

test('example prompts fill the prompt box and generate; each stage shows its time', async (t) => {
  const { page, errors } = await openPage(browser, server.url + '/?autoplay=0');
  await waitForFrame(page);
  const examples = await page.locator('#examples button[data-prompt]').evaluateAll((bs) => bs.map((b) => b.dataset.prompt));
  assert.ok(examples.includes(PROMPT), JSON.stringify(examples));
  const carry = 'a person picks up the small box with both hands and carries it to the left';
  assert.ok(examples.includes(carry), JSON.stringify(examples));
  const carried = await generate(page, null, () => page.click(`#examples button[data-prompt="${carry}"]`));
  assert.equal(await page.inputValue('#prompt-text'), carry);
  assert.match(carried.steps, /pick_up.*carry/);

  const d = await data(page);
  assert.match(d.stageTimes, /^plan:\d+\.\d,object:\d+\.\d,models:\d+\.\d,motion:\d+\.\d,retrieval:\d+\.\d,interaction:\d+\.\d,sequence:\d+\.\d$/, d.stageTimes);
  const times = Object.fromEntries(d.stageTimes.split(',').map((s) => s.split(':')).map(([k, v]) => [k, Number(v)]));
  assert.ok(times.motion > 0, d.stageTimes);
  const progress = await page.locator('#progress').textContent();
  assert.match(progress, /planning \d+\.\d ms · object \d+\.\d ms · world models \d+\.\d ms · motion synthesis \d+\.\d ms · contact retrieval \d+\.\d ms · world model and refinement \d+\.\d ms · sequence \d+\.\d ms/);
  t.diagnostic(`${d.stageTimes} | ${progress}`);

  // Every other example generates a motion too.
  for (const prompt of examples.filter((p) => p !== carry)) {
    const m = await generate(page, null, () => page.click(`#examples button[data-prompt="${prompt}"]`));
    assert.ok(m.frames > 30, `${prompt}: ${m.frames} frames`);
  }
  assert.deepEqual(errors, []);
});

test('the skeleton and trajectory toggles draw over the body and on the ground', async (t) => {
  const { page, errors } = await openPage(browser, server.url + '/?autoplay=0&seed=1');
  await waitForFrame(page);
  const motion = await generate(page);
  const walk = motion.spans.find((s) => s.kind === 'walk');
  await hideOverlays(page);
  await showFrame(page, Math.floor((walk.start + walk.end) / 2));
  const plain = await captureCanvas(page, 'viewer-plain');
  const body = silhouette(plain, isSkin);
  assert.ok(body.count > 1500, `body pixels ${body.count}`);
  const pad = 20;
  const nearBody = [body.left - pad, body.top - pad, body.right + pad, body.bottom + pad];
  assert.equal(silhouette(plain, isSkeletonGreen).count, 0, 'green before the skeleton is shown');
  assert.equal(silhouette(plain, isTrajectoryYellow).count, 0, 'yellow before the trajectory is shown');

  await toggleView(page, 'show-skeleton', 'viewSkeleton', true);
  const skeleton = await captureCanvas(page, 'viewer-skeleton');
  const bones = silhouette(skeleton, isSkeletonGreen, nearBody);
  const everywhere = silhouette(skeleton, isSkeletonGreen);
  t.diagnostic(JSON.stringify({ body, bones: bones.count, everywhere: everywhere.count }));
  // Drawn over the body, not hidden inside it: many green pixels, all of them near the body, spread
  // over its height (head to feet).
  assert.ok(bones.count > 300, `skeleton pixels near the body: ${bones.count}`);
  assert.equal(everywhere.count, bones.count, 'skeleton pixels away from the body');
  assert.ok(bones.bottom - bones.top > 0.7 * (body.bottom - body.top), `skeleton spans ${bones.top}..${bones.bottom}`);
  // It follows the body: another frame moves it.
  await showFrame(page, walk.end - 1);
  const later = silhouette(await captureCanvas(page, 'viewer-skeleton-later'), isSkeletonGreen);
  assert.ok(Math.abs(later.cx - bones.cx) > 10, `the skeleton did not move: ${bones.cx} -> ${later.cx}`);
  await toggleView(page, 'show-skeleton', 'viewSkeleton', false);
  assert.equal(silhouette(await captureCanvas(page, 'viewer-skeleton-off'), isSkeletonGreen).count, 0);

  await toggleView(page, 'show-trajectory', 'viewTrajectory', true);
  const path = silhouette(await captureCanvas(page, 'viewer-trajectory'), isTrajectoryYellow);
  t.diagnostic(JSON.stringify({ path }));
  // A strip on the ground along the walk: below the hips, and wider than it is tall on screen.
  assert.ok(path.count > 150, `trajectory pixels ${path.count}`);
  assert.ok(path.cy > body.top + 0.5 * (body.bottom - body.top), `the trajectory is not low: ${path.cy}`);
  assert.ok(path.right - path.left > 2 * (path.bottom - path.top), JSON.stringify(path));
  await toggleView(page, 'show-trajectory', 'viewTrajectory', false);
  assert.equal(silhouette(await captureCanvas(page, 'viewer-trajectory-off'), isTrajectoryYellow).count, 0);
  assert.deepEqual(errors, []);
});

// Unlit overlay colours of the contact points (red body vertices, blue object points, as in the
// paper's figures) and of the object's trajectory (cyan); nothing else in the scene has them.
const isContactRed = (r, g, b) => r > 200 && g < 90 && b < 90;
const isContactBlue = (r, g, b) => b > 200 && r < 60 && g < 120;
const isObjectPathCyan = (r, g, b) => g > 190 && b > 200 && r < 150;

test('the contacts toggle marks touching body vertices red and object points blue; trajectories show the object path', async (t) => {
  const { page, errors } = await openPage(browser, server.url + '/?autoplay=0&seed=1');
  await waitForFrame(page);
  await generate(page, 'a person picks up the small box with both hands and carries it to the left');
  await page.waitForFunction(() => document.body.dataset.sequenceFingerprint, null, { timeout: 60_000 });
  const sequence = JSON.parse(await page.evaluate(() => window.interdreamerSequence));
  const touching = sequence.contacts.map((c) => c.human_vertices.length > 0 && c.object_points.length > 0);
  // The middle of the longest run of frames in contact (the carry), and a frame with no contact.
  let best = { start: 0, len: 0 };
  for (let f = 0, start = 0; f <= touching.length; f++) {
    if (f < touching.length && touching[f]) continue;
    if (f - start > best.len) best = { start, len: f - start };
    start = f + 1;
  }
  assert.ok(best.len > 10, `no contact run: ${JSON.stringify(best)}`);
  const hold = best.start + Math.floor(best.len / 2);
  const free = touching.indexOf(false);
  assert.ok(free >= 0, 'every frame touches');
  await hideOverlays(page);
  await showFrame(page, hold);
  const plain = await captureCanvas(page, 'viewer-contacts-off');
  assert.equal(silhouette(plain, isContactRed).count, 0, 'red before contacts are shown');
  assert.equal(silhouette(plain, isContactBlue).count, 0, 'blue before contacts are shown');
  const body = silhouette(plain, isSkin);

  await toggleView(page, 'show-contacts', 'viewContacts', true);
  const shown = await captureCanvas(page, 'viewer-contacts');
  const red = silhouette(shown, isContactRed);
  const blue = silhouette(shown, isContactBlue);
  const [humanCount, objectCount] = (await data(page)).contactPoints.split(',').map(Number);
  t.diagnostic(JSON.stringify({ hold, free, humanCount, objectCount, red, blue, body }));
  // Every stored contact of the frame is drawn, and the two sets sit together (hands on the box).
  assert.equal(humanCount, sequence.contacts[hold].human_vertices.length);
  assert.equal(objectCount, sequence.contacts[hold].object_points.length);
  assert.ok(red.count > 30, `red pixels ${red.count}`);
  assert.ok(blue.count > 30, `blue pixels ${blue.count}`);
  const apart = Math.hypot(red.cx - blue.cx, red.cy - blue.cy);
  assert.ok(apart < 0.25 * (body.bottom - body.top), `red and blue centroids ${apart.toFixed(0)} px apart`);
  assert.ok(red.cy > body.top && red.cy < body.bottom, `the red points are not on the body: ${red.cy}`);

  // A frame without contact shows none; the overlay follows the playhead.
  await showFrame(page, free);
  assert.equal((await data(page)).contactPoints, '0,0');
  const none = await captureCanvas(page, 'viewer-contacts-free');
  assert.equal(silhouette(none, isContactRed).count + silhouette(none, isContactBlue).count, 0);
  await showFrame(page, hold);
  await toggleView(page, 'show-contacts', 'viewContacts', false);
  const off = await captureCanvas(page, 'viewer-contacts-toggled-off');
  assert.equal(silhouette(off, isContactRed).count + silhouette(off, isContactBlue).count, 0);

  // The trajectories: the object's path (cyan) beside the pelvis path (yellow).
  assert.equal(silhouette(off, isObjectPathCyan).count, 0, 'cyan before the trajectories are shown');
  await toggleView(page, 'show-trajectory', 'viewTrajectory', true);
  const paths = await captureCanvas(page, 'viewer-object-trajectory');
  const cyan = silhouette(paths, isObjectPathCyan);
  const yellow = silhouette(paths, isTrajectoryYellow);
  t.diagnostic(JSON.stringify({ cyan, yellow }));
  assert.ok(cyan.count > 100, `object path pixels ${cyan.count}`);
  assert.ok(yellow.count > 100, `pelvis path pixels ${yellow.count}`);
  // A path on the ground (below the hips), not a dot: the box was carried some way.
  assert.ok(cyan.cy > body.top + 0.5 * (body.bottom - body.top), `the object path is not low: ${cyan.cy}`);
  assert.ok(Math.max(cyan.right - cyan.left, cyan.bottom - cyan.top) > 30, JSON.stringify(cyan));
  assert.deepEqual(errors, []);
});

test('follow mode keeps the body near the image centre; the fixed camera does not', async (t) => {
  const { page, errors } = await openPage(browser, server.url + '/?autoplay=0&seed=1');
  await waitForFrame(page);
  const motion = await generate(page);
  const walk = motion.spans.find((s) => s.kind === 'walk');
  await hideOverlays(page);
  const moments = { start: 0, midWalk: Math.floor((walk.start + walk.end) / 2), end: motion.frames - 1 };
  const offCentre = async (mode) => {
    const out = {};
    for (const [name, frame] of Object.entries(moments)) {
      await showFrame(page, frame);
      const image = await captureCanvas(page, `viewer-${mode}-${name}`);
      const s = silhouette(image, isSkin);
      assert.ok(s.count > 1500, `${mode} ${name}: body pixels ${s.count}`);
      out[name] = { dx: (s.cx - image.width / 2) / image.width, dy: (s.cy - image.height / 2) / image.height };
    }
    return out;
  };
  const fixed = await offCentre('fixed');
  await toggleView(page, 'follow-camera', 'viewFollow', true);
  const follow = await offCentre('follow');
  t.diagnostic(JSON.stringify({ moments, fixed, follow }));
  for (const [name, o] of Object.entries(follow)) {
    assert.ok(Math.abs(o.dx) < 0.05 && Math.abs(o.dy) < 0.12, `follow ${name} is off centre: ${JSON.stringify(o)}`);
  }
  // The fixed camera frames the whole motion, so the body starts on one side and ends on the other.
  assert.ok(fixed.start.dx < -0.08 && fixed.end.dx > 0.08, `fixed: ${JSON.stringify(fixed)}`);
  // Mid-walk too the fixed view has the body well off centre, where the follow view has it centred.
  assert.ok(Math.abs(fixed.midWalk.dx) > 0.05, `fixed mid-walk: ${JSON.stringify(fixed.midWalk)}`);

  // While playing, the camera glides after the pelvis: mid-walk the body is still near the centre.
  await showFrame(page, walk.start);
  await pressOnPage(page, ' ');
  await page.waitForFunction((f) => Number(document.body.dataset.motionFrame) >= f, moments.midWalk, { timeout: 20_000 });
  const playing = await captureCanvas(page, 'viewer-follow-playing');
  await pressOnPage(page, ' ');
  const s = silhouette(playing, isSkin);
  const dx = (s.cx - playing.width / 2) / playing.width;
  t.diagnostic(`playing mid-walk dx ${dx}`);
  assert.ok(Math.abs(dx) < 0.08, `the follow camera lost the walking body: dx ${dx}`);

  // Off again: back to the fixed framing, the first frame where it was.
  await toggleView(page, 'follow-camera', 'viewFollow', false);
  await showFrame(page, 0);
  const back = silhouette(await captureCanvas(page, 'viewer-fixed-again'), isSkin);
  const w = playing.width;
  assert.ok(Math.abs((back.cx - w / 2) / w - fixed.start.dx) < 0.01, `fixed framing not restored: ${back.cx}`);
  assert.deepEqual(errors, []);
});
