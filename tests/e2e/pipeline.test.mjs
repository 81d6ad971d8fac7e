// The whole pipeline in the page: Generate plans the prompt, synthesises the motion, fetches the
// world models and rolls the object out with the refinement (wasm, tract), exactly the code of
// `interdreamer generate`. The page's sequence is compared with the native one for the same
// prompt and seed, and the page's stage times (performance.now()) are the browser half of the
// generation benchmark (`interdreamer bench generate` is the native half). The page's sequence must
// be byte-identical to the CLI's.
//
// INTERDREAMER_BENCH_BIN may name another `interdreamer` binary (a release build) for the native
// timings; by default it is INTERDREAMER_BIN, the debug build `cargo xtask e2e` makes.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { startServer, launchBrowser, openPage, waitForFrame, nativeGenerate } from './harness.mjs';

let server;
let browser;
before(async () => { server = await startServer(); browser = await launchBrowser('webgl2'); });
after(async () => { await browser?.close(); await server?.stop(); });

const CARRY = 'a person picks up the small box with both hands and carries it to the left';
// About 31 s of motion: its interaction stage runs long enough to watch it stream and cancel it.
const LONG = 'walk to the box, pick it up with both hands, carry it six steps to the left, put it down, '
  + 'sit on it, stand up, walk forward four steps, turn around and walk back four steps';
// About 57 s of motion: two seconds or more of worker time, long enough to cancel it midway.
const LONGER = 'walk to the box, pick it up with both hands, carry it six steps to the left, put it down, '
  + 'sit on it, stand up, walk forward four steps, turn around, walk back four steps, pick up the box, '
  + 'carry it forward five steps, put it down, sit on it, stand up, walk backward three steps and turn around';
// LONGER and as much again: long enough (about 3,700 frames) that the cancel test can press
// Cancel while it runs on a fast machine.
const LONGEST = `${LONGER}, then pick up the box, carry it six steps to the right, put it down, sit on it, `
  + 'stand up, walk forward four steps, turn around, walk back four steps, pick up the box, '
  + 'carry it forward five steps, put it down, sit on it and stand up';
// The benchmark's prompts (cli/src/generate.rs, BENCH_PROMPTS).
const BENCH = [
  ['6s', 'A person picks up the small box with both hands and puts it down.'],
  ['20s', 'walk to the box, pick it up with both hands, carry it six steps to the left, put it down, sit on it and stand up'],
];

/** Types the prompt, presses Generate and waits; returns the page's signals and sequence. */
async function generate(page, text) {
  await page.fill('#prompt-text', text);
  await page.click('#generate');
  return finished(page);
}

/** Waits for the generation under way; returns the page's signals and sequence. */
async function finished(page) {
  await page.waitForFunction(
    () => document.body.dataset.motionFrames || document.body.dataset.motionError,
    null,
    { timeout: 120_000 },
  );
  const data = await page.evaluate(() => ({ ...document.body.dataset }));
  assert.equal(data.motionError, undefined, `generation failed: ${data.motionError}`);
  const json = await page.evaluate(() => window.interdreamerSequence);
  return { data, json, sequence: JSON.parse(json) };
}

const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];
const stageTimes = (signal) => Object.fromEntries(
  signal.split(',').map((s) => s.split(':')).map(([k, v]) => [k, Number(v)]),
);

