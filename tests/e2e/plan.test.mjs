// The prompt box and the plan card: the built-in planner runs in the page (wasm).

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { startServer, launchBrowser, openPage, waitForFrame } from './harness.mjs';

let server;
let browser;
before(async () => { server = await startServer(); browser = await launchBrowser('webgl2'); });
after(async () => { await browser?.close(); await server?.stop(); });

async function planFor(page, text) {
  await page.fill('#prompt-text', text);
  await page.click('#generate');
  await page.waitForSelector('#plan-card:not([hidden])');
  return page.locator('#plan-card');
}

test('generate shows the plan with the object, parts and ordered steps', async () => {
  const { page, errors } = await openPage(browser, server.url + '/');
  await waitForFrame(page);
  const card = await planFor(page, 'A person picks up the small box with the right hand, then walks three steps to the left.');
  const text = await card.textContent();
  assert.match(text, /boxsmall|smallbox/);
  assert.match(text, /right hand/);
  assert.match(text, /built-in planner/);
  const steps = await card.locator('ol.steps li').allTextContents();
  assert.ok(steps.length >= 2, JSON.stringify(steps));
  const pick = steps.findIndex((s) => s.includes('pick up'));
  const walk = steps.findIndex((s) => /walk|carry/.test(s) && s.includes('left'));
  assert.ok(pick >= 0 && walk > pick, JSON.stringify(steps));
  assert.deepEqual(errors, []);
});

test('an empty prompt gives a clear message, not a crash', async () => {
  const { page, errors } = await openPage(browser, server.url + '/');
  await waitForFrame(page);
  const card = await planFor(page, '   ');
  assert.match(await card.textContent(), /empty/);
  assert.deepEqual(errors, []);
});

test('markup in the prompt is shown as text and never runs', async () => {
  const { page, errors } = await openPage(browser, server.url + '/');
  await waitForFrame(page);
  await page.evaluate(() => { window.__pwned = false; });
  const hostile = 'a person kicks the ball <img src=x onerror="window.__pwned=true"> with the left foot';
  const card = await planFor(page, hostile);
  await page.waitForTimeout(300);
  assert.equal(await page.evaluate(() => window.__pwned), false);
  assert.equal(await card.locator('img').count(), 0);
  assert.deepEqual(errors, []);
});
