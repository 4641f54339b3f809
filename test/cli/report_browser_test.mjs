// End-to-end test of the HTML report (--report): writes reports with the CLI, opens them in
// headless chromium and checks them against the CSV, JSON and inverse-dynamics/kinematics
// outputs of the same runs (never against values the page computed about itself).
// Run by ctest as:
//   node report_browser_test.mjs --cpmsim <binary> --root <repo root> --web <repo>/web [--chromium PATH]
import { execFileSync, spawnSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { openReport, setupBrowserTest } from './browser_test_lib.mjs';

// ---- arguments and set-up ------------------------------------------------------------------

const { args, require, launchChromium, TMP, check, finish } =
  await setupBrowserTest('report test', 'report_browser_test.mjs');
const { PNG } = require('pngjs');

const BIN = args.cpmsim;
const SCN = path.join(args.root, 'scenarios');

function run(argv, env = {}) {
  const r = spawnSync(BIN, argv, { encoding: 'utf8', env: { ...process.env, ...env }, maxBuffer: 1 << 26 });
  return { rc: r.status, stdout: r.stdout, stderr: r.stderr };
}

// CSV with a header line -> { name: [numbers] }, plus the row count.
function readCsv(file) {
  const lines = fs.readFileSync(file, 'utf8').trim().split('\n');
  const head = lines[0].split(',');
  const cols = Object.fromEntries(head.map((h) => [h, []]));
  for (const line of lines.slice(1)) {
    const cells = line.split(',');
    head.forEach((h, i) => cols[h].push(Number(cells[i])));
  }
  return { cols, rows: lines.length - 1 };
}

function sameArrays(a, b) {
  if (!Array.isArray(a) || a.length !== b.length) return `lengths ${a && a.length} and ${b.length}`;
  for (let i = 0; i < a.length; i++) if (a[i] !== b[i]) return `index ${i}: ${a[i]} != ${b[i]}`;
  return null;
}

function closeArrays(a, b, tol) {
  if (!Array.isArray(a) || a.length !== b.length) return `lengths ${a && a.length} and ${b.length}`;
  for (let i = 0; i < a.length; i++) {
    if (!(Math.abs(a[i] - b[i]) <= tol * Math.max(1, Math.abs(b[i])))) return `index ${i}: ${a[i]} vs ${b[i]}`;
  }
  return null;
}

const rel = (a, b) => Math.abs(a - b) / Math.max(Math.abs(b), 1e-300);
const fmtNum = (v) => String(Number(v.toPrecision(4)));

// The report keeps its times exactly and every other column as float32 (include/cpmsim/io/
// report.hpp, report_data): the CSV's values rounded to float32, as the page must hold them.
const F32 = 2 ** -24;  // round to nearest float32: relative error at most 2^-24
const fround = (a) => a.map((v) => Math.fround(v));

// Like closeArrays, with the float32 rounding of the expected values added to the tolerance.
function closeFloat32(a, b, tol) {
  if (!Array.isArray(a) || a.length !== b.length) return `lengths ${a && a.length} and ${b.length}`;
  for (let i = 0; i < a.length; i++) {
    const t = tol * Math.max(1, Math.abs(b[i]));
    if (!(Math.abs(a[i] - b[i]) <= t + F32 * (Math.abs(b[i]) + t))) return `index ${i}: ${a[i]} vs ${b[i]}`;
  }
  return null;
}

// Columns coded from the format documented at report_data, to feed the page's decoder.
function float64Column(values) {
  const b = Buffer.alloc(8 * values.length);
  values.forEach((v, k) => b.writeDoubleLE(v, 8 * k));
  return { type: 'float64', n: values.length, base64: b.toString('base64') };
}

function float32Delta2Column(values) {
  const f = new Float32Array(1);
  const u = new Uint32Array(f.buffer);
  const bytes = [];
  let key1 = 0;
  let key2 = 0;
  for (const v of values) {
    f[0] = v;
    const key = u[0] & 0x80000000 ? ~(u[0] & 0x7fffffff) >>> 0 : u[0];
    const d2 = (key - 2 * key1 + key2) >>> 0;  // modulo 2^32
    let z = ((d2 << 1) ^ (d2 & 0x80000000 ? -1 : 0)) >>> 0;
    while (z >= 0x80) {
      bytes.push((z & 0x7f) | 0x80);
      z = Math.floor(z / 0x80);
    }
    bytes.push(z);
    key2 = key1;
    key1 = key;
  }
  return { type: 'float32-delta2', n: values.length, base64: Buffer.from(bytes).toString('base64') };
}

// Do two rectangles [left, top, right, bottom] overlap?
const intersects = (a, b) => a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3];

// Decoded screenshot -> fraction of pixels unlike the most common colour, number of colours.
function pixelStats(png) {
  const img = PNG.sync.read(png);
  const counts = new Map();
  for (let i = 0; i < img.data.length; i += 4) {
    const key = (img.data[i] << 16) | (img.data[i + 1] << 8) | img.data[i + 2];
    counts.set(key, (counts.get(key) || 0) + 1);
  }
  const total = img.width * img.height;
  const top = Math.max(...counts.values());
  return { other: 1 - top / total, colours: counts.size, width: img.width, height: img.height };
}

// Pixels of a screenshot within `tol` (RGB distance) of each colour '#rrggbb'.
function colourCounts(png, colours, tol = 60) {
  const img = PNG.sync.read(png);
  const rgb = colours.map((c) => [1, 3, 5].map((i) => parseInt(c.slice(i, i + 2), 16)));
  const counts = colours.map(() => 0);
  for (let i = 0; i < img.data.length; i += 4) {
    rgb.forEach(([r, g, b], k) => {
      if (Math.hypot(img.data[i] - r, img.data[i + 1] - g, img.data[i + 2] - b) <= tol) counts[k]++;
    });
  }
  return counts;
}

function differingFraction(pngA, pngB) {
  const a = PNG.sync.read(pngA);
  const b = PNG.sync.read(pngB);
  if (a.width !== b.width || a.height !== b.height) return 1;
  let diff = 0;
  for (let i = 0; i < a.data.length; i += 4) {
    if (a.data[i] !== b.data[i] || a.data[i + 1] !== b.data[i + 1] || a.data[i + 2] !== b.data[i + 2]) diff++;
  }
  return diff / (a.width * a.height);
}

// ---- the runs --------------------------------------------------------------------------------

const t3Report = path.join(TMP, 'table3.html');
let r = run(['table3', '--csv-dir', path.join(TMP, 't3'), '--json', path.join(TMP, 't3.json'), '--report', t3Report]);
check(`table3 --report exits 0 (rc=${r.rc})`, r.rc === 0, r.stderr);
check('table3 --report writes the report', fs.existsSync(t3Report));
// 7.3 MB while the data were JSON numbers; three.js and uPlot inlined take 0.69 MB of it.
const t3Size = fs.existsSync(t3Report) ? fs.statSync(t3Report).size : Infinity;
check(`table3 report is below 2 MB (${t3Size} bytes)`, t3Size < 2e6);
const t3Json = JSON.parse(fs.readFileSync(path.join(TMP, 't3.json'), 'utf8'));

