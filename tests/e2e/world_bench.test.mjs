// The world model in the browser: `/?bench=world` loads the rollout model into the wasm (tract),
// runs one N = 64 step on fixed inputs and reports its output fingerprint and median step time.
// The same step run natively (`interdreamer bench world-step`) must give the same bits (FNV-1a
// fingerprints): both run tract's generic kernels.
// The time ratio browser / native is printed, not asserted (speed targets belong in benchmarks).
//
// INTERDREAMER_BENCH_BIN may name another `interdreamer` binary (a release build) for the native
// side; by default it is INTERDREAMER_BIN, the debug build `cargo xtask e2e` makes.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { startServer, launchBrowser, openPage } from './harness.mjs';

const MODEL = 'assets/models/world_contact_vertices_h4f12.onnx';

let server;
let browser;
before(async () => { server = await startServer(); browser = await launchBrowser('webgl2'); });
after(async () => { await browser?.close(); await server?.stop(); });

/** The native step on the file the server serves: `{ n, step_us, load_ms, output_fnv, output }`. */
function nativeStep() {
  const bin = process.env.INTERDREAMER_BENCH_BIN || process.env.INTERDREAMER_BIN;
  const line = execFileSync(bin, [
    'bench', 'world-step', '--json', '--model', `${process.env.INTERDREAMER_WEB_ROOT}/${MODEL}`,
  ], { encoding: 'utf8', timeout: 120_000 });
  return { bin, ...JSON.parse(line.trim().split('\n').pop()) };
}

test('the browser runs the world-model step like native and reports its time', async () => {
  const { context, page, errors } = await openPage(browser, `${server.url}/?bench=world&autoplay=0`);
  try {
    await page.waitForFunction(
      () => document.body.dataset.worldBenchStepUs || document.body.dataset.worldBenchError,
      null,
      { timeout: 120_000 },
    );
    const data = await page.evaluate(() => ({ ...document.body.dataset }));
    assert.equal(data.worldBenchError, undefined, `the browser bench failed: ${data.worldBenchError}`);
    assert.equal(data.worldBenchN, '64');
    const browserUs = Number(data.worldBenchStepUs);
    const browserLoadMs = Number(data.worldBenchLoadMs);
    assert.ok(Number.isFinite(browserUs) && browserUs > 0, `browser step time ${data.worldBenchStepUs}`);
    assert.ok(Number.isFinite(browserLoadMs) && browserLoadMs > 0, `browser load time ${data.worldBenchLoadMs}`);
    assert.match(data.worldBenchOutput, /^[0-9a-f]{16}$/);

    const native = nativeStep();
    assert.equal(native.n, 64);
    const browserValues = data.worldBenchValues.split(',').map((v) => Math.fround(Number(v)));
    assert.equal(browserValues.length, native.output.length);
    assert.ok(native.output.some((v) => v !== 0), 'the native output is all zeros');
    // tract's native x86_64 kernels (AVX/FMA) and its generic wasm kernels sum in different
    // orders, so the bits differ in the last place (max 7e-7 seen on outputs of order 1); a
    // wrong input, model or decoding differs by orders of magnitude more.
    const diffs = browserValues.map((v, i) => Math.abs(v - Math.fround(native.output[i])));
    const maxDiff = Math.max(...diffs);
    const differing = diffs.filter((d) => d !== 0).length;
    const bitIdentical = data.worldBenchOutput === native.output_fnv;
    assert.equal(bitIdentical, differing === 0, 'the fingerprint disagrees with the values');
    assert.ok(maxDiff <= 1e-5, `browser and native outputs differ by up to ${maxDiff} (${differing} of ${diffs.length} values)`);
    assert.deepEqual(errors, []);

    console.log(`world step N=64: native ${native.step_us.toFixed(1)} us (median of ${native.runs}, ${native.bin}), `
      + `browser wasm ${browserUs.toFixed(1)} us (median of ${data.worldBenchRuns}), `
      + `browser/native = ${(browserUs / native.step_us).toFixed(2)}; `
      + `model load: native ${native.load_ms.toFixed(1)} ms, browser ${browserLoadMs.toFixed(1)} ms; `
      + `output fingerprint native ${native.output_fnv}, browser ${data.worldBenchOutput} `
      + `(${bitIdentical ? 'bit-identical' : `${differing} of ${diffs.length} values differ, max |diff| ${maxDiff}`})`);
    // Both sides run tract's generic kernels (the wasm build has no simd128; the CLI sets
    // TRACT_CPU_ISA), so the bits must agree, unless the native binary was told otherwise.
    if (!process.env.TRACT_CPU_ISA) {
      assert.ok(bitIdentical, `the world-model step is not bit-identical: ${differing} values differ`);
    }
  } finally {
    await context.close();
  }
});
