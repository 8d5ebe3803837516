// Figures for the review page (not a test; run by hand, see review/README.md):
//   node bench_review.mjs BUNDLE [--runs 5] [--calls 200]
// 1. Time to first render: navigation start -> the page has drawn the first floor (rooms,
//    nodes, plan image) and listed its goals, in headless Chromium, median of --runs fresh
//    browser contexts.
// 2. API latency of an override (POST /api/decisions/{id}/override) against a trivial GET
//    (/api/session) in the same run, sequential over one keep-alive connection, medians.
import { api, csrfToken, launchBrowser, startReview } from './harness.mjs';

const args = process.argv.slice(2);
const bundle = args[0];
const opt = (name, fallback) => {
  const i = args.indexOf(name);
  return i >= 0 ? Number(args[i + 1]) : fallback;
};
const runs = opt('--runs', 5);
const calls = opt('--calls', 200);
if (!bundle) { console.error('usage: node bench_review.mjs BUNDLE [--runs N] [--calls N]'); process.exit(2); }

const median = (xs) => { const s = [...xs].sort((a, b) => a - b); return s[Math.floor(s.length / 2)]; };
const server = await startReview(bundle);
const browser = await launchBrowser();
try {
  const maps = (await api(server.url, 'GET', '/api/maps')).body.maps;
  const first = maps[0];
  const map = (await api(server.url, 'GET', `/api/maps/${first.id}`)).body;
  const render = [];
  for (let i = 0; i < runs; ++i) {
    const context = await browser.newContext({ viewport: { width: 1400, height: 860 } });
    const page = await context.newPage();
    await page.goto(server.url);
    await page.waitForSelector('body[data-ready]', { timeout: 120000 });
    render.push(await page.evaluate(() => window.__review.readyAt));
    await context.close();
  }
  console.log(`map '${first.name}': ${map.rooms.length} rooms, ${map.nodes.length} nodes, ` +
              `${map.frame.cols}x${map.frame.rows} cells, ${maps.length} floor(s)`);
  console.log(`time to first render: median ${median(render).toFixed(0)} ms over ${runs} runs ` +
              `(all: ${render.map((x) => x.toFixed(0)).join(', ')})`);

  const goals = (await api(server.url, 'GET', `/api/maps/${first.id}/goals`)).body.goals;
  const decision = goals.flatMap((g) => g.decisions).find((d) => d.status === 'ok');
  if (!decision) {
    console.log('no ok decision in the bundle: override latency not measured');
  } else {
    const csrf = await csrfToken(server.url);
    const timeIt = async (fn) => { const t0 = performance.now(); await fn(); return performance.now() - t0; };
    const get = [], post = [];
    for (let i = 0; i < calls; ++i) {
      get.push(await timeIt(() => api(server.url, 'GET', '/api/session')));
      const node = map.nodes[i % map.nodes.length].id;
      post.push(await timeIt(async () => {
        const r = await api(server.url, 'POST', `/api/decisions/${decision.id}/override`,
                            { body: { node }, csrf });
        if (r.status !== 200) throw new Error(`override failed: ${r.text}`);
      }));
    }
    console.log(`override POST: median ${median(post).toFixed(2)} ms; trivial GET /api/session: ` +
                `median ${median(get).toFixed(2)} ms; ratio ${(median(post) / median(get)).toFixed(1)}x ` +
                `(${calls} each, interleaved)`);
  }
} finally {
  await browser.close();
  await server.stop();
}