test('the page runs the same pipeline as the native CLI', async (t) => {
  const { context, page, errors } = await openPage(browser, `${server.url}/?autoplay=0&seed=1`);
  try {
    await waitForFrame(page);
    // A five-step prompt with another seed must match byte for byte as well.
    await page.fill('#seed', '4');
    const five = await generate(page, BENCH[1][1]);
    const fiveNative = nativeGenerate(BENCH[1][1], 4);
    assert.equal(five.sequence.seed, 4);
    assert.ok(five.json === fiveNative.json, 'the five-step sequence differs between the page and the CLI');
    await page.fill('#seed', '1');
    const web = await generate(page, CARRY);
    const cli = nativeGenerate(CARRY, 1);
    const a = web.sequence;
    const b = cli.sequence;
    assert.equal(a.generator.object_motion, 'world_model:contact_vertices');
    assert.equal(a.generator.object_motion, b.generator.object_motion);
    // The object's pose at first contact was retrieved from the contact maps the server serves
    // (GET /api/retrieval/{category}), the same record as the CLI drew from the committed file.
    assert.match(a.generator.initial_object_pose, /^retrieval:boxsmall\/\d+\/\d+$/);
    assert.equal(a.generator.initial_object_pose, b.generator.initial_object_pose);
    assert.equal(`retrieval:${web.data.retrieval}`, a.generator.initial_object_pose);
    assert.equal(a.human.length, b.human.length, 'frame counts differ');
    assert.equal(a.object, b.object);
    assert.deepEqual(a.plan, b.plan);
    // The synthesised motion is bit-identical (the motion test checks it too).
    assert.equal(web.data.motionFingerprint, JSON.parse(execFileSync(process.env.INTERDREAMER_BIN, [
      'motion', '--seed', '1', '--objects', `${process.env.INTERDREAMER_WEB_ROOT}/assets/objects`, CARRY,
    ], { encoding: 'utf8' })).fingerprint);
    let objectGap = 0;
    for (let f = 0; f < a.human.length; f += 1) {
      const p = a.object_poses[f].translation;
      const q = b.object_poses[f].translation;
      objectGap = Math.max(objectGap, Math.hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]));
    }
    const touching = (s) => s.contacts.filter((c) => c.human_vertices.length > 0).length;
    t.diagnostic(JSON.stringify({
      bit_identical: web.json === cli.json,
      web: web.data.sequenceFingerprint,
      native: cli.summary.sequence_fingerprint,
      max_object_gap_mm: +(objectGap * 1e3).toFixed(3),
      contact_frames: [touching(a), touching(b)],
    }));
    assert.equal(web.json === cli.json, web.data.sequenceFingerprint === cli.summary.sequence_fingerprint,
      'the fingerprints disagree with the documents');
    // Determinism: the same text and seed give the same bytes in the page and natively (both run
    // tract's generic kernels: no simd128 in the wasm build, TRACT_CPU_ISA set by the CLI).
    assert.equal(objectGap, 0, `object paths differ by up to ${objectGap} m`);
    assert.equal(web.data.sequenceFingerprint, cli.summary.sequence_fingerprint);
    assert.ok(web.json === cli.json, 'the page and the CLI wrote different sequence JSON');
    assert.equal(touching(a), touching(b));
    assert.ok(touching(a) > 60, 'the box is held in the page');
    // The page measures the same quality gates and step outcomes as the CLI's summary line, and
    // says so in the status line once the sequence plays.
    await page.waitForFunction(() => document.body.dataset.quality, null, { timeout: 60_000 });
    const quality = await page.evaluate(() => ({
      ok: document.body.dataset.quality,
      failures: JSON.parse(document.body.dataset.qualityFailures),
      status: document.getElementById('status').textContent,
    }));
    assert.equal(quality.ok, cli.summary.quality.ok ? 'ok' : 'fail');
    assert.deepEqual(quality.failures, cli.summary.quality_failures);
    assert.match(quality.status, /quality check/);
    // A sequence that fails a gate fails it the same way in both (sitting sinks into the seat).
    const sit = 'A person sits on the black chair.';
    await generate(page, sit);
    const sitNative = nativeGenerate(sit, 1);
    await page.waitForFunction(() => document.body.dataset.quality, null, { timeout: 60_000 });
    const sitQuality = await page.evaluate(() => ({
      ok: document.body.dataset.quality,
      failures: JSON.parse(document.body.dataset.qualityFailures),
      status: document.getElementById('status').textContent,
    }));
    assert.equal(sitQuality.ok, 'fail', JSON.stringify(sitNative.summary.quality));
    assert.ok(sitQuality.failures.length > 0);
    assert.deepEqual(sitQuality.failures, sitNative.summary.quality_failures);
    assert.match(sitQuality.status, /quality checks? failed: /);
    t.diagnostic(JSON.stringify({ quality, sitQuality }));
    await page.fill('#seed', '1');
    // The same seed again in the page gives the same bytes.
    const again = await generate(page, CARRY);
    assert.equal(again.json, web.json, 'the page is not reproducible');
    assert.deepEqual(errors, []);
  } finally {
    await context.close();
  }
});