const wpScenario = path.join(SCN, 'waypoints.toml');
const wpReport = path.join(TMP, 'waypoints.html');
r = run(['simulate', wpScenario, '--joint-forces', '--csv', path.join(TMP, 'wp.csv'), '--json', path.join(TMP, 'wp.json'), '--report', wpReport]);
check(`simulate --report exits 0 (rc=${r.rc})`, r.rc === 0, r.stderr);
check('simulate --report writes the report', fs.existsSync(wpReport));
const wpJson = JSON.parse(fs.readFileSync(path.join(TMP, 'wp.json'), 'utf8'));

r = run(['inverse-dynamics', path.join(SCN, 'paper_circle.toml'), '--csv', path.join(TMP, 'id_circle.csv')]);
check(`inverse-dynamics (paper circle) exits 0 (rc=${r.rc})`, r.rc === 0, r.stderr);
r = run(['inverse-dynamics', wpScenario, '--csv', path.join(TMP, 'id_wp.csv')]);
check(`inverse-dynamics (waypoints) exits 0 (rc=${r.rc})`, r.rc === 0, r.stderr);

// ---- missing assets and bad paths: exit 2 before the run, the file named, nothing written ----

const none = path.join(TMP, 'no_assets');
r = run(['simulate', path.join(SCN, 'line.toml'), '--csv', path.join(TMP, 'x.csv'), '--report', path.join(TMP, 'x.html')],
  { CPMSIM_REPORT_ASSETS: none });
check(`missing assets (CPMSIM_REPORT_ASSETS): exit 2 (rc=${r.rc})`, r.rc === 2);
check('missing assets: stderr names the missing file',
  r.stderr.includes(path.join(none, 'three', 'build', 'three.min.js')), r.stderr);
check('missing assets: no report and no CSV written',
  !fs.existsSync(path.join(TMP, 'x.html')) && !fs.existsSync(path.join(TMP, 'x.csv')));
r = run(['table3', '--report-assets', none, '--report', path.join(TMP, 'y.html'), '--json', path.join(TMP, 'y.json')]);
check(`missing assets (--report-assets): exit 2 (rc=${r.rc})`, r.rc === 2);
check('missing assets (--report-assets): stderr names the folder given', r.stderr.includes(none), r.stderr);
check('missing assets (--report-assets): nothing written',
  !fs.existsSync(path.join(TMP, 'y.html')) && !fs.existsSync(path.join(TMP, 'y.json')));
r = run(['simulate', path.join(SCN, 'line.toml'), '--report', path.join(TMP, 'no_such_dir', 'r.html')]);
check(`report in a missing folder: exit 2 (rc=${r.rc})`, r.rc === 2 && r.stderr.includes('no_such_dir'), r.stderr);
r = run(['simulate', path.join(SCN, 'line.toml'), '--report', path.join(TMP, 'line.html')], { CPMSIM_REPORT_ASSETS: '' });
check(`empty CPMSIM_REPORT_ASSETS falls back to the default (rc=${r.rc})`, r.rc === 0, r.stderr);

// ---- the reports in the browser --------------------------------------------------------------

// expected: { file, runs: [{label, csv}], idCsv, json rows (or null), hasPaper }
const reports = [
  {
    name: 'table3',
    file: t3Report,
    runs: t3Json.results.map((row) => ({ label: row.controller, csv: readCsv(path.join(TMP, 't3', `${row.controller}.csv`)), json: row })),
    idCsv: readCsv(path.join(TMP, 'id_circle.csv')),
    hasPaper: true,
    maxForce: t3Json.max_force,
  },
  {
    name: 'simulate',
    file: wpReport,
    runs: [{ label: wpJson.scenario.controller.type, csv: readCsv(path.join(TMP, 'wp.csv')), json: wpJson.metrics }],
    idCsv: readCsv(path.join(TMP, 'id_wp.csv')),
    hasPaper: false,
    maxForce: wpJson.scenario.actuators.max_force,
    moves: wpJson.moves,
    jointForces: wpJson.joint_forces,
  },
];

// compare's page: every law's run, the adaptive law's estimates against time with the plant's
// values, and with --runs a histogram per metric with one series per law. Checked against
// `simulate` of the adaptive law (its trace CSV, the estimates' columns), the plant's masses and
// friction of simulate's JSON through the closed forms of docs/identification.md, and compare's
// own CSV (the values binned) and JSON (the counts of runs that ended ok).
const cmpScenario = path.join(SCN, 'compare_montecarlo.toml');
const cmpReport = path.join(TMP, 'compare.html');
r = run(['compare', cmpScenario, '--controllers', 'computed_torque,adaptive,sliding_mode', '--runs', '6',
  '--seed', '3', '--json', path.join(TMP, 'cmp.json'), '--csv', path.join(TMP, 'cmp.csv'), '--report', cmpReport]);
check(`compare --report exits 0 (rc=${r.rc})`, r.rc === 0, r.stderr);
// The same draws as compare's runs (same seed, run k draws the same values in any study).
r = run(['montecarlo', cmpScenario, '--runs', '6', '--seed', '3', '--set', 'simulation.duration=0.5', '--csv', path.join(TMP, 'cmp_draws.csv')]);
check(`montecarlo of compare's scenario exits 0 (rc=${r.rc})`, r.rc === 0, r.stderr);
r = run(['simulate', cmpScenario, '--set', 'controller.type=adaptive', '--csv', path.join(TMP, 'cmp_adaptive.csv'),
  '--json', path.join(TMP, 'cmp_adaptive.json')]);
check(`simulate of compare's adaptive law exits 0 (rc=${r.rc})`, r.rc === 0, r.stderr);

