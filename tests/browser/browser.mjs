// Shared by check_report.mjs and shoot.mjs: Debian's Chromium, headless, never a downloaded
// browser, with the background-networking features off (this CI has no network).
import { chromium } from 'playwright-core';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';

export const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';

export async function launch(file, viewport = { width: 1280, height: 800 }) {
  const profile = mkdtempSync(join(tmpdir(), 'mmauv-chromium-'));
  // a fresh profile folder (Playwright passes it as --user-data-dir)
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM,
    headless: true,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
    viewport,
    deviceScaleFactor: 1,
  });
  const browser = {
    close: async () => { await context.close(); rmSync(profile, { recursive: true, force: true }); },
  };
  const page = context.pages()[0] || await context.newPage();
  const errors = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(`console error: ${m.text()}`); });
  page.on('pageerror', (e) => errors.push(`page error: ${e.message}`));
  page.on('requestfailed', (r) => errors.push(`request failed: ${r.url()}`));
  page.on('request', (r) => { if (!r.url().startsWith('file:') && !r.url().startsWith('data:')) errors.push(`network request: ${r.url()}`); });
  try {
    await page.goto(pathToFileURL(resolve(file)).href, { waitUntil: 'load' });
    await page.waitForFunction(() => window.mmauvViewer || document.getElementById('error')?.hidden === false, null, { timeout: 15000 });
  } catch (e) {
    await browser.close();
    throw new Error(`${e.message.split('\n')[0]}${errors.length ? ' (' + errors.join('; ') + ')' : ''}`);
  }
  return { browser, page, errors };
}