test('generation benchmark: the page reports each stage time', async (t) => {
  const { context, page, errors } = await openPage(browser, `${server.url}/?autoplay=0&seed=1`);
  const runs = 5;
  try {
    await waitForFrame(page);
    const rows = {};
    for (const [name, prompt] of BENCH) {
      const samples = [];
      for (let i = 0; i <= runs; i += 1) {
        const { sequence } = await generate(page, prompt);
        // The worker's quality check follows the sequence; the next run starts after it.
        await page.waitForFunction(() => document.body.dataset.quality, null, { timeout: 60_000 });
        const data = await page.evaluate(() => ({ ...document.body.dataset }));
        const times = stageTimes(data.stageTimes);
        for (const k of ['plan', 'object', 'models', 'motion', 'retrieval', 'interaction', 'sequence']) {
          assert.ok(Number.isFinite(times[k]) && times[k] >= 0, `${k} in ${data.stageTimes}`);
        }
        assert.ok(times.interaction > 0, data.stageTimes);
        const work = JSON.parse(data.generationFrameWork);
        assert.ok(work.frames > 0 && work.work_ms_p50 <= work.work_ms_p95, data.generationFrameWork);
        const firstFrame = Number(data.firstFrameMs);
        const wall = Number(data.generationMs);
        assert.ok(firstFrame > 0 && firstFrame <= wall, `first frame ${firstFrame} ms, sequence ${wall} ms`);
        // The first run fetches the object and the models; the rest are timed.
        if (i > 0) {
          samples.push({
            ...times,
            frames: sequence.human.length,
            first_frame: firstFrame,
            wall,
            work_p95: work.work_ms_p95,
            work_max: work.work_ms_max,
          });
        }
      }
      const pick = (k) => median(samples.map((s) => s[k]));
      rows[name] = {
        frames: samples[0].frames,
        plan_ms: pick('plan'),
        motion_ms: pick('motion'),
        retrieval_ms: pick('retrieval'),
        interaction_ms: pick('interaction'),
        sequence_ms: pick('sequence'),
        total_ms: median(samples.map((s) => s.plan + s.motion + s.retrieval + s.interaction + s.sequence)),
        // From pressing Generate: the first frame presented, and the whole sequence installed.
        first_frame_ms: pick('first_frame'),
        generate_to_sequence_ms: pick('wall'),
        // The main thread's work per animation frame while the worker generated.
        frame_work_p95_ms: pick('work_p95'),
        frame_work_max_ms: Math.max(...samples.map((s) => s.work_max)),
      };
    }
    const bin = process.env.INTERDREAMER_BENCH_BIN || process.env.INTERDREAMER_BIN;
    const root = process.env.INTERDREAMER_WEB_ROOT;
    const nativeRows = JSON.parse(execFileSync(bin, [
      'bench', 'generate', '--json', '--runs', '3',
      '--models', `${root}/assets/models`, '--objects', `${root}/assets/objects`,
      '--contact-maps', `${root}/assets/retrieval/contact_maps.idcm`,
    ], { encoding: 'utf8', timeout: 300_000 }).trim().split('\n').pop());
    for (const r of nativeRows) {
      assert.equal(rows[r.name].frames, r.frames, `${r.name}: frame counts differ`);
      rows[r.name].native_total_ms = r.total_ms;
      rows[r.name].ratio = +(rows[r.name].total_ms / r.total_ms).toFixed(2);
    }
    t.diagnostic(`browser generation (median of ${runs}), native from ${bin}: ${JSON.stringify(rows)}`);
    assert.deepEqual(errors, []);
  } finally {
    await context.close();
  }
});

test('playback benchmark: the 20 s sequence plays on the WebGL2 path, with the page\'s work per frame', async (t) => {
  // Speed is reported, not asserted (a benchmark): the page's work per presented frame (advance,
  // skinning upload, draw submission: what a laptop CPU pays for 60 fps) and the present
  // intervals, from data-frame-stats, over the second window of 120 frames (the first warms up).
  // Here the GPU is SwiftShader on the same two cores, so the intervals are a lower bound.
  const { context, page, errors } = await openPage(browser, `${server.url}/?autoplay=0&seed=1`);
  try {
    await waitForFrame(page);
    const { data, sequence } = await generate(page, BENCH[1][1]);
    assert.ok(sequence.human.length >= 600, `${sequence.human.length} frames`);
    assert.equal(data.frameStats, undefined, 'no frame statistics before playing');
    const start = await page.evaluate(() => Number(document.body.dataset.motionFrame));
    await page.click('#play-pause');
    await page.waitForFunction(
      () => JSON.parse(document.body.dataset.frameStats || '{"window":0}').window >= 2,
      null,
      { timeout: 120_000 },
    );
    const stats = await page.evaluate(() => JSON.parse(document.body.dataset.frameStats));
    const frame = await page.evaluate(() => Number(document.body.dataset.motionFrame));
    assert.equal(stats.frames, 120);
    assert.ok(stats.work_ms_p50 > 0 && stats.work_ms_p50 <= stats.work_ms_p95, JSON.stringify(stats));
    assert.ok(stats.work_ms_p95 <= stats.work_ms_max, JSON.stringify(stats));
    assert.ok(stats.interval_ms_p50 > 0 && stats.fps > 0, JSON.stringify(stats));
    assert.notEqual(frame, start, 'the playhead moved');
    const gpu = await page.evaluate(() => document.body.dataset.backend);
    assert.equal(gpu, 'webgl2');
    t.diagnostic(`playback of ${sequence.human.length} frames (${gpu}): ${JSON.stringify(stats)}`);
    assert.deepEqual(errors, []);
  } finally {
    await context.close();
  }
});

