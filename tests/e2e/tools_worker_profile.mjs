// A CPU profile of the page's generation worker (not a test): opens the app in headless Chromium,
// attaches to the worker over CDP, generates one prompt ten times (two warm-ups, eight profiled)
// and prints the inclusive and own share of each wasm function within `GenerationRun::step`.
// The module's name section gives the Rust names. Usage (after `cargo xtask build-web`):
//   INTERDREAMER_BIN=... INTERDREAMER_WEB_ROOT=dist CHROMIUM_PATH=/usr/bin/chromium \
//     node tests/e2e/tools_worker_profile.mjs ["prompt"] [out.cpuprofile]

import fs from 'node:fs';
import { startServer, launchBrowser, openPage, waitForFrame } from './harness.mjs';

const text = process.argv[2] || 'A person picks up the small box with both hands and puts it down.';
const out = process.argv[3] || 'worker.cpuprofile';
const server = await startServer();
const browser = await launchBrowser('webgl2');
const { context, page } = await openPage(browser, `${server.url}/?autoplay=0&seed=1`);
await waitForFrame(page);

// The worker's session, through the browser's: Target.sendMessageToTarget carries its messages.
const cdp = await browser.newBrowserCDPSession();
const { targetInfos } = await cdp.send('Target.getTargets');
const worker = targetInfos.find((t) => t.type === 'worker');
if (!worker) throw new Error('the page started no worker');
const { sessionId } = await cdp.send('Target.attachToTarget', { targetId: worker.targetId, flatten: false });
let nextId = 1;
const pending = new Map();
cdp.on('Target.receivedMessageFromTarget', (e) => {
  const m = JSON.parse(e.message);
  if (m.id && pending.has(m.id)) { pending.get(m.id)(m); pending.delete(m.id); }
});
const send = (method, params = {}) => new Promise((resolve) => {
  const id = nextId++;
  pending.set(id, resolve);
  cdp.send('Target.sendMessageToTarget', { sessionId, message: JSON.stringify({ id, method, params }) });
});

async function generate(i) {
  // A changed prompt each time, so the page does not answer from its history.
  await page.fill('#prompt-text', text + (i % 2 ? ' ' : ''));
  await page.evaluate(() => { delete document.body.dataset.generationFrameWork; });
  await page.click('#generate');
  await page.waitForFunction(() => document.body.dataset.generationFrameWork, null, { timeout: 60_000 });
}

await send('Profiler.enable');
await send('Profiler.setSamplingInterval', { interval: 100 });
for (let i = 0; i < 2; i++) await generate(i);
await send('Profiler.start');
for (let i = 0; i < 8; i++) await generate(i);
const { result } = await send('Profiler.stop');
fs.writeFileSync(out, JSON.stringify(result.profile));
await context.close(); await browser.close(); await server.stop();

// Inclusive and own time of each function in samples under GenerationRun::step.
const { nodes, samples, timeDeltas } = result.profile;
const byId = new Map(nodes.map((n) => [n.id, n]));
const parent = new Map();
for (const n of nodes) for (const c of n.children || []) parent.set(c, n.id);
const name = (n) => (n.callFrame.functionName || '(anonymous)').replace(/::h[0-9a-f]{16}$/, '');
const inclusive = new Map();
const own = new Map();
let base = 0;
samples.forEach((id, k) => {
  const chain = [];
  for (let x = id; x !== undefined; x = parent.get(x)) chain.push(name(byId.get(x)));
  if (!chain.some((c) => c.includes('GenerationRun::step'))) return;
  const dt = timeDeltas[k] || 0;
  base += dt;
  own.set(chain[0], (own.get(chain[0]) || 0) + dt);
  for (const c of new Set(chain)) inclusive.set(c, (inclusive.get(c) || 0) + dt);
});
console.log(`generation: ${(base / 8000).toFixed(1)} ms a run (8 runs); profile in ${out}`);
console.log('incl%  own%  function');
[...inclusive.entries()].sort((a, b) => b[1] - a[1]).slice(0, 45).forEach(([f, t]) => {
  const pct = (v) => (100 * v / base).toFixed(1).padStart(5);
  console.log(`${pct(t)} ${pct(own.get(f) || 0)}  ${f.slice(0, 120)}`);
});
