// Browser tests of `reasonnavi review` in real headless Chromium (Debian's /usr/bin/chromium
// driven by playwright-core). Each test suite builds its own bundle, starts the real binary on
// a free port, and checks what a person sees and what the bundle then holds.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { chmodSync, copyFileSync, writeFileSync, mkdirSync } from 'node:fs';
import http from 'node:http';
import path from 'node:path';
import {
  api, buildFixtureBundle, csrfToken, launchBrowser, openPage, removeDir, scratchDir,
  startReview, worldToPage,
} from './harness.mjs';

const HOSTILE_ROOM = '<img src=x onerror="window.__xss=1"><script>window.__xss=2</script>Lab & Co';

let dir, bundle, server, browser;

before(async () => {
  dir = scratchDir('review');
  bundle = buildFixtureBundle(path.join(dir, 'site.db'), '--floors', '2');
  server = await startReview(bundle);
  browser = await launchBrowser();
});

after(async () => {
  if (browser) await browser.close();
  if (server) {
    const code = await server.stop();
    assert.equal(code, 0, `review should exit 0 on SIGINT (stderr: ${server.stderr()})`);
  }
  removeDir(dir);
});

async function mapJson(mapId) {
  return (await api(server.url, 'GET', `/api/maps/${mapId}`)).body;
}
async function goalsJson(mapId) {
  return (await api(server.url, 'GET', `/api/maps/${mapId}/goals`)).body.goals;
}
async function firstMapId() {
  return (await api(server.url, 'GET', '/api/maps')).body.maps[0].id;
}

test('the page loads and draws the rooms of the first floor', async () => {
  const { page, context, errors } = await openPage(browser, server.url);
  assert.equal(await page.getAttribute('body', 'data-ready'), 'yes');
  const mapId = await firstMapId();
  const map = await mapJson(mapId);
  const drawn = Number(await page.getAttribute('#map', 'data-drawn-rooms'));
  assert.equal(drawn, map.rooms.length);
  // The pixel at each room's label point (offset below the number) carries a room colour,
  // not the canvas background; neighbouring rooms get different colours.
  const colours = [];
  for (const room of map.rooms) {
    const p = await worldToPage(page, room.label_point[0] + 0.6, room.label_point[1] + 0.6);
    const rgba = await page.evaluate(([x, y]) => {
      const canvas = document.getElementById('map');
      const rect = canvas.getBoundingClientRect();
      const ratio = window.devicePixelRatio || 1;
      const d = canvas.getContext('2d').getImageData(Math.round((x - rect.left) * ratio),
                                                     Math.round((y - rect.top) * ratio), 1, 1).data;
      return Array.from(d);
    }, [p.x, p.y]);
    assert.notDeepEqual(rgba.slice(0, 3), [0xe9, 0xec, 0xf1], `room ${room.number} not drawn`);
    colours.push(rgba.slice(0, 3).join(','));
  }
  assert.equal(new Set(colours).size, map.rooms.length, `room colours: ${colours}`);
  // The room list names every room; the floor switcher lists both floors.
  assert.equal(await page.locator('#room-list li').count(), map.rooms.length);
  assert.equal(await page.locator('#floor-select option').count(), 2);
  // Zoom in and out change the scale; nodes can be hidden.
  const before = Number(await page.getAttribute('#map', 'data-scale'));
  await page.click('#zoom-in');
  const zoomed = Number(await page.getAttribute('#map', 'data-scale'));
  assert.ok(zoomed > before * 1.4, `zoom ${before} -> ${zoomed}`);
  await page.mouse.move(700, 400);
  await page.mouse.wheel(0, 400);
  assert.ok(Number(await page.getAttribute('#map', 'data-scale')) < zoomed);
  await page.click('#zoom-fit');
  assert.deepEqual(errors, []);
  if (process.env.REASONNAVI_SCREENSHOT) {
    await page.click('#tabs button[data-tab="goals"]');
    await page.click('#goal-list li:first-child');
    await page.waitForSelector('#goal-detail .decision');
    mkdirSync(path.dirname(process.env.REASONNAVI_SCREENSHOT), { recursive: true });
    await page.screenshot({ path: process.env.REASONNAVI_SCREENSHOT });
  }
  await context.close();
});