async function checkComparePage() {
  const N = 'compare';
  const cmpJson = JSON.parse(fs.readFileSync(path.join(TMP, 'cmp.json'), 'utf8'));
  const adCsv = readCsv(path.join(TMP, 'cmp_adaptive.csv'));
  const plant = JSON.parse(fs.readFileSync(path.join(TMP, 'cmp_adaptive.json'), 'utf8')).scenario.plant;
  const { page, consoleErrors, ready } = await openReport(browser, cmpReport);
  check(`${N}: page loads and builds`, ready, consoleErrors.join('\n'));
  if (!ready) return;
  const labels = await page.evaluate(() => window.cpmsimReport.data.runs.map((x) => x.label));
  check(`${N}: the page has every law's run`, JSON.stringify(labels) === JSON.stringify(['computed_torque', 'computed_torque+fc', 'adaptive', 'sliding_mode']),
    labels.join(', '));

  // The estimates: one plot per estimate, the law's trace (simulate's CSV, to float32) and the
  // plant's value: A = (m1 + 2 m2 + m3 + m4)/2, B = (m1/6 + m2/4) L1^2, C = (m1 + m2) g L1 / 2,
  // E = 2 A g, then the friction.
  const { m1, m2, m3, m4, L1 } = plant;
  const g = Math.hypot(...plant.gravity);
  const A = (m1 + 2 * m2 + m3 + m4) / 2;
  const truth = { A_hat: A, B_hat: (m1 / 6 + m2 / 4) * L1 * L1, C_hat: ((m1 + m2) * g * L1) / 2, E_hat: 2 * A * g };
  ['x', 'y', 'z'].forEach((a, i) => {
    truth[`fv_${a}_hat`] = plant.friction.viscous[i];
    truth[`FC_${a}_hat`] = plant.friction.coulomb[i];
  });
  const names = Object.keys(adCsv.cols).filter((k) => k.endsWith('_hat'));
  check(`${N}: simulate's CSV has the ten estimates (${names.length})`, names.length === 10);
  for (const name of names) {
    const id = `estimate/adaptive/${name}`;
    const d = await page.evaluate((id) => {
      const u = window.cpmsimReport.plots[id];
      return u ? { data: u.data, canvas: true } : null;
    }, id);
    if (!d) {
      check(`${N}: plot ${id} exists`, false);
      continue;
    }
    const e = closeFloat32(d.data[1], adCsv.cols[name], 1e-9);
    check(`${N}: ${id} is the adaptive law's ${name} (simulate's CSV)`, !e, e);
    const want = truth[name];
    check(`${N}: ${id} draws the plant's value ${want}`, d.data.length === 3 && d.data[2].every((v) => Math.abs(v - want) <= 1e-12 * Math.max(1, Math.abs(want))),
      d.data[2] && d.data[2][0]);
    const el = (await page.evaluateHandle((id) => window.cpmsimReport.plots[id].ctx.canvas, id)).asElement();
    await el.scrollIntoViewIfNeeded();
    const st = pixelStats(await el.screenshot());
    check(`${N}: ${id} renders (${(100 * st.other).toFixed(1)}% drawn)`, st.other > 0.01 && st.colours >= 8);
  }

  // The histograms: one per metric, one series per law; each law's counts add up to its runs
  // that ended ok (compare's JSON), and the bins span the values of compare's CSV.
  const csvText = fs.readFileSync(path.join(TMP, 'cmp.csv'), 'utf8').trim().split('\n');
  const head = csvText[0].split(',');
  const mcRows = csvText.slice(1).map((l) => l.split(',')).filter((f) => f[head.indexOf('run')] !== '' && f[head.indexOf('status')] === 'ok');
  const hist = await page.evaluate(() => window.cpmsimReport.histograms);
  const metrics = ['position_rsme', 'max_position_error_after_settle', 'rms_force', 'chattering'];
  check(`${N}: a histogram per metric (${Object.keys(hist || {}).join(', ')})`, hist && metrics.every((m) => hist[m]));
  for (const m of metrics) {
    const h = hist[m];
    if (!h) continue;
    const laws = cmpJson.results.map((x) => x.controller);
    check(`${N}: ${m}: one series per law`, JSON.stringify(h.series.map((x) => x.label)) === JSON.stringify(laws));
    for (const sr of h.series) {
      const ok = cmpJson.results.find((x) => x.controller === sr.label).montecarlo.ok;
      const sum = sr.counts.reduce((a, b) => a + b, 0);
      check(`${N}: ${m}/${sr.label}: the counts add up to its ${ok} runs ended ok (${sum})`, sum === ok && ok > 0);
    }
    const vals = mcRows.map((f) => Number(f[head.indexOf(m)]));
    check(`${N}: ${m}: the bins span the runs' values in compare's CSV`, h.lo === Math.min(...vals) && h.hi === Math.max(...vals),
      `${h.lo}..${h.hi} vs ${Math.min(...vals)}..${Math.max(...vals)}`);
    const paths = await page.evaluate((m) => document.querySelectorAll(`.histogram[data-metric="${m}"] path[data-law]`).length, m);
    check(`${N}: ${m}: the SVG draws ${laws.length} outlines (${paths})`, paths === laws.length);
  }

  // The scatter of a metric against a drawn key: per law, the points (the key's draw in run k,
  // the metric of the law's run k) of compare's CSV and montecarlo's draws; the table's rank
  // correlations are the JSON's, which are Spearman's recomputed here from the same pairs.
  const draws = readCsv(path.join(TMP, 'cmp_draws.csv')).cols;
  const spearman = (x, y) => {
    const ranks = (v) => {
      const o = v.map((_, i) => i).sort((a, b) => v[a] - v[b]);
      const rk = new Array(v.length);
      for (let i = 0; i < o.length;) {
        let j = i;
        while (j + 1 < o.length && v[o[j + 1]] === v[o[i]]) j++;
        for (let k = i; k <= j; k++) rk[o[k]] = (i + j) / 2 + 1;
        i = j + 1;
      }
      return rk;
    };
    const a = ranks(x), b = ranks(y), n = x.length;
    const ma = a.reduce((p, q) => p + q, 0) / n, mb = b.reduce((p, q) => p + q, 0) / n;
    let sab = 0, saa = 0, sbb = 0;
    for (let i = 0; i < n; i++) [sab, saa, sbb] = [sab + (a[i] - ma) * (b[i] - mb), saa + (a[i] - ma) ** 2, sbb + (b[i] - mb) ** 2];
    return saa > 0 && sbb > 0 ? sab / Math.sqrt(saa * sbb) : null;
  };
  const pairsOf = (law, metric, key) => csvText.slice(1).map((l) => l.split(','))
    .filter((f) => f[head.indexOf('controller')] === law && f[head.indexOf('run')] !== '' && f[head.indexOf('status')] === 'ok')
    .map((f) => [draws[key][Number(f[head.indexOf('run')])], Number(f[head.indexOf(metric)])]);
  const keys = ['plant.friction.coulomb', 'plant.friction.viscous', 'plant.m3', 'plant.m4'];
  for (const law of cmpJson.results) {
    for (const m of metrics) {
      for (const k of keys) {
        const p = pairsOf(law.controller, m, k);
        const want = spearman(p.map((x) => x[0]), p.map((x) => x[1]));
        const got = law.montecarlo.rank_correlation[m][k];
        check(`${N}: ${law.controller}: rank correlation of ${m} with ${k} = Spearman's of the CSV's pairs (${got})`,
          (got === null) === (want === null) && (got === null || Math.abs(got - want) <= 1e-12), `${got} vs ${want}`);
      }
    }
  }
  const checkScatter = async (what) => {
    const sc = await page.evaluate(() => window.cpmsimReport.scatter);
    if (!sc) return check(`${N}: ${what}: a scatter`, false);
    check(`${N}: ${what}: one point series per law`, JSON.stringify(sc.series.map((x) => x.label)) === JSON.stringify(cmpJson.results.map((x) => x.controller)));
    for (const sr of sc.series) {
      const want = pairsOf(sr.label, sc.metric, sc.key).map(String).sort();
      const got = sr.points.map(String).sort();
      check(`${N}: ${what}: ${sr.label}: the points (${sc.key}, ${sc.metric}) are the CSV's runs (${got.length})`,
        got.length > 0 && JSON.stringify(got) === JSON.stringify(want), `${got.slice(0, 2)} vs ${want.slice(0, 2)}`);
    }
    const circles = await page.evaluate(() => document.querySelectorAll('[data-plot="compare-scatter"] circle').length);
    check(`${N}: ${what}: the SVG draws every point (${circles})`, circles === sc.series.reduce((a, x) => a + x.points.length, 0));
    return sc;
  };
  const first = await checkScatter('the scatter shown first');
  // It opens on the pair of largest |rho|.
  let best = 0;
  for (const law of cmpJson.results) for (const m of metrics) for (const k of keys) best = Math.max(best, Math.abs(law.montecarlo.rank_correlation[m][k] || 0));
  check(`${N}: the scatter opens on the pair of largest |rank correlation| (${best})`, first &&
    cmpJson.results.some((l) => Math.abs(l.montecarlo.rank_correlation[first.metric][first.key] || 0) === best));
  const other = first && first.key === 'plant.m3' ? 'plant.m4' : 'plant.m3';
  await page.click(`[data-table="compare-scatter"] td[data-key="${other}"]`);
  const second = await checkScatter(`after a click on ${other}`);
  check(`${N}: a click on a cell plots that key`, second && second.key === other);
  check(`${N}: no console errors`, consoleErrors.length === 0, consoleErrors.join('\n'));
  await page.close();
}

