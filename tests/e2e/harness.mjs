// The browser end-to-end harness: starts the real server on a free loopback port and drives
// real headless Debian Chromium through playwright-core (which never downloads a browser).

import { execFileSync, spawn } from 'node:child_process';
import { mkdirSync, mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { chromium } from 'playwright-core';
import { PNG } from 'pngjs';

const env = (name) => {
  const value = process.env[name];
  if (!value) throw new Error(`${name} is not set; run the e2e tests through \`cargo xtask e2e\``);
  return value;
};

export const artifactsDir = () => {
  const dir = process.env.E2E_ARTIFACTS || 'target/e2e-artifacts';
  mkdirSync(dir, { recursive: true });
  return dir;
};

/** Starts `interdreamer serve` on 127.0.0.1:0 and resolves once it prints its URL. */
export async function startServer(extraArgs = [], extraEnv = {}) {
  const child = spawn(
    env('INTERDREAMER_BIN'),
    ['serve', '--addr', '127.0.0.1:0', '--web-root', env('INTERDREAMER_WEB_ROOT'), ...extraArgs],
    { stdio: ['ignore', 'pipe', 'pipe'], env: { ...process.env, ...extraEnv } },
  );
  let log = '';
  const url = await new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`server did not start:\n${log}`)), 30_000);
    const onData = (chunk) => {
      log += chunk;
      const match = /listening on (http:\/\/[^\s]+)/.exec(log);
      if (match) {
        clearTimeout(timer);
        resolve(match[1].replace(/\/$/, ''));
      }
    };
    child.stdout.on('data', onData);
    child.stderr.on('data', (chunk) => { log += chunk; });
    child.on('exit', (code) => { clearTimeout(timer); reject(new Error(`server exited with ${code}:\n${log}`)); });
  });
  return {
    url,
    process: child,
    log: () => log,
    stop: () => new Promise((resolve) => {
      if (child.exitCode !== null) return resolve();
      child.once('exit', resolve);
      child.kill('SIGTERM');
    }),
  };
}

const COMMON_FLAGS = [
  '--no-sandbox', '--disable-quic', '--no-first-run', '--disable-background-networking',
  '--disable-component-update', '--disable-sync',
];

/** Chromium flags per GPU tier (see TECH-NOTES: both were checked on machines like CI's). */
export const BACKEND_FLAGS = {
  webgl2: [...COMMON_FLAGS, '--disable-gpu', '--enable-unsafe-swiftshader'],
  webgpu: [...COMMON_FLAGS, '--enable-unsafe-webgpu', '--enable-features=Vulkan',
    '--use-vulkan=swiftshader', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
};

/** Launches headless Chromium (a fresh profile each time) for one backend. */
export async function launchBrowser(backend) {
  return chromium.launch({
    executablePath: env('CHROMIUM_PATH'),
    headless: true,
    args: BACKEND_FLAGS[backend],
  });
}

/** Opens a page that records page errors; `errors` fills as they happen. */
export async function openPage(browser, url, viewport = { width: 1280, height: 720 }) {
  const context = await browser.newContext({ viewport });
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (error) => errors.push(String(error)));
  page.on('console', (msg) => { if (msg.type() === 'error') errors.push(`console: ${msg.text()}`); });
  await page.goto(url);
  return { context, page, errors };
}

/** Waits for the page's "frame drawn" signal, failing early with the app's own error. */
export async function waitForFrame(page, timeout = 90_000) {
  await page.waitForFunction(
    () => document.body.dataset.frameDrawn === '1' || document.body.dataset.appError,
    null,
    { timeout },
  );
  const appError = await page.evaluate(() => document.body.dataset.appError);
  if (appError) throw new Error(`the app reported: ${appError}`);
}

/** Screenshots the canvas, keeps it as an artefact, and returns decoded RGBA pixels. */
export async function captureCanvas(page, name) {
  const png = await page.locator('#viewport').screenshot();
  writeFileSync(join(artifactsDir(), `${name}.png`), png);
  return PNG.sync.read(png);
}

/** Summary statistics of a region of an image: mean, spread, distinct colours, and a pixel predicate. */
export function regionStats(image, x0, y0, x1, y1, predicate = () => false) {
  const { width, data } = image;
  let n = 0; let sum = 0; let sumSq = 0; let hits = 0; let hitX = 0; let hitY = 0;
  const colours = new Set();
  for (let y = Math.floor(y0); y < Math.floor(y1); y++) {
    for (let x = Math.floor(x0); x < Math.floor(x1); x++) {
      const i = (y * width + x) * 4;
      const r = data[i]; const g = data[i + 1]; const b = data[i + 2];
      const lum = 0.299 * r + 0.587 * g + 0.114 * b;
      n++; sum += lum; sumSq += lum * lum;
      colours.add((r >> 3) << 10 | (g >> 3) << 5 | (b >> 3));
      if (predicate(r, g, b)) { hits++; hitX += x; hitY += y; }
    }
  }
  const mean = sum / n;
  return {
    mean,
    std: Math.sqrt(Math.max(sumSq / n - mean * mean, 0)),
    distinctColours: colours.size,
    hitFraction: hits / n,
    hitCentroid: hits ? [hitX / hits, hitY / hits] : null,
  };
}

/** `interdreamer generate` (`$INTERDREAMER_BIN`) on the files the server serves: the summary
 * line and the sequence, to compare with the page's. */
export function nativeGenerate(text, seed) {
  const dir = mkdtempSync(join(tmpdir(), 'interdreamer-gen-'));
  const out = join(dir, 'seq.json');
  const root = env('INTERDREAMER_WEB_ROOT');
  const line = execFileSync(env('INTERDREAMER_BIN'), [
    'generate', '--text', text, '--seed', String(seed), '--out', out,
    '--models', `${root}/assets/models`, '--objects', `${root}/assets/objects`,
    '--contact-maps', `${root}/assets/retrieval/contact_maps.idcm`,
  ], { encoding: 'utf8', timeout: 180_000 });
  const json = readFileSync(out, 'utf8');
  return { summary: JSON.parse(line.trim().split('\n').pop()), json, sequence: JSON.parse(json) };
}
