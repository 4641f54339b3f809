// End-to-end test of the workspace report (workspace --report): writes one with the CLI, opens it
// in headless chromium and checks it against the CSV and JSON of the same run: the points the page
// decodes are the CSV's rows, every slice draws the usable cubes the CSV has in that plane, the 3D
// view holds every point (never values the page computed about itself).
// Run by ctest as:
//   node workspace_report_browser_test.mjs --cpmsim <binary> --root <repo root> --web <repo>/web [--chromium PATH]
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { openReport, setupBrowserTest } from './browser_test_lib.mjs';

const { args, require, launchChromium, TMP, check, finish } =
  await setupBrowserTest('workspace report test', 'workspace_report_browser_test.mjs');
const { PNG } = require('pngjs');

// The CSV as { head, rows: [[cells as text]] }.
function readCsv(file) {
  const lines = fs.readFileSync(file, 'utf8').trim().split('\n');
  return { head: lines[0].split(','), rows: lines.slice(1).map((l) => l.split(',')) };
}

// A CSV cell as the page must hold it: the float32 nearest, null where the CSV has no finite
// number (the force capability is "inf" without a force limit). The coordinates are kept exactly
// (the page rebuilds them from the grid index with compute_workspace's arithmetic).
const EXACT = new Set(['x', 'y', 'z']);
function expected(name, text) {
  const v = Number(text);
  if (!Number.isFinite(v)) return null;
  return EXACT.has(name) ? v : Math.fround(v);
}

const raf2 = () => new Promise((res) => requestAnimationFrame(() => requestAnimationFrame(res)));

// ---- the run ---------------------------------------------------------------------------------

const scenario = path.join(args.root, 'scenarios', 'paper_circle.toml');
const csvFile = path.join(TMP, 'ws.csv');
const jsonFile = path.join(TMP, 'ws.json');
const report = path.join(TMP, 'ws.html');
const r = spawnSync(args.cpmsim, ['workspace', scenario, '--resolution', '0.05', '--csv', csvFile, '--json', jsonFile,
  '--report', report], { encoding: 'utf8', maxBuffer: 1 << 26 });
const J = fs.existsSync(jsonFile) ? JSON.parse(fs.readFileSync(jsonFile, 'utf8')) : null;
// Exit 0 when the task path lies inside, 4 when it leaves (a study without a solution).
check(`workspace --report exits as its path check says (rc=${r.status})`, J && r.status === (J.path.inside ? 0 : 4), r.stderr);
if (!J || !fs.existsSync(report)) {
  console.log('no report written');
  finish(1);
}
const csv = readCsv(csvFile);
const size = fs.statSync(report).size;
// three.js and uPlot inlined take 0.69 MB; the 13 000 points at 0.05 m about 0.5 MB.
check(`the report is below 2 MB (${size} bytes)`, size < 2e6);
check(`the CSV has the usable points of the JSON (${csv.rows.length})`, csv.rows.length === J.usable_points && csv.rows.length > 1000);

// Grid index of a CSV row along axis a (0 x, 1 y, 2 z): its cube's centre is
// box.min + resolution (index + 1/2).
const h = J.resolution;
const gridIndex = (row, a) => Math.round((Number(row[a]) - J.box.min[a]) / h - 0.5);

// ---- the page --------------------------------------------------------------------------------

