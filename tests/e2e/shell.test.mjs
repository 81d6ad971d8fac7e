// The shell: the page starts the GPU on each tier, draws the lit mesh on the ground grid, and the
// mesh is in the middle of the canvas.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { startServer, launchBrowser, openPage, waitForFrame, captureCanvas, regionStats } from './harness.mjs';

let server;
before(async () => { server = await startServer(); });
after(async () => { await server?.stop(); });

// The placeholder figure is orange; the ground and sky are greys and blue-greys.
const isOrange = (r, g, b) => r > 110 && r - b > 60 && r - g > 25;

for (const backend of ['webgl2', 'webgpu']) {
  test(`the scene is drawn with ${backend}`, async () => {
    const browser = await launchBrowser(backend);
    try {
      const { page, errors } = await openPage(browser, server.url + '/');
      await waitForFrame(page);
      assert.equal(await page.evaluate(() => document.body.dataset.backend), backend);
      const image = await captureCanvas(page, `shell-${backend}`);
      const { width: w, height: h } = image;
      assert.ok(w > 400 && h > 300, `canvas ${w}x${h}`);

      const whole = regionStats(image, 0, 0, w, h);
      assert.ok(whole.std > 8, `the canvas looks blank (luminance spread ${whole.std.toFixed(1)})`);
      assert.ok(whole.distinctColours > 40, `only ${whole.distinctColours} colours`);

      const centre = regionStats(image, w * 0.35, h * 0.2, w * 0.65, h * 0.9, isOrange);
      assert.ok(centre.hitFraction > 0.04, `mesh pixels in the centre: ${(centre.hitFraction * 100).toFixed(1)}%`);
      const [cx] = centre.hitCentroid;
      assert.ok(Math.abs(cx - w / 2) < w * 0.1, `the mesh is off-centre (x = ${cx.toFixed(0)} of ${w})`);
      for (const [x0, y0] of [[0, 0], [w * 0.85, 0], [0, h * 0.85], [w * 0.85, h * 0.85]]) {
        const corner = regionStats(image, x0, y0, x0 + w * 0.15, y0 + h * 0.15, isOrange);
        assert.ok(corner.hitFraction < 0.01, `mesh colour in a corner at ${x0},${y0}`);
      }
      assert.deepEqual(errors, [], `page errors: ${errors.join('\n')}`);
    } finally {
      await browser.close();
    }
  });
}

test('the canvas follows the window size', async () => {
  const browser = await launchBrowser('webgl2');
  try {
    const { page } = await openPage(browser, server.url + '/', { width: 800, height: 600 });
    await waitForFrame(page);
    const before = await page.evaluate(() => [document.getElementById('viewport').width, document.getElementById('viewport').height]);
    await page.setViewportSize({ width: 1200, height: 800 });
    await page.waitForFunction((w) => document.getElementById('viewport').width > w, before[0], { timeout: 10_000 });
    const afterSize = await page.evaluate(() => [document.getElementById('viewport').width, document.getElementById('viewport').height]);
    assert.ok(afterSize[0] > before[0] && afterSize[1] > before[1], `${before} -> ${afterSize}`);
  } finally {
    await browser.close();
  }
});

test('the page explains itself when no GPU API is available', async () => {
  const browser = await launchBrowser('webgl2');
  try {
    const context = await browser.newContext();
    // Hide both APIs before any page script runs.
    await context.addInitScript(() => {
      Object.defineProperty(navigator, 'gpu', { value: undefined });
      const original = HTMLCanvasElement.prototype.getContext;
      HTMLCanvasElement.prototype.getContext = function (kind, ...rest) {
        if (kind === 'webgl2' || kind === 'webgl' || kind === 'webgpu') return null;
        return original.call(this, kind, ...rest);
      };
    });
    const page = await context.newPage();
    await page.goto(server.url + '/');
    await page.waitForFunction(() => document.body.dataset.appError, null, { timeout: 60_000 });
    assert.equal(await page.evaluate(() => document.body.dataset.backend), 'none');
    const text = await page.locator('#gpu-error').textContent();
    assert.match(text, /neither WebGPU .* nor WebGL2/);
    assert.ok(await page.locator('#gpu-error').isVisible());
  } finally {
    await browser.close();
  }
});
