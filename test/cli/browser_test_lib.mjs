// What the report tests in headless chromium share (report_browser_test.mjs,
// workspace_report_browser_test.mjs, design_report_browser_test.mjs): their arguments, the checks and their count, and a report
// opened in a page that records its console errors.
//   const T = await setupBrowserTest('design report test', 'design_report_browser_test.mjs');
//   T.check(name, cond, detail); ...; T.finish();
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { createRequire } from 'node:module';
import { pathToFileURL } from 'node:url';

// Parses --cpmsim BIN --root REPO --web REPO/web [--chromium PATH] (exit 2 when one is missing
// or web/ has no `npm ci`), makes a temporary folder and returns { args, require (web/'s
// packages), launchChromium (web/chromium.mjs), TMP, check, finish }.
export async function setupBrowserTest(name, script) {
  const args = {};
  for (let i = 2; i < process.argv.length; i += 2) args[process.argv[i].replace(/^--/, '')] = process.argv[i + 1];
  for (const k of ['cpmsim', 'root', 'web']) {
    if (!args[k]) {
      console.error(`usage: node ${script} --cpmsim BIN --root REPO --web REPO/web [--chromium PATH]`);
      process.exit(2);
    }
    args[k] = path.resolve(args[k]);
  }
  if (!fs.existsSync(path.join(args.web, 'node_modules', 'playwright-core'))) {
    console.error(`${name}: ${args.web}/node_modules has no playwright-core; run \`npm ci\` in ${args.web} ` +
      '(scripts/build.sh does)');
    process.exit(2);
  }
  const require = createRequire(path.join(args.web, 'package.json'));
  const { launchChromium } = await import(pathToFileURL(path.join(args.web, 'chromium.mjs')).href);
  const TMP = fs.mkdtempSync(path.join(os.tmpdir(), `cpmsim_${script.replace(/\.mjs$/, '')}.`));
  let passed = 0;
  let failed = 0;
  const check = (label, cond, detail) => {
    if (cond) {
      passed++;
      console.log(`ok   ${label}`);
    } else {
      failed++;
      console.log(`FAIL ${label}${detail !== undefined ? `\n       ${detail}` : ''}`);
    }
  };
  // Prints the count and exits: 0 when every check passed (the temporary folder removed), else 1
  // (kept, and said). `extra` failures count as well (a check that could not run).
  const finish = (extra = 0) => {
    const bad = failed + extra;
    if (bad === 0) fs.rmSync(TMP, { recursive: true, force: true });
    else console.log(`outputs kept in ${TMP}`);
    console.log(`${passed} passed, ${bad} failed`);
    process.exit(bad === 0 ? 0 : 1);
  };
  return { args, require, launchChromium, TMP, check, finish };
}

// Opens the report file in a new page of the browser's context (1440 x 900) and waits until it
// has built (window.cpmsimReport.ready, at most 60 s). Returns { page, consoleErrors,
// foreignRequests, ready }: consoleErrors collects the page's console errors and uncaught
// exceptions from the start, foreignRequests the URLs it asked for beyond file:, data: and blob:
// (refused: a self-contained page asks for none).
export async function openReport(browser, file) {
  const page = await browser.context.newPage();
  await page.setViewportSize({ width: 1440, height: 900 });
  const consoleErrors = [];
  const foreignRequests = [];
  page.on('console', (m) => {
    if (m.type() === 'error') consoleErrors.push(m.text());
  });
  page.on('pageerror', (e) => consoleErrors.push(`page error: ${e.message}`));
  await page.route('**/*', (route) => {
    const url = route.request().url();
    if (url.startsWith('file:') || url.startsWith('data:') || url.startsWith('blob:')) return route.continue();
    foreignRequests.push(url);
    return route.abort();
  });
  await page.goto(pathToFileURL(file).href);
  const ready = await page
    .waitForFunction(() => window.cpmsimReport && window.cpmsimReport.ready, null, { timeout: 60000 })
    .then(() => true, () => false);
  return { page, consoleErrors, foreignRequests, ready };
}
