// Development helper: screenshots of a report as a user sees it.
//   node shoot.mjs report.html out-prefix [width height] [t ...]
// Writes out-prefix-page.png (viewport), out-prefix-full.png (whole page) and, for each t given,
// out-prefix-tNNN.png with the animation at that time (follow view) and -whole (whole path).
import { launch } from './browser.mjs';

const [file, prefix, w = '1280', h = '800', ...times] = process.argv.slice(2);
if (!file || !prefix) {
  console.error('usage: node shoot.mjs report.html out-prefix [width height] [t ...]');
  process.exit(2);
}
const { browser, page, errors } = await launch(file, { width: +w, height: +h });
try {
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