let browser;
try {
  browser = await launchChromium(args.chromium);
} catch (err) {
  console.error(`report test: cannot start chromium: ${err.message}`);
  process.exit(1);
}
const started = Date.now();
try {
  for (const rep of reports) {
    try {
      await checkReport(rep);
    } catch (err) {
      check(`${rep.name}: the checks ran to the end`, false, err.stack);
    }
  }
  try {
    await checkComparePage();
  } catch (err) {
    check('compare: the checks ran to the end', false, err.stack);
  }
} finally {
  await browser.close();
}
console.log(`browser checks took ${((Date.now() - started) / 1000).toFixed(1)} s`);
finish();

async function checkReport(rep) {
  const N = rep.name;
  const { page, consoleErrors, foreignRequests, ready } = await openReport(browser, rep.file);
  check(`${N}: page loads and builds (cpmsimReport.ready)`, ready, consoleErrors.join('\n'));
  if (!ready) return;
  await page.waitForTimeout(200);

  // Every plot and both 3D views render: a screenshot of each canvas is not blank.
  const ids = ['desired_force/x', 'desired_force/y', 'desired_force/z', 'top_view'];
  if (rep.runs.length > 1) ids.push('compare_position_error', 'compare_velocity_error');
  for (const run of rep.runs) ids.push(`position_error/${run.label}`, `velocity_error/${run.label}`, `force/${run.label}`);
  // simulate --joint-forces: |F| of each joint kind against time.
  if (rep.jointForces) for (const run of rep.runs) ids.push(...['A', 'M', 'B'].map((k) => `joint-forces/${run.label}/${k}`));
  const present = await page.evaluate(() => Object.keys(window.cpmsimReport.plots));
  check(`${N}: the page has exactly the expected plots`, JSON.stringify([...present].sort()) === JSON.stringify([...ids].sort()),
    `page: ${present.join(', ')}`);
  for (const id of ids) {
    const canvas = await page.evaluateHandle((id) => window.cpmsimReport.plots[id] && window.cpmsimReport.plots[id].ctx.canvas, id);
    const el = canvas.asElement();
    if (!el) {
      check(`${N}: plot ${id} exists`, false);
      continue;
    }
    const png = await el.screenshot();
    const s = pixelStats(png);
    check(`${N}: plot ${id} renders (${(100 * s.other).toFixed(1)}% drawn, ${s.colours} colours)`,
      s.other > 0.01 && s.colours >= 8 && s.width >= 300);
    // Each series draws its line: shown alone (as clicks on the legend do), its colour covers
    // more of the canvas than with every series hidden (axes and labels alone).
    const strokes = await page.evaluate((id) => window.cpmsimReport.plots[id].series.slice(1).map((x) => x._stroke), id);
    const showOnly = async (i) => {
      await page.evaluate(({ id, i }) => {
        const u = window.cpmsimReport.plots[id];
        u.series.forEach((_, j) => j > 0 && u.setSeries(j, { show: j === i + 1 }));
      }, { id, i });
      await page.evaluate(() => new Promise((res) => requestAnimationFrame(() => res())));
      return el.screenshot();
    };
    const baseline = colourCounts(await showOnly(-1), strokes);
    const counts = [];
    for (let i = 0; i < strokes.length; i++) {
      counts.push(colourCounts(await showOnly(i), [strokes[i]])[0] - baseline[i]);
    }
    await page.evaluate((id) => {
      const u = window.cpmsimReport.plots[id];
      u.series.forEach((_, j) => j > 0 && u.setSeries(j, { show: true }));
    }, id);
    check(`${N}: plot ${id} draws each series (pixels of its colour: ${counts.join(', ')})`, counts.every((n) => n >= 20));
  }
  await page.addStyleTag({ content: '.view3d .overlay { visibility: hidden; }' });  // WebGL pixels only
  const glInfo = await page.evaluate(() => window.cpmsimReport.view3d && window.cpmsimReport.view3d.glInfo());
  check(`${N}: the 3D view has a WebGL context (${glInfo && glInfo.renderer})`, !!(glInfo && glInfo.version));
  for (const [name, expr] of [['3D view of the CPM', 'view3d'], ['3D path view', 'pathView']]) {
    const handle = await page.evaluateHandle((k) => window.cpmsimReport[k] && window.cpmsimReport[k].canvas, expr);
    const el = handle.asElement();
    if (!el) {
      check(`${N}: ${name} exists`, false);
      continue;
    }
    const s = pixelStats(await el.screenshot());
    check(`${N}: ${name} renders (${(100 * s.other).toFixed(1)}% drawn, ${s.colours} colours)`, s.other > 0.02 && s.colours >= 30);
  }

  // The page's data equals the traces the same run wrote as CSV.
  const pageRuns = await page.evaluate(() => window.cpmsimReport.data.runs.map((r) => r.label));
  check(`${N}: runs in the page are the runs of the CSV files`, JSON.stringify(pageRuns) === JSON.stringify(rep.runs.map((x) => x.label)),
    pageRuns.join(', '));
  for (let i = 0; i < rep.runs.length; i++) await checkRunData(page, rep, i);

  // Desired forces against `cpmsim inverse-dynamics` of the same scenario, one plot per axis,
  // each with a y range fitted to its data: containing them and at most 1.5 times their spread
  // (on the actuators' +-max_force scale F_d,x of the paper's circle, +-3.9 N, took 1/36 of it).
  for (const a of ['x', 'y', 'z']) {
    const id = `desired_force/${a}`;
    const c = `F_${a}`;
    const df = await page.evaluate((id) => {
      const u = window.cpmsimReport.plots[id];
      return { data: u.data, y: [u.scales.y.min, u.scales.y.max] };
    }, id);
    check(`${N}: ${id} has the inverse-dynamics sample count (${rep.idCsv.rows})`, df.data[0].length === rep.idCsv.rows);
    const dt = closeArrays(df.data[0], rep.idCsv.cols.t, 1e-12);
    check(`${N}: ${id} times equal inverse-dynamics t`, !dt, dt);
    const d = closeFloat32(df.data[1], rep.idCsv.cols[c], 1e-9);
    check(`${N}: ${id} equals inverse-dynamics ${c} (to float32)`, !d, d);
    const lo = Math.min(...rep.idCsv.cols[c]);
    const hi = Math.max(...rep.idCsv.cols[c]);
    check(`${N}: ${id} y range [${df.y.map((v) => fmtNum(v)).join(', ')}] N holds its data [${fmtNum(lo)}, ${fmtNum(hi)}] N`,
      df.y[0] <= lo && df.y[1] >= hi);
    if (hi > lo) {
      const factor = (df.y[1] - df.y[0]) / (hi - lo);
      check(`${N}: ${id} y range is fitted to its data (${factor.toFixed(2)} times their spread)`, factor <= 1.5);
    }
  }
  // The actuator forces keep the +-max_force band in view.
  for (const run of rep.runs) {
    const y = await page.evaluate((id) => [window.cpmsimReport.plots[id].scales.y.min, window.cpmsimReport.plots[id].scales.y.max], `force/${run.label}`);
    check(`${N}: force/${run.label} y range [${y.map((v) => fmtNum(v)).join(', ')}] N shows +-max_force (${rep.maxForce} N)`,
      y[0] <= -rep.maxForce && y[1] >= rep.maxForce);
  }

  // Metrics table against the JSON of the same run.
  const rows = await page.evaluate(() =>
    [...document.querySelectorAll('table[data-table=metrics] tbody tr')].map((tr) => ({
      run: tr.dataset.run,
      cells: Object.fromEntries([...tr.querySelectorAll('td[data-metric]')].map((td) => [td.dataset.metric, td.textContent])),
    })),
  );
  for (const run of rep.runs) {
    const row = rows.find((x) => x.run === run.label);
    if (!row) {
      check(`${N}: metrics table has a row for ${run.label}`, false);
      continue;
    }
    const m = run.json;
    for (const key of ['position_rsme', 'velocity_rsme', 'max_position_error_after_settle']) {
      const shown = Number(row.cells[key]);
      check(`${N}: table ${run.label} ${key} = ${row.cells[key]} (JSON ${m[key]})`, rel(shown, m[key]) < 1e-3);
    }
    check(`${N}: table ${run.label} peak |F| (JSON ${m.peak_force})`, Math.abs(Number(row.cells.peak_force) - m.peak_force) < 0.006);
    check(`${N}: table ${run.label} samples = CSV rows (${run.csv.rows})`, Number(row.cells.samples) === run.csv.rows);
    if (rep.hasPaper) {
      check(`${N}: table ${run.label} paper position RSME (JSON ${m.paper_position_rsme})`,
        rel(Number(row.cells.paper_position_rsme), m.paper_position_rsme) < 1e-3);
      check(`${N}: table ${run.label} paper velocity RSME (JSON ${m.paper_velocity_rsme})`,
        rel(Number(row.cells.paper_velocity_rsme), m.paper_velocity_rsme) < 1e-3);
    } else {
      check(`${N}: table has no paper column`, row.cells.paper_position_rsme === undefined);
    }
  }

  // Sizing table and force-speed plots against the JSON of the same run (docs/sizing.md).
  const sizing = await page.evaluate(() => ({
    rows: [...document.querySelectorAll('table[data-table=sizing] tbody tr')].map((tr) => ({
      run: tr.dataset.run,
      actuator: tr.dataset.actuator,
      cells: Object.fromEntries([...tr.querySelectorAll('td[data-metric]')].map((td) => [td.dataset.metric, td.textContent])),
    })),
    plots: window.cpmsimReport.forceSpeed,
  }));
  for (const run of rep.runs) {
    const acts = run.json.actuators;
    for (const a of ['x', 'y', 'z']) {
      const row = sizing.rows.find((x) => x.run === run.label && x.actuator === a);
      check(`${N}: sizing table has ${run.label} ${a}`, !!row);
      if (!row) continue;
      for (const key of ['peak_force', 'rms_force', 'peak_speed', 'peak_power', 'positive_work', 'net_work']) {
        check(`${N}: sizing ${run.label} ${a} ${key} = ${row.cells[key]} (JSON ${acts[a][key]})`,
          rel(Number(row.cells[key]), acts[a][key]) < 1e-4 || Math.abs(acts[a][key]) < 1e-12);
      }
      const plot = sizing.plots[`force_speed/${run.label}/${a}`];
      check(`${N}: force-speed plot ${run.label} ${a} has a point per sample (${plot && plot.points} of ${run.csv.rows})`,
        plot && plot.points === run.csv.rows);
      check(`${N}: force-speed plot ${run.label} ${a} shows the limit ${rep.maxForce} N and the run's peaks`,
        plot && plot.limit === rep.maxForce && plot.fRange[1] >= Math.max(rep.maxForce, acts[a].peak_force) &&
          plot.vRange[1] >= acts[a].peak_speed);
    }
  }
  // Moves table against the JSON: one row per move (only runs on a path that stops have any).
  if (rep.moves) {
    const mrows = await page.evaluate(() =>
      [...document.querySelectorAll('table[data-table=moves] tbody tr')].map((tr) => ({
        move: Number(tr.dataset.move),
        cells: Object.fromEntries([...tr.querySelectorAll('td[data-metric]')].map((td) => [td.dataset.metric, td.textContent])),
      })),
    );
    check(`${N}: moves table has one row per move (${mrows.length} of ${rep.moves.length})`, mrows.length === rep.moves.length);
    for (const m of rep.moves) {
      const row = mrows.find((x) => x.move === m.move);
      if (!row) continue;
      check(`${N}: move ${m.move} arrival error ${row.cells.arrival_error} (JSON ${m.arrival_error})`,
        rel(Number(row.cells.arrival_error), m.arrival_error) < 1e-3);
      check(`${N}: move ${m.move} settling time ${row.cells.settling_time} (JSON ${m.settling_time})`,
        m.settling_time == null ? row.cells.settling_time === 'not settled' : Math.abs(Number(row.cells.settling_time) - m.settling_time) < 1e-6);
    }
  } else {
    check(`${N}: no moves section`, await page.evaluate(() => !document.getElementById('moves')));
  }

  // Joint forces (simulate --joint-forces): the table's nine peaks against the JSON's, and a
  // plot per joint kind; none without the flag.
  if (rep.jointForces) {
    const jrows = await page.evaluate(() =>
      [...document.querySelectorAll('table[data-table=joint-forces] tbody tr')].map((tr) => ({
        joint: tr.dataset.joint,
        peak: Number(tr.querySelector('td[data-metric=peak]').textContent),
        time: Number(tr.querySelector('td[data-metric=time]').textContent),
      })),
    );
    check(`${N}: joint forces table has nine rows (${jrows.length})`, jrows.length === 9);
    for (const row of jrows) {
      const want = rep.jointForces.peaks[row.joint];
      check(`${N}: joint ${row.joint} peak ${row.peak} at ${row.time} (JSON ${want.peak} at ${want.time})`,
        rel(row.peak, want.peak) < 1e-4 && Math.abs(row.time - want.time) < 1e-3);
    }
    const plots = await page.evaluate(() => [...document.querySelectorAll('[data-plot^="joint-forces/"]')].length);
    check(`${N}: a joint-force plot per joint kind (${plots})`, plots === 3);
  } else {
    check(`${N}: no joint forces section`, await page.evaluate(() => !document.getElementById('joint-forces')));
  }

  await checkDecoder(page, rep);
  await checkLabels3d(page, rep);
  await checkInteraction(page, rep);
  await checkLayout(page, rep);

  check(`${N}: no console errors`, consoleErrors.length === 0, consoleErrors.join('\n'));
  check(`${N}: no network requests (offline)`, foreignRequests.length === 0, foreignRequests.join('\n'));
  await page.close();
}

