// Screenshot of an HTML report for the README: the top of the page (heading, metrics, the
// comparison of the runs' errors and the 3D view at t = 1 s of the first run) at a laptop's width.
//   node web/screenshot.mjs REPORT.html OUT.png
import path from 'node:path';
import { pathToFileURL } from 'node:url';
import { launchChromium } from './chromium.mjs';

const [report, out] = process.argv.slice(2);
if (!report || !out) {
  console.error('usage: node web/screenshot.mjs REPORT.html OUT.png');
  process.exit(2);
}
const { context, close } = await launchChromium();
try {
  const page = await context.newPage();
  await page.setViewportSize({ width: 1440, height: 900 });
  const errors = [];
  page.on('console', (m) => m.type() === 'error' && errors.push(m.text()));
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(pathToFileURL(path.resolve(report)).href);
  await page.waitForFunction(() => window.cpmsimReport && window.cpmsimReport.ready, null, { timeout: 60000 });
  await page.evaluate(() => {
    const v = window.cpmsimReport.view3d;
    v.selectRun(0);
    v.setSample(v.state().sample + 1000);
  });
  await page.waitForTimeout(300);
  if (errors.length) throw new Error(`the report logged errors:\n${errors.join('\n')}`);
  const bottom = await page.evaluate(() => {
    const s = document.getElementById('cpm');
    return Math.ceil(s.getBoundingClientRect().bottom + window.scrollY + 12);
  });
  await page.screenshot({ path: out, fullPage: true, clip: { x: 0, y: 0, width: 1440, height: bottom } });
  console.log(`wrote ${out} (1440 x ${bottom})`);
} finally {
  await close();
}