test('generation never freezes the page, shows its progress, and can be cancelled', async () => {
  const { context, page, errors } = await openPage(browser, `${server.url}/?autoplay=0&seed=1`);
  try {
    await waitForFrame(page);
    // Load the object and models once, so that the run below is all pipeline work.
    await generate(page, LONGER);
    await page.fill('#prompt-text', LONGEST);
    await page.fill('#seed', '2');
    // The interaction stage of this prompt takes about three seconds here (in the worker), and
    // the checks below take about 300 ms before they press Cancel (LONGER alone, two seconds
    // before the refiner's iterations fell by a quarter, ended first). The main thread runs 4x slower
    // (CDP throttles the page, not its worker): it must still draw while the worker generates.
    const cdp = await context.newCDPSession(page);
    await cdp.send('Emulation.setCPUThrottlingRate', { rate: 4 });
    await page.click('#generate');
    await page.waitForFunction(() => document.body.dataset.generationProgress, null, { timeout: 60_000 });
    assert.equal(await page.locator('#cancel').isVisible(), true, 'Cancel is offered while generating');
    // The page keeps drawing while the pipeline runs: count animation frames for 250 ms.
    const frames = await page.evaluate(() => new Promise((resolve) => {
      let n = 0;
      const t0 = performance.now();
      const tick = () => { n += 1; if (performance.now() - t0 < 250) requestAnimationFrame(tick); else resolve(n); };
      requestAnimationFrame(tick);
    }));
    const progress = await page.evaluate(() => document.body.dataset.generationProgress);
    const [settled, total] = (progress ?? '0/0').split('/').map(Number);
    assert.ok(frames >= 5, `only ${frames} animation frames in 250 ms while generating`);
    const workersBefore = page.workers().length;
    // Checked and pressed in one task, so the generation cannot end in between (a Playwright
    // click on the throttled page takes long enough for it to).
    const running = await page.evaluate(() => {
      const under = document.body.dataset.generationProgress !== undefined;
      if (under) document.getElementById('cancel').click();
      return under;
    });
    assert.ok(running, 'the generation ended before Cancel could be pressed');
    await cdp.send('Emulation.setCPUThrottlingRate', { rate: 1 });
    await page.waitForFunction(() => document.body.dataset.generationCancelled === '1', null, { timeout: 10_000 });
    assert.match(await page.locator('#status').textContent(), /cancelled/i);
    assert.equal(await page.locator('#cancel').isVisible(), false);
    await page.waitForTimeout(1500);
    const after = await page.evaluate(() => ({ ...document.body.dataset }));
    assert.equal(after.motionFrames, undefined, 'a cancelled generation still installed its result');
    assert.equal(after.generationProgress, undefined);
    assert.equal(after.streamedFrames, undefined, 'what streamed before Cancel is gone');
    // Cancel terminated the worker and started a fresh one.
    assert.equal(page.workers().length, workersBefore, 'one generation worker after Cancel');
    // Generating again after a cancel works.
    const again = await generate(page, BENCH[0][1]);
    assert.ok(again.sequence.human.length > 100);
    assert.deepEqual(errors, []);
    assert.ok(total > 0 && settled <= total, progress);
  } finally {
    await context.close();
  }
});