async function checkRunData(page, rep, i) {
  const N = rep.name;
  const { label, csv } = rep.runs[i];
  const c = csv.cols;
  const embedded = await page.evaluate((i) => window.cpmsimReport.data.runs[i].trace, i);
  check(`${N}/${label}: embedded trace has the CSV's ${csv.rows} samples`, embedded.t.length === csv.rows, embedded.t.length);
  check(`${N}/${label}: embedded times equal the CSV's t exactly`, !sameArrays(embedded.t, c.t), sameArrays(embedded.t, c.t));
  const cols = Object.keys(embedded).filter((k) => k !== 'sat' && k !== 't');
  const bad = cols.map((k) => [k, c[k] ? sameArrays(embedded[k], fround(c[k])) : 'not in the CSV']).filter(([, d]) => d);
  check(`${N}/${label}: embedded trace equals the CSV rounded to float32 in every sample of ${cols.length} columns`,
    bad.length === 0 && cols.length === 21, bad.map(([k, d]) => `${k}: ${d}`).join('; '));
  const sat = c.sat_x.map((x, k) => x | (c.sat_y[k] << 1) | (c.sat_z[k] << 2));
  check(`${N}/${label}: embedded saturation flags equal the CSV`, !sameArrays(embedded.sat, sat));

  // What the plots draw.
  const plotData = await page.evaluate((label) => {
    const P = window.cpmsimReport.plots;
    return ['position_error', 'velocity_error', 'force'].map((k) => P[`${k}/${label}`].data);
  }, label);
  const f = Object.fromEntries(Object.entries(c).map(([k, v]) => [k, fround(v)]));
  const norm = (p) => f[`${p}_x`].map((x, k) => Math.sqrt(x * x + f[`${p}_y`][k] ** 2 + f[`${p}_z`][k] ** 2));
  [['position_error', 'e'], ['velocity_error', 'edot'], ['force', 'F']].forEach(([plot, p], j) => {
    const d = plotData[j];
    check(`${N}/${label}: ${plot} plot has ${csv.rows} samples at the CSV's times`, !sameArrays(d[0], c.t), sameArrays(d[0], c.t));
    const first = p === 'F' ? 1 : 2;  // the error plots show the norm first
    ['x', 'y', 'z'].forEach((a, k) => {
      const diff = sameArrays(d[k + first], f[`${p}_${a}`]);
      check(`${N}/${label}: ${plot} plot ${p}_${a} equals the CSV (to float32)`, !diff, diff);
    });
    if (p !== 'F') {
      const diff = closeArrays(d[1], norm(p), 1e-14);
      check(`${N}/${label}: ${plot} plot |${p}| equals the norm of the CSV's columns (to float32)`, !diff, diff);
    }
  });

  // The value at a known time: t = 1 s, read where the user reads it (the legend at the cursor).
  const k1 = c.t.findIndex((t) => Math.abs(t - 1.0) < 1e-12);
  check(`${N}/${label}: the CSV has a sample at t = 1 s`, k1 >= 0);
  const legend = await page.evaluate(({ label }) => {
    const u = window.cpmsimReport.plots[`position_error/${label}`];
    u.setCursor({ left: u.valToPos(1.0, 'x'), top: 20 });
    const values = [...u.root.querySelectorAll('.u-legend .u-series .u-value')].map((e) => e.textContent);
    return { idx: u.cursor.idx, values };
  }, { label });
  check(`${N}/${label}: cursor at t = 1 s selects the CSV's sample ${k1}`, legend.idx === k1, legend.idx);
  // Legend rows: t, |e|, e_x, e_y, e_z.
  ['e_x', 'e_y', 'e_z'].forEach((col, k) => {
    const shown = Number(legend.values[k + 2]);
    check(`${N}/${label}: legend at t = 1 s shows ${col} = ${legend.values[k + 2]} (CSV ${c[col][k1]})`,
      Math.abs(shown - c[col][k1]) <= 1e-4 * Math.abs(c[col][k1]) + 1e-300);
  });

  // Top view: the run's path is the CSV's x and y; the desired path is the CSV's x_d, y_d.
  const top = await page.evaluate((i) => window.cpmsimReport.plots.top_view.data, i);
  const diffXY = sameArrays(top[i + 2][0], f.x) || sameArrays(top[i + 2][1], f.y);
  check(`${N}/${label}: top view draws the CSV's x, y (to float32)`, !diffXY, diffXY);
  if (i === 0) {
    const n = Math.min(top[1][0].length, c.x_d.length);
    const diffD = closeFloat32(top[1][0].slice(0, n), c.x_d.slice(0, n), 1e-12) || closeFloat32(top[1][1].slice(0, n), c.y_d.slice(0, n), 1e-12);
    check(`${N}: top view's desired path is the CSV's x_d, y_d`, !diffD && top[1][0].length === rep.idCsv.rows, diffD);
  }

  // 3D view at t = 1 s: the platform at the CSV's position, the joints where
  // `cpmsim kinematics` puts them for that position.
  const pose = await page.evaluate(({ i, k }) => {
    const v = window.cpmsimReport.view3d;
    v.selectRun(i);
    v.setSample(k);
    return { state: v.state(), platform: v.platformPosition(), joints: v.joints() };
  }, { i, k: k1 });
  const q = [c.x[k1], c.y[k1], c.z[k1]];
  check(`${N}/${label}: 3D view shows sample ${k1} (t = ${pose.state.time})`, pose.state.sample === k1 && pose.state.time === c.t[k1]);
  check(`${N}/${label}: 3D platform at the CSV's position at t = 1 s (to float32)`, !closeArrays(pose.platform, fround(q), 1e-12),
    `${pose.platform} vs ${q}`);
  const kinFile = path.join(TMP, `kin_${N}_${i}.json`);
  execFileSync(BIN, ['kinematics', ...q.map(String), '--json', kinFile, ...(rep.name === 'simulate' ? ['--scenario', wpScenario] : [])]);
  const kin = JSON.parse(fs.readFileSync(kinFile, 'utf8'));
  // The page draws the joints from q and the angles th_i1, th_i2 as float32, each off by at most
  // 2^-24 of itself: A_i moves by at most 2^-24 (|x| + |y| + |z|), M_i by L1 2^-24 |th_i1| more
  // and B_i by L2 2^-24 |th_i2| more (|d cos|, |d sin| <= |d th|), with L1 = |M_i - A_i| and
  // L2 = |B_i - M_i| from the kinematics.
  const dist = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
  const slack = { A: [], M: [], B: [] };
  kin.limbs.forEach((l, j) => {
    const th1 = c[`th${j + 1}1`][k1];
    const th2 = c[`th${j + 1}2`][k1];
    slack.A.push(F32 * (Math.abs(q[0]) + Math.abs(q[1]) + Math.abs(q[2])));
    slack.M.push(slack.A[j] + dist(l.M, l.A) * F32 * Math.abs(th1));
    slack.B.push(slack.M[j] + dist(l.B, l.M) * F32 * Math.abs(th2));
  });
  for (const J of ['A', 'M', 'B']) {
    const bad = [];
    kin.limbs.forEach((l, j) => {
      for (let d = 0; d < 3; d++) {
        const got = pose.joints[J][j][d];
        if (!(Math.abs(got - l[J][d]) <= 1e-9 * Math.max(1, Math.abs(l[J][d])) + slack[J][j])) bad.push(`${J}${j + 1}[${d}]: ${got} vs ${l[J][d]}`);
      }
    });
    check(`${N}/${label}: 3D joints ${J}_1..3 match \`cpmsim kinematics\` at that position (to float32)`, bad.length === 0, bad.join('; '));
  }
}

