// `npm run bench:app`: the app's rendering speed in headless Chromium on SwiftShader, on the Fuji sample at the pyramid
// level whose mesh is closest to 1M vertices, with 71 handles. Writes bench/results/app.json and app.md.
// Bars (the issue's): deformed frame ≤ 1.15 × undeformed frame; deformation update ≤ 0.3 × undeformed frame.
// First, at the app's default level: the latency of a real drag (pointer move → painted frame), per method.
import { spawn } from 'node:child_process';
import { createServer } from 'node:net';
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import os from 'node:os';
import { chromium } from 'playwright-core';
import { CHROMIUM, ensureAppBuilt, ensureChromium, ensureNodeModules, root } from './ensure.mjs';

const HANDLES = 71;
const RUNS = Number(process.env.BERANN_BENCH_RUNS || 5);
const TARGET_VERTICES = 1_000_000;
const BARS = { frameRatio: 1.15, updateToFrame: 0.3, dragLatencyMs: 250 };
const DRAG_HANDLES = 6;
const DRAG_MOVES = Number(process.env.BERANN_BENCH_DRAG_MOVES || 20);

/** The Chromium flags of playwright.config.ts (a TypeScript file, so read rather than imported). */
function chromiumArgs() {
  const src = readFileSync(join(root, 'playwright.config.ts'), 'utf8');
  const m = /CHROMIUM_ARGS\s*=\s*\[([\s\S]*?)\]/.exec(src);
  if (!m) throw new Error('playwright.config.ts has no CHROMIUM_ARGS array.');
  return [...m[1].matchAll(/'([^']+)'/g)].map((x) => x[1]);
}

function freePort() {
  return new Promise((resolve, reject) => {
    const s = createServer();
    s.once('error', reject);
    s.listen(0, '127.0.0.1', () => { const { port } = s.address(); s.close(() => resolve(port)); });
  });
}

async function startPreview(port) {
  const child = spawn(process.execPath, [join(root, 'node_modules', 'vite', 'bin', 'vite.js'), 'preview', '--host', '127.0.0.1',
    '--port', String(port), '--strictPort', '--bypass-lock'], { cwd: root, stdio: ['ignore', 'pipe', 'pipe'] });
  let log = '';
  child.stdout.on('data', (d) => { log += d; });
  child.stderr.on('data', (d) => { log += d; });
  const url = `http://127.0.0.1:${port}/`;
  for (let i = 0; i < 300; i++) {
    try { if ((await fetch(url)).ok) return { child, url }; } catch { /* not up yet */ }
    if (child.exitCode !== null) break;
    await new Promise((r) => setTimeout(r, 200));
  }
  child.kill();
  throw new Error(`vite preview did not start on port ${port}:\n${log}`);
}

const median = (a) => { const s = [...a].sort((x, y) => x - y); return s.length % 2 ? s[s.length >> 1] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2; };
const round = (x, d = 1) => Math.round(x * 10 ** d) / 10 ** d;

async function waitReady(page) {
  await page.waitForFunction(() => document.body.dataset.state === 'ready' && window.berann, null, { timeout: 300_000, polling: 100 });
  await page.evaluate(() => window.berann.whenReady());
}

/** The pyramid level (halvings of the full DEM, as src/core/pyramid.ts) whose vertex count is closest to the target. */
function closestLevel(width, height, count) {
  let best = 0, bestD = Infinity, w = width, h = height;
  for (let l = 0; l < count; l++) {
    const d = Math.abs(w * h - TARGET_VERTICES);
    if (d < bestD) { bestD = d; best = l; }
    w = Math.floor(w / 2); h = Math.floor(h / 2);
  }
  return best;
}

