// End-to-end test of the design report (design --report): runs a small search with the CLI, opens
// its page in headless chromium and checks it against the JSON of the same search: one scatter
// per pair of objectives (one per key with a single objective), each with a dot per front member
// placed in the order of the JSON's values and the scenario's design marked, the axes' units and
// senses, the tooltips and the table with the JSON's values, the hover highlighting the member
// everywhere, and the plots drawn (pixels). Never values the page computed about itself.
// Run by ctest as:
//   node design_report_browser_test.mjs --cpmsim <binary> --root <repo root> --web <repo>/web [--chromium PATH]
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { openReport, setupBrowserTest } from './browser_test_lib.mjs';

const { args, require, launchChromium, TMP, check, finish } =
  await setupBrowserTest('design report test', 'design_report_browser_test.mjs');
const { PNG } = require('pngjs');

const UNITS = { workspace_volume: 'm³', peak_force: 'N', min_singularity: '', 'robot.L1': 'm', 'robot.L2': 'm' };
// A value as the page writes it: 6 significant digits, exponent form below 1e-3 and from 1e6.
function sig6(v) {
  const a = Math.abs(v);
  if (v === 0) return '0';
  if (a < 1e-3 || a >= 1e6) return v.toExponential(5);
  return String(Number(v.toPrecision(6)));
}
const withUnit = (name) => (UNITS[name] ? `${name} [${UNITS[name]}]` : name);

// One search: its JSON, its report and the folder of its front's scenarios.
function search(tag, argv) {
  const json = path.join(TMP, `${tag}.json`);
  const report = path.join(TMP, `${tag}.html`);
  const front = path.join(TMP, `${tag}_front`);
  const r = spawnSync(args.cpmsim, ['design', path.join(args.root, 'scenarios', 'paper_circle.toml'), ...argv,
    '--resolution', '0.06', '--threads', '2', '--json', json, '--report', report, '--scenario-out', front], { encoding: 'utf8' });
  check(`${tag}: design --report exits 0 (rc=${r.status})`, r.status === 0, r.stderr);
  const J = fs.existsSync(json) ? JSON.parse(fs.readFileSync(json, 'utf8')) : null;
  return { J, report: fs.existsSync(report) ? report : null, front };
}

// The knee of the JSON's front by the documented rule: each objective normalised over the front
// (0 at its best member, 1 at its worst), the member nearest 0, the lowest index of equals.
function knee(J) {
  const u = (m, o) => {
    const v = J.front.map((f) => f.objectives[o.name]);
    const [best, worst] = o.sense === 'max' ? [Math.max(...v), Math.min(...v)] : [Math.min(...v), Math.max(...v)];
    return best === worst ? 0 : (m.objectives[o.name] - best) / (worst - best);
  };
  const d = J.front.map((m) => Math.hypot(...J.objectives.map((o) => u(m, o))));
  return d.indexOf(Math.min(...d));
}

const three = search('three', ['--vary', 'robot.L1=0.35:0.65', '--vary', 'robot.L2=0.25:0.5',
  '--objectives', 'workspace_volume,peak_force,min_singularity', '--population', '16', '--generations', '4']);
const one = search('one', ['--vary', 'robot.L1=0.35:0.65', '--vary', 'robot.L2=0.25:0.5',
  '--objectives', 'peak_force', '--population', '8', '--generations', '2']);
if (!three.J || !three.report || !one.J || !one.report) {
  console.log('no report written');
  finish(1);
}
// The page beyond its data (the data now hold the chosen design's workspace): the page's own
// script and style, no library inlined (three.js alone is over 600 kB).
const html = fs.readFileSync(three.report, 'utf8');
const size = Buffer.byteLength(html);
const payload = Buffer.byteLength((html.match(/<script type="application\/json" id="cpmsim-data">([\s\S]*?)<\/script>/) || ['', ''])[1]);
check(`the report is self-contained, no library inlined (${size} bytes, ${size - payload} beyond its data)`,
  payload > 0 && size - payload < 300000 && !/<script[^>]+src=|<link[^>]+href=/i.test(html));

let browser;
try {
  browser = await launchChromium(args.chromium);
} catch (err) {
  console.error(`design report test: cannot start chromium: ${err.message}`);
  process.exit(1);
}
const started = Date.now();

