// Real-browser check of mmauv HTML reports, in Debian's headless Chromium (never a downloaded
// browser).
//
//   node check_report.mjs [--out SCREENSHOT_DIR] report.html [report.html ...]
//
// For each report: the page loads with no console error, page error or network request; the
// animation advances and draws the hull, pitched by theta, and the moving mass where the data
// put them; the slider moves the cursor of every plot consistently; a click and a drag on a plot
// move the time; the keyboard plays, pauses and steps; on a report with several runs the run
// selector switches the animated run. Screenshots go to SCREENSHOT_DIR (default: screenshots/).
// Ends with "N passed, M failed"; exit status 0 when all passed, 1 otherwise, 2 on bad usage.
import { readFileSync, mkdirSync } from 'node:fs';
import { basename, dirname, join } from 'node:path';
import { inflateSync } from 'node:zlib';
import { launch } from './browser.mjs';

// ------------------------------------------------------------------ PNG decoding (8-bit RGB/RGBA)
function decodePng(buf) {
  if (buf.readUInt32BE(0) !== 0x89504e47) throw new Error('not a PNG');
  let off = 8, width = 0, height = 0, type = 0;
  const idat = [];
  while (off < buf.length) {
    const len = buf.readUInt32BE(off), kind = buf.toString('ascii', off + 4, off + 8);
    const body = buf.subarray(off + 8, off + 8 + len);
    if (kind === 'IHDR') {
      width = body.readUInt32BE(0); height = body.readUInt32BE(4); type = body[9];
      if (body[8] !== 8 || (type !== 2 && type !== 6) || body[12] !== 0) throw new Error('unsupported PNG layout');
    } else if (kind === 'IDAT') idat.push(body);
    else if (kind === 'IEND') break;
    off += 12 + len;
  }
  const bpp = type === 6 ? 4 : 3, stride = width * bpp;
  const raw = inflateSync(Buffer.concat(idat));
  const out = Buffer.alloc(width * height * 4);
  let prev = Buffer.alloc(stride), pos = 0;
  for (let y = 0; y < height; y++) {
    const filter = raw[pos++], line = Buffer.from(raw.subarray(pos, pos + stride));
    pos += stride;
    for (let i = 0; i < stride; i++) {
      const a = i >= bpp ? line[i - bpp] : 0, b = prev[i], c = i >= bpp ? prev[i - bpp] : 0;
      let add = 0;
      if (filter === 1) add = a;
      else if (filter === 2) add = b;
      else if (filter === 3) add = (a + b) >> 1;
      else if (filter === 4) { const p = a + b - c, pa = Math.abs(p - a), pb = Math.abs(p - b), pc = Math.abs(p - c); add = pa <= pb && pa <= pc ? a : pb <= pc ? b : c; }
      line[i] = (line[i] + add) & 255;
    }
    for (let x = 0; x < width; x++) {
      const o = (y * width + x) * 4;
      out[o] = line[x * bpp]; out[o + 1] = line[x * bpp + 1]; out[o + 2] = line[x * bpp + 2];
      out[o + 3] = bpp === 4 ? line[x * bpp + 3] : 255;
    }
    prev = line;
  }
  return { width, height, px: out };
}
const hex = (h) => [1, 3, 5].map((i) => parseInt(h.slice(i, i + 2), 16));
const near = (img, o, rgb, tol) => Math.abs(img.px[o] - rgb[0]) <= tol && Math.abs(img.px[o + 1] - rgb[1]) <= tol && Math.abs(img.px[o + 2] - rgb[2]) <= tol;
function pixelsLike(img, rgb, tol, box) {
  const pts = [];
  const [x0, y0, x1, y1] = box || [0, 0, img.width, img.height];
  for (let y = Math.max(0, y0); y < Math.min(img.height, y1); y++) {
    for (let x = Math.max(0, x0); x < Math.min(img.width, x1); x++) if (near(img, (y * img.width + x) * 4, rgb, tol)) pts.push([x, y]);
  }
  return pts;
}
function moments(pts) {
  let sx = 0, sy = 0;
  for (const [x, y] of pts) { sx += x; sy += y; }
  const mx = sx / pts.length, my = sy / pts.length;
  let xx = 0, yy = 0, xy = 0;
  for (const [x, y] of pts) { xx += (x - mx) ** 2; yy += (y - my) ** 2; xy += (x - mx) * (y - my); }
  return { mx, my, angle: 0.5 * Math.atan2(2 * xy, xx - yy) }; // principal axis, screen coordinates
}
function differingPixels(a, b) {
  if (a.width !== b.width || a.height !== b.height) return Infinity;
  let n = 0;
  for (let o = 0; o < a.px.length; o += 4) if (a.px[o] !== b.px[o] || a.px[o + 1] !== b.px[o + 1] || a.px[o + 2] !== b.px[o + 2]) n++;
  return n;
}