test('the floor switcher shows the second floor', async () => {
  const { page, context } = await openPage(browser, server.url);
  const maps = (await api(server.url, 'GET', '/api/maps')).body.maps;
  await page.selectOption('#floor-select', String(maps[1].id));
  await page.waitForFunction((id) => window.__review.map && window.__review.map.id === id, maps[1].id);
  assert.match(await page.textContent('#floor-info'), /4 rooms/);
  assert.ok(page.url().includes(`map=${maps[1].id}`));
  await context.close();
});

test('a decision shows its models, reasoning, images, candidates and judge; baselines are labelled', async () => {
  const { page, context } = await openPage(browser, server.url);
  await page.click('#tabs button[data-tab="goals"]');
  const goals = await goalsJson(await firstMapId());
  const ensemble = goals.find((g) => g.decisions.some((d) => (d.candidates || []).length === 2));
  assert.ok(ensemble, 'fixture has an ensemble decision');
  await page.click(`#goal-list li[data-goal="${ensemble.id}"]`);
  const card = page.locator('#goal-detail .decision').first();
  await card.waitFor();
  const text = await card.textContent();
  assert.match(text, /BLUE candidate/);
  assert.match(text, /RED candidate/);
  assert.match(text, /Judge verdict/);
  assert.match(text, /Reasoning \(raw text\)/);
  assert.match(text, /tokens/);
  // The exact images sent: each <img> loads a PNG from the bundle.
  await card.locator('details.call').first().click();
  const img = card.locator('.images img').first();
  await img.waitFor();
  const width = await img.evaluate(async (el) => { await el.decode(); return el.naturalWidth; });
  assert.ok(width > 0);
  const baseline = goals.find((g) => g.decisions.some((d) => d.baseline));
  assert.ok(baseline, 'fixture has a builtin:prior decision');
  await page.click(`#goal-list li[data-goal="${baseline.id}"]`);
  await page.waitForSelector('#goal-detail .badge.baseline');
  assert.match(await page.textContent('#goal-detail'), /built-in baseline \(not an MLLM\)/);
  await context.close();
});

test('a node-click override survives a reload', async () => {
  const mapId = await firstMapId();
  const map = await mapJson(mapId);
  const goals = await goalsJson(mapId);
  const goal = goals.find((g) => g.decisions.length && g.decisions[0].status === 'ok');
  const decision = goal.decisions[0];
  const target = map.nodes.find((n) => n.id !== decision.node && n.room === 1);
  const { page, context } = await openPage(browser, `${server.url}?map=${mapId}`);
  await page.click('#tabs button[data-tab="goals"]');
  await page.click(`#goal-list li[data-goal="${goal.id}"]`);
  await page.click(`#goal-detail .decision[data-decision="${decision.id}"] button.override`);
  assert.equal(await page.isVisible('#mode'), true);
  const p = await worldToPage(page, target.x, target.y);
  await page.mouse.click(p.x, p.y);
  await page.waitForSelector(`#goal-detail .decision[data-decision="${decision.id}"] .badge.override`);
  await page.reload();
  await page.waitForSelector('body[data-ready="yes"]');
  await page.click('#tabs button[data-tab="goals"]');
  await page.click(`#goal-list li[data-goal="${goal.id}"]`);
  const badge = page.locator(`#goal-detail .decision[data-decision="${decision.id}"] .badge.override`);
  await badge.waitFor();
  assert.equal(await badge.textContent(), `override: node ${target.number}`);
  const stored = (await goalsJson(mapId)).find((g) => g.id === goal.id).decisions[0];
  assert.equal(stored.review.override_node, target.id);
  assert.equal(stored.effective.source, 'override');
  assert.ok(Math.abs(stored.effective.x - target.x) < 1e-9);
  const audit = (await api(server.url, 'GET', `/api/maps/${mapId}/audit`)).body.audit;
  assert.ok(audit.some((a) => a.what === 'override' && a.target === `goal:${goal.id}`), JSON.stringify(audit));
  await context.close();
});

