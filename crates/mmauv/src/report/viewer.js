// mmauv report viewer.
//
// Hand-written on purpose, with no library: the page must work offline from one file, so any
// dependency would have to be inlined into every report and kept up to date. Plain DOM and
// 2D canvas only. Reads the JSON object in <script id="mmauv-data"> (format: FORMAT.md) and
// shows tables, static images, an animation of the vehicle and plots synchronised with it.
// Must not contain a closing script tag. Test hook: window.mmauvViewer (see the end).
(function () {
  'use strict';

  const C = { blue: '#0072B2', orange: '#E69F00', green: '#009E73', verm: '#D55E00',
    purple: '#CC79A7', sky: '#56B4E9', grey: '#6E6E6E', ink: '#1d2329', black: '#000000' };
  const RUN_COLORS = [C.blue, C.verm, C.green, C.purple, C.orange, C.sky, C.grey];
  const HULL_FILL = '#cfdbe6';
  const HULL_EDGE = '#2f4256';
  const REQUIRED = ['t', 'x', 'y', 'theta', 's', 'F', 'x_d', 'y_d'];
  const TOUCH_TOL = 0.005;       // |s| >= (1 - TOUCH_TOL) l/2 counts as touching an end
  const FOLLOW_SPAN = 2.4;       // the follow view is this many hull lengths wide
  const ARROW_FRACTION = 0.5;    // the run's max F is drawn this fraction of the hull length
  const FLASH_WALL = 0.35;       // an end-stop contact flashes this long (wall-clock seconds)
  const FLASH_MAX_RUN = 2.0;     // ... but at most this long in run time (fast playback)
  const DEG = 180 / Math.PI;

  const $ = (id) => document.getElementById(id);
  const el = (tag, attrs, text) => {
    const e = document.createElement(tag);
    for (const k in attrs || {}) e.setAttribute(k, attrs[k]);
    if (text !== undefined) e.textContent = text;
    return e;
  };
  function fail(msg) { const e = $('error'); e.textContent = msg; e.hidden = false; }

  // ---------------------------------------------------------------- numbers
  function fmt(v, sig) {
    if (v === null || v === undefined) return '\u2013';
    if (typeof v !== 'number') return String(v);
    if (!isFinite(v)) return String(v);
    if (Number.isInteger(v) && Math.abs(v) < 1e9) return String(v);
    const a = Math.abs(v);
    if (a !== 0 && (a < 1e-3 || a >= 1e6)) return v.toExponential((sig || 4) - 1);
    return String(parseFloat(v.toPrecision(sig || 4)));
  }
  const fixed = (v, d) => (isFinite(v) ? (Math.abs(v) < 0.5 * Math.pow(10, -d) ? 0 : v).toFixed(d) : '\u2013');
  function niceStep(x) {
    const e = Math.pow(10, Math.floor(Math.log10(x)));
    const f = x / e;
    return (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * e;
  }
  function ticks(lo, hi, n) {
    if (!(hi > lo) || !(n > 0)) return { step: 1, out: [], dec: 0 };
    const step = niceStep((hi - lo) / n);
    const out = [];
    for (let v = Math.ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step) {
      out.push(Math.abs(v) < step * 1e-9 ? 0 : v);
    }
    return { step, out, dec: Math.max(0, -Math.floor(Math.log10(step) + 1e-9)) };
  }

  // ---------------------------------------------------------------- data
  $('error').hidden = true;
  let data;
  try {
    data = JSON.parse($('mmauv-data').textContent);
  } catch (e) {
    fail('This page holds no report data: ' + e.message);
    return;
  }
  if (!data || data.format !== 'mmauv-report') {
    fail('The embedded data is not an mmauv report (format must be "mmauv-report").');
    return;
  }

  function prepare(raw, index) {
    const c = raw.columns || {};
    for (const k of REQUIRED) {
      if (!Array.isArray(c[k])) throw new Error('run "' + raw.id + '" lacks the column ' + k);
    }
    const n = c.t.length;
    const col = {};
    for (const k in c) {
      if (c[k].length !== n) throw new Error('run "' + raw.id + '": column ' + k + ' has ' + c[k].length + ' rows, t has ' + n);
      col[k] = Float64Array.from(c[k], (v) => (v === null ? NaN : v));
      if (!REQUIRED.includes(k) && !col[k].some(isFinite)) delete col[k]; // an all-empty column
    }
    if (!col.ex) col.ex = col.x.map((v, i) => v - col.x_d[i]);
    if (!col.ey) col.ey = col.y.map((v, i) => v - col.y_d[i]);
    const veh = raw.vehicle || {};
    const r = {
      raw, index, n, col, color: RUN_COLORS[index % RUN_COLORS.length],
      L: veh.length > 0 ? veh.length : 2.0, D: veh.diameter > 0 ? veh.diameter : 0.4,
      slot: veh.slot_length > 0 ? veh.slot_length : 0.2,
      t0: col.t[0], t1: col.t[n - 1],
    };
    r.half = r.slot / 2;
    // touching an end at each sample: +1 upper, -1 lower, 0 free
    r.touch = new Int8Array(n);
    for (let k = 0; k < n; k++) {
      const a = col.at_stop ? col.at_stop[k] : 0;
      const s = col.s[k];
      r.touch[k] = a > 0 ? 1 : a < 0 ? -1 : Math.abs(s) >= r.half * (1 - TOUCH_TOL) ? Math.sign(s) : 0;
    }
    r.exact = !!col.contacts;
    if (!r.exact) {
      col.contacts = new Float64Array(n);
      let count = 0;
      for (let k = 0; k < n; k++) {
        if (r.touch[k] && (k === 0 || r.touch[k - 1] !== r.touch[k])) count++;
        col.contacts[k] = count;
      }
    }
    r.hitT = new Float64Array(n);     // time of the last contact at or before sample k
    r.hitEnd = new Int8Array(n);      // its end (+1 / -1)
    let lt = -Infinity, le = 0;
    for (let k = 0; k < n; k++) {
      if (col.contacts[k] > (k ? col.contacts[k - 1] : 0)) { lt = col.t[k]; le = r.touch[k] || Math.sign(col.s[k]) || 1; }
      r.hitT[k] = lt; r.hitEnd[k] = le;
    }
    r.maxF = 0;
    const b = [Infinity, Infinity, -Infinity, -Infinity];
    for (let k = 0; k < n; k++) {
      if (col.F[k] > r.maxF) r.maxF = col.F[k];
      for (const [px, py] of [[col.x[k], col.y[k]], [col.x_d[k], col.y_d[k]]]) {
        if (isFinite(px) && isFinite(py)) {
          b[0] = Math.min(b[0], px); b[1] = Math.min(b[1], py); b[2] = Math.max(b[2], px); b[3] = Math.max(b[3], py);
        }
      }
    }
    r.bounds = b;
    return r;
  }

  let runs;
  try {
    runs = (data.runs || []).map(prepare);
  } catch (e) {
    fail('The report data is malformed: ' + e.message);
    return;
  }
  const overlay = data.overlay !== undefined ? !!data.overlay : data.kind === 'compare';

  // sample k at or before t and the fraction to the next one
  function locate(r, t) {
    const T = r.col.t;
    if (!(t > T[0])) return [0, 0];
    if (t >= T[r.n - 1]) return [r.n - 1, 0];
    let lo = 0, hi = r.n - 1;
    while (hi - lo > 1) { const m = (lo + hi) >> 1; if (T[m] <= t) lo = m; else hi = m; }
    return [lo, (t - T[lo]) / (T[hi] - T[lo])];
  }
  function value(r, name, k, f) {
    const a = r.col[name];
    if (!a) return NaN;
    return f > 0 && k + 1 < r.n ? a[k] + (a[k + 1] - a[k]) * f : a[k];
  }
  function stateAt(r, t) {
    const [k, f] = locate(r, t);
    const st = { k, f, t: Math.min(Math.max(t, r.t0), r.t1) };
    for (const name of ['x', 'y', 'theta', 's', 'F', 'x_d', 'y_d', 'ex', 'ey', 's_c', 'u']) st[name] = value(r, name, k, f);
    st.touch = r.touch[k];
    st.contacts = r.col.contacts[k];
    st.hitT = r.hitT[k];
    st.hitEnd = r.hitEnd[k];
    return st;
  }

  // ---------------------------------------------------------------- page text, tables, images
  $('title').textContent = data.title || 'mmauv report';
  $('subtitle').textContent = data.subtitle || '';
  document.title = (data.title || 'mmauv report') + ' \u2013 mmauv';
  $('meta').textContent = [data.kind ? 'report: ' + data.kind : '', data.generator ? 'made by ' + data.generator : '',
    runs.length ? runs.length + (runs.length > 1 ? ' runs' : ' run') : ''].filter(Boolean).join(' \u00b7 ');

  function table(columns, rows) {
    const tb = el('table');
    if (columns && columns.length) {
      const tr = el('tr');
      for (const c of columns) {
        const th = tr.appendChild(el('th', { scope: 'col' }, c));
        const q = overlay && runs.find((r) => r.raw.label === c); // a run's column: its colour
        if (q) th.prepend(el('i', { class: 'swatch', style: 'background:' + q.color }));
      }
      tb.appendChild(el('thead')).appendChild(tr);
    }
    const body = tb.appendChild(el('tbody'));
    for (const row of rows || []) {
      const tr = body.appendChild(el('tr'));
      row.forEach((v, i) => tr.appendChild(el(i === 0 ? 'th' : 'td', i === 0 ? { scope: 'row' } : {}, fmt(v, 5))));
    }
    return tb;
  }
  const tables = data.tables || [];
  const images = data.images || [];
  if (tables.length || images.length) {
    $('overview').hidden = false;
    $('overview-tables').hidden = !tables.length;
    $('overview-images').hidden = !images.length;
    if (data.kind === 'compare') {
      $('overview-tables').querySelector('summary').textContent = 'Comparison tables';
      $('overview-images').querySelector('summary').textContent = 'Plots of the comparison';
    }
    for (const t of tables) {
      let fig;
      if (t.collapsed) {
        fig = $('tables').appendChild(el('details', { class: 'wide' }));
        fig.appendChild(el('summary', {}, (t.title || 'table') + ' (' + (t.rows || []).length + ' rows)'));
      } else {
        fig = $('tables').appendChild(el('figure'));
        fig.appendChild(el('figcaption', {}, t.title || ''));
      }
      fig.appendChild(table(t.columns, t.rows));
      if (t.note) fig.appendChild(el('p', { class: 'tnote' }, t.note));
    }
    for (const im of images) {
      const fig = $('images').appendChild(el('figure'));
      const img = fig.appendChild(el('img', { src: im.src, alt: im.alt || im.title || 'plot', tabindex: '0' }));
      fig.appendChild(el('figcaption', {}, (im.title || '') + ' (click to enlarge)'));
      const open = () => { $('zoom-img').src = im.src; $('zoom-img').alt = img.alt; $('zoom').showModal(); };
      img.addEventListener('click', open);
      img.addEventListener('keydown', (e) => { if (e.key === 'Enter') open(); });
    }
  }
  if (!runs.length) { // a campaign that kept no run: tables and images only
    window.mmauvViewer = { runCount: () => 0, plotCount: () => 0 };
    return;
  }

  // ---------------------------------------------------------------- state
  const S = { run: 0, t: runs[0].t0, playing: false, speed: 10, follow: true, others: true,
    window: 0, last: 0, frames: 0, drag: null, view: null };
  const cur = () => runs[S.run];

  // ---------------------------------------------------------------- the scene
  const scene = $('scene');
  let dpr = window.devicePixelRatio || 1;

  function sizeCanvas(cv, w, h) {
    dpr = window.devicePixelRatio || 1;
    cv.style.height = h + 'px';
    const W = Math.round(w * dpr), H = Math.round(h * dpr);
    if (cv.width !== W || cv.height !== H) { cv.width = W; cv.height = H; }
  }

  function shownRuns() { return overlay && S.others ? runs : [cur()]; }

  function makeView(W, H, st) {
    const r = cur();
    let cx, cy, k;
    if (S.follow) {
      cx = st.x; cy = st.y; k = W / (FOLLOW_SPAN * r.L);
    } else {
      const b = [Infinity, Infinity, -Infinity, -Infinity];
      for (const q of shownRuns()) {
        b[0] = Math.min(b[0], q.bounds[0]); b[1] = Math.min(b[1], q.bounds[1]);
        b[2] = Math.max(b[2], q.bounds[2]); b[3] = Math.max(b[3], q.bounds[3]);
      }
      const pad = 0.6 * r.L;
      const bw = b[2] - b[0] + 2 * pad, bh = b[3] - b[1] + 2 * pad;
      k = Math.min(W / bw, (H - 40) / bh);
      cx = (b[0] + b[2]) / 2; cy = (b[1] + b[3]) / 2 - 20 / k; // leave room for the slot gauge
    }
    return { cx, cy, k, W, H, X: (x) => W / 2 + (x - cx) * k, Y: (y) => H / 2 - (y - cy) * k };
  }

  function polyline(ctx, V, xs, ys, k0, k1, endX, endY) {
    ctx.beginPath();
    let pen = false;
    for (let k = k0; k <= k1; k++) {
      const x = xs[k], y = ys[k];
      if (!(isFinite(x) && isFinite(y))) { pen = false; continue; }
      if (pen) ctx.lineTo(V.X(x), V.Y(y)); else { ctx.moveTo(V.X(x), V.Y(y)); pen = true; }
    }
    if (pen && endX !== undefined && isFinite(endX)) ctx.lineTo(V.X(endX), V.Y(endY));
    ctx.stroke();
  }

  function drawGrid(ctx, V) {
    const x0 = V.cx - V.W / 2 / V.k, x1 = V.cx + V.W / 2 / V.k;
    const y0 = V.cy - V.H / 2 / V.k, y1 = V.cy + V.H / 2 / V.k;
    const tx = ticks(x0, x1, Math.max(2, V.W / 90)), ty = ticks(y0, y1, Math.max(2, V.H / 90));
    const step = Math.max(tx.step, ty.step);
    const gx = ticks(x0, x1, (x1 - x0) / step), gy = ticks(y0, y1, (y1 - y0) / step);
    ctx.strokeStyle = '#e1e7ed'; ctx.lineWidth = 1;
    ctx.beginPath();
    for (const v of gx.out) { const p = Math.round(V.X(v)) + 0.5; ctx.moveTo(p, 0); ctx.lineTo(p, V.H); }
    for (const v of gy.out) { const p = Math.round(V.Y(v)) + 0.5; ctx.moveTo(0, p); ctx.lineTo(V.W, p); }
    ctx.stroke();
    // tick labels on a light strip along the bottom and the left edge
    ctx.fillStyle = 'rgba(246,249,251,0.9)'; ctx.fillRect(0, V.H - 15, V.W, 15); ctx.fillRect(0, 0, 30, V.H - 15);
    ctx.fillStyle = '#66717c'; ctx.font = '10px system-ui, sans-serif';
    ctx.textAlign = 'center'; ctx.textBaseline = 'bottom';
    for (const v of gx.out) if (V.X(v) > 40 && V.X(v) < V.W - 50) ctx.fillText(v.toFixed(gx.dec), V.X(v), V.H - 2);
    ctx.textAlign = 'left'; ctx.textBaseline = 'middle';
    for (const v of gy.out) if (V.Y(v) > 86 && V.Y(v) < V.H - 24) ctx.fillText(v.toFixed(gy.dec), 3, V.Y(v));
    ctx.font = 'bold 10px system-ui, sans-serif';
    ctx.textAlign = 'right'; ctx.textBaseline = 'bottom';
    ctx.fillText('x [m] \u2192', V.W - 4, V.H - 2);
    ctx.textAlign = 'left'; ctx.textBaseline = 'top';
    ctx.fillText('y [m]', 2, 56); ctx.fillText('\u2191 up', 2, 67);
  }

  function arrow(ctx, x0, y0, x1, y1, head) {
    const a = Math.atan2(y1 - y0, x1 - x0);
    ctx.beginPath(); ctx.moveTo(x0, y0); ctx.lineTo(x1 - head * 0.6 * Math.cos(a), y1 - head * 0.6 * Math.sin(a)); ctx.stroke();
    ctx.beginPath(); ctx.moveTo(x1, y1);
    ctx.lineTo(x1 - head * Math.cos(a - 0.4), y1 - head * Math.sin(a - 0.4));
    ctx.lineTo(x1 - head * Math.cos(a + 0.4), y1 - head * Math.sin(a + 0.4));
    ctx.closePath(); ctx.fill();
  }

  function flashing(r, st) {
    const hot = st.touch !== 0;
    const recent = S.t - st.hitT < Math.min(FLASH_MAX_RUN, FLASH_WALL * (S.playing ? S.speed : 1));
    return hot ? st.touch : recent ? st.hitEnd : 0;
  }

  function drawVehicle(ctx, r, st, V, ghost) {
    const a = (r.L / 2) * V.k, b = (r.D / 2) * V.k, h = r.half * V.k;
    ctx.save();
    ctx.translate(V.X(st.x), V.Y(st.y));
    ctx.rotate(-st.theta);                 // theta counter-clockwise, nose up; screen y is down
    if (ghost) {
      ctx.setLineDash([5, 3]); ctx.strokeStyle = r.color; ctx.lineWidth = 1.5;
      ctx.globalAlpha = 0.9;
      ctx.beginPath(); ctx.ellipse(0, 0, a, b, 0, 0, 2 * Math.PI); ctx.stroke();
      ctx.setLineDash([]);
      ctx.fillStyle = r.color;
      ctx.beginPath(); ctx.arc(st.s * V.k, 0, 3.5, 0, 2 * Math.PI); ctx.fill();
      ctx.restore();
      return;
    }
    // tail fins (side view), propeller and hull
    ctx.fillStyle = '#9fb3c6'; ctx.strokeStyle = HULL_EDGE; ctx.lineWidth = 1;
    for (const sgn of [-1, 1]) {
      ctx.beginPath();
      ctx.moveTo(-0.70 * a, sgn * 0.62 * b); ctx.lineTo(-0.97 * a, sgn * 1.45 * b);
      ctx.lineTo(-1.02 * a, sgn * 1.45 * b); ctx.lineTo(-0.96 * a, sgn * 0.2 * b);
      ctx.closePath(); ctx.fill(); ctx.stroke();
    }
    ctx.fillStyle = '#5d6d7e';
    ctx.fillRect(-a - Math.max(3, 0.03 * a), -0.45 * b, Math.max(3, 0.03 * a), 0.9 * b);
    ctx.beginPath(); ctx.ellipse(0, 0, a, b, 0, 0, 2 * Math.PI);
    ctx.fillStyle = HULL_FILL; ctx.fill();
    ctx.lineWidth = 1.5; ctx.strokeStyle = HULL_EDGE; ctx.stroke();
    // nose window, so that nose and stern read at a glance
    ctx.beginPath(); ctx.ellipse(0.86 * a, 0, 0.1 * a, 0.5 * b, 0, -Math.PI / 2, Math.PI / 2);
    ctx.fillStyle = '#8fa9c1'; ctx.fill();
    // slot along the body x axis, centred on the CB, with its ends
    const hot = flashing(r, st);
    ctx.lineCap = 'round';
    ctx.strokeStyle = '#3d4a57'; ctx.lineWidth = 3;
    ctx.beginPath(); ctx.moveTo(-h, 0); ctx.lineTo(h, 0); ctx.stroke();
    for (const end of [-1, 1]) {
      const red = hot === end;
      ctx.strokeStyle = red ? C.verm : '#3d4a57'; ctx.lineWidth = red ? 4 : 2;
      ctx.beginPath(); ctx.moveTo(end * h, -7); ctx.lineTo(end * h, 7); ctx.stroke();
      if (red) { ctx.lineWidth = 2; ctx.beginPath(); ctx.arc(end * h, 0, 11, 0, 2 * Math.PI); ctx.stroke(); }
    }
    // CB: a small ring; the moving mass: a dot of exaggerated size at its true position s
    ctx.strokeStyle = HULL_EDGE; ctx.lineWidth = 1;
    ctx.beginPath(); ctx.arc(0, 0, 2.5, 0, 2 * Math.PI); ctx.stroke();
    ctx.fillStyle = C.black; ctx.strokeStyle = '#ffffff'; ctx.lineWidth = 1.5;
    ctx.beginPath(); ctx.arc(st.s * V.k, 0, 5.5, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
    // thrust: along +body x, acting at the stern; length F / maxF * ARROW_FRACTION * L
    if (r.maxF > 0 && st.F > 0) {
      const len = (st.F / r.maxF) * ARROW_FRACTION * r.L * V.k;
      const tip = -a - 4;
      ctx.strokeStyle = C.green; ctx.fillStyle = C.green; ctx.lineWidth = 3; ctx.lineCap = 'butt';
      arrow(ctx, tip - len, 0, tip, 0, Math.min(12, 4 + len / 3));
    }
    ctx.restore();
  }

  function drawGauge(ctx, r, st, V) {
    // the slot enlarged, bottom left: s, s_c and the end-stop state
    const w = Math.min(270, V.W * 0.45), x0 = 36, y0 = V.H - 66, bw = w - 30;
    ctx.fillStyle = 'rgba(255,255,255,0.88)'; ctx.strokeStyle = '#c5ced6'; ctx.lineWidth = 1;
    ctx.fillRect(x0, y0, w, 46); ctx.strokeRect(x0 + 0.5, y0 + 0.5, w, 46);
    ctx.fillStyle = C.ink; ctx.font = '11px system-ui, sans-serif'; ctx.textAlign = 'left'; ctx.textBaseline = 'top';
    const hot = flashing(r, st);
    ctx.fillText('slot, enlarged: s = ' + fixed(st.s * 100, 2) + ' cm', x0 + 6, y0 + 4);
    if (hot) {
      ctx.fillStyle = C.verm; ctx.font = 'bold 11px system-ui, sans-serif'; ctx.textAlign = 'right';
      ctx.fillText(hot > 0 ? 'contact at +l/2' : 'contact at \u2212l/2', x0 + w - 5, y0 + 4);
      ctx.textAlign = 'left';
    }
    const cx = x0 + 15 + bw / 2, cy = y0 + 30, sx = (v) => cx + (v / r.half) * (bw / 2);
    ctx.strokeStyle = '#3d4a57'; ctx.lineWidth = 4; ctx.lineCap = 'round';
    ctx.beginPath(); ctx.moveTo(sx(-r.half), cy); ctx.lineTo(sx(r.half), cy); ctx.stroke();
    for (const end of [-1, 1]) {
      ctx.strokeStyle = hot === end ? C.verm : '#3d4a57'; ctx.lineWidth = hot === end ? 5 : 2;
      ctx.beginPath(); ctx.moveTo(sx(end * r.half), cy - 9); ctx.lineTo(sx(end * r.half), cy + 9); ctx.stroke();
      if (hot === end) { ctx.lineWidth = 2; ctx.beginPath(); ctx.arc(sx(end * r.half), cy, 10, 0, 2 * Math.PI); ctx.stroke(); }
    }
    if (isFinite(st.s_c)) {
      ctx.fillStyle = C.orange; const p = sx(Math.max(-r.half, Math.min(r.half, st.s_c)));
      ctx.beginPath(); ctx.moveTo(p, cy - 4); ctx.lineTo(p - 5, cy - 12); ctx.lineTo(p + 5, cy - 12); ctx.closePath(); ctx.fill();
    }
    ctx.fillStyle = C.black; ctx.strokeStyle = '#fff'; ctx.lineWidth = 1.5;
    ctx.beginPath(); ctx.arc(sx(st.s), cy, 6, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
    ctx.lineCap = 'butt';
  }

  function drawMinimap(ctx, r, st, V) {
    const b = r.bounds, w = 150, pad = 6;
    const k = Math.min((w - 2 * pad) / (b[2] - b[0] || 1), 70 / (b[3] - b[1] || 1));
    const h = (b[3] - b[1]) * k + 2 * pad, x0 = V.W - w - 8, y0 = 8;
    const X = (x) => x0 + pad + (x - b[0]) * k, Y = (y) => y0 + pad + (b[3] - y) * k;
    ctx.fillStyle = 'rgba(255,255,255,0.88)'; ctx.strokeStyle = '#c5ced6'; ctx.lineWidth = 1;
    ctx.fillRect(x0, y0, w, h); ctx.strokeRect(x0 + 0.5, y0 + 0.5, w, h);
    const mini = { X, Y };
    ctx.strokeStyle = 'rgba(110,110,110,0.6)'; ctx.lineWidth = 1;
    polyline(ctx, mini, r.col.x_d, r.col.y_d, 0, r.n - 1);
    ctx.strokeStyle = C.blue; ctx.lineWidth = 1.5;
    polyline(ctx, mini, r.col.x, r.col.y, 0, st.k, st.x, st.y);
    const hw = V.W / 2 / V.k, hh = V.H / 2 / V.k;
    ctx.save(); ctx.beginPath(); ctx.rect(x0, y0, w, h); ctx.clip();
    ctx.strokeStyle = C.ink; ctx.lineWidth = 1;
    ctx.strokeRect(X(V.cx - hw), Y(V.cy + hh), 2 * hw * k, 2 * hh * k);
    ctx.restore();
    ctx.fillStyle = '#66717c'; ctx.font = '10px system-ui, sans-serif'; ctx.textAlign = 'right'; ctx.textBaseline = 'top';
    ctx.fillText('whole path (f)', x0 + w - 3, y0 + h + 2);
  }

  function drawScene() {
    const r = cur(), st = stateAt(r, S.t);
    const W = scene.clientWidth, H = scene.clientHeight;
    const ctx = scene.getContext('2d');
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    const V = makeView(W, H, st);
    S.view = V; S.st = st;
    ctx.fillStyle = '#f6f9fb'; ctx.fillRect(0, 0, W, H);
    drawGrid(ctx, V);
    ctx.lineJoin = 'round';
    // desired path, faint
    ctx.setLineDash([7, 5]); ctx.strokeStyle = 'rgba(110,110,110,0.55)'; ctx.lineWidth = 1.5;
    polyline(ctx, V, r.col.x_d, r.col.y_d, 0, r.n - 1);
    ctx.setLineDash([]);
    // other runs of a comparison: path so far, and (below) a ghost hull
    const others = overlay && S.others ? runs.filter((q) => q !== r).map((q) => [q, stateAt(q, S.t)]) : [];
    for (const [q, sq] of others) {
      ctx.strokeStyle = q.color; ctx.globalAlpha = 0.75; ctx.lineWidth = 1.5;
      polyline(ctx, V, q.col.x, q.col.y, 0, sq.k, sq.x, sq.y);
      ctx.globalAlpha = 1;
    }
    // path so far
    ctx.strokeStyle = r.color; ctx.lineWidth = 2.2;
    polyline(ctx, V, r.col.x, r.col.y, 0, st.k, st.x, st.y);
    // desired point q_d and the error vector to it
    const qx = V.X(st.x_d), qy = V.Y(st.y_d);
    ctx.setLineDash([2, 3]); ctx.strokeStyle = C.orange; ctx.lineWidth = 1.5;
    ctx.beginPath(); ctx.moveTo(V.X(st.x), V.Y(st.y)); ctx.lineTo(qx, qy); ctx.stroke();
    ctx.setLineDash([]);
    drawVehicle(ctx, r, st, V, false);
    for (const [q, sq] of others) if (S.t <= q.t1) drawVehicle(ctx, q, sq, V, true); // none after a run ended
    ctx.strokeStyle = C.orange; ctx.lineWidth = 2.5;
    ctx.beginPath(); ctx.moveTo(qx - 6, qy - 6); ctx.lineTo(qx + 6, qy + 6); ctx.moveTo(qx - 6, qy + 6); ctx.lineTo(qx + 6, qy - 6); ctx.stroke();
    ctx.fillStyle = '#8a5d00'; ctx.font = '11px system-ui, sans-serif'; ctx.textAlign = 'left'; ctx.textBaseline = 'bottom';
    ctx.fillText('q_d', qx + 7, qy - 5);
    if (!(qx >= 0 && qx <= W && qy >= 0 && qy <= H)) {
      // q_d outside the view: an arrow at the edge points to it, with the distance
      const vx = V.X(st.x), vy = V.Y(st.y), ang = Math.atan2(qy - vy, qx - vx);
      const dx = Math.cos(ang), dy = Math.sin(ang), m = 40; // clear of the text above, the gauge below
      const tt = Math.min(dx > 0 ? (W - m - vx) / dx : dx < 0 ? (m - vx) / dx : Infinity,
        dy > 0 ? (H - 80 - vy) / dy : dy < 0 ? (60 - vy) / dy : Infinity);
      const px = vx + dx * tt, py = vy + dy * tt;
      ctx.strokeStyle = C.orange; ctx.fillStyle = C.orange; ctx.lineWidth = 3;
      arrow(ctx, px - dx * 22, py - dy * 22, px, py, 10);
      ctx.fillStyle = '#8a5d00'; ctx.font = 'bold 11px system-ui, sans-serif';
      ctx.textAlign = dx > 0.3 ? 'right' : dx < -0.3 ? 'left' : 'center';
      ctx.textBaseline = dy > 0.3 ? 'bottom' : dy < -0.3 ? 'top' : 'middle';
      ctx.fillText('q_d ' + fixed(Math.hypot(st.ex, st.ey), 2) + ' m', px - dx * 26, py - dy * 26);
    }
    // text, scale bar, gauge, minimap
    ctx.fillStyle = 'rgba(255,255,255,0.85)'; ctx.fillRect(6, 6, 230, 44);
    ctx.fillStyle = C.ink; ctx.textBaseline = 'top';
    ctx.font = 'bold 15px system-ui, sans-serif';
    ctx.fillText('t = ' + fixed(S.t, 1) + ' s', 12, 9);
    ctx.font = '12px system-ui, sans-serif';
    const total = r.raw.summary && typeof r.raw.summary.end_stop_contacts === 'number' ? ' of ' + r.raw.summary.end_stop_contacts : '';
    ctx.fillText('end-stop contacts so far: ' + (r.exact ? '' : '\u2248') + st.contacts + total, 12, 30);
    const bar = niceStep(100 / V.k), bpx = bar * V.k, bx = W - bpx - 14, by = H - 22;
    ctx.fillStyle = 'rgba(255,255,255,0.85)'; ctx.fillRect(bx - 8, by - 18, bpx + 16, 22); ctx.fillStyle = C.ink;
    ctx.strokeStyle = C.ink; ctx.lineWidth = 2;
    ctx.beginPath(); ctx.moveTo(bx, by - 4); ctx.lineTo(bx, by); ctx.lineTo(bx + bpx, by); ctx.lineTo(bx + bpx, by - 4); ctx.stroke();
    ctx.textAlign = 'center'; ctx.textBaseline = 'bottom';
    ctx.fillText(fmt(bar, 3) + ' m', bx + bpx / 2, by - 3);
    drawGauge(ctx, r, st, V);
    if (S.follow) drawMinimap(ctx, r, st, V);
    S.frames++;
  }

  // ---------------------------------------------------------------- plots
  const PLOTS = [
    { title: 'Inertial errors', unit: 'm', zero: true, series: [
      { col: 'ex', label: 'x \u2212 x_d', color: C.blue },
      { col: 'ey', label: 'y \u2212 y_d', color: C.verm, dash: [6, 3] }] },
    { title: 'Moving mass offset', unit: 'm', ends: true, series: [
      { col: 's', label: 's', color: C.blue },
      { col: 's_c', label: 's_c (command)', color: C.orange, dash: [5, 3], single: true }] },
    { title: 'Thrust', unit: 'N', series: [{ col: 'F', label: 'F', color: C.green }] },
    { title: 'Pitch', unit: 'deg', zero: true, series: [{ col: 'theta', label: '\u03b8', color: C.purple, scale: DEG }] },
  ];
  const plotBox = $('plots');
  for (const p of PLOTS) {
    p.canvas = plotBox.appendChild(el('canvas', { role: 'img', 'aria-label': p.title + ' [' + p.unit + '] against time; click to jump' }));
    p.layer = document.createElement('canvas');
    p.key = '';
    attachPlotPointer(p);
  }
  const M = { left: 50, right: 14, top: 22, bottom: 20 };

  function timeRange() {
    let a = cur().t0, b = cur().t1;
    if (overlay) for (const q of runs) { a = Math.min(a, q.t0); b = Math.max(b, q.t1); }
    if (S.drag) return S.drag;
    if (!(b > a)) b = a + 1;
    if (S.window > 0 && S.window < b - a) {
      let t0 = S.t - S.window / 2;
      t0 = Math.max(a, Math.min(b - S.window, t0));
      return [t0, t0 + S.window];
    }
    return [a, b];
  }

  function plotSeries(p) {   // [{run, s (series), width, color, dash}]
    const out = [];
    const list = overlay ? runs : [cur()];
    for (const q of list) {
      p.series.forEach((s, j) => {
        if (overlay && s.single) return;
        if (!q.col[s.col]) return;
        const mine = q === cur();
        out.push({ q, s, color: overlay ? q.color : s.color, dash: s.dash || [], width: mine ? 1.6 : 1.1,
          alpha: overlay && !mine ? 0.75 : 1 });
      });
    }
    out.sort((a, b) => ((a.q === cur()) - (b.q === cur())) || (!!b.s.single - !!a.s.single));
    return out;
  }

  function renderLayer(p, W, H, t0, t1) {
    const ctx = p.layer.getContext('2d');
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.fillStyle = '#ffffff'; ctx.fillRect(0, 0, W, H);
    const L = M.left, R = W - M.right, T = M.top, B = H - M.bottom;
    const lines = plotSeries(p);
    let lo = Infinity, hi = -Infinity;
    for (const ln of lines) {
      const [k0] = locate(ln.q, t0), [k1] = locate(ln.q, t1), a = ln.q.col[ln.s.col], sc = ln.s.scale || 1;
      for (let k = k0; k <= Math.min(k1 + 1, ln.q.n - 1); k++) { const v = a[k] * sc; if (v < lo) lo = v; if (v > hi) hi = v; }
    }
    if (p.ends) { lo = Math.min(lo, -cur().half); hi = Math.max(hi, cur().half); }
    if (p.zero) { lo = Math.min(lo, 0); hi = Math.max(hi, 0); }
    if (!isFinite(lo) || !isFinite(hi)) { lo = -1; hi = 1; }
    if (hi - lo < 1e-12) { lo -= 1; hi += 1; }
    const padv = (hi - lo) * 0.08; lo -= padv; hi += padv;
    const X = (t) => L + ((t - t0) / (t1 - t0)) * (R - L), Y = (v) => B - ((v - lo) / (hi - lo)) * (B - T);
    p.axis = { left: L, right: R, top: T, bottom: B, t0, t1, lo, hi, X, Y };
    // grid and ticks
    const tx = ticks(t0, t1, Math.max(2, (R - L) / 70)), ty = ticks(lo, hi, Math.max(2, (B - T) / 28));
    ctx.strokeStyle = '#eceff2'; ctx.lineWidth = 1; ctx.beginPath();
    for (const v of tx.out) { const x = Math.round(X(v)) + 0.5; ctx.moveTo(x, T); ctx.lineTo(x, B); }
    for (const v of ty.out) { const y = Math.round(Y(v)) + 0.5; ctx.moveTo(L, y); ctx.lineTo(R, y); }
    ctx.stroke();
    ctx.strokeStyle = '#59636e'; ctx.beginPath(); ctx.moveTo(L + 0.5, T); ctx.lineTo(L + 0.5, B + 0.5); ctx.lineTo(R, B + 0.5); ctx.stroke();
    ctx.fillStyle = '#3b4550'; ctx.font = '10.5px system-ui, sans-serif';
    ctx.textAlign = 'center'; ctx.textBaseline = 'top';
    for (const v of tx.out) { ctx.fillText(v.toFixed(tx.dec), X(v), B + 4); }
    ctx.textAlign = 'right'; ctx.font = 'bold 10.5px system-ui, sans-serif'; ctx.fillText('t [s]', L - 12, B + 4);
    ctx.font = '10.5px system-ui, sans-serif'; ctx.textBaseline = 'middle';
    for (const v of ty.out) ctx.fillText(v.toFixed(ty.dec), L - 5, Y(v));
    // reference lines
    ctx.save(); ctx.beginPath(); ctx.rect(L, T, R - L, B - T); ctx.clip();
    if (p.zero) { ctx.strokeStyle = '#9aa4ad'; ctx.beginPath(); ctx.moveTo(L, Y(0)); ctx.lineTo(R, Y(0)); ctx.stroke(); }
    if (p.ends) {
      ctx.strokeStyle = C.grey; ctx.setLineDash([2, 2]);
      for (const v of [-cur().half, cur().half]) { ctx.beginPath(); ctx.moveTo(L, Y(v)); ctx.lineTo(R, Y(v)); ctx.stroke(); }
      ctx.setLineDash([]);
    }
    for (const ln of lines) {
      ctx.strokeStyle = ln.color; ctx.lineWidth = ln.width; ctx.setLineDash(ln.dash); ctx.globalAlpha = ln.alpha;
      drawLine(ctx, ln.q, ln.q.col[ln.s.col], ln.s.scale || 1, t0, t1, X, Y);
    }
    ctx.globalAlpha = 1; ctx.setLineDash([]); ctx.restore();
    // title and legend
    ctx.textBaseline = 'alphabetic'; ctx.textAlign = 'left'; ctx.fillStyle = C.ink;
    ctx.font = 'bold 12px system-ui, sans-serif';
    const title = p.title + ' [' + p.unit + ']';
    ctx.fillText(title, L, 14);
    ctx.font = '11px system-ui, sans-serif';
    const items = [];
    if (overlay) {
      p.series.forEach((s) => { if (!s.single) items.push({ label: s.label, color: C.ink, dash: s.dash || [] }); });
      if (items.length < 2) items.length = 0; // one variable: the run colours say it all
    } else {
      p.series.forEach((s) => { if (cur().col[s.col]) items.push({ label: s.label, color: s.color, dash: s.dash || [] }); });
    }
    if (p.ends) items.push({ label: '\u00b1l/2 (slot ends)', color: C.grey, dash: [2, 2] });
    let x = R;
    for (let i = items.length - 1; i >= 0; i--) {
      const it = items[i], w = ctx.measureText(it.label).width;
      x -= w; ctx.fillStyle = '#333'; ctx.fillText(it.label, x, 14);
      x -= 24; ctx.strokeStyle = it.color; ctx.lineWidth = 2; ctx.setLineDash(it.dash);
      ctx.beginPath(); ctx.moveTo(x, 10); ctx.lineTo(x + 19, 10); ctx.stroke(); ctx.setLineDash([]);
      x -= 12;
    }
  }

  // one series; more samples than pixels are drawn as a min/max band per pixel column
  function drawLine(ctx, q, a, sc, t0, t1, X, Y) {
    const T = q.col.t;
    const [k0] = locate(q, t0), [k1] = locate(q, t1);
    const k2 = Math.min(q.n - 1, k1 + 1);
    ctx.beginPath();
    let pen = false, col = NaN, first = 0, mn = 0, mx = 0, last = 0;
    const flush = () => {
      if (col !== col) return;
      if (pen) ctx.lineTo(col, Y(first)); else { ctx.moveTo(col, Y(first)); pen = true; }
      if (mn !== first || mx !== first) { ctx.lineTo(col, Y(mn)); ctx.lineTo(col, Y(mx)); }
      ctx.lineTo(col, Y(last));
      col = NaN;
    };
    const dense = k2 - k0 > 2 * (X(t1) - X(t0));
    for (let k = k0; k <= k2; k++) {
      const v = a[k] * sc;
      if (!isFinite(v)) { flush(); pen = false; continue; }
      if (!dense) {
        if (pen) ctx.lineTo(X(T[k]), Y(v)); else { ctx.moveTo(X(T[k]), Y(v)); pen = true; }
        continue;
      }
      const c = Math.round(X(T[k]));
      if (c !== col) { flush(); col = c; first = mn = mx = last = v; } else { if (v < mn) mn = v; if (v > mx) mx = v; last = v; }
    }
    flush();
    ctx.stroke();
  }

  function drawPlot(p) {
    const W = p.canvas.clientWidth, H = p.canvas.clientHeight;
    if (!W || !H) return;
    const [t0, t1] = timeRange();
    const key = [S.run, t0, t1, W, H, dpr].join('|');
    if (p.key !== key) {
      if (p.layer.width !== p.canvas.width || p.layer.height !== p.canvas.height) {
        p.layer.width = p.canvas.width; p.layer.height = p.canvas.height;
      }
      renderLayer(p, W, H, t0, t1);
      p.key = key;
    }
    const ctx = p.canvas.getContext('2d');
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.drawImage(p.layer, 0, 0);
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    const A = p.axis, x = A.X(S.t);
    p.cursor = x >= A.left - 0.5 && x <= A.right + 0.5 ? x : NaN;
    if (isNaN(p.cursor)) return;
    ctx.strokeStyle = C.ink; ctx.lineWidth = 2;  // on whole pixels, so that it stays crisp
    ctx.beginPath(); ctx.moveTo(Math.round(x), A.top); ctx.lineTo(Math.round(x), A.bottom); ctx.stroke();
    for (const ln of plotSeries(p)) {
      if (ln.q !== cur()) continue;
      const [k, f] = locate(ln.q, S.t), v = value(ln.q, ln.s.col, k, f) * (ln.s.scale || 1);
      if (!isFinite(v)) continue;
      ctx.fillStyle = ln.color; ctx.strokeStyle = '#fff'; ctx.lineWidth = 1;
      ctx.beginPath(); ctx.arc(x, Math.max(A.top, Math.min(A.bottom, A.Y(v))), 3.5, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
    }
  }

  function attachPlotPointer(p) {
    const timeAt = (e) => {
      const A = p.axis, rect = p.canvas.getBoundingClientRect();
      const x = Math.max(A.left, Math.min(A.right, e.clientX - rect.left));
      return A.t0 + ((x - A.left) / (A.right - A.left)) * (A.t1 - A.t0);
    };
    p.canvas.addEventListener('pointerdown', (e) => {
      if (!p.axis || e.button !== 0) return;
      p.canvas.setPointerCapture(e.pointerId);
      S.drag = [p.axis.t0, p.axis.t1];
      setTime(timeAt(e));
      e.preventDefault();
    });
    p.canvas.addEventListener('pointermove', (e) => { if (S.drag && p.canvas.hasPointerCapture(e.pointerId)) setTime(timeAt(e)); });
    const up = () => { if (S.drag) { S.drag = null; render(); } };
    p.canvas.addEventListener('pointerup', up);
    p.canvas.addEventListener('pointercancel', up);
  }

  // ---------------------------------------------------------------- text readout, legend
  const READ = [
    ['t', (st) => fixed(S.t, 2) + ' s'], ['x', (st) => fixed(st.x, 3) + ' m'], ['y', (st) => fixed(st.y, 3) + ' m'],
    ['\u03b8', (st) => fixed(st.theta * DEG, 2) + '\u00b0'], ['u', (st) => fixed(st.u, 3) + ' m/s'],
    ['s', (st) => fixed(st.s * 100, 2) + ' cm'], ['s_c', (st) => fixed(st.s_c * 100, 2) + ' cm'],
    ['F', (st) => fixed(st.F, 3) + ' N'], ['x \u2212 x_d', (st) => fixed(st.ex, 3) + ' m'],
    ['y \u2212 y_d', (st) => fixed(st.ey, 3) + ' m'],
    ['contacts', (st) => (cur().exact ? '' : '\u2248') + st.contacts],
  ];
  const readCells = READ.map(([label]) => {
    const d = $('readout').appendChild(el('div'));
    d.appendChild(el('dt', {}, label));
    return d.appendChild(el('dd', {}, ''));
  });

  function legend() {
    const r = cur(), box = $('legend');
    box.textContent = '';
    const item = (cls, color, text) => {
      const s = box.appendChild(el('span'));
      const i = s.appendChild(el('i', { class: cls }));
      if (cls === 'dot') i.style.background = color; else i.style.borderTopColor = color;
      s.appendChild(document.createTextNode(text));
    };
    if (overlay) for (const q of runs) item('', q.color, q.raw.label || q.raw.id);
    else item('', r.color, 'path so far');
    item('dash', C.grey, 'desired path');
    item('', C.orange, '\u00d7 q_d (desired point)');
    item('dot', C.black, 'moving mass (dot enlarged)');
    item('', C.verm, 'slot end in contact');
    item('', C.green, 'thrust F: arrow of the run\u2019s max F (' + fmt(r.maxF, 3) + ' N) = ' + ARROW_FRACTION + ' hull length');
  }

  function runInfo() {
    const r = cur(), raw = r.raw, notes = [];
    $('run-label').textContent = runs.length > 1 ? '' : raw.label || raw.id || '';
    const sm = raw.summary || {};
    if (sm.status && sm.status !== 'ok') {
      // summary.json's divergence is a sentence ("diverged at t = ... s: ..."); else say when
      notes.push('status: ' + sm.status + ': ' + (typeof sm.divergence === 'string' ? sm.divergence
        : sm.diverged_at != null ? 'at t = ' + fmt(sm.diverged_at) + ' s' : ''));
    }
    if (raw.assumed && raw.assumed.length) notes.push('hull ' + fmt(r.L) + ' m \u00d7 ' + fmt(r.D) + ' m assumed (' + raw.assumed.join(', ') + ' not in the scenario)');
    if (raw.decimated) notes.push('decimated: ' + (raw.decimated.note || 'stride ' + raw.decimated.stride));
    if (!r.exact) notes.push('contacts estimated from the samples');
    $('run-note').textContent = notes.join(' \u00b7 ');
    $('run-note').style.color = sm.status && sm.status !== 'ok' ? C.verm : C.grey;
    const tb = $('summary');
    tb.textContent = '';
    const body = tb.appendChild(el('tbody'));
    for (const k in sm) {
      const v = sm[k];
      const tr = body.appendChild(el('tr'));
      tr.appendChild(el('td', {}, k));
      tr.appendChild(el('td', {}, v !== null && typeof v === 'object' ? JSON.stringify(v) : fmt(v, 6)));
    }
    $('toml').textContent = raw.scenario_toml || '(not given)';
    const sl = $('slider');
    sl.min = r.t0; sl.max = r.t1;
    legend();
  }

  // ---------------------------------------------------------------- control
  function render() {
    const st = stateAt(cur(), S.t);
    drawScene();
    for (const p of PLOTS) drawPlot(p);
    READ.forEach(([, f], i) => { readCells[i].textContent = f(st); });
    $('clock').textContent = 't = ' + fixed(S.t, 1) + ' / ' + fixed(cur().t1, 0) + ' s';
    const sl = $('slider');
    if (document.activeElement !== sl || S.playing) sl.value = S.t;
  }
  let raf = 0;
  function frame(now) {
    raf = 0;
    if (S.playing) {
      const dt = Math.min(0.1, Math.max(0, (now - S.last) / 1000));
      S.last = now;
      S.t = Math.min(cur().t1, S.t + dt * S.speed);
      if (S.t >= cur().t1) setPlaying(false);
    }
    render();
    if (S.playing) raf = requestAnimationFrame(frame);
  }
  function schedule() { if (!raf) raf = requestAnimationFrame(frame); }
  function setPlaying(on) {
    if (on && S.t >= cur().t1) S.t = cur().t0;
    S.playing = on;
    S.last = performance.now();
    const b = $('play');
    b.innerHTML = on ? '&#10073;&#10073; Pause' : '&#9654; Play';
    b.setAttribute('aria-label', on ? 'Pause' : 'Play');
    schedule();
  }
  function setTime(t) {
    const r = cur();
    S.t = Math.min(r.t1, Math.max(r.t0, Number(t)));
    if (!isFinite(S.t)) S.t = r.t0;
    render();
  }
  function stepSample(dir, big) {
    setPlaying(false);
    const r = cur();
    if (big) return setTime(S.t + dir * 10);
    const [k, f] = locate(r, S.t), T = r.col.t;
    if (dir > 0) setTime(T[Math.min(r.n - 1, k + 1)]);
    else setTime(f > 0 ? T[k] : T[Math.max(0, k - 1)]);
  }
  function selectRun(i) {
    S.run = Math.max(0, Math.min(runs.length - 1, i | 0));
    $('run-select').value = String(S.run);
    for (const p of PLOTS) p.key = '';
    runInfo();
    setTime(S.t);
  }

  $('play').addEventListener('click', () => setPlaying(!S.playing));
  $('slider').addEventListener('input', (e) => setTime(parseFloat(e.target.value)));
  $('speed').addEventListener('change', (e) => { S.speed = parseFloat(e.target.value); });
  $('follow').addEventListener('change', (e) => { S.follow = e.target.checked; render(); });
  $('others').addEventListener('change', (e) => { S.others = e.target.checked; render(); });
  $('window').addEventListener('change', (e) => { S.window = parseFloat(e.target.value); render(); });
  $('run-select').addEventListener('change', (e) => selectRun(parseInt(e.target.value, 10)));
  document.addEventListener('keydown', (e) => {
    const tg = e.target, tag = tg.tagName;
    if (e.ctrlKey || e.metaKey || e.altKey || tag === 'SELECT' || tag === 'TEXTAREA') return;
    if (tag === 'INPUT' && tg.type !== 'range' && tg.type !== 'checkbox') return;
    if ((tag === 'SUMMARY' || tag === 'A') && (e.key === ' ' || e.key === 'Enter')) return;
    if ($('zoom').open) return;
    if (e.key === ' ') setPlaying(!S.playing);
    else if (e.key === 'ArrowRight') stepSample(1, e.shiftKey);
    else if (e.key === 'ArrowLeft') stepSample(-1, e.shiftKey);
    else if (e.key === 'Home') { setPlaying(false); setTime(cur().t0); }
    else if (e.key === 'End') { setPlaying(false); setTime(cur().t1); }
    else if (e.key === 'f' || e.key === 'F') { $('follow').checked = S.follow = !S.follow; render(); }
    else return;
    e.preventDefault();
  });

  function layout() {
    const w = scene.parentElement.clientWidth - 12;
    sizeCanvas(scene, w, Math.round(Math.max(240, Math.min(w * 0.62, window.innerHeight - 260))));
    for (const p of PLOTS) sizeCanvas(p.canvas, p.canvas.clientWidth, 150);
    render();
  }

  $('player').hidden = false;
  if (runs.length > 1) {
    $('run-pick').hidden = false;
    runs.forEach((q, i) => $('run-select').appendChild(el('option', { value: String(i) }, q.raw.label || q.raw.id)));
  }
  $('others-pick').hidden = !(overlay && runs.length > 1);
  runInfo();
  layout();
  new ResizeObserver(() => layout()).observe(document.querySelector('.viewer'));

  // ---------------------------------------------------------------- test hook
  // Coordinates are CSS pixels relative to the canvas's top-left corner.
  window.mmauvViewer = {
    t: () => S.t,
    setTime: (t) => { setTime(t); return S.t; },
    play: () => setPlaying(true),
    pause: () => setPlaying(false),
    playing: () => S.playing,
    setSpeed: (x) => { S.speed = x; $('speed').value = String(x); },
    setFollow: (on) => { $('follow').checked = S.follow = !!on; render(); },
    runCount: () => runs.length,
    run: () => S.run,
    selectRun: (i) => selectRun(i),
    range: () => [cur().t0, cur().t1],
    plotCount: () => PLOTS.length,
    cursorX: (i) => PLOTS[i].cursor,
    plotAxis: (i) => { const A = PLOTS[i].axis; return { left: A.left, right: A.right, top: A.top, bottom: A.bottom, t0: A.t0, t1: A.t1 }; },
    view: () => ({ follow: S.follow, cx: S.view.cx, cy: S.view.cy, scale: S.view.k, width: S.view.W, height: S.view.H }),
    vehicleXY: () => ({ x: S.view.X(S.st.x), y: S.view.Y(S.st.y) }),
    massXY: () => ({ x: S.view.X(S.st.x + S.st.s * Math.cos(S.st.theta)), y: S.view.Y(S.st.y + S.st.s * Math.sin(S.st.theta)) }),
    state: () => Object.assign({}, S.st),
    frames: () => S.frames,
    colors: { hull: HULL_FILL, mass: C.black, contact: C.verm, cursor: C.ink },
  };
})();