// The checks of one page against its search's JSON; `pairs`: the plots expected, [x, y] names.
async function checkPage(tag, J, report, pairs) {
  const { page, consoleErrors, foreignRequests, ready } = await openReport(browser, report);
  check(`${tag}: the page loads and builds`, ready, consoleErrors.join('\n'));
  if (!ready) throw new Error('the page did not build');
  const n = J.front.length;
  const keyOf = (m, name) => (name in m.objectives ? m.objectives[name] : m.design[name]);
  const plots = await page.evaluate(() => window.cpmsimReport.design.plots.map((p) => ({ id: p.id, x: p.x, y: p.y })));
  check(`${tag}: ${pairs.length} plot(s), ${pairs.map((p) => p.join(' x ')).join(', ')}`,
    plots.length === pairs.length && pairs.every(([x, y], i) => plots[i].x === x && plots[i].y === y), JSON.stringify(plots));
  for (const [xName, yName] of pairs) {
    const id = `${xName}|${yName}`;
    const dom = await page.evaluate((id) => {
      const svg = Array.from(document.querySelectorAll('svg[data-plot]')).find((s) => s.getAttribute('data-plot') === id);
      if (!svg) return null;
      const frame = svg.querySelector('rect');
      const dots = Array.from(svg.querySelectorAll('circle[data-member]')).map((c) => ({
        member: Number(c.getAttribute('data-member')), cx: Number(c.getAttribute('cx')), cy: Number(c.getAttribute('cy')),
        title: c.querySelector('title').textContent }));
      const base = svg.querySelector('[data-member="scenario"]');
      const axis = (a) => svg.querySelector(`text[data-axis="${a}"]`).textContent;
      return { dots, baseline: base ? base.querySelector('title').textContent : null, x: axis('x'), y: axis('y'),
        frame: ['x', 'y', 'width', 'height'].map((k) => Number(frame.getAttribute(k))) };
    }, id);
    if (!dom) {
      check(`${tag} ${id}: the plot is there`, false);
      continue;
    }
    check(`${tag} ${id}: one dot per front member (${dom.dots.length} of ${n})`,
      dom.dots.length === n && dom.dots.every((d, i) => d.member === i));
    check(`${tag} ${id}: the scenario's design marked (${J.baseline.feasible ? 'feasible' : 'infeasible'})`,
      (dom.baseline !== null) === J.baseline.feasible);
    // The dots in the order of the JSON's values: x grows to the right, y upwards; inside the frame.
    let order = null;
    for (let i = 0; !order && i < n; i++) {
      for (let j = 0; !order && j < n; j++) {
        const a = J.front[i], b = J.front[j], p = dom.dots[i], q = dom.dots[j];
        if (keyOf(a, xName) < keyOf(b, xName) && !(p.cx < q.cx)) order = `x: member ${i} left of ${j}`;
        if (keyOf(a, yName) < keyOf(b, yName) && !(p.cy > q.cy)) order = `y: member ${i} below ${j}`;
      }
    }
    const [fx, fy, fw, fh] = dom.frame;
    const inside = dom.dots.every((d) => d.cx >= fx && d.cx <= fx + fw && d.cy >= fy && d.cy <= fy + fh);
    check(`${tag} ${id}: the dots in the order of the JSON's values, inside the frame`, !order && inside, order);
    // The axes: the objective's unit and its sense, with the better direction.
    const sense = (name) => (J.objectives.find((o) => o.name === name) || {}).sense;
    const axisOk = (text, name, a) => text.startsWith(withUnit(name)) &&
      (!sense(name) || text.includes(sense(name) === 'max' ? 'maximised' : 'minimised')) &&
      (!sense(name) || text.includes(`better ${{ xmax: '→', xmin: '←', ymax: '↑', ymin: '↓' }[a + sense(name)]}`));
    check(`${tag} ${id}: the axes say their units and senses ('${dom.x}', '${dom.y}')`, axisOk(dom.x, xName, 'x') && axisOk(dom.y, yName, 'y'));
    // The tooltip of each dot: its member's keys and objectives, as the JSON has them.
    let tip = null;
    dom.dots.forEach((d, i) => {
      const m = J.front[i];
      for (const v of J.vary) if (!tip && !d.title.includes(`${v.key} = ${sig6(m.design[v.key])}`)) tip = `${i}: ${d.title}`;
      for (const o of J.objectives) if (!tip && !d.title.includes(`${o.name} = ${sig6(m.objectives[o.name])}`)) tip = `${i}: ${d.title}`;
    });
    check(`${tag} ${id}: each dot's tooltip has its design and objectives`, !tip, tip);
  }
  // The table: a row per member and the scenario's, with the JSON's values.
  const table = await page.evaluate(() => Array.from(document.querySelectorAll('[data-table="design-front"] tbody tr')).map((tr) => ({
    member: tr.getAttribute('data-member'), cells: Array.from(tr.querySelectorAll('td')).slice(1).map((td) => td.textContent) })));
  let bad = table.length === n + 1 ? null : `${table.length} rows`;
  const want = J.front.concat([J.baseline]);
  for (let i = 0; !bad && i < want.length; i++) {
    const m = want[i];
    const cells = J.vary.map((v) => sig6(m.design[v.key])).concat(J.objectives.map((o) => (m.objectives[o.name] == null ? '–' : sig6(m.objectives[o.name]))));
    if (JSON.stringify(cells) !== JSON.stringify(table[i].cells)) bad = `row ${i}: ${table[i].cells} != ${cells}`;
  }
  check(`${tag}: the table has the JSON's ${n} members and the scenario's design, to 6 digits`, !bad, bad);
  const search = await page.evaluate(() => document.querySelector('[data-figure="search"] td').textContent);
  check(`${tag}: the settings say the search (${search})`, search.includes(`${J.population} designs`) &&
    search.includes(`${J.generations} generations`) && search.includes(`seed ${J.seed}`) && search.includes(`${J.evaluations} evaluations`));
  // Pointing at a row highlights its member in every plot.
  const k = String(n - 1);
  const lit = await page.evaluate((k) => {
    document.querySelector(`[data-table="design-front"] tr[data-member="${k}"]`).dispatchEvent(new MouseEvent('mouseenter'));
    const marked = Array.from(document.querySelectorAll('svg[data-plot] [data-member]')).filter((c) => c.getAttribute('stroke-width') === '2.5');
    return { hovered: window.cpmsimReport.design.hovered, marked: marked.map((c) => c.getAttribute('data-member')) };
  }, k);
  check(`${tag}: pointing at row ${k} highlights that member in each plot (${lit.marked.length})`,
    lit.hovered === k && lit.marked.length === pairs.length && lit.marked.every((m) => m === k));
  await page.evaluate((k) => document.querySelector(`[data-table="design-front"] tr[data-member="${k}"]`).dispatchEvent(new MouseEvent('mouseleave')), k);
  // The first plot drawn: blue pixels of the dots, red ones of the scenario's diamond.
  const svg = (await page.$$('svg[data-plot]'))[0];
  await svg.scrollIntoViewIfNeeded();
  const img = PNG.sync.read(await svg.screenshot());
  let blue = 0, red = 0;
  for (let i = 0; i < img.data.length; i += 4) {
    const [r, g, b] = [img.data[i], img.data[i + 1], img.data[i + 2]];
    if (b > r + 60 && b > g + 40) blue++;
    if (r > b + 60 && r > g + 60) red++;
  }
  check(`${tag}: the first plot is drawn (${blue} blue, ${red} red pixels)`, blue > 30 && (red > 30) === J.baseline.feasible);
  check(`${tag}: no console errors`, consoleErrors.length === 0, consoleErrors.join('\n'));
  check(`${tag}: the page asks for nothing beyond its file`, foreignRequests.length === 0, foreignRequests.join('\n'));
  await page.close();
}