let browser;
try {
  browser = await launchChromium(args.chromium);
} catch (err) {
  console.error(`workspace report test: cannot start chromium: ${err.message}`);
  process.exit(1);
}
const started = Date.now();
try {
  const { page, consoleErrors, foreignRequests, ready } = await openReport(browser, report);
  check('the page loads and builds', ready, consoleErrors.join('\n'));
  if (!ready) throw new Error('the page did not build');

  // The decoded points are the CSV's rows, in its order.
  const cols = await page.evaluate((head) => {
    const P = window.cpmsimReport.workspace.points;
    return Object.fromEntries(head.map((c) => [c, P[c] ? Array.from(P[c]) : null]));
  }, csv.head);
  for (const [i, name] of csv.head.entries()) {
    const got = cols[name];
    if (!got) {
      check(`the page has the CSV's column ${name}`, false);
      continue;
    }
    let bad = got.length === csv.rows.length ? null : `${got.length} values for ${csv.rows.length} rows`;
    for (let k = 0; !bad && k < csv.rows.length; k++) {
      const want = expected(name, csv.rows[k][i]);
      if (got[k] !== want) bad = `row ${k + 1}: ${got[k]} != ${want} (CSV ${csv.rows[k][i]})`;
    }
    check(`column ${name}: the CSV's ${csv.rows.length} values${EXACT.has(name) ? ' exactly' : ', each to float32'}`, !bad, bad);
  }

  // The path: 400 samples, inside or not as the JSON says.
  const pathInfo = await page.evaluate(() => {
    const p = window.cpmsimReport.data.path;
    return p && { n: p.samples.x.length, inside: p.inside };
  });
  check(`the task path has 400 samples (${pathInfo && pathInfo.n})`, pathInfo && pathInfo.n === 400);
  check('the task path is inside as the JSON says', pathInfo && pathInfo.inside === J.path.inside);
  const volumeText = await page.evaluate(() => document.querySelector('[data-figure="volume"] td').textContent);
  const sig6 = (v) => String(Number(v.toPrecision(6)));
  check(`the figures show the JSON's volume (${volumeText})`, volumeText.includes(sig6(J.volume)) && volumeText.includes(String(Number(J.volume_error_bound.toPrecision(3)))));

  // Slices: in each orientation, the first plane, the middle one and the one the page opens with;
  // each draws as many usable cubes as the CSV has rows in that plane.
  const planes = [{ id: 'xy', w: 2 }, { id: 'yz', w: 0 }, { id: 'zx', w: 1 }];
  const first = await page.evaluate(() => window.cpmsimReport.workspace.slice());
  for (const p of planes) {
    const counts = new Array(J.cells[p.w]).fill(0);
    for (const row of csv.rows) counts[gridIndex(row, p.w)]++;
    const indices = new Set([0, Math.floor(J.cells[p.w] / 2)]);
    if (first.plane === p.id) indices.add(first.index);
    for (const k of indices) {
      const s = await page.evaluate(({ id, k }) => window.cpmsimReport.workspace.setSlice(id, k), { id: p.id, k });
      check(`slice ${p.id} ${k}: draws the CSV's ${counts[k]} usable cubes of the plane (${s.cells})`, s.cells === counts[k]);
      const centre = J.box.min[p.w] + h * k + 0.5 * h;
      check(`slice ${p.id} ${k}: at ${'xyz'[p.w]} = ${centre}`, Math.abs(s.value - centre) <= 1e-12);
    }
  }

  // The slice's pixels: with the path hidden, the coloured (not grey, not white) area of the plot is
  // the usable cubes' (to 5%: cubes are drawn on whole pixels), and switching the measure redraws.
  const xy = planes[0];
  const k = first.plane === 'xy' ? first.index : Math.floor(J.cells[2] / 2);
  await page.evaluate((k) => {
    window.cpmsimReport.workspace.setPathShown(false);
    window.cpmsimReport.workspace.setSlice('xy', k);
  }, k);
  const s = await page.evaluate(() => window.cpmsimReport.workspace.slice());
  const canvas = (await page.evaluateHandle(() => window.cpmsimReport.workspace.sliceCanvas)).asElement();
  await canvas.scrollIntoViewIfNeeded();
  const countColoured = async () => {
    const img = PNG.sync.read(await canvas.screenshot());
    const sx = img.width / s.width;
    const [l, t, rr, b] = s.plot.map((v) => Math.round(v * sx));
    let n = 0;
    const greys = [[0xe5, 0xe7, 0xeb], [0xff, 0xff, 0xff], [0x6b, 0x72, 0x80]];
    for (let y = t + 1; y < b - 1; y++) {
      for (let x = l + 1; x < rr - 1; x++) {
        const o = 4 * (y * img.width + x);
        const px = [img.data[o], img.data[o + 1], img.data[o + 2]];
        if (!greys.some((g) => Math.hypot(px[0] - g[0], px[1] - g[1], px[2] - g[2]) < 10)) n++;
      }
    }
    return { n, area: s.cells * (s.cellPx * sx) ** 2, img };
  };
  const c1 = await countColoured();
  check(`slice xy ${k}: the coloured pixels are the ${s.cells} cubes' area (${c1.n} of ${c1.area.toFixed(0)})`,
    s.cells > 0 && Math.abs(c1.n - c1.area) <= 0.05 * c1.area);
  await page.evaluate(() => window.cpmsimReport.workspace.setMeasure('mass_condition'));
  const c2 = await countColoured();
  let differ = 0;
  for (let i = 0; i < c1.img.data.length; i += 4) if (c1.img.data[i] !== c2.img.data[i] || c1.img.data[i + 1] !== c2.img.data[i + 1]) differ++;
  check(`another measure recolours the slice (${differ} pixels changed)`, differ > 0.2 * c1.n);
  const m = await page.evaluate(() => window.cpmsimReport.workspace.slice().measure);
  check(`the slice says its measure (${m})`, m === 'mass_condition');

  // The 3D view: every point, where the CSV has it (to float32, the GPU's precision), and drawn.
  const v = await page.evaluate(() => {
    const w = window.cpmsimReport.workspace.view3d;
    return w && { points: w.points(), drawn: w.drawnPoints(), positions: w.positions() };
  });
  check(`the 3D view holds the CSV's ${csv.rows.length} points (${v && v.points}, ${v && v.drawn} drawn)`,
    v && v.points === csv.rows.length && v.drawn === csv.rows.length);
  if (v) {
    let bad = null;
    for (let k2 = 0; !bad && k2 < csv.rows.length; k2++) {
      for (let a = 0; a < 3; a++) {
        if (v.positions[3 * k2 + a] !== Math.fround(Number(csv.rows[k2][a]))) bad = `point ${k2 + 1} axis ${a}: ${v.positions[3 * k2 + a]}`;
      }
    }
    check('the 3D points are at the CSV\'s positions (float32)', !bad, bad);
  }
  const view = (await page.evaluateHandle(() => window.cpmsimReport.workspace.view3d.canvas)).asElement();
  await view.scrollIntoViewIfNeeded();
  await page.evaluate(raf2);
  const img = PNG.sync.read(await view.screenshot());
  const colours = new Map();
  for (let i = 0; i < img.data.length; i += 4) {
    const key = (img.data[i] << 16) | (img.data[i + 1] << 8) | img.data[i + 2];
    colours.set(key, (colours.get(key) || 0) + 1);
  }
  const other = 1 - Math.max(...colours.values()) / (img.width * img.height);
  check(`the 3D view renders (${(100 * other).toFixed(1)}% drawn, ${colours.size} colours)`, other > 0.05 && colours.size > 50);
  // Cut at the slice: the points beyond its plane are clipped away, so the image changes.
  await page.evaluate(() => window.cpmsimReport.workspace.view3d.setCut(true));
  await page.evaluate(raf2);
  const cut = PNG.sync.read(await view.screenshot());
  let changed = 0;
  for (let i = 0; i < img.data.length; i += 4) if (img.data[i] !== cut.data[i] || img.data[i + 1] !== cut.data[i + 1]) changed++;
  check(`cut at the slice changes the 3D view (${changed} pixels)`, changed > 0.01 * img.width * img.height);
  check('no console errors', consoleErrors.length === 0, consoleErrors.join('\n'));
  check('the page asks for nothing beyond its file', foreignRequests.length === 0, foreignRequests.join('\n'));
  await page.close();
} catch (err) {
  check('the checks ran to the end', false, err.stack);
} finally {
  await browser.close();
}
console.log(`browser checks took ${((Date.now() - started) / 1000).toFixed(1)} s`);
finish();
