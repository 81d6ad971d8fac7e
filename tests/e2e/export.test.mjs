// GLB export (`interdreamer export`, `interdreamer_core::export::glb`): the file of a generated
// sequence passes the Khronos glTF validator with no errors, and three.js's GLTFLoader loads it in
// headless Chromium as one skinned, animated human plus the object, whose animation puts the object
// and the pelvis where the sequence has them.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, normalize } from 'node:path';
import { fileURLToPath } from 'node:url';
import validator from 'gltf-validator';
import { launchBrowser, openPage, startServer, waitForFrame } from './harness.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const CARRY = 'a person picks up the small box with both hands and carries it to the left';

let browser;
before(async () => { browser = await launchBrowser('webgl2'); });
after(async () => { await browser?.close(); });

/** `interdreamer generate` then `interdreamer export` on the files the server serves. */
function exportGlb(text, seed) {
  const bin = process.env.INTERDREAMER_BIN;
  const root = process.env.INTERDREAMER_WEB_ROOT;
  const dir = mkdtempSync(join(tmpdir(), 'interdreamer-glb-'));
  const seq = join(dir, 'seq.json');
  const glb = join(dir, 'seq.glb');
  execFileSync(bin, [
    'generate', '--text', text, '--seed', String(seed), '--out', seq,
    '--models', `${root}/assets/models`, '--objects', `${root}/assets/objects`,
    '--contact-maps', `${root}/assets/retrieval/contact_maps.idcm`,
  ], { encoding: 'utf8', timeout: 120_000 });
  const line = execFileSync(bin, ['export', seq, '--out', glb, '--objects', `${root}/assets/objects`],
    { encoding: 'utf8', timeout: 60_000 });
  return {
    summary: JSON.parse(line.trim().split('\n').pop()),
    bytes: readFileSync(glb),
    sequence: JSON.parse(readFileSync(seq, 'utf8')),
  };
}

const PAGE = `<!doctype html><meta charset="utf-8"><title>GLB</title>
<script type="importmap">{"imports": {"three": "/build/three.module.js", "three/addons/": "/examples/jsm/"}}</script>
<script type="module">
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
new GLTFLoader().load('/seq.glb', (gltf) => {
  const skinned = [];
  const meshes = [];
  gltf.scene.traverse((o) => { if (o.isSkinnedMesh) skinned.push(o); else if (o.isMesh) meshes.push(o); });
  const clip = gltf.animations[0];
  const mixer = new THREE.AnimationMixer(gltf.scene);
  mixer.clipAction(clip).play();
  const at = (frame) => {
    mixer.setTime(frame / 30);
    gltf.scene.updateMatrixWorld(true);
    const object = gltf.scene.getObjectByName(window.objectName);
    const pelvis = gltf.scene.getObjectByName('pelvis');
    const o = new THREE.Vector3().setFromMatrixPosition(object.matrixWorld);
    const p = new THREE.Vector3().setFromMatrixPosition(pelvis.matrixWorld);
    const box = new THREE.Box3().setFromObject(skinned[0], true);
    return { object: o.toArray(), pelvis: p.toArray(), bodyMin: box.min.toArray(), bodyMax: box.max.toArray() };
  };
  window.result = {
    skinned: skinned.length,
    bones: skinned[0]?.skeleton.bones.length,
    vertices: skinned[0]?.geometry.attributes.position.count,
    meshes: meshes.map((m) => m.name),
    tracks: clip.tracks.length,
    duration: clip.duration,
    frames: [0, 60, 120].map(at),
  };
}, undefined, (e) => { window.result = { error: String(e) }; });
</script>`;