test('approve and reject are stored with an audit row', async () => {
  const mapId = await firstMapId();
  const goals = await goalsJson(mapId);
  const goal = goals[goals.length - 1];
  const decision = goal.decisions[0];
  const { page, context } = await openPage(browser, `${server.url}?map=${mapId}`);
  await page.click('#tabs button[data-tab="goals"]');
  await page.click(`#goal-list li[data-goal="${goal.id}"]`);
  await page.click(`#goal-detail .decision[data-decision="${decision.id}"] button.reject`);
  await page.waitForSelector(`#goal-detail .decision[data-decision="${decision.id}"] .badge.reject`);
  await page.click(`#goal-detail .decision[data-decision="${decision.id}"] button.approve`);
  await page.waitForSelector(`#goal-detail .decision[data-decision="${decision.id}"] .badge.approve`);
  const audit = (await api(server.url, 'GET', `/api/maps/${mapId}/audit`)).body.audit;
  const rows = audit.filter((a) => a.what === 'verdict' && a.target === `decision:${decision.id}`);
  assert.ok(rows.length >= 2, JSON.stringify(rows));
  assert.ok(rows.some((r) => r.new_value === 'reject'));
  assert.ok(rows.some((r) => r.new_value === 'approve' && r.old_value === 'reject'));
  await context.close();
});

test('a rename and a type change are stored and shown after a reload', async () => {
  const mapId = await firstMapId();
  const { page, context } = await openPage(browser, `${server.url}?map=${mapId}`);
  await page.click('#room-list li[data-room="3"]');
  await page.fill('#room-name', 'Study');
  await page.fill('#room-type', 'office');
  await page.click('#room-save');
  await page.waitForFunction(() => window.__review.map.rooms[3].name === 'Study');
  await page.reload();
  await page.waitForSelector('body[data-ready="yes"]');
  const item = page.locator('#room-list li[data-room="3"]');
  assert.equal(await item.locator('.room-name').textContent(), 'Study');
  assert.match(await item.textContent(), /office/);
  const room = (await mapJson(mapId)).rooms[3];
  assert.equal(room.name, 'Study');
  assert.equal(room.type, 'office');
  const audit = (await api(server.url, 'GET', `/api/maps/${mapId}/audit`)).body.audit;
  assert.ok(audit.some((a) => a.what === 'room.name' && a.target === 'room:3' && a.new_value === 'Study'));
  assert.ok(audit.some((a) => a.what === 'room.type' && a.new_value === 'office'));
  await context.close();
});

test('HTML and script in a room name and a goal text render as text', async () => {
  const mapId = await firstMapId();
  const { page, context, errors } = await openPage(browser, `${server.url}?map=${mapId}`);
  const item = page.locator('#room-list li[data-room="2"] .room-name');
  assert.equal(await item.textContent(), HOSTILE_ROOM);
  assert.equal(await page.locator('#room-list img').count(), 0);
  assert.equal(await page.locator('#side script').count(), 0);
  await page.click('#room-list li[data-room="2"]');
  assert.equal(await page.inputValue('#room-name'), HOSTILE_ROOM);
  await page.click('#tabs button[data-tab="goals"]');
  const goals = await goalsJson(mapId);
  const hostile = goals.find((g) => g.text.includes('<script>'));
  assert.ok(hostile, 'fixture has a goal text with a script tag');
  const goalItem = page.locator(`#goal-list li[data-goal="${hostile.id}"] .goal-text`);
  assert.equal(await goalItem.textContent(), hostile.text);
  await page.click(`#goal-list li[data-goal="${hostile.id}"]`);
  assert.equal(await page.locator('#goal-detail h3 .goal-text').textContent(), hostile.text);
  assert.equal(await page.locator('#goal-list b, #goal-detail h3 b').count(), 0);
  assert.equal(await page.evaluate(() => window.__xss), undefined);
  assert.deepEqual(errors.filter((e) => !/Failed to load resource/.test(e)), []);
  await context.close();
});