async function checkInteraction(page, rep) {
  const N = rep.name;
  const last = rep.runs.length - 1;
  const { csv } = rep.runs[last];
  const c = csv.cols;
  const canvas = (await page.evaluateHandle(() => window.cpmsimReport.view3d.canvas)).asElement();

  // Play moves the platform (and the picture); pause stops it. At a quarter of real time, so
  // that on a loaded machine the run does not reach its end (and stop by itself) before the
  // pause is clicked.
  await page.selectOption('[data-control=speed]', '0.25');
  await page.evaluate((i) => {
    const v = window.cpmsimReport.view3d;
    v.selectRun(i);
    v.setSample(0);
  }, last);
  await page.waitForTimeout(100);
  const before = await canvas.screenshot();
  const p0 = await page.evaluate(() => window.cpmsimReport.view3d.platformPosition());
  await page.click('[data-control=play]');
  // Wait for the animation to advance (not a fixed delay: software WebGL on a loaded machine can
  // draw only a few frames a second).
  await page
    .waitForFunction(() => window.cpmsimReport.view3d.state().time > 0.1, null, { timeout: 30000 })
    .catch(() => {});
  const playing = await page.evaluate(() => ({ s: window.cpmsimReport.view3d.state(), p: window.cpmsimReport.view3d.platformPosition() }));
  check(`${N}: play starts the animation (t = ${playing.s.time.toFixed(3)} s)`, playing.s.playing && playing.s.time > 0.1);
  check(`${N}: play moves the platform`, Math.hypot(playing.p[0] - p0[0], playing.p[1] - p0[1], playing.p[2] - p0[2]) > 1e-3);
  const k = playing.s.sample;
  check(`${N}: the moving platform follows the CSV (sample ${k})`, !closeArrays(playing.p, fround([c.x[k], c.y[k], c.z[k]]), 1e-12));
  const after = await canvas.screenshot();
  const moved = differingFraction(before, after);
  check(`${N}: play changes the 3D picture (${(100 * moved).toFixed(2)}% of the pixels)`, moved > 0.002);
  await page.click('[data-control=play]');
  const t1 = await page.evaluate(() => window.cpmsimReport.view3d.state());
  await page.waitForTimeout(300);
  const t2 = await page.evaluate(() => window.cpmsimReport.view3d.state());
  check(`${N}: pause stops the animation`, !t1.playing && t1.time === t2.time);

  // Scrub, speed and run selection through the controls.
  const target = Math.min(2000, csv.rows - 1);
  await page.$eval('[data-control=scrub]', (e, v) => {
    e.value = String(v);
    e.dispatchEvent(new Event('input', { bubbles: true }));
  }, target);
  const scrub = await page.evaluate(() => ({ s: window.cpmsimReport.view3d.state(), p: window.cpmsimReport.view3d.platformPosition() }));
  check(`${N}: the time slider scrubs to sample ${target}`, scrub.s.sample === target && scrub.s.time === c.t[target] &&
    !closeArrays(scrub.p, fround([c.x[target], c.y[target], c.z[target]]), 1e-12));
  await page.selectOption('[data-control=speed]', '2');
  check(`${N}: speed select sets 2x`, (await page.evaluate(() => window.cpmsimReport.view3d.state().speed)) === 2);
  if (rep.runs.length > 1) {
    await page.selectOption('[data-control=run]', '1');
    check(`${N}: run select picks run 1`, (await page.evaluate(() => window.cpmsimReport.view3d.state().run)) === 1);
  }

  // Orbit: dragging the 3D view moves the camera.
  const cam0 = await page.evaluate(() => window.cpmsimReport.view3d.camera());
  const box = await canvas.boundingBox();
  await canvas.scrollIntoViewIfNeeded();
  const b2 = await canvas.boundingBox();
  await page.mouse.move(b2.x + b2.width / 2, b2.y + b2.height / 2);
  await page.mouse.down();
  await page.mouse.move(b2.x + b2.width / 2 + 120, b2.y + b2.height / 2 + 40, { steps: 8 });
  await page.mouse.up();
  const cam1 = await page.evaluate(() => window.cpmsimReport.view3d.camera());
  check(`${N}: dragging the 3D view orbits the camera`, box && Math.hypot(cam1[0] - cam0[0], cam1[1] - cam0[1], cam1[2] - cam0[2]) > 1e-3);

  // Zoom: a drag across a plot narrows its time axis, a double click restores it.
  const id = `position_error/${rep.runs[0].label}`;
  const over = (await page.evaluateHandle((id) => window.cpmsimReport.plots[id].over, id)).asElement();
  await over.scrollIntoViewIfNeeded();
  const ob = await over.boundingBox();
  await page.mouse.move(ob.x + ob.width * 0.3, ob.y + ob.height * 0.5);
  await page.mouse.down();
  await page.mouse.move(ob.x + ob.width * 0.6, ob.y + ob.height * 0.52, { steps: 6 });
  await page.mouse.up();
  const zoomed = await page.evaluate((id) => window.cpmsimReport.plots[id].scales.x, id);
  const tEnd = rep.runs[0].csv.cols.t[rep.runs[0].csv.rows - 1];
  check(`${N}: drag zooms the time axis to [${zoomed.min.toFixed(3)}, ${zoomed.max.toFixed(3)}] s`,
    Math.abs(zoomed.min - 0.3 * tEnd) < 0.05 * tEnd && Math.abs(zoomed.max - 0.6 * tEnd) < 0.05 * tEnd);
  await page.mouse.dblclick(ob.x + ob.width * 0.5, ob.y + ob.height * 0.5);
  const reset = await page.evaluate((id) => window.cpmsimReport.plots[id].scales.x, id);
  check(`${N}: double click resets the zoom`, Math.abs(reset.min) < 1e-9 && Math.abs(reset.max - tEnd) < 1e-9);

  // Log scale: magnitudes of the CSV's errors on a log axis, zeros left out.
  await page.click(`[data-log-toggle="${id}"]`);
  const logPlot = await page.evaluate((id) => {
    const u = window.cpmsimReport.plots[id];
    return { distr: u.scales.y.distr, ex: u.data[2] };
  }, id);
  const c0 = rep.runs[0].csv.cols;
  const wantAbs = fround(c0.e_x).map((v) => (v === 0 ? null : Math.abs(v)));
  check(`${N}: log toggle puts ${id} on a log axis with |e_x| of the CSV`, logPlot.distr === 3 && !sameArrays(logPlot.ex, wantAbs),
    sameArrays(logPlot.ex, wantAbs));
  const logCanvas = (await page.evaluateHandle((id) => window.cpmsimReport.plots[id].ctx.canvas, id)).asElement();
  const s = pixelStats(await logCanvas.screenshot());
  check(`${N}: the log-scale plot renders`, s.other > 0.01 && s.colours >= 8);
}

