// Launches Debian's chromium headless through playwright-core (no browser download), with
// WebGL on SwiftShader so that the report's 3D views render without a GPU. Shared by the
// report test (test/cli/report_browser_test.mjs) and the screenshot script (web/screenshot.mjs).
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { createRequire } from 'node:module';

const require = createRequire(import.meta.url);
const { chromium } = require('playwright-core');

export const DEFAULT_CHROMIUM = '/usr/bin/chromium';

// Returns { context, close }: a browser context on a new empty profile folder (which close()
// removes).
export async function launchChromium(executablePath = process.env.CPMSIM_CHROMIUM || DEFAULT_CHROMIUM) {
  if (!fs.existsSync(executablePath)) {
    throw new Error(`chromium not found at ${executablePath}; install it with ` +
      '`apt-get install chromium` (scripts/install-deps.sh with CPMSIM_WITH_BROWSER=1 does)');
  }
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'cpmsim-chromium-'));
  let context;
  try {
    context = await chromium.launchPersistentContext(profile, {
      executablePath,
      headless: true,
      args: [
        '--headless',
        '--no-sandbox',
        '--disable-gpu',
        '--use-angle=swiftshader',
        '--enable-unsafe-swiftshader',
        '--disable-quic',
        '--no-first-run',
        '--disable-background-networking',
        '--disable-component-update',
        '--disable-sync',
      ],
      viewport: { width: 1440, height: 900 },
    });
  } catch (err) {
    fs.rmSync(profile, { recursive: true, force: true });
    throw err;
  }
  const close = async () => {
    await context.close();
    fs.rmSync(profile, { recursive: true, force: true });
  };
  return { context, close };
}