test('a merge re-assigns nodes and marks decisions that need re-reasoning', async () => {
  const mapId = await firstMapId();
  const beforeMap = await mapJson(mapId);
  const absorbedNodes = beforeMap.nodes.filter((n) => n.room === 0).map((n) => n.id);
  assert.ok(absorbedNodes.length > 0);
  const { page, context } = await openPage(browser, `${server.url}?map=${mapId}`);
  await page.click('#merge-box summary');
  await page.selectOption('#merge-keep', '1');
  await page.selectOption('#merge-absorb', '0');
  await page.click('#merge-go');
  await page.waitForSelector('#room-list li[data-room="0"] .badge.stale');
  assert.match(await page.textContent('#room-list li[data-room="0"]'), /merged into 2 Bedroom/);
  const afterMap = await mapJson(mapId);
  for (const id of absorbedNodes) assert.equal(afterMap.nodes[id].room, 1);
  assert.equal(afterMap.rooms[0].merged_into, 1);
  assert.equal(Number(await page.getAttribute('#map', 'data-drawn-rooms')), beforeMap.rooms.length - 1);
  // Decisions in either room are marked; the page shows it on the goal list.
  const goals = await goalsJson(mapId);
  const stale = goals.flatMap((g) => g.decisions).filter((d) => d.stale);
  assert.ok(stale.length > 0, 'some decision points into room 1 or 2');
  for (const d of stale) assert.ok(d.room === 0 || d.room === 1, `decision ${d.id} room ${d.room}`);
  await page.click('#tabs button[data-tab="goals"]');
  assert.ok(await page.locator('#goal-list .badge.stale').count() > 0);
  // A second merge of the absorbed room is refused with a clear message.
  const csrf = await csrfToken(server.url);
  const again = await api(server.url, 'POST', `/api/maps/${mapId}/merge`,
                          { body: { keep: 2, absorb: 0 }, csrf });
  assert.equal(again.status, 409);
  assert.match(again.body.error.message, /room 0 .*merged/);
  await context.close();
});

test('a free-text note is stored in the audit trail', async () => {
  const mapId = await firstMapId();
  const { page, context } = await openPage(browser, `${server.url}?map=${mapId}`);
  await page.click('#tabs button[data-tab="audit"]');
  await page.fill('#map-note', 'Door to the balcony is <b>locked</b> at night');
  await page.click('#map-note-go');
  await page.waitForFunction(() => [...document.querySelectorAll('#audit-list li')]
    .some((li) => li.textContent.includes('balcony is <b>locked</b>')));
  await context.close();
});

test('two tabs editing at once never corrupt the bundle', async () => {
  const mapId = (await api(server.url, 'GET', '/api/maps')).body.maps[1].id;
  const tabA = await openPage(browser, `${server.url}?map=${mapId}`);
  const tabB = await openPage(browser, `${server.url}?map=${mapId}`);
  const hammer = (page, tag) => page.evaluate(async ([m, t]) => {
    const token = window.__review.session.csrf_token;
    const jobs = [];
    for (let i = 0; i < 25; ++i) {
      jobs.push(fetch(`/api/maps/${m}/rooms/${i % 4}`, {
        method: 'POST',
        headers: { 'Content-Type': 'application/json', 'X-CSRF-Token': token },
        body: JSON.stringify({ name: `${t}-${i}` }),
      }).then((r) => r.status));
    }
    return Promise.all(jobs);
  }, [mapId, tag]);
  const [a, b] = await Promise.all([hammer(tabA.page, 'A'), hammer(tabB.page, 'B')]);
  assert.deepEqual([...new Set([...a, ...b])], [200]);
  const status = (await api(server.url, 'GET', '/api/status')).body;
  assert.equal(status.state, 'ok', status.message);
  const audit = (await api(server.url, 'GET', `/api/maps/${mapId}/audit`)).body.audit;
  assert.equal(audit.filter((r) => r.what === 'room.name').length, 50);
  // The last name of each room is one of the names written to it.
  const rooms = (await mapJson(mapId)).rooms;
  for (const room of rooms) assert.match(room.name, /^[AB]-\d+$/);
  await tabA.context.close();
  await tabB.context.close();
});