// The page's decoder on columns coded here from the documented format: both zeros, signs
// changing, jumps across the float32 range, subnormals, NaN (read as null), and a ramp.
async function checkDecoder(page, rep) {
  const N = rep.name;
  const tiny = 2 ** -149;  // smallest float32 subnormal
  const big = 3.4028234663852886e38;  // largest float32
  const values = [0, -0, 1, -1, tiny, -tiny, big, -big, NaN, 0.1, 1e-30, -1e30, 2.5, -0];
  for (let k = 0; k < 50; k++) values.push(0.3 + 1e-3 * k * k);
  const want32 = values.map((v) => (Number.isNaN(v) ? null : Math.fround(v)));
  const want64 = values.map((v) => (Number.isNaN(v) ? null : v));
  const got = await page.evaluate(
    (cols) => cols.map((c) => window.cpmsimReport.decodeColumn(c)),
    [float32Delta2Column(values), float64Column(values)],
  );
  const same = (a, b) => a.length === b.length && a.every((v, k) => Object.is(v, b[k]));
  check(`${N}: the page decodes float32-delta2 columns (zeros with their signs, NaN as null)`, same(got[0], want32),
    `${got[0].slice(0, 14)} vs ${want32.slice(0, 14)}`);
  check(`${N}: the page decodes float64 columns exactly`, same(got[1], want64), `${got[1].slice(0, 14)}`);
  const truncated = float32Delta2Column(values);
  truncated.n += 1;
  const error = await page.evaluate((c) => {
    try {
      window.cpmsimReport.decodeColumn(c);
      return null;
    } catch (e) {
      return e.message;
    }
  }, truncated);
  check(`${N}: a column shorter than its n is an error (${error})`, error && error.includes('ends after'));
}