// ------------------------------------------------------------------ the report's own data
function reportData(file) {
  const html = readFileSync(file, 'utf8');
  const m = html.match(/<script type="application\/json" id="mmauv-data">([\s\S]*?)<\/script>/);
  if (!m) throw new Error('no <script type="application/json" id="mmauv-data"> element');
  const external = html.match(/<(script|img|link|iframe)[^>]+(src|href)="(https?:)?\/\/[^"]*"/i) || html.match(/url\(\s*['"]?https?:/i) || html.match(/@import/i);
  if (external) throw new Error('the page refers to an external resource: ' + external[0].slice(0, 80));
  return { data: JSON.parse(m[1]), bytes: Buffer.byteLength(html) };
}
function interp(run, name, t) {
  const T = run.columns.t, a = run.columns[name], n = T.length;
  if (t <= T[0]) return a[0];
  if (t >= T[n - 1]) return a[n - 1];
  let lo = 0, hi = n - 1;
  while (hi - lo > 1) { const m = (lo + hi) >> 1; if (T[m] <= t) lo = m; else hi = m; }
  return a[lo] + (a[hi] - a[lo]) * ((t - T[lo]) / (T[hi] - T[lo]));
}

// ------------------------------------------------------------------ the checks
async function checkReport(file, outDir, results) {
  // mmauv names every report report.html: name it by its folder then (out/paper-nominal/report.html -> paper-nominal)
  let name = basename(file).replace(/\.html?$/, '');
  if (name === 'report') name = basename(dirname(file)) || name;
  const check = (ok, what, detail) => {
    results.push({ ok, what: `${name}: ${what}`, detail });
    console.log(`${ok ? 'ok  ' : 'FAIL'} ${name}: ${what}${!ok && detail ? ' -- ' + detail : ''}`);
    return ok;
  };
  let data, bytes;
  try { ({ data, bytes } = reportData(file)); } catch (e) { check(false, 'the report holds valid embedded data', e.message); return; }
  check(data.format === 'mmauv-report' && ['run', 'campaign', 'compare'].includes(data.kind), `embedded data is an mmauv report (kind ${data.kind}, ${(bytes / 1e6).toFixed(2)} MB)`);
  let browser, page, errors;
  try {
    ({ browser, page, errors } = await launch(file, { width: 1280, height: 800 }));
  } catch (e) {
    check(false, 'the page opens in Chromium and the viewer starts or reports a problem', e.message.split('\n')[0]);
    if (browser) await browser.close();
    return;
  }
  const shot = (suffix) => join(outDir, `${name}-${suffix}.png`);
  try {
    const hook = await page.evaluate(() => !!window.mmauvViewer);
    const errText = await page.evaluate(() => { const e = document.getElementById('error'); return e && !e.hidden ? e.textContent : ''; });
    if (!check(hook && !errText, 'the viewer starts', errText || 'window.mmauvViewer missing')) return;
    await page.screenshot({ path: shot('page') });
    await page.screenshot({ path: shot('full'), fullPage: true });
    if (!data.runs || !data.runs.length) {
      check(errors.length === 0, 'no console errors, page errors or network requests', errors.join('; '));
      return;
    }
    const V = (fn, ...args) => page.evaluate(([fn, args]) => window.mmauvViewer[fn](...args), [fn, args]);
    const scene = page.locator('#scene');
    await scene.scrollIntoViewIfNeeded();
    const grab = async (suffix) => decodePng(await scene.screenshot(suffix ? { path: shot(suffix) } : {}));
    const [t0, t1] = await V('range');
    const span = t1 - t0;

    // 1. play advances the time and the picture
    await V('setFollow', true);
    await V('setSpeed', 100);
    await V('setTime', t0 + 0.30 * span);
    const before = await grab('scene-before-play');
    const tBefore = await V('t'), framesBefore = await V('frames');
    await V('play');
    await page.waitForTimeout(1500);
    await V('pause');
    const tAfter = await V('t'), framesAfter = await V('frames');
    const after = await grab('scene-after-play');
    check(tAfter > tBefore + 1, `play advances t (x100: ${tBefore.toFixed(1)} s -> ${tAfter.toFixed(1)} s)`, `frames ${framesBefore} -> ${framesAfter}`);
    const diff = differingPixels(before, after);
    check(diff > 0.002 * before.width * before.height, `the animation changes the picture (${diff} pixels differ)`);

    // 2. the hull and the mass are drawn where the data put them
    const run = data.runs[await V('run')];
    const L = run.vehicle.length, D = run.vehicle.diameter;
    const hull = hex((await page.evaluate(() => window.mmauvViewer.colors.hull)));
    for (const [mode, frac] of [['whole', 0.2], ['whole', 0.45], ['follow', 0.45], ['follow', 0.7]]) {
      await V('setFollow', mode === 'follow');
      const t = await V('setTime', t0 + frac * span);
      const x = interp(run, 'x', t), y = interp(run, 'y', t), th = interp(run, 'theta', t), s = interp(run, 's', t);
      const v = await V('view');
      const ex = v.width / 2 + (x - v.cx) * v.scale, ey = v.height / 2 - (y - v.cy) * v.scale;
      const hookXY = await V('vehicleXY');
      check(Math.hypot(hookXY.x - ex, hookXY.y - ey) < 1, `${mode} view at t=${t.toFixed(1)}: the view maps the data's (x, y) to the vehicle's place`,
        `expected (${ex.toFixed(1)}, ${ey.toFixed(1)}), viewer (${hookXY.x.toFixed(1)}, ${hookXY.y.toFixed(1)})`);
      if (mode === 'follow') check(Math.hypot(ex - v.width / 2, ey - v.height / 2) < 1, `follow view at t=${t.toFixed(1)}: the vehicle stays centred`);
      const img = await grab(`scene-${mode}-t${Math.round(t)}`);
      const a = (L / 2) * v.scale, b = (D / 2) * v.scale;
      const pts = pixelsLike(img, hull, 6, [Math.floor(ex - a - 2), Math.floor(ey - a - 2), Math.ceil(ex + a + 2), Math.ceil(ey + a + 2)]);
      const area = Math.PI * Math.max(0, a - 2) * Math.max(0, b - 2); // inside the outline
      if (!check(pts.length > 0.35 * area, `${mode} view at t=${t.toFixed(1)}: the hull is drawn (${pts.length} hull pixels, ellipse ${area.toFixed(0)})`)) continue;
      const m = moments(pts);
      check(Math.hypot(m.mx - ex, m.my - ey) < 0.12 * a + 3, `${mode} view at t=${t.toFixed(1)}: the hull is centred on (x, y)`,
        `hull centroid (${m.mx.toFixed(1)}, ${m.my.toFixed(1)}), expected (${ex.toFixed(1)}, ${ey.toFixed(1)})`);
      let dAng = Math.abs(((m.angle - -th) % Math.PI + 1.5 * Math.PI) % Math.PI - Math.PI / 2);
      check(dAng < 0.1, `${mode} view at t=${t.toFixed(1)}: the hull is pitched by theta = ${(th * 180 / Math.PI).toFixed(1)} deg`,
        `hull axis on screen ${(-m.angle * 180 / Math.PI).toFixed(1)} deg`);
      if (mode === 'follow') {
        const mx = ex + s * Math.cos(th) * v.scale, my = ey - s * Math.sin(th) * v.scale;
        const dark = pixelsLike(img, [0, 0, 0], 40, [Math.floor(mx - 9), Math.floor(my - 9), Math.ceil(mx + 10), Math.ceil(my + 10)]);
        const dm = dark.length ? moments(dark) : { mx: NaN, my: NaN };
        check(dark.length > 40 && Math.hypot(dm.mx - mx, dm.my - my) < 2, `follow view at t=${t.toFixed(1)}: the moving mass is drawn at s = ${(s * 100).toFixed(2)} cm`,
          `mass dot centroid (${dm.mx.toFixed(1)}, ${dm.my.toFixed(1)}), expected (${mx.toFixed(1)}, ${my.toFixed(1)}), ${dark.length} pixels`);
      }
    }

    // 3. the slider moves every plot's cursor, consistently with the time
    const nPlots = await V('plotCount');
    const slider = page.locator('#slider');
    await slider.scrollIntoViewIfNeeded();
    const box = await slider.boundingBox();
    let lastX = null;
    for (const frac of [0.25, 0.75]) {
      await page.mouse.click(box.x + frac * box.width, box.y + box.height / 2);
      const t = await V('t');
      const sv = parseFloat(await slider.inputValue());
      check(Math.abs(sv - t) < 1e-6 * span + 1e-9 && Math.abs((t - t0) / span - frac) < 0.05, `a click on the slider at ${frac * 100}% sets t = ${t.toFixed(1)} s`, `slider value ${sv}`);
      const xs = [];
      let consistent = true, drawn = true;
      const why = [];
      for (let i = 0; i < nPlots; i++) {
        const ax = await V('plotAxis', i), cx = await V('cursorX', i);
        xs.push(cx);
        const want = ax.left + ((t - ax.t0) / (ax.t1 - ax.t0)) * (ax.right - ax.left);
        if (!(Math.abs(cx - want) < 1)) { consistent = false; why.push(`plot ${i}: cursor ${cx}, expected ${want.toFixed(1)}`); }
        const img = decodePng(await page.locator('#plots canvas').nth(i).screenshot());
        const col = Math.round(cx), ink = hex(await page.evaluate(() => window.mmauvViewer.colors.cursor));
        let hit = 0, rows = 0;
        for (let y = Math.ceil(ax.top) + 1; y < Math.floor(ax.bottom); y++) {
          rows++;
          let found = false;
          for (const dx of [-1, 0, 1]) if (near(img, (y * img.width + col + dx) * 4, ink, 50)) found = true;
          if (found) hit++;
        }
        if (hit < 0.6 * rows) { drawn = false; why.push(`plot ${i}: cursor colour in ${hit}/${rows} rows at x=${col}`); }
      }
      check(consistent, `the cursor of each of the ${nPlots} plots is at t = ${t.toFixed(1)} s`, why.join('; '));
      check(drawn, 'each plot draws its cursor line there', why.join('; '));
      if (lastX) check(xs.every((x, i) => x > lastX[i] + 10), 'moving the slider right moves every cursor right', `${lastX} -> ${xs}`);
      lastX = xs;
    }
    await page.locator('#plots').screenshot({ path: shot('plots') });

    // 4. a click and a drag on a plot move the time
    for (const i of [0, nPlots - 1]) {
      const canvas = page.locator('#plots canvas').nth(i);
      await canvas.scrollIntoViewIfNeeded();
      const cb = await canvas.boundingBox(), ax = await V('plotAxis', i);
      const at = (f) => [cb.x + ax.left + f * (ax.right - ax.left), cb.y + (ax.top + ax.bottom) / 2];
      const expect = (f) => ax.t0 + f * (ax.t1 - ax.t0), tol = (ax.t1 - ax.t0) / (ax.right - ax.left) * 1.5;
      await page.mouse.click(...at(0.4));
      let t = await V('t');
      check(Math.abs(t - expect(0.4)) < tol, `a click on plot ${i} at 40% of its axis jumps to t = ${t.toFixed(1)} s`, `expected ${expect(0.4).toFixed(2)}`);
      await page.mouse.move(...at(0.2));
      await page.mouse.down();
      await page.mouse.move(...at(0.5), { steps: 5 });
      await page.mouse.move(...at(0.8), { steps: 5 });
      await page.mouse.up();
      t = await V('t');
      check(Math.abs(t - expect(0.8)) < tol, `a drag on plot ${i} to 80% ends at t = ${t.toFixed(1)} s`, `expected ${expect(0.8).toFixed(2)}`);
    }

    // 5. keyboard: space plays and pauses, the arrow steps one sample
    await page.locator('h1').click();
    await V('setSpeed', 1); // real time, so that a short run (a divergence) does not end meanwhile
    await V('setTime', t0 + 0.5 * span);
    await page.keyboard.press('Space');
    const playing = await V('playing');
    await page.waitForTimeout(200);
    await page.keyboard.press('Space');
    const paused = !(await V('playing'));
    check(playing && paused, 'space plays and pauses');
    const tk = await V('t');
    await page.keyboard.press('ArrowRight');
    const tk1 = await V('t');
    const T = run.columns.t, dt = T[1] - T[0];
    check(tk1 > tk && tk1 - tk <= dt * 1.0001 + 1e-9, `the right arrow steps to the next sample (${tk.toFixed(3)} -> ${tk1.toFixed(3)} s)`);

    // 6. the run selector
    const nRuns = await V('runCount');
    if (nRuns > 1) {
      await V('setFollow', false);
      const t = await V('setTime', t0 + 0.5 * span);
      const img0 = await grab('scene-run1');
      await page.selectOption('#run-select', '1');
      const r1 = data.runs[1], v = await V('view'), xy = await V('vehicleXY');
      const ex = v.width / 2 + (interp(r1, 'x', t) - v.cx) * v.scale, ey = v.height / 2 - (interp(r1, 'y', t) - v.cy) * v.scale;
      check(await V('run') === 1, 'the run selector selects the second run');
      check(Math.hypot(xy.x - ex, xy.y - ey) < 1, 'the animation follows the selected run\'s data', `expected (${ex.toFixed(1)}, ${ey.toFixed(1)}), viewer (${xy.x.toFixed(1)}, ${xy.y.toFixed(1)})`);
      const summaryText = await page.locator('#summary').textContent();
      const key = Object.keys(r1.summary).find((k) => typeof r1.summary[k] === 'number' && Math.abs(r1.summary[k]) >= 1e-3 && Math.abs(r1.summary[k]) < 1e6 && r1.summary[k] !== data.runs[0].summary[k]);
      check(!key || summaryText.includes(String(parseFloat(r1.summary[key].toPrecision(6)))), `the summary table shows the selected run's ${key || 'summary'}`);
      const img1 = await grab('scene-run2');
      check(differingPixels(img0, img1) > 0, 'the scene changes with the selected run');
      await page.screenshot({ path: shot('run2-page') });
      await page.selectOption('#run-select', '0');
    } else {
      console.log(`     ${name}: one run, no run selector to check`);
    }
    check(errors.length === 0, 'no console errors, page errors or network requests', errors.join('; '));
  } catch (e) {
    check(false, 'the checks ran to the end', e.stack || String(e));
  } finally {
    await browser.close();
  }
}

const args = process.argv.slice(2);
let outDir = 'screenshots';
const files = [];
for (let i = 0; i < args.length; i++) {
  if (args[i] === '--out') outDir = args[++i];
  else files.push(args[i]);
}
if (!files.length || !outDir) {
  console.error('usage: node check_report.mjs [--out SCREENSHOT_DIR] report.html [report.html ...]');
  process.exit(2);
}
mkdirSync(outDir, { recursive: true });
const results = [];
for (const f of files) await checkReport(f, outDir, results);
const failed = results.filter((r) => !r.ok).length;
console.log(`\nscreenshots in ${outDir}`);
console.log(`${results.length - failed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
