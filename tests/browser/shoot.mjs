// Screenshots of a report as a user sees it.
//   node shoot.mjs report.html out-prefix [width height] [--at T] [t ...]
// Writes out-prefix-page.png (viewport), out-prefix-full.png (whole page) and, for each t given,
// out-prefix-tNNN.png with the animation at that time (follow view) and -whole (whole path).
// With --at T the page screenshots show the run at time T (the README's still is made so).
import { launch } from './browser.mjs';

const args = process.argv.slice(2);
let at = null;
const i = args.indexOf('--at');
if (i >= 0) { at = +args[i + 1]; args.splice(i, 2); }
const [file, prefix, w = '1280', h = '800', ...times] = args;
if (!file || !prefix || (at !== null && !Number.isFinite(at))) {
  console.error('usage: node shoot.mjs report.html out-prefix [width height] [--at T] [t ...]');
  process.exit(2);
}
const { browser, page, errors } = await launch(file, { width: +w, height: +h });
try {
  if (at !== null) {
    await page.evaluate((t) => { window.mmauvViewer.setFollow(true); window.mmauvViewer.setTime(t); }, at);
  }
  await page.screenshot({ path: `${prefix}-page.png` });
  await page.screenshot({ path: `${prefix}-full.png`, fullPage: true });
  for (const t of times) {
    await page.evaluate((t) => { window.mmauvViewer.setFollow(true); window.mmauvViewer.setTime(t); }, +t);
    await page.locator('#player').screenshot({ path: `${prefix}-t${t}.png` });
    await page.evaluate(() => window.mmauvViewer.setFollow(false));
    await page.locator('#player').screenshot({ path: `${prefix}-t${t}-whole.png` });
  }
} finally {
  await browser.close();
}
if (errors.length) {
  console.error(errors.join('\n'));
  process.exit(1);
}