// The 3D views' axis names lie inside their canvases and clear of every tick label. The label
// rectangles come from the views (projected sprite quads); each axis name's is checked against
// the pixels: hiding that name changes pixels only inside its rectangle.
async function checkLabels3d(page, rep) {
  const N = rep.name;
  for (const [name, key] of [['3D view of the CPM', 'view3d'], ['3D path view', 'pathView']]) {
    const canvas = (await page.evaluateHandle((k) => window.cpmsimReport[k].canvas, key)).asElement();
    await canvas.scrollIntoViewIfNeeded();
    const { labels, width, height } = await page.evaluate((k) => {
      const v = window.cpmsimReport[k];
      return { labels: v.labels(), width: v.canvas.clientWidth, height: v.canvas.clientHeight };
    }, key);
    const axes = labels.map((l, i) => ({ ...l, i })).filter((l) => l.role === 'axis');
    const ticks = labels.filter((l) => l.role === 'tick');
    check(`${N}: ${name} names its three axes and has tick labels (${axes.length}, ${ticks.length})`, axes.length === 3 && ticks.length >= 3);
    for (const a of axes) {
      const r = a.rect;
      check(`${N}: ${name}: "${a.text}" inside the canvas`, r[0] >= 0 && r[1] >= 0 && r[2] <= width && r[3] <= height, r.join(', '));
      const hit = ticks.filter((t) => intersects(r, t.rect)).map((t) => t.text);
      check(`${N}: ${name}: "${a.text}" clear of the tick labels`, hit.length === 0, `overlaps ${hit.join(', ')}`);
      const shown = PNG.sync.read(await canvas.screenshot());
      await page.evaluate(({ k, i }) => window.cpmsimReport[k].setLabelVisible(i, false), { k: key, i: a.i });
      await page.evaluate(() => new Promise((res) => requestAnimationFrame(() => requestAnimationFrame(res))));
      const hidden = PNG.sync.read(await canvas.screenshot());
      await page.evaluate(({ k, i }) => window.cpmsimReport[k].setLabelVisible(i, true), { k: key, i: a.i });
      await page.evaluate(() => new Promise((res) => requestAnimationFrame(() => requestAnimationFrame(res))));
      let n = 0;
      let outside = 0;
      for (let y = 0; y < shown.height; y++) {
        for (let x = 0; x < shown.width; x++) {
          const o = 4 * (y * shown.width + x);
          if (shown.data[o] === hidden.data[o] && shown.data[o + 1] === hidden.data[o + 1] && shown.data[o + 2] === hidden.data[o + 2]) continue;
          n++;
          if (x < r[0] - 1 || x > r[2] + 1 || y < r[1] - 1 || y > r[3] + 1) outside++;
        }
      }
      check(`${N}: ${name}: "${a.text}" is drawn within its rectangle (${n} pixels, ${outside} outside)`, n >= 20 && outside === 0);
    }
  }
}

// Every plot and 3D view fills its panel, and each row of panels fills its section, at several
// window widths (the window resized, not reloaded): where three plots wrap onto two rows, the
// one alone on its row spans the whole row.
async function checkLayout(page, rep) {
  const N = rep.name;
  for (const width of [1440, 1200, 900]) {
    await page.setViewportSize({ width, height: 900 });
    await page.evaluate(() => new Promise((res) => requestAnimationFrame(() => requestAnimationFrame(res))));
    await page.waitForTimeout(150);
    const m = await page.evaluate(() => {
      const R = window.cpmsimReport;
      const panels = Object.entries(R.plots).map(([id, u]) => ({
        id,
        drawn: u.ctx.canvas.getBoundingClientRect().width,
        panel: u.root.closest('.plot-box').clientWidth,
      }));
      for (const [id, v] of [['3D view of the CPM', R.view3d], ['3D path view', R.pathView]]) {
        panels.push({ id, drawn: v.canvas.getBoundingClientRect().width, panel: v.canvas.parentElement.clientWidth });
      }
      const rows = [];
      for (const g of document.querySelectorAll('.grid')) {
        const gr = g.getBoundingClientRect();
        const byTop = new Map();
        for (const c of g.children) {
          const b = c.getBoundingClientRect();
          const key = Math.round(b.top);
          byTop.set(key, [...(byTop.get(key) || []), b]);
        }
        for (const bs of byTop.values()) {
          rows.push({
            section: g.closest('section').id,
            n: bs.length,
            left: Math.min(...bs.map((b) => b.left)) - gr.left,
            right: gr.right - Math.max(...bs.map((b) => b.right)),
          });
        }
      }
      return { panels, rows };
    });
    const bad = m.panels.filter((p) => !(Math.abs(p.drawn - p.panel) <= 2)).map((p) => `${p.id}: ${p.drawn} of ${p.panel} px`);
    check(`${N}: at ${width} px every plot and 3D view fills its panel (${m.panels.length})`, bad.length === 0, bad.join('; '));
    const gaps = m.rows.filter((r) => !(Math.abs(r.left) <= 2 && Math.abs(r.right) <= 2))
      .map((r) => `${r.section}: row of ${r.n}, ${r.left.toFixed(0)} px free left, ${r.right.toFixed(0)} px right`);
    check(`${N}: at ${width} px every row of panels fills its section (${m.rows.length} rows)`, gaps.length === 0, gaps.join('; '));
  }
  await page.setViewportSize({ width: 1440, height: 900 });
}