test('generation streams: the first frames play while the worker makes the rest, then the sequence takes over', async (t) => {
  const { context, page, errors } = await openPage(browser, `${server.url}/?seed=1`);
  try {
    await waitForFrame(page);
    assert.equal(page.workers().length, 1, 'the page runs one generation worker');
    // Warm: the object, the models and the maps are in the worker's caches. The 57 s prompt
    // streams for two seconds or more, so every check below sees it under way.
    await generate(page, LONGER);
    await page.fill('#seed', '3');
    await page.fill('#prompt-text', LONGER);
    await page.click('#generate');
    const streaming = () => document.body.dataset.streamedFrames && !document.body.dataset.motionFrames;
    await page.waitForFunction(streaming, null, { timeout: 60_000 });
    const first = await page.evaluate(() => ({ ...document.body.dataset }));
    // While the rest is generated, the playhead moves, and never past the frames that exist.
    const handle = await page.waitForFunction(() => {
      const d = document.body.dataset;
      if (!d.streamedFrames || d.motionFrames || !(Number(d.motionFrame) > 0)) return false;
      const scrub = document.getElementById('scrub');
      return {
        frame: Number(d.motionFrame),
        streamed: Number(d.streamedFrames),
        generating: scrub.classList.contains('generating'),
        max: Number(scrub.max),
      };
    }, null, { timeout: 30_000 });
    const during = await handle.jsonValue();
    const done = await finished(page);
    const native = nativeGenerate(LONGER, 3);
    assert.ok(done.json === native.json, 'the streamed generation ended with the CLI\'s bytes');
    t.diagnostic(JSON.stringify({
      streamed_at_first: Number(first.streamedFrames),
      first_frame_ms: Number(done.data.firstFrameMs),
      during,
      frames: done.sequence.human.length,
    }));
    assert.ok(Number(first.streamedFrames) < done.sequence.human.length, 'the first frames came before the rest');
    assert.ok(during.frame < during.streamed, JSON.stringify(during));
    assert.equal(during.generating, true, 'the scrub bar shows how far generation has got');
    assert.equal(during.max, done.sequence.human.length - 1, 'the scrub bar spans the whole motion');
    const after = await page.evaluate(() => document.getElementById('scrub').classList.contains('generating'));
    assert.equal(after, false);
    assert.ok(Number(done.data.firstFrameMs) < Number(done.data.generationMs), JSON.stringify(done.data));
    assert.deepEqual(errors, []);
  } finally {
    await context.close();
  }
});

test('a regenerate link makes the same sequence as the CLI; a link from another version says so', async () => {
  const cli = nativeGenerate(CARRY, 7);
  const version = cli.sequence.generator.version;
  const fragment = `prompt=${encodeURIComponent(CARRY)}&seed=7&v=${encodeURIComponent(version)}`;
  const { context, page, errors } = await openPage(browser, `${server.url}/?autoplay=0#${fragment}`);
  try {
    await page.waitForFunction(() => document.body.dataset.motionFrames || document.body.dataset.motionError
      || document.body.dataset.regenerateError, null, { timeout: 120_000 });
    const data = await page.evaluate(() => ({ ...document.body.dataset }));
    assert.equal(data.regenerateError, undefined, data.regenerateError);
    assert.equal(data.motionError, undefined, data.motionError);
    assert.equal(await page.inputValue('#prompt-text'), CARRY);
    assert.equal(await page.inputValue('#seed'), '7');
    assert.equal(data.sequenceFingerprint, cli.summary.sequence_fingerprint, 'the link made another sequence');
    // The page offers the same link for what it made.
    const again = new URL(data.regenerateUrl);
    assert.equal(again.origin, server.url);
    assert.equal(decodeURIComponent(again.hash), decodeURIComponent(`#${fragment}`));
    assert.deepEqual(errors, []);
  } finally {
    await context.close();
  }
  const old = await openPage(browser, `${server.url}/?autoplay=0#prompt=${encodeURIComponent(CARRY)}&seed=7&v=0.0.0-old`);
  try {
    await waitForFrame(old.page);
    await old.page.waitForFunction(() => document.body.dataset.regenerateError, null, { timeout: 30_000 });
    assert.match(await old.page.locator('#status').textContent(), /version 0\.0\.0-old/);
    await old.page.waitForTimeout(1000);
    assert.equal(await old.page.evaluate(() => document.body.dataset.motionFrames), undefined, 'it generated anyway');
    assert.equal(await old.page.inputValue('#prompt-text'), CARRY, 'the form is filled for a new try');
    assert.deepEqual(old.errors, []);
  } finally {
    await old.context.close();
  }
});
