// Shared pieces of the browser tests: build a bundle, start the real `reasonnavi review`
// binary on a free port, drive Debian's Chromium through playwright-core, and talk to the API.
//
// Environment (set by tests/browser/CMakeLists.txt):
//   REASONNAVI_BIN        the reasonnavi executable
//   REVIEW_FIXTURE_BIN    the fixture writer (tests/review/review_fixture_main.cpp)
//   REASONNAVI_CHROMIUM   optional, default /usr/bin/chromium
//   REASONNAVI_SCREENSHOT optional: where to save the page screenshot (docs/review.png)
import { spawn, execFileSync } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { chromium } from 'playwright-core';

export const BIN = process.env.REASONNAVI_BIN;
export const FIXTURE_BIN = process.env.REVIEW_FIXTURE_BIN;

export function scratchDir(name) {
  return mkdtempSync(path.join(tmpdir(), `rn-browser-${name}-`));
}

// Writes the fixture bundle (rooms, nodes, goals, decisions) with the C++ helper.
export function buildFixtureBundle(file, ...args) {
  if (!FIXTURE_BIN) throw new Error('REVIEW_FIXTURE_BIN is not set (run through ctest)');
  execFileSync(FIXTURE_BIN, [file, ...args], { stdio: ['ignore', 'pipe', 'inherit'] });
  return file;
}

// Starts `reasonnavi review BUNDLE --port 0` and resolves with {url, port, proc, stop()} once
// it printed its URL.
export function startReview(bundle, extraArgs = []) {
  if (!BIN) throw new Error('REASONNAVI_BIN is not set (run through ctest)');
  return new Promise((resolve, reject) => {
    const proc = spawn(BIN, ['review', bundle, '--port', '0', ...extraArgs],
                       { stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '', err = '';
    const timer = setTimeout(() => reject(new Error(`review did not start: ${err}`)), 20000);
    proc.stdout.on('data', (chunk) => {
      out += chunk;
      const match = out.match(/^(http:\/\/127\.0\.0\.1:(\d+)\/)\n/m);
      if (match) {
        clearTimeout(timer);
        resolve({
          url: match[1],
          port: Number(match[2]),
          proc,
          stderr: () => err,
          stop: () => new Promise((done) => {
            if (proc.exitCode !== null) return done(proc.exitCode);
            proc.once('exit', (code, signal) => done(code ?? signal));
            proc.kill('SIGINT');
          }),
        });
      }
    });
    proc.stderr.on('data', (chunk) => { err += chunk; });
    proc.once('exit', (code) => {
      clearTimeout(timer);
      reject(new Error(`review exited with ${code} before serving: ${err}`));
    });
  });
}

export const CHROMIUM_ARGS = [
  '--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync',
];

// A fresh browser (playwright-core gives each launch a new, empty user-data-dir).
export async function launchBrowser() {
  return chromium.launch({
    executablePath: process.env.REASONNAVI_CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: CHROMIUM_ARGS,
  });
}

export async function openPage(browser, url, viewport = { width: 1400, height: 860 }) {
  const context = await browser.newContext({ viewport });
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  await page.goto(url);
  await page.waitForSelector('body[data-ready]', { timeout: 20000 });
  return { page, context, errors };
}

// JSON API helpers from Node (not the browser): {status, body}.
export async function api(base, method, route, { body, csrf, headers = {}, raw } = {}) {
  const init = { method, headers: { ...headers } };
  if (body !== undefined) {
    init.body = raw ? body : JSON.stringify(body);
    if (!init.headers['Content-Type']) init.headers['Content-Type'] = 'application/json';
  }
  if (csrf) init.headers['X-CSRF-Token'] = csrf;
  const response = await fetch(new URL(route, base), init);
  const text = await response.text();
  let json = null;
  try { json = JSON.parse(text); } catch { /* not JSON */ }
  return { status: response.status, body: json, text, headers: response.headers };
}

export async function csrfToken(base) {
  return (await api(base, 'GET', '/api/session')).body.csrf_token;
}

// Screen position (page coordinates) of a world point on the map canvas.
export async function worldToPage(page, x, y) {
  return page.evaluate(([wx, wy]) => {
    const v = window.__review.view;
    const rect = document.getElementById('map').getBoundingClientRect();
    return { x: rect.left + v.scale * wx + v.tx, y: rect.top - v.scale * wy + v.ty };
  }, [x, y]);
}

export function removeDir(dir) {
  rmSync(dir, { recursive: true, force: true });
}