test('GLB export passes the Khronos glTF validator and loads in three.js', async (t) => {
  const { summary, bytes, sequence } = exportGlb(CARRY, 1);
  assert.equal(summary.frames, sequence.human.length);
  const report = await validator.validateBytes(new Uint8Array(bytes));
  const errors = report.issues.messages.filter((m) => m.severity === 0);
  t.diagnostic(JSON.stringify({
    bytes: bytes.length,
    frames: summary.frames,
    errors: report.issues.numErrors,
    warnings: report.issues.numWarnings,
    infos: report.issues.numInfos,
    hints: report.issues.numHints,
    first_warnings: report.issues.messages.filter((m) => m.severity === 1).slice(0, 3).map((m) => m.code),
  }));
  assert.equal(report.issues.numErrors, 0, JSON.stringify(errors.slice(0, 10)));
  assert.equal(report.info.animationCount, 1);
  assert.equal(report.info.hasSkins, true);

  const three = join(here, 'node_modules', 'three');
  const context = await browser.newContext();
  try {
    const page = await context.newPage();
    const pageErrors = [];
    page.on('pageerror', (e) => pageErrors.push(String(e)));
    await page.route('http://three.test/**', async (route) => {
      const path = new URL(route.request().url()).pathname;
      if (path === '/') return route.fulfill({ contentType: 'text/html', body: PAGE });
      if (path === '/seq.glb') return route.fulfill({ contentType: 'model/gltf-binary', body: bytes });
      const file = normalize(join(three, path));
      if (!file.startsWith(three) || !file.endsWith('.js')) return route.fulfill({ status: 404, body: '' });
      return route.fulfill({ contentType: 'text/javascript', path: file });
    });
    await page.addInitScript((name) => { window.objectName = name; }, sequence.object);
    await page.goto('http://three.test/');
    await page.waitForFunction(() => window.result, null, { timeout: 60_000 });
    const r = await page.evaluate(() => window.result);
    assert.equal(r.error, undefined, r.error);
    assert.deepEqual(pageErrors, []);
    assert.equal(r.skinned, 1, 'one skinned human');
    assert.equal(r.bones, 24);
    assert.ok(r.vertices > 10_000, `${r.vertices} vertices`);
    assert.deepEqual(r.meshes, [sequence.object]);
    assert.equal(r.tracks, 24 + 3);
    assert.ok(Math.abs(r.duration - (sequence.human.length - 1) / 30) < 1e-3, `${r.duration} s`);
    const dist = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
    [0, 60, 120].forEach((f, i) => {
      const got = r.frames[i];
      // The object where the sequence has it.
      assert.ok(dist(got.object, sequence.object_poses[f].translation) < 1e-4, `frame ${f}: object`);
      // The pelvis moved by the sequence's root translation since frame 0.
      const moved = sequence.human[f].root_translation.map((v, k) => v - sequence.human[0].root_translation[k]);
      const pelvisMoved = got.pelvis.map((v, k) => v - r.frames[0].pelvis[k]);
      assert.ok(dist(moved, pelvisMoved) < 1e-4, `frame ${f}: pelvis`);
      // The skinned body stands on the floor, about a person tall.
      assert.ok(got.bodyMin[1] > -0.05 && got.bodyMax[1] - got.bodyMin[1] > 0.7, JSON.stringify(got));
    });
  } finally {
    await context.close();
  }
});

test('the page exports GLB, BVH and .npz byte for byte as the CLI does, and Sequence JSON the document', async (t) => {
  const server = await startServer();
  const { context, page, errors } = await openPage(browser, `${server.url}/?autoplay=0&seed=1`);
  try {
    await waitForFrame(page);
    assert.equal(await page.locator('#export-glb').isDisabled(), true, 'nothing to export yet');
    await page.fill('#prompt-text', CARRY);
    await page.click('#generate');
    await page.waitForFunction(
      () => document.body.dataset.motionFrames || document.body.dataset.motionError, null, { timeout: 120_000 },
    );
    const json = await page.evaluate(() => window.interdreamerSequence);
    assert.ok(json, await page.evaluate(() => document.body.dataset.motionError));
    const [glbDownload] = await Promise.all([page.waitForEvent('download'), page.click('#export-glb')]);
    assert.match(glbDownload.suggestedFilename(), /^interdreamer-boxsmall-seed1\.glb$/);
    const pageGlb = readFileSync(await glbDownload.path());
    await page.waitForFunction((n) => document.body.dataset.exportBytes === n, String(pageGlb.length), { timeout: 10_000 });
    const formats = {};
    for (const ext of ['bvh', 'npz']) {
      const [d] = await Promise.all([page.waitForEvent('download'), page.click(`#export-${ext}`)]);
      assert.equal(d.suggestedFilename(), `interdreamer-boxsmall-seed1.${ext}`);
      formats[ext] = readFileSync(await d.path());
    }
    assert.match(formats.bvh.toString('utf8'), /^HIERARCHY\nROOT pelvis\n/);
    assert.equal(formats.npz.subarray(0, 2).toString('latin1'), 'PK', 'a zip archive');
    const [jsonDownload] = await Promise.all([page.waitForEvent('download'), page.click('#export-json')]);
    assert.equal(readFileSync(await jsonDownload.path(), 'utf8'), json, 'the JSON download is the document');
    // The CLI's export of the page's document is the same file, byte for byte.
    const dir = mkdtempSync(join(tmpdir(), 'interdreamer-glb-'));
    writeFileSync(join(dir, 'seq.json'), json);
    execFileSync(process.env.INTERDREAMER_BIN, [
      'export', join(dir, 'seq.json'), '--out', join(dir, 'cli.glb'),
      '--objects', `${process.env.INTERDREAMER_WEB_ROOT}/assets/objects`,
    ], { encoding: 'utf8', timeout: 60_000 });
    const cliGlb = readFileSync(join(dir, 'cli.glb'));
    for (const ext of ['bvh', 'npz']) {
      execFileSync(process.env.INTERDREAMER_BIN, ['export', join(dir, 'seq.json'), '--out', join(dir, `cli.${ext}`)],
        { encoding: 'utf8', timeout: 60_000 });
      assert.ok(readFileSync(join(dir, `cli.${ext}`)).equals(formats[ext]), `the page and the CLI wrote different ${ext} files`);
    }
    t.diagnostic(JSON.stringify({ page_bytes: pageGlb.length, cli_bytes: cliGlb.length }));
    assert.ok(pageGlb.equals(cliGlb), 'the page and the CLI wrote different GLB files');
    const report = await validator.validateBytes(new Uint8Array(pageGlb));
    assert.equal(report.issues.numErrors, 0);
    // The last export was the .npz.
    assert.equal(await page.evaluate(() => document.body.dataset.exportBytes), String(formats.npz.length));
    assert.deepEqual(errors, []);
  } finally {
    await context.close();
    await server.stop();
  }
});