test('the API rejects a missing CSRF token, bad ids, bad bodies and oversized bodies', async () => {
  const base = server.url;
  const csrf = await csrfToken(base);
  const mapId = await firstMapId();
  let r = await api(base, 'POST', `/api/maps/${mapId}/rooms/1`, { body: { name: 'x' } });
  assert.equal(r.status, 403);
  assert.match(r.body.error.message, /X-CSRF-Token/);
  r = await api(base, 'POST', `/api/maps/${mapId}/rooms/1`, { body: { name: 'x' }, csrf: 'f'.repeat(64) });
  assert.equal(r.status, 403);
  r = await api(base, 'POST', `/api/maps/${mapId}/rooms/1`, { body: 'name=x', raw: true, csrf,
    headers: { 'Content-Type': 'application/x-www-form-urlencoded' } });
  assert.equal(r.status, 415);
  r = await api(base, 'GET', '/api/maps/abc');
  assert.equal(r.status, 400);
  assert.match(r.body.error.message, /map id 'abc'/);
  r = await api(base, 'GET', '/api/maps/999999');
  assert.equal(r.status, 404);
  r = await api(base, 'POST', '/api/decisions/-3/verdict', { body: { verdict: 'approve' }, csrf });
  assert.equal(r.status, 400);
  r = await api(base, 'POST', '/api/decisions/999999/verdict', { body: { verdict: 'approve' }, csrf });
  assert.equal(r.status, 404);
  r = await api(base, 'POST', `/api/maps/${mapId}/rooms/99`, { body: { name: 'x' }, csrf });
  assert.equal(r.status, 404);
  r = await api(base, 'POST', '/api/decisions/1/verdict', { body: { verdict: 'maybe' }, csrf });
  assert.equal(r.status, 400);
  assert.match(r.body.error.message, /verdict/);
  r = await api(base, 'POST', '/api/decisions/1/override', { body: { node: 'seven' }, csrf });
  assert.equal(r.status, 400);
  assert.match(r.body.error.message, /node/);
  r = await api(base, 'POST', `/api/maps/${mapId}/rooms/1`, { body: '{"name": ', raw: true, csrf });
  assert.equal(r.status, 400);
  r = await api(base, 'POST', `/api/maps/${mapId}/rooms/1`, { body: { name: 'x', colour: 'red' }, csrf });
  assert.equal(r.status, 400);
  assert.match(r.body.error.message, /colour/);
  r = await api(base, 'POST', `/api/maps/${mapId}/rooms/1`, { body: { name: 'x'.repeat(70000) }, csrf });
  assert.equal(r.status, 413);
  r = await api(base, 'GET', '/../../etc/passwd');
  assert.equal(r.status, 404);
  r = await api(base, 'GET', '/%2e%2e/%2e%2e/etc/passwd');
  assert.equal(r.status, 404);
  r = await api(base, 'GET', '/app.js/../../../etc/passwd');
  assert.equal(r.status, 404);
  // A foreign Host header (DNS rebinding) is refused; fetch cannot set Host, node:http can.
  const hostStatus = await new Promise((resolve, reject) => {
    const req = http.request({ host: '127.0.0.1', port: server.port, path: '/api/status',
                               headers: { Host: 'evil.example:80' } },
                             (res) => { res.resume(); resolve(res.statusCode); });
    req.on('error', reject);
    req.end();
  });
  assert.equal(hostStatus, 403);
});

test('a read-only bundle is served read-only and a corrupt one is reported on the page', async () => {
  const roDir = scratchDir('readonly');
  const ro = path.join(roDir, 'ro.db');
  buildFixtureBundle(ro);
  chmodSync(ro, 0o444);
  const roServer = await startReview(ro);
  const corrupt = path.join(roDir, 'corrupt.db');
  writeFileSync(corrupt, 'SQLite format 3\0' + 'garbage '.repeat(600));
  const badServer = await startReview(corrupt);
  try {
    const a = await openPage(browser, roServer.url);
    assert.equal(await a.page.getAttribute('body', 'data-ready'), 'yes');
    assert.match(await a.page.textContent('#banner'), /Read-only bundle/);
    await a.page.click('#room-list li[data-room="1"]');
    assert.equal(await a.page.isDisabled('#room-save'), true);
    const csrf = await csrfToken(roServer.url);
    const r = await api(roServer.url, 'POST', '/api/maps/1/rooms/1', { body: { name: 'x' }, csrf });
    assert.equal(r.status, 403);
    assert.match(r.body.error.message, /read-only/);
    await a.context.close();
    const b = await openPage(browser, badServer.url);
    assert.equal(await b.page.getAttribute('body', 'data-ready'), 'error');
    assert.match(await b.page.textContent('#banner'), /corrupt/i);
    await b.context.close();
  } finally {
    assert.equal(await roServer.stop(), 0);
    assert.equal(await badServer.stop(), 0);
    chmodSync(ro, 0o644);
    removeDir(roDir);
  }
});
