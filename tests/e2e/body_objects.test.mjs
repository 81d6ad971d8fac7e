// The body model and the object catalogue in the debug view: the skinned MakeHuman body in its
// rest pose, its body-part colours, and every catalogue object drawn beside it.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { startServer, launchBrowser, openPage, waitForFrame, captureCanvas, regionStats } from './harness.mjs';

let server;
let browser;
before(async () => { server = await startServer(); browser = await launchBrowser('webgl2'); });
after(async () => { await browser?.close(); await server?.stop(); });

const CATEGORIES = [
  'backpack', 'basketball', 'boxlarge', 'boxlong', 'boxmedium', 'boxsmall', 'boxtiny', 'chairblack',
  'chairwood', 'keyboard', 'monitor', 'plasticcontainer', 'stool', 'suitcase', 'tablesmall', 'tablesquare',
  'toolbox', 'trashbin', 'yogaball', 'yogamat', 'clothesstand', 'floorlamp', 'largebox', 'largetable', 'mop',
  'plasticbox', 'smallbox', 'smalltable', 'trashcan', 'tripod', 'vacuum', 'whitechair', 'woodchair',
];

// Hue bucket (0..11) of a saturated pixel, or -1 for greys.
function hueBucket(r, g, b) {
  const max = Math.max(r, g, b); const min = Math.min(r, g, b);
  if (max < 60 || max - min < 50) return -1;
  let h;
  if (max === r) h = ((g - b) / (max - min) + 6) % 6;
  else if (max === g) h = (b - r) / (max - min) + 2;
  else h = (r - g) / (max - min) + 4;
  return Math.floor(h * 2);
}

test('the body-part debug view shows the parts in distinct colours', async () => {
  const { page, errors } = await openPage(browser, server.url + '/?view=parts');
  await waitForFrame(page);
  assert.equal(await page.locator('#show-parts').isChecked(), true);
  const image = await captureCanvas(page, 'body-parts');
  const { width: w, height: h, data } = image;
  const buckets = new Map();
  for (let y = Math.floor(h * 0.15); y < h * 0.95; y++) {
    for (let x = Math.floor(w * 0.3); x < w * 0.7; x++) {
      const i = (y * w + x) * 4;
      const bucket = hueBucket(data[i], data[i + 1], data[i + 2]);
      if (bucket >= 0) buckets.set(bucket, (buckets.get(bucket) || 0) + 1);
    }
  }
  const used = [...buckets.values()].filter((n) => n > 150).length;
  assert.ok(used >= 6, `only ${used} hue groups: ${JSON.stringify([...buckets])}`);
  assert.deepEqual(errors, []);
});

test('the parts toggle switches between skin and part colours', async () => {
  const { page, errors } = await openPage(browser, server.url + '/');
  await waitForFrame(page);
  await page.check('#show-parts');
  await page.waitForFunction(() => document.body.dataset.bodyColoring === 'parts');
  await page.uncheck('#show-parts');
  await page.waitForFunction(() => document.body.dataset.bodyColoring === 'skin');
  assert.deepEqual(errors, []);
});

const isObjectBlue = (r, g, b) => b > 90 && b - r > 45 && b - g > 10;

test('every catalogue object loads and is drawn beside the body', async () => {
  const { page, errors } = await openPage(browser, server.url + '/');
  await waitForFrame(page);
  const offered = await page.locator('#object-picker option').evaluateAll((os) => os.map((o) => o.value).filter(Boolean));
  assert.deepEqual(offered, CATEGORIES);
  for (const id of CATEGORIES) {
    await page.selectOption('#object-picker', id);
    await page.waitForFunction(
      (want) => document.body.dataset.objectDrawn === want || document.body.dataset.objectError,
      id,
      { timeout: 20_000 },
    );
    const failure = await page.evaluate(() => document.body.dataset.objectError);
    assert.equal(failure, undefined, `${id}: ${failure}`);
    if (['boxlarge', 'chairblack', 'yogaball', 'floorlamp'].includes(id)) {
      const image = await captureCanvas(page, `object-${id}`);
      const { width: w, height: h } = image;
      const right = regionStats(image, w * 0.5, 0, w, h, isObjectBlue);
      const left = regionStats(image, 0, 0, w * 0.4, h, isObjectBlue);
      assert.ok(right.hitFraction > 0.004, `${id}: object pixels ${(right.hitFraction * 100).toFixed(2)}%`);
      assert.ok(left.hitFraction < right.hitFraction / 4, `${id} is not beside the body's left`);
    }
  }
  assert.deepEqual(errors, []);
});
