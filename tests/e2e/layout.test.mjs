// Accessibility and polish: every control has a label, keyboard focus is visible, nothing moves
// while generating, and the app fits a phone-width screen as well as 1280×720.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { startServer, launchBrowser, openPage, waitForFrame, captureCanvas } from './harness.mjs';

let server;
let browser;
before(async () => { server = await startServer(); browser = await launchBrowser('webgl2'); });
after(async () => { await browser?.close(); await server?.stop(); });

const CONTROLS = 'button, input, select, textarea';
const STABLE = ['#prompt-text', '#generate', '#share', '#export-glb', '#history-toggle', '#viewport', '#timeline', '#play-pause', '#scrub', '#show-contacts'];

/** The boxes of the elements that must not move, by selector. */
const boxes = (page) => page.evaluate((selectors) => Object.fromEntries(selectors.map((s) => {
  const r = document.querySelector(s).getBoundingClientRect();
  return [s, [r.x, r.y, r.width, r.height].map((v) => Math.round(v * 2) / 2)];
})), STABLE);

/** Controls (visible or not) whose accessible name is empty. */
const unlabelled = (page) => page.$$eval(CONTROLS, (els) => els.filter((el) => {
  const byId = (ids) => ids.split(/\s+/).map((id) => document.getElementById(id)?.textContent ?? '').join(' ');
  const name = [
    el.getAttribute('aria-label'),
    el.getAttribute('aria-labelledby') && byId(el.getAttribute('aria-labelledby')),
    [...(el.labels ?? [])].map((l) => l.textContent).join(' '),
    el.tagName === 'BUTTON' ? el.textContent : '',
    el.getAttribute('title'),
  ].filter(Boolean).join(' ').trim();
  return name === '';
}).map((el) => el.outerHTML.slice(0, 80)));

test('every control has a label and a visible keyboard focus', async () => {
  const { page, errors } = await openPage(browser, server.url + '/');
  await waitForFrame(page);
  assert.deepEqual(await unlabelled(page), []);
  // Tab through the first controls: each focused one draws the focus outline.
  await page.evaluate(() => document.activeElement?.blur());
  for (let i = 0; i < 6; i++) {
    await page.keyboard.press('Tab');
    const focus = await page.evaluate(() => {
      const el = document.activeElement;
      const style = getComputedStyle(el);
      return { tag: el.tagName, id: el.id, outline: style.outlineStyle, width: parseFloat(style.outlineWidth) };
    });
    assert.notEqual(focus.tag, 'BODY', 'Tab left the controls');
    assert.equal(focus.outline, 'solid', JSON.stringify(focus));
    assert.ok(focus.width >= 2, JSON.stringify(focus));
  }
  assert.deepEqual(errors, []);
});

test('nothing moves while generating: the bar, the view and the timeline keep their places', async () => {
  const { page, errors } = await openPage(browser, server.url + '/?autoplay=0');
  await waitForFrame(page);
  const idle = await boxes(page);
  await page.fill('#prompt-text', 'a person picks up the small box with both hands and carries it to the left');
  const during = [];
  await page.click('#generate');
  // Sample the layout while the stages run (the Cancel button shows, the progress line fills).
  while (!(await page.evaluate(() => document.body.dataset.sequenceFingerprint || document.body.dataset.motionError))) {
    during.push(await boxes(page));
    await page.waitForTimeout(40);
  }
  const done = await boxes(page);
  assert.ok(during.length >= 2, `only ${during.length} samples while generating`);
  for (const sample of [...during, done]) {
    const moved = Object.keys(idle).filter((k) => JSON.stringify(sample[k]) !== JSON.stringify(idle[k]))
      .map((k) => `${k}: ${idle[k]} -> ${sample[k]}`);
    assert.deepEqual(moved, []);
  }
  assert.deepEqual(errors, []);
});

test('at phone width (390 px) everything fits: no sideways scrolling, the view stays usable', async () => {
  const { page, errors } = await openPage(browser, server.url + '/?autoplay=0', { width: 390, height: 844 });
  await waitForFrame(page);
  await page.fill('#prompt-text', 'a person kicks the ball');
  await page.click('#generate');
  await page.waitForFunction(() => document.body.dataset.sequenceFingerprint || document.body.dataset.motionError, null, { timeout: 120_000 });
  const fit = await page.evaluate((selector) => {
    const width = document.documentElement.clientWidth;
    const outside = [...document.querySelectorAll(selector)]
      .filter((el) => el.offsetParent !== null && getComputedStyle(el).visibility !== 'hidden')
      .map((el) => ({ id: el.id || el.className, r: el.getBoundingClientRect() }))
      .filter(({ r }) => r.left < -0.5 || r.right > width + 0.5)
      .map(({ id, r }) => `${id}: ${r.left.toFixed(0)}..${r.right.toFixed(0)}`);
    const canvas = document.getElementById('viewport').getBoundingClientRect();
    return { scrollWidth: document.documentElement.scrollWidth, width, outside, canvas: [canvas.width, canvas.height] };
  }, CONTROLS);
  assert.ok(fit.scrollWidth <= fit.width, `the page scrolls sideways: ${JSON.stringify(fit)}`);
  assert.deepEqual(fit.outside, []);
  assert.ok(fit.canvas[0] >= 380 && fit.canvas[1] >= 250, `the view is too small: ${fit.canvas}`);
  const image = await captureCanvas(page, 'phone-width');
  let skin = 0;
  for (let i = 0; i < image.data.length; i += 4) {
    const [r, g, b] = [image.data[i], image.data[i + 1], image.data[i + 2]];
    if (r > 90 && r - b > 35 && r - g > 15) skin++;
  }
  assert.ok(skin > 300, `the body is not in view at phone width: ${skin} skin pixels`);
  assert.deepEqual(errors, []);
});