async function measure(page, method) {
  return page.evaluate(async ({ HANDLES, RUNS, method }) => {
    const b = window.berann, view = b.view;
    const dem = b.store.getState().dem, ms = b.modelSpace();
    const t = dem.georef.transform;
    // Deterministic handles of every kind, spread over the inner 90% of the DEM, on the terrain.
    let seed = 12345;
    const rnd = () => { seed = (seed * 16807) % 2147483647; return seed / 2147483647; };
    const cell = Math.abs(t[1] * ms.scale[0]);
    const cps = [];
    while (cps.length < HANDLES) {
      const c = Math.floor((0.05 + 0.9 * rnd()) * dem.width), r = Math.floor((0.05 + 0.9 * rnd()) * dem.height);
      const z = dem.elevations[r * dem.width + c];
      if (z !== z) continue;
      const X = t[0] + (c + 0.37) * t[1] + (r + 0.61) * t[2], Y = t[3] + (c + 0.37) * t[4] + (r + 0.61) * t[5];
      const p = [(X - ms.origin[0]) * ms.scale[0], (Y - ms.origin[1]) * ms.scale[1], z];
      const i = cps.length;
      const kind = i % 10 === 3 ? 'vertical' : i % 10 === 7 ? 'radial' : 'point';
      const q = kind === 'vertical' ? [p[0], p[1], p[2] + 200 * rnd()]
        : [p[0] + (rnd() - 0.5) * 20 * cell, p[1] + (rnd() - 0.5) * 20 * cell, p[2] + (rnd() - 0.5) * 200];
      cps.push({ kind, p, q, radius: kind === 'radial' ? 40 * cell : 0, strength: kind === 'radial' ? 0.5 : 0 });
    }
    const params = { ...b.store.getState().params, method };
    const now = () => performance.now();
    const times = { undeformed: [], deformed: [], press: [], firstUpdate: [], update: [], updatePick: [], updateFolds: [], fullUpdate: [] };
    const rect = document.getElementById('viewport').getBoundingClientRect();
    const cx = rect.left + rect.width / 2, cy = rect.top + rect.height / 2;
    // Warm up both shader variants.
    await view.setDeformation(cps, params); await view.renderNow(); view.pick(cx, cy); view.foldOver();
    for (let run = 0; run < RUNS; run++) {
      // Undeformed and deformed frames alternate, so that a change in machine load hits both alike.
      let t0 = 0;
      for (let k = 0; k < 2; k++) {
        await view.setDeformation([], params);
        t0 = now(); await view.renderNow(); times.undeformed.push(now() - t0);
        await view.setDeformation(cps, params);
        t0 = now(); await view.renderNow(); times.deformed.push(now() - t0);
      }
      // A handle moved (as in a drag step) → displacement texture ready; each timed step moves it once more.
      const h = cps[run % HANDLES];
      const step = () => { h.q = [h.q[0] + cell, h.q[1] - cell, h.q[2]]; };
      // The press on the handle (prepareDrag: for MLS it builds the sums the drag's steps update) with the frame drawn
      // after it, then the first step, then more: the steps a drag makes after its first.
      t0 = now(); view.prepareDrag(); await view.renderNow(); times.press.push(now() - t0);
      step(); t0 = now(); await view.setDeformation(cps, params); times.firstUpdate.push(now() - t0);
      step(); t0 = now(); await view.setDeformation(cps, params); times.update.push(now() - t0);
      step(); t0 = now(); await view.setDeformation(cps, params); view.pick(cx, cy); times.updatePick.push(now() - t0);
      step(); t0 = now(); await view.setDeformation(cps, params); view.foldOver(); times.updateFolds.push(now() - t0);
      // A handle added (not a drag): the deformation evaluated afresh.
      const extra = { ...cps[0], p: [cps[0].p[0] + cell / 3, cps[0].p[1], cps[0].p[2]], q: [...cps[0].q] };
      t0 = now(); await view.setDeformation([...cps, extra], params); times.fullUpdate.push(now() - t0);
    }
    await view.setDeformation([], params);
    return { times, kinds: cps.reduce((m, c) => ({ ...m, [c.kind]: (m[c.kind] || 0) + 1 }), {}) };
  }, { HANDLES, RUNS, method });
}

