// The prompt box and the plan card: the built-in planner runs in the page (wasm); with an LLM
// configured on the server, the page plans through /api/plan.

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
  const { page, errors, context } = await openPage(browser, server.url + '/');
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
  // Closed: a page left playing keeps the shared software GPU busy for the next tests.
  await context.close();
});

test('an empty prompt gives a clear message, not a crash', async () => {
  const { page, errors, context } = await openPage(browser, server.url + '/');
  await waitForFrame(page);
  const card = await planFor(page, '   ');
  assert.match(await card.textContent(), /empty/);
  assert.deepEqual(errors, []);
  // Closed: a page left playing keeps the shared software GPU busy for the next tests.
  await context.close();
});

test('markup in the prompt is shown as text and never runs', async () => {
  const { page, errors, context } = await openPage(browser, server.url + '/');
  await waitForFrame(page);
  await page.evaluate(() => { window.__pwned = false; });
  const hostile = 'a person kicks the ball <img src=x onerror="window.__pwned=true"> with the left foot';
  const card = await planFor(page, hostile);
  await page.waitForTimeout(300);
  assert.equal(await page.evaluate(() => window.__pwned), false);
  assert.equal(await card.locator('img').count(), 0);
  assert.deepEqual(errors, []);
  // Closed: a page left playing keeps the shared software GPU busy for the next tests.
  await context.close();
});

test('with an LLM configured on the server, the page plans through /api/plan and the card says which planner answered', async (t) => {
  const { createServer } = await import('node:http');
  // A fake OpenAI-compatible endpoint: a fixed plan, or HTTP 500 while `failing`.
  let failing = false;
  const asked = [];
  const llm = createServer((request, response) => {
    let body = '';
    request.on('data', (chunk) => { body += chunk; });
    request.on('end', () => {
      asked.push(body);
      if (failing) { response.writeHead(500); response.end('{"error":"overloaded"}'); return; }
      const content = JSON.stringify({
        reasoning: ['the fake LLM read a yoga ball', 'sitting on it uses the pelvis'],
        object: 'yogaball', body_parts: ['pelvis'], rewritten: 'a person sits down on an object',
        actions: [{ type: 'approach' }, { type: 'sit_on' }],
      });
      response.writeHead(200, { 'content-type': 'application/json' });
      response.end(JSON.stringify({ id: 'x', object: 'chat.completion', choices: [{ index: 0, message: { role: 'assistant', content }, finish_reason: 'stop' }] }));
    });
  });
  await new Promise((resolve) => llm.listen(0, '127.0.0.1', resolve));
  const llmServer = await startServer(
    ['--llm-url', `http://127.0.0.1:${llm.address().port}/v1`, '--llm-model', 'fake-model', '--llm-retries', '0'],
  );
  try {
    const { page, errors } = await openPage(browser, llmServer.url + '/?autoplay=0');
    await waitForFrame(page);
    await page.waitForFunction(() => document.body.dataset.llmPlanner === '1', null, { timeout: 10_000 });
    const card = await planFor(page, 'a person rests on the big bouncy ball');
    const text = await card.textContent();
    assert.match(text, /LLM \(fake-model\)/);
    assert.match(text, /the fake LLM read a yoga ball/);
    assert.match(text, /yogaball/);
    assert.equal(asked.length, 1, 'the LLM was not asked exactly once');
    assert.match(asked[0], /bouncy ball/);
    await page.waitForFunction(() => document.body.dataset.sequenceFingerprint || document.body.dataset.motionError, null, { timeout: 120_000 });
    assert.equal(await page.evaluate(() => document.body.dataset.motionError), undefined);
    assert.deepEqual(JSON.parse(await page.evaluate(() => window.interdreamerSequence)).plan.planner, { kind: 'llm', model: 'fake-model' });

    // The LLM fails: the server's built-in planner answers, and the card says why.
    failing = true;
    await page.evaluate(() => { document.getElementById('plan-card').hidden = true; });
    const fallback = await (await planFor(page, 'a person kicks the ball')).textContent();
    t.diagnostic(fallback);
    assert.match(fallback, /built-in planner \(the LLM failed: .*500/);
    assert.match(fallback, /basketball/);
    assert.deepEqual(errors, []);
  } finally {
    await llmServer.stop();
    llm.close();
  }
});