// The chosen member's workspace section against an independent run: `cpmsim workspace --csv` on
// the member's written scenario at the search's grid. The section is there and names the knee
// (computed here from the JSON) with its keys; each slice draws as many usable cubes as the CSV
// has in that plane, the coloured pixels are their area, and the task path is drawn.
async function checkWorkspace(tag, J, report, front) {
  const k = knee(J);
  const label = `front_${String(k).padStart(3, '0')}`;
  const csvFile = path.join(TMP, `${tag}_chosen.csv`);
  const wsJson = path.join(TMP, `${tag}_chosen.json`);
  const r = spawnSync(args.cpmsim, ['workspace', path.join(front, `${label}.toml`), '--resolution', String(J.resolution),
    '--refine', String(J.refine), '--csv', csvFile, '--json', wsJson], { encoding: 'utf8' });
  check(`${tag}: cpmsim workspace on ${label}.toml exits 0 (rc=${r.status})`, r.status === 0, r.stderr);
  const W = JSON.parse(fs.readFileSync(wsJson, 'utf8'));
  const rows = fs.readFileSync(csvFile, 'utf8').trim().split('\n').slice(1).map((l) => l.split(',').map(Number));
  const h = W.resolution;
  const { page, consoleErrors, ready } = await openReport(browser, report);
  check(`${tag}: the page with the chosen workspace loads`, ready, consoleErrors.join('\n'));
  const sec = await page.evaluate(() => {
    const s = document.getElementById('design-workspace');
    const c = document.querySelector('#design-workspace [data-chosen]');
    const ws = window.cpmsimReport.design.workspace;
    return s && c && ws ? { title: s.querySelector('h2').textContent, chosen: c.getAttribute('data-chosen'), text: c.textContent,
      member: ws.member, n: ws.points.n, volume: document.querySelector('#design-workspace [data-figure="volume"] td').textContent,
      rings: Array.from(document.querySelectorAll('svg[data-plot] circle[data-chosen]')).map((e) => e.getAttribute('data-chosen')) } : null;
  });
  check(`${tag}: the workspace section is there`, sec !== null);
  if (!sec) return;
  const m = J.front[k];
  const named = sec.title.includes(label) && sec.chosen === String(k) && sec.member === k && sec.text.includes(label) &&
    J.vary.every((v) => sec.text.includes(`${v.key} = ${sig6(m.design[v.key])}`));
  check(`${tag}: it names the knee ${label} and its design keys ('${sec.text}')`, named);
  check(`${tag}: the knee is ringed in every plot (${sec.rings.length})`, sec.rings.length === J.objectives.length * (J.objectives.length - 1) / 2 &&
    sec.rings.every((x) => x === String(k)));
  check(`${tag}: ${sec.n} usable points, the CSV's ${rows.length}`, sec.n === rows.length && rows.length === W.usable_points);
  check(`${tag}: the section's volume is workspace's (${sec.volume})`, sec.volume.includes(sig6(W.volume)));
  const planes = [{ id: 'xy', w: 2 }, { id: 'yz', w: 0 }, { id: 'zx', w: 1 }];
  let bad = null;
  for (const p of planes) {
    const counts = new Array(W.cells[p.w]).fill(0);
    for (const row of rows) counts[Math.round((row[p.w] - W.box.min[p.w]) / h - 0.5)]++;
    for (const i of new Set([0, Math.floor(W.cells[p.w] / 2), counts.indexOf(Math.max(...counts))])) {
      const sl = await page.evaluate(({ id, i }) => window.cpmsimReport.design.workspace.setSlice(id, i), { id: p.id, i });
      if (!bad && sl.cells !== counts[i]) bad = `${p.id} ${i}: ${sl.cells} cubes drawn, the CSV has ${counts[i]}`;
    }
  }
  check(`${tag}: every slice tried draws the CSV's usable cubes of its plane`, !bad, bad);
  // The task path on the slice through it, and the coloured pixels of a slice without it.
  const zi = Math.round((0.3 - W.box.min[2]) / h - 0.5);
  const withPath = await page.evaluate((i) => window.cpmsimReport.design.workspace.setSlice('xy', i), zi);
  check(`${tag}: the task path drawn on the slice (${withPath.pathPoints} of the 400 samples both commands take)`, withPath.pathPoints === 400);
  await page.evaluate(() => window.cpmsimReport.design.workspace.setPathShown(false));
  const sl = await page.evaluate(() => window.cpmsimReport.design.workspace.slice());
  const canvas = (await page.evaluateHandle(() => window.cpmsimReport.design.workspace.sliceCanvas)).asElement();
  await canvas.scrollIntoViewIfNeeded();
  const img = PNG.sync.read(await canvas.screenshot());
  const sx = img.width / sl.width;
  const [l, t, rr, b] = sl.plot.map((v) => Math.round(v * sx));
  const greys = [[0xe5, 0xe7, 0xeb], [0xff, 0xff, 0xff], [0x6b, 0x72, 0x80]];
  let coloured = 0;
  for (let y = t + 1; y < b - 1; y++) {
    for (let x = l + 1; x < rr - 1; x++) {
      const o = 4 * (y * img.width + x);
      if (!greys.some((g) => Math.hypot(img.data[o] - g[0], img.data[o + 1] - g[1], img.data[o + 2] - g[2]) < 10)) coloured++;
    }
  }
  const area = sl.cells * (sl.cellPx * sx) ** 2;
  check(`${tag}: the slice's coloured pixels are its ${sl.cells} cubes' area (${coloured} of ${area.toFixed(0)})`,
    sl.cells > 0 && Math.abs(coloured - area) <= 0.05 * area);
  check(`${tag}: no console errors with the workspace`, consoleErrors.length === 0, consoleErrors.join('\n'));
  await page.close();
}

try {
  await checkWorkspace('three objectives', three.J, three.report, three.front);
  await checkPage('three objectives', three.J, three.report,
    [['workspace_volume', 'peak_force'], ['workspace_volume', 'min_singularity'], ['peak_force', 'min_singularity']]);
  await checkPage('one objective', one.J, one.report, [['robot.L1', 'peak_force'], ['robot.L2', 'peak_force']]);
} catch (err) {
  check('the checks ran to the end', false, err.stack);
} finally {
  await browser.close();
}
console.log(`browser checks took ${((Date.now() - started) / 1000).toFixed(1)} s`);
finish();