/**
 * A drag as the user makes it, at the level the app chose: DRAG_HANDLES point handles on a ring round the DEM's
 * centre, then the mouse grabs one and makes DRAG_MOVES moves of 6 px. Each move is timed from the pointermove
 * event's arrival in the page to the end of the first frame drawn once the store holds the move and no deformation
 * work is pending (a one-pixel readback after that frame's draw waits for the GPU). Moves are made one at a time.
 */
async function dragLatency(page, method) {
  const start = await page.evaluate(({ DRAG_HANDLES, method }) => {
    const b = window.berann, s = b.store.getState(), dem = s.dem, t = dem.georef.transform;
    b.store.dispatch({ type: 'setHandles', handles: [] });
    b.store.dispatch({ type: 'setParams', params: { ...s.params, method } });
    const at = (c, r) => [t[0] + (c + 0.5) * t[1] + (r + 0.5) * t[2], t[3] + (c + 0.5) * t[4] + (r + 0.5) * t[5]];
    const handles = [];
    for (let i = 0; i < DRAG_HANDLES; i++) {
      const a = (2 * Math.PI * i) / DRAG_HANDLES;
      const c = Math.round(dem.width * (0.5 + 0.2 * Math.cos(a))), r = Math.round(dem.height * (0.5 + 0.2 * Math.sin(a)));
      const z = dem.elevations[r * dem.width + c];
      const [X, Y] = at(c, r);
      handles.push({ id: `d${i}`, kind: 'point', from: [X, Y, z === z ? z : 0], to: [X, Y, z === z ? z : 0] });
    }
    b.store.dispatch({ type: 'setHandles', handles });
    return null;
  }, { DRAG_HANDLES, method });
  void start;
  await page.evaluate(() => window.berann.whenReady());
  const xy = await page.evaluate(() => {
    const b = window.berann, h = b.store.getState().handles[0], ms = b.modelSpace();
    const q = [(h.to[0] - ms.origin[0]) * ms.scale[0], (h.to[1] - ms.origin[1]) * ms.scale[1], h.to[2]];
    return b.view.project(q, 'perspective');
  });
  if (!xy) throw new Error('the dragged handle is not on screen');
  await page.evaluate(() => {
    window.__drag = { t0: 0, handles: null };
    window.addEventListener('pointermove', () => {
      window.__drag.t0 = performance.now();
      window.__drag.handles = window.berann.store.getState().handles;
    }, { capture: true });
  });
  const waitPainted = () => page.evaluate(() => new Promise((resolve) => {
    const b = window.berann, gl = document.querySelector('#viewport canvas').getContext('webgl2');
    const poll = () => {
      const s = b.store.getState();
      if (s.handles === window.__drag.handles || s.pending > 0) { requestAnimationFrame(poll); return; }
      // This frame's callbacks run after the view's draw, which was requested before the deformation ended.
      requestAnimationFrame(() => {
        gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(4));
        resolve(performance.now() - window.__drag.t0);
      });
    };
    requestAnimationFrame(poll);
  }));
  await page.mouse.move(xy[0], xy[1]);
  await page.mouse.down();
  const times = [];
  for (let i = 1; i <= DRAG_MOVES + 1; i++) {
    await page.mouse.move(xy[0] + 6 * i, xy[1] - 3 * i);
    const ms = await waitPainted();
    if (i > 1) times.push(ms); // the first move also starts the drag
  }
  await page.mouse.up();
  await page.evaluate(() => window.berann.whenReady());
  await page.evaluate(() => window.berann.store.dispatch({ type: 'setHandles', handles: [] }));
  await page.evaluate(() => window.berann.whenReady());
  return times;
}

async function main() {
  ensureNodeModules();
  ensureChromium();
  ensureAppBuilt();
  const load0 = os.loadavg()[0];
  const port = await freePort();
  const { child, url } = await startPreview(port);
  const browser = await chromium.launch({ executablePath: CHROMIUM, args: chromiumArgs() });
  try {
    const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
    page.on('pageerror', (e) => console.error('page error:', e.message));
    const t0 = Date.now();
    await page.goto(url);
    await waitReady(page);
    const loadToFirstFrame = Date.now() - t0;
    const firstFrameSinceNavigation = await page.evaluate(() => performance.now());
    const full = await page.evaluate(() => { const s = window.berann.store.getState(); return { width: s.fullDem.width, height: s.fullDem.height, levelCount: s.levelCount, level: s.level }; });
    const dragShown = await page.evaluate(() => { const d = window.berann.store.getState().dem; return { width: d.width, height: d.height }; });
    const drag = {};
    for (const method of ['idw', 'mls']) {
      console.error(`berann: dragging with ${method.toUpperCase()} …`);
      const times = await dragLatency(page, method);
      drag[method] = { medianMs: round(median(times)), samplesMs: times.map((x) => round(x)), pass: median(times) <= BARS.dragLatencyMs };
    }
    const level = closestLevel(full.width, full.height, full.levelCount);
    if (level !== full.level) {
      await page.selectOption('#p-level', String(level));
      await page.waitForFunction((l) => window.berann.store.getState().level === l, level, { timeout: 120_000 });
      await waitReady(page);
    }
    const shown = await page.evaluate(() => { const d = window.berann.store.getState().dem; return { width: d.width, height: d.height, name: d.name }; });
    const results = {};
    for (const method of ['idw', 'mls']) {
      console.error(`berann: measuring ${method.toUpperCase()} …`);
      const { times, kinds } = await measure(page, method);
      const m = Object.fromEntries(Object.entries(times).map(([k, v]) => [k, round(median(v))]));
      results[method] = {
        medianMs: m, samplesMs: Object.fromEntries(Object.entries(times).map(([k, v]) => [k, v.map((x) => round(x))])), kinds,
        frameRatio: round(m.deformed / m.undeformed, 3),
        updateToFrame: round(m.update / m.undeformed, 3),
        firstUpdateToFrame: round(m.firstUpdate / m.undeformed, 3),
        pressToFrame: round(m.press / m.undeformed, 3),
        updatePickToFrame: round(m.updatePick / m.undeformed, 3),
        fullUpdateToFrame: round(m.fullUpdate / m.undeformed, 3),
        pass: { frameRatio: m.deformed / m.undeformed <= BARS.frameRatio, updateToFrame: m.update / m.undeformed <= BARS.updateToFrame },
      };
    }
    const report = {
      date: new Date().toISOString(), machine: { cpus: os.cpus().length, loadAverageStart: round(load0, 2), loadAverageEnd: round(os.loadavg()[0], 2) },
      browser: `Chromium ${browser.version()} (SwiftShader)`, viewport: '1280×800', runs: RUNS,
      dem: { name: shown.name, full: `${full.width}×${full.height}`, level, width: shown.width, height: shown.height, vertices: shown.width * shown.height },
      handles: HANDLES, bars: BARS,
      drag: { level: full.level, width: dragShown.width, height: dragShown.height, handles: DRAG_HANDLES, moves: DRAG_MOVES, results: drag }, loadToFirstFrameMs: loadToFirstFrame, firstFrameSinceNavigationMs: round(firstFrameSinceNavigation), results,
    };
    mkdirSync(join(root, 'bench', 'results'), { recursive: true });
    writeFileSync(join(root, 'bench', 'results', 'app.json'), JSON.stringify(report, null, 2) + '\n');
    writeFileSync(join(root, 'bench', 'results', 'app.md'), markdown(report));
    console.log(markdown(report));
  } finally {
    await browser.close();
    child.kill();
  }
}

function markdown(r) {
  const ok = (b) => (b ? 'pass' : 'FAIL');
  const rows = Object.entries(r.results).map(([method, x]) =>
    `| ${method.toUpperCase()} | ${x.medianMs.undeformed} | ${x.medianMs.deformed} | ${x.frameRatio} (${ok(x.pass.frameRatio)}) | ` +
    `${x.medianMs.press} (${x.pressToFrame}) | ${x.medianMs.firstUpdate} (${x.firstUpdateToFrame}) | ${x.medianMs.update} | ${x.updateToFrame} (${ok(x.pass.updateToFrame)}) | ${x.medianMs.updatePick} | ${x.medianMs.updateFolds} | ` +
    `${x.medianMs.fullUpdate} (${x.fullUpdateToFrame}) |`);
  return `# App benchmark (npm run bench:app)

${r.date} · ${r.browser} · ${r.viewport} · ${r.machine.cpus} CPU cores, load average ${r.machine.loadAverageStart} → ${r.machine.loadAverageEnd}
(SwiftShader shares the CPUs with everything else on the machine: compare ratios, not absolute times).

DEM: ${r.dem.name} (${r.dem.full}) at pyramid level ${r.dem.level}: ${r.dem.width}×${r.dem.height} = ${r.dem.vertices.toLocaleString('en')} vertices (the level closest to 1M).
${r.handles} handles (${Object.entries(r.results.idw.kinds).map(([k, n]) => `${n} ${k}`).join(', ')}). Medians of ${r.runs} runs (frames: ${2 * r.runs} each), ms.
Page load to first frame: ${r.loadToFirstFrameMs} ms (navigation start to the first rendered terrain: ${r.firstFrameSinceNavigationMs} ms), at the app's default level.

## Dragging at the default level

A real drag at the level the app opens the sample with (level ${r.drag.level}, ${r.drag.width}×${r.drag.height}), ${r.drag.handles} point
handles, ${r.drag.moves} mouse moves of 6 px one at a time: pointer move → painted frame, ms. Bar: median ≤ ${r.bars.dragLatencyMs} ms.

| method | median | samples |
|---|---|---|
${Object.entries(r.drag.results).map(([m, x]) => `| ${m.toUpperCase()} | ${x.medianMs} (${ok(x.pass)}) | ${x.samplesMs.join(', ')} |`).join('\n')}

## Deformation updates at the level closest to 1M vertices

Bars: deformed frame ≤ ${r.bars.frameRatio} × undeformed frame; deformation update ≤ ${r.bars.updateToFrame} × undeformed frame.

| method | undeformed frame | deformed frame | ratio | press on a handle + its frame (/ frame) | first drag step (/ frame) | update (a later drag step, texture ready) | update / frame | update + readback for picking | update + fold count | full evaluation (handle added; / frame) |
|---|---|---|---|---|---|---|---|---|---|---|
${rows.join('\n')}

A frame is a render plus a one-pixel readback (renderNow). "Update" is setDeformation after one handle's target
moved (a drag step after the first), until a one-texel readback has waited for the GPU: an increment (only the moved
handle is evaluated; for MLS the rigid sums it enters are updated and the fit formed again, see docs/rendering.md)
and the surface pass. The press on a handle (\`prepareDrag\`) builds those sums for MLS (a second deformation pass;
nothing for IDW, whose state every evaluation keeps), timed with the frame drawn after it; the "first drag step" is
then the first move of the drag. "Full evaluation" is setDeformation after a handle was
added: the whole deformation, for either method. "+ readback for
picking" adds the first pick after it (full RGBA32F readback and the block bounds of the CPU surface); "+ fold count"
adds foldOver() (GPU block sums, a small readback), which the UI calls after each update.
`;
}

main().catch((e) => { console.error(`berann: bench:app failed: ${e.message}`); process.exit(1); });
