//! `mmauv animate`: a stretch of a finished run as an animated GIF, drawn by mmauv itself from
//! the run's folder (`timeseries.csv` and `scenario.toml`), with the scene of the HTML report's
//! viewer: the hull to scale pitched by `theta`, the slot and the moving mass at `s` (with an
//! enlarged gauge of the slot below, its ends red while the mass touches them), the thrust arrow
//! scaled by `F`, the desired point `q_d`, the desired path and the path so far, and `s` over
//! the stretch with the current time.
//!
//! Frames are drawn with plotters' bitmap backend and the embedded font, mapped to a fixed
//! palette (the scene's colours, their blends with white and a grey ramp for the text: no
//! colour quantiser, so the bytes are the same on every run), and encoded with the `gif`
//! crate; each frame after the first holds only the rectangle that changed, its unchanged
//! pixels transparent. The camera is fixed on the stretch (the vehicle moves a few
//! centimetres a second, so over a stretch it stays in view).

use std::borrow::Cow;
use std::collections::HashMap;
use std::io;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::outdir::{DirError, FileTarget};
use crate::output::OutputError;
use crate::plot::colors::{BLUE, GREEN, GREY, ORANGE, VERMILLION};
use crate::plot::{FONT, register_fonts};
use crate::scenario::{self, Origin};

/// What to animate and how.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// Start of the stretch, s of run time.
    pub from: f64,
    /// End of the stretch, s.
    pub to: f64,
    /// Frames per second of the GIF; its frame delay is a whole number of hundredths of a
    /// second, `100 / fps` rounded, and the frames are spaced so that `speed` holds exactly.
    pub fps: f64,
    /// Run seconds per second of the GIF (1: real time).
    pub speed: f64,
    /// Width and height, px.
    pub size: (u32, u32),
}

impl Default for Options {
    fn default() -> Self {
        Options {
            from: 0.0,
            to: 30.0,
            fps: 10.0,
            speed: 2.0,
            size: (600, 300),
        }
    }
}

/// The most frames an animation may have.
pub const MAX_FRAMES: usize = 3000;

/// Why no animation was made.
#[derive(Debug, thiserror::Error)]
pub enum AnimateError {
    /// Bad options or a folder that is not a run's.
    #[error("{0}")]
    Input(String),
    /// A file of the run could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The error.
        source: io::Error,
    },
    /// The GIF could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The GIF's place cannot be taken (a file it would replace, a folder in use), or the run's
    /// folder is being written.
    #[error(transparent)]
    Dir(#[from] DirError),
}

/// What [`animate`] wrote.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Animation {
    /// Frames.
    pub frames: usize,
    /// Delay between frames, hundredths of a second.
    pub delay_cs: u16,
    /// Size of the GIF, bytes.
    pub bytes: usize,
}

/// The columns read from `timeseries.csv`.
const NAMES: [&str; 11] = [
    "t", "x", "y", "theta", "s", "s_c", "F", "x_d", "y_d", "at_stop", "contacts",
];
type Row = [f64; NAMES.len()];
const T: usize = 0;
const X: usize = 1;
const Y: usize = 2;
const THETA: usize = 3;
const S: usize = 4;
const SC: usize = 5;
const F: usize = 6;
const XD: usize = 7;
const YD: usize = 8;
const AT_STOP: usize = 9;
const CONTACTS: usize = 10;

/// Points of the paths kept at most (a stride that doubles when full).
const PATH_POINTS: usize = 20_000;

/// What the frames are drawn from.
struct Data {
    /// Every row of the stretch, and one either side.
    rows: Vec<Row>,
    /// `(t, x, y, x_d, y_d)` over the whole run, decimated.
    path: Vec<[f64; 5]>,
    /// Largest thrust of the run, N.
    f_peak: f64,
    /// Time span of the run, s.
    span: (f64, f64),
}

fn read(path: &Path, from: f64, to: f64) -> Result<Data, AnimateError> {
    let bad = |why: String| AnimateError::Input(format!("{}: {why}", path.display()));
    let mut reader = csv::Reader::from_path(path).map_err(|e| match e.into_kind() {
        csv::ErrorKind::Io(source) => AnimateError::Read {
            path: path.to_path_buf(),
            source,
        },
        other => bad(format!("{other:?}")),
    })?;
    let header = reader.headers().map_err(|e| bad(e.to_string()))?.clone();
    // Where each column is; `s_c` (absent: NaN), `at_stop` and `contacts` (absent: 0) may be
    // missing.
    let mut at = [usize::MAX; NAMES.len()];
    for (k, name) in NAMES.iter().enumerate() {
        match header.iter().position(|h| h == *name) {
            Some(i) => at[k] = i,
            None if [SC, AT_STOP, CONTACTS].contains(&k) => {}
            None => {
                return Err(bad(format!(
                    "no column `{name}` (is it a run's time series?)"
                )));
            }
        }
    }
    let mut data = Data {
        rows: Vec::new(),
        path: Vec::new(),
        f_peak: 0.0,
        span: (f64::NAN, f64::NAN),
    };
    let mut stride = 1usize;
    let mut previous: Option<Row> = None;
    let mut record = csv::StringRecord::new();
    let mut line = 1u64;
    let mut last_t = f64::NEG_INFINITY;
    loop {
        match reader.read_record(&mut record) {
            Ok(true) => {}
            Ok(false) => break,
            Err(e) => return Err(bad(e.to_string())),
        }
        line += 1;
        let mut row = [f64::NAN; NAMES.len()];
        for (k, i) in at.iter().enumerate() {
            if *i == usize::MAX {
                row[k] = if k == SC { f64::NAN } else { 0.0 };
                continue;
            }
            let cell = record.get(*i).unwrap_or("").trim();
            row[k] = if cell.is_empty() {
                f64::NAN
            } else {
                cell.parse().map_err(|_| {
                    bad(format!(
                        "line {line}, column {}: {cell:?} is not a number",
                        NAMES[k]
                    ))
                })?
            };
        }
        let t = row[T];
        if t.is_nan() || t <= last_t {
            return Err(bad(format!("line {line}: t = {t} does not increase")));
        }
        last_t = t;
        if data.span.0.is_nan() {
            data.span.0 = t;
        }
        data.span.1 = t;
        if row[F].is_finite() {
            data.f_peak = data.f_peak.max(row[F]);
        }
        let n = (line - 2) as usize;
        if n.is_multiple_of(stride) {
            if data.path.len() == PATH_POINTS {
                data.path = data.path.iter().step_by(2).copied().collect();
                stride *= 2;
            }
            if n.is_multiple_of(stride) {
                data.path.push([t, row[X], row[Y], row[XD], row[YD]]);
            }
        }
        if t >= from && data.rows.last().is_none_or(|r| r[T] < to) {
            if data.rows.is_empty()
                && let Some(p) = previous
            {
                data.rows.push(p);
            }
            data.rows.push(row);
        }
        previous = Some(row);
    }
    if data.rows.is_empty() && previous.is_none() {
        return Err(bad("no rows".into()));
    }
    Ok(data)
}

/// The row values at `t`, linearly interpolated between the rows either side (the counts and
/// `at_stop` taken from the row at or before `t`).
fn state_at(rows: &[Row], t: f64) -> Row {
    let i = rows.partition_point(|r| r[T] <= t).max(1);
    let (a, b) = (&rows[i - 1], &rows[i.min(rows.len() - 1)]);
    let w = if b[T] > a[T] {
        ((t - a[T]) / (b[T] - a[T])).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let mut out = *a;
    for k in [X, Y, THETA, S, SC, F, XD, YD] {
        out[k] = a[k] + w * (b[k] - a[k]);
    }
    out[T] = t;
    out
}

/// The scene's fixed geometry.
struct Scene {
    name: String,
    length: f64,
    diameter: f64,
    half_slot: f64,
    end_stops: bool,
    /// The scene's centre, m, and its scale, px per m.
    centre: (f64, f64),
    scale: f64,
    size: (u32, u32),
    /// Height of the scene, px (the strip below holds the gauge and the trace).
    scene_h: i32,
    speed: f64,
    stretch: (f64, f64),
}

const HULL_FILL: RGBColor = RGBColor(207, 219, 230);
const HULL_EDGE: RGBColor = RGBColor(47, 66, 86);
const INK: RGBColor = RGBColor(29, 35, 41);
const LIGHT: RGBColor = RGBColor(225, 225, 225);
const CONTACT: RGBColor = RGBColor(213, 0, 0);

impl Scene {
    fn px(&self, x: f64, y: f64) -> (i32, i32) {
        let (w, _) = self.size;
        let h = self.scene_h as f64;
        (
            (0.5 * w as f64 + (x - self.centre.0) * self.scale).round() as i32,
            (0.5 * h - (y - self.centre.1) * self.scale).round() as i32,
        )
    }

    /// The body-frame point `(bx, by)` of the vehicle at `(x, y, theta)`, in pixels.
    fn body(&self, st: &Row, bx: f64, by: f64) -> (i32, i32) {
        let (c, s) = (libm::cos(st[THETA]), libm::sin(st[THETA]));
        self.px(st[X] + bx * c - by * s, st[Y] + bx * s + by * c)
    }
}

type Draw<'a> = DrawingArea<BitMapBackend<'a>, Shift>;
type DrawResult = Result<(), String>;

fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

fn text(area: &Draw, s: &str, at: (i32, i32), size: u32, color: RGBColor) -> DrawResult {
    let style = TextStyle::from((FONT, size).into_font()).color(&color);
    area.draw(&Text::new(s.to_string(), at, style)).map_err(err)
}

/// `points` drawn dashed: pieces of `on` pixels every `on + off`.
fn dashed(area: &Draw, points: &[(i32, i32)], on: f64, off: f64, style: ShapeStyle) -> DrawResult {
    let mut piece: Vec<(i32, i32)> = Vec::new();
    let mut run = 0.0;
    for w in points.windows(2) {
        let (a, b) = (w[0], w[1]);
        let d = (((b.0 - a.0) as f64).powi(2) + ((b.1 - a.1) as f64).powi(2)).sqrt();
        if run < on {
            if piece.is_empty() {
                piece.push(a);
            }
            piece.push(b);
        }
        run += d;
        if run >= on + off {
            run = 0.0;
        }
        if run >= on && !piece.is_empty() {
            area.draw(&PathElement::new(std::mem::take(&mut piece), style))
                .map_err(err)?;
        }
    }
    if piece.len() > 1 {
        area.draw(&PathElement::new(piece, style)).map_err(err)?;
    }
    Ok(())
}

fn draw_frame(area: &Draw, sc: &Scene, data: &Data, t: f64) -> DrawResult {
    let st = state_at(&data.rows, t);
    let (w, h) = (sc.size.0 as i32, sc.size.1 as i32);
    area.fill(&WHITE).map_err(err)?;
    // The desired path, dashed, and the path so far.
    let desired: Vec<(i32, i32)> = data.path.iter().map(|p| sc.px(p[3], p[4])).collect();
    dashed(area, &desired, 8.0, 6.0, GREY.stroke_width(1))?;
    let mut so_far: Vec<(i32, i32)> = data
        .path
        .iter()
        .take_while(|p| p[0] <= t)
        .map(|p| sc.px(p[1], p[2]))
        .collect();
    so_far.push(sc.px(st[X], st[Y]));
    area.draw(&PathElement::new(so_far, BLUE.stroke_width(2)))
        .map_err(err)?;

    // The hull: fins at the tail, the elliptic outline, the slot and the mass.
    let (a, b) = (0.5 * sc.length, 0.5 * sc.diameter);
    for side in [1.0, -1.0] {
        let fin = vec![
            sc.body(&st, -0.62 * a, side * 0.75 * b),
            sc.body(&st, -a, side * 1.7 * b),
            sc.body(&st, -0.97 * a, side * 0.2 * b),
        ];
        area.draw(&Polygon::new(fin.clone(), HULL_FILL.filled()))
            .map_err(err)?;
        let mut edge = fin;
        edge.push(edge[0]);
        area.draw(&PathElement::new(edge, HULL_EDGE.stroke_width(1)))
            .map_err(err)?;
    }
    let outline: Vec<(i32, i32)> = (0..72)
        .map(|k| {
            let u = k as f64 * std::f64::consts::TAU / 72.0;
            sc.body(&st, a * libm::cos(u), b * libm::sin(u))
        })
        .collect();
    area.draw(&Polygon::new(outline.clone(), HULL_FILL.filled()))
        .map_err(err)?;
    let mut edge = outline;
    edge.push(edge[0]);
    area.draw(&PathElement::new(edge, HULL_EDGE.stroke_width(2)))
        .map_err(err)?;
    let l2 = sc.half_slot;
    // An end is red while the mass touches it, and flashes for 0.35 s of the GIF's time (at
    // most 2 s of the run's) after an impact, as in the report's viewer.
    let mut touching = touching(&st, l2);
    let window = (0.35 * sc.speed).min(2.0);
    if touching == 0.0 && state_at(&data.rows, t - window)[CONTACTS] < st[CONTACTS] {
        touching = st[S].signum();
    }
    area.draw(&PathElement::new(
        vec![sc.body(&st, -l2, 0.0), sc.body(&st, l2, 0.0)],
        HULL_EDGE.stroke_width(2),
    ))
    .map_err(err)?;
    for end in [1.0, -1.0] {
        let color = if touching == end { CONTACT } else { HULL_EDGE };
        let tick = 0.35 * b;
        area.draw(&PathElement::new(
            vec![sc.body(&st, end * l2, -tick), sc.body(&st, end * l2, tick)],
            color.stroke_width(3),
        ))
        .map_err(err)?;
    }
    let m = sc.body(&st, st[S].clamp(-2.0 * l2, 2.0 * l2), 0.0);
    area.draw(&Circle::new(m, 5, BLACK.filled())).map_err(err)?;

    // The thrust arrow behind the tail, along the body axis; half a hull for the run's peak.
    if data.f_peak > 0.0 && st[F] > 0.0 {
        let len = 0.5 * sc.length * st[F] / data.f_peak;
        let tail = -a - 0.06 * sc.length;
        let head = (tail - len).min(tail - 1e-9);
        let shaft = vec![sc.body(&st, head, 0.0), sc.body(&st, tail, 0.0)];
        area.draw(&PathElement::new(shaft, GREEN.stroke_width(3)))
            .map_err(err)?;
        let hl = (0.08 * sc.length).min(0.4 * len.max(0.05 * sc.length));
        let tip = vec![
            sc.body(&st, tail, 0.0),
            sc.body(&st, tail - hl, 0.5 * hl),
            sc.body(&st, tail - hl, -0.5 * hl),
        ];
        area.draw(&Polygon::new(tip, GREEN.filled())).map_err(err)?;
    }

    // The desired point q_d.
    let (qx, qy) = sc.px(st[XD], st[YD]);
    for (dx, dy) in [(1, 1), (1, -1)] {
        area.draw(&PathElement::new(
            vec![(qx - 6 * dx, qy - 6 * dy), (qx + 6 * dx, qy + 6 * dy)],
            ORANGE.stroke_width(3),
        ))
        .map_err(err)?;
    }
    text(area, "q_d", (qx + 8, qy + 2), 13, ORANGE)?;

    // The strip below is drawn over whatever of the scene reached it.
    let y0 = sc.scene_h;
    area.draw(&Rectangle::new([(0, y0), (w, h)], WHITE.filled()))
        .map_err(err)?;
    // Readouts (on a white box) and a scale bar.
    area.draw(&Rectangle::new(
        [(0, 0), ((0.72 * w as f64) as i32, 40)],
        WHITE.mix(0.85).filled(),
    ))
    .map_err(err)?;
    let contacts = st[CONTACTS];
    let top = format!(
        "t = {:.1} s   F = {:.2} N   \u{3b8} = {:.1}\u{b0}   impacts so far: {}",
        t,
        st[F],
        st[THETA].to_degrees(),
        contacts
    );
    text(area, &top, (8, 6), 14, INK)?;
    let title = format!("{}, \u{d7}{} real time", sc.name, sc.speed);
    text(area, &title, (8, 24), 12, GREY)?;
    let bar_m = nice_length(0.25 * w as f64 / sc.scale);
    let bar_px = (bar_m * sc.scale).round() as i32;
    let (bx, by) = (w - 12 - bar_px, sc.scene_h - 12);
    area.draw(&PathElement::new(
        vec![
            (bx, by - 4),
            (bx, by),
            (bx + bar_px, by),
            (bx + bar_px, by - 4),
        ],
        INK.stroke_width(1),
    ))
    .map_err(err)?;
    text(
        area,
        &format!("{bar_m} m"),
        (bx + bar_px / 2 - 12, by - 18),
        12,
        INK,
    )?;

    // The strip below: the slot enlarged, then s over the stretch.
    area.draw(&PathElement::new(
        vec![(0, y0), (w, y0)],
        LIGHT.stroke_width(1),
    ))
    .map_err(err)?;
    let mid = y0 + (h - y0) / 2 + 6;
    let (g0, g1) = (24, (0.36 * w as f64) as i32);
    let gx = |s: f64| g0 + ((s + l2) / (2.0 * l2) * (g1 - g0) as f64).round() as i32;
    text(
        area,
        &format!("slot, enlarged: s = {:.1} cm", 100.0 * st[S]),
        (g0 - 8, y0 + 4),
        12,
        INK,
    )?;
    area.draw(&PathElement::new(
        vec![(gx(-l2), mid), (gx(l2), mid)],
        HULL_EDGE.stroke_width(3),
    ))
    .map_err(err)?;
    for end in [1.0, -1.0] {
        let color = if touching == end { CONTACT } else { HULL_EDGE };
        let x = gx(end * l2);
        let width = if touching == end { 5 } else { 3 };
        area.draw(&PathElement::new(
            vec![(x, mid - 11), (x, mid + 11)],
            color.stroke_width(width),
        ))
        .map_err(err)?;
    }
    if st[SC].is_finite() {
        let x = gx(st[SC].clamp(-l2, l2));
        let tri = vec![(x - 5, mid - 17), (x + 5, mid - 17), (x, mid - 9)];
        area.draw(&Polygon::new(tri, ORANGE.filled()))
            .map_err(err)?;
    }
    let mx = gx(st[S].clamp(-1.1 * l2, 1.1 * l2));
    area.draw(&Circle::new((mx, mid), 7, BLACK.filled()))
        .map_err(err)?;

    let (p0, p1) = ((0.47 * w as f64) as i32, w - 10);
    let (q0, q1) = (y0 + 18, h - 8);
    let (t0, t1) = sc.stretch;
    let tx = |t: f64| p0 + ((t - t0) / (t1 - t0) * (p1 - p0) as f64).round() as i32;
    let sy = |s: f64| {
        let f = (s / (1.25 * l2)).clamp(-1.0, 1.0);
        ((q0 + q1) as f64 / 2.0 - f * (q1 - q0) as f64 / 2.0).round() as i32
    };
    text(area, "s over the stretch", (p0, y0 + 4), 12, INK)?;
    text(area, "+l/2", (p0 - 30, sy(l2) - 6), 11, GREY)?;
    text(area, "\u{2212}l/2", (p0 - 30, sy(-l2) - 6), 11, GREY)?;
    for end in [l2, -l2] {
        dashed(
            area,
            &[(p0, sy(end)), (p1, sy(end))],
            5.0,
            4.0,
            GREY.stroke_width(1),
        )?;
    }
    let trace: Vec<(i32, i32)> = data
        .rows
        .iter()
        .filter(|r| r[T] >= t0 && r[T] <= t1 && r[S].is_finite())
        .map(|r| (tx(r[T]), sy(r[S])))
        .collect();
    area.draw(&PathElement::new(trace, BLUE.stroke_width(1)))
        .map_err(err)?;
    let cx = tx(t);
    area.draw(&PathElement::new(
        vec![(cx, q0 - 2), (cx, q1 + 2)],
        VERMILLION.stroke_width(2),
    ))
    .map_err(err)?;
    if !sc.end_stops {
        text(area, "no end stops", (g1 - 70, y0 + 4), 11, GREY)?;
    }
    Ok(())
}

/// +1 / -1 while the mass touches the upper / lower end (at rest there, or within 0.5% of it),
/// else 0.
fn touching(st: &Row, half: f64) -> f64 {
    if st[AT_STOP] != 0.0 {
        st[AT_STOP].signum()
    } else if st[S].abs() >= 0.995 * half {
        st[S].signum()
    } else {
        0.0
    }
}

/// 1, 2 or 5 times a power of ten, at most `x`.
fn nice_length(x: f64) -> f64 {
    let e = libm::floor(libm::log10(x.max(1e-9)));
    let p = libm::pow(10.0, e);
    let f = x / p;
    let m = if f >= 5.0 {
        5.0
    } else if f >= 2.0 {
        2.0
    } else {
        1.0
    };
    format!("{}", m * p).parse().unwrap_or(m * p)
}

/// A fixed palette: the scene's colours, their blends with white, and a grey ramp; the last
/// entry is the transparent index of the frames after the first.
fn palette() -> Vec<[u8; 3]> {
    let base = [
        WHITE, BLACK, INK, GREY, LIGHT, HULL_FILL, HULL_EDGE, CONTACT, BLUE, GREEN, ORANGE,
        VERMILLION,
    ];
    let mut out: Vec<[u8; 3]> = Vec::new();
    let mut add = |c: [u8; 3]| {
        if !out.contains(&c) {
            out.push(c);
        }
    };
    for c in base {
        add([c.0, c.1, c.2]);
    }
    for c in base {
        for k in 1..8 {
            let f = k as f64 / 8.0;
            let mix = |v: u8| (v as f64 * f + 255.0 * (1.0 - f)).round() as u8;
            add([mix(c.0), mix(c.1), mix(c.2)]);
        }
    }
    for k in 0..32 {
        let v = (k * 255 / 31) as u8;
        add([v, v, v]);
    }
    out.truncate(255);
    out
}

/// Maps RGB pixels to the nearest palette entry (squared distance, the lower index on ties).
struct Quantizer {
    palette: Vec<[u8; 3]>,
    cache: HashMap<[u8; 3], u8>,
}

impl Quantizer {
    fn index(&mut self, c: [u8; 3]) -> u8 {
        if let Some(i) = self.cache.get(&c) {
            return *i;
        }
        let d = |p: &[u8; 3]| {
            (0..3)
                .map(|k| (p[k] as i32 - c[k] as i32).pow(2))
                .sum::<i32>()
        };
        let (i, _) = self
            .palette
            .iter()
            .enumerate()
            .min_by_key(|(i, p)| (d(p), *i))
            .unwrap_or((0, &[0, 0, 0]));
        self.cache.insert(c, i as u8);
        i as u8
    }
}

/// Renders the stretch `opts` of the run in `run_dir` to the GIF `out`.
pub fn animate(run_dir: &Path, opts: &Options, out: &Path) -> Result<Animation, AnimateError> {
    let Options {
        from,
        to,
        fps,
        speed,
        size,
    } = *opts;
    let input = |m: String| Err(AnimateError::Input(m));
    if !(from.is_finite() && to.is_finite() && from < to) {
        return input(format!("--from {from} --to {to}: expected from < to"));
    }
    if !(fps.is_finite() && (1.0..=50.0).contains(&fps)) {
        return input(format!("--fps {fps}: expected 1 to 50 frames a second"));
    }
    if !(speed.is_finite() && speed > 0.0 && speed <= 1e4) {
        return input(format!(
            "--speed {speed}: expected more than 0 (1 is real time), at most 1e4"
        ));
    }
    let (w, h) = size;
    if !(200..=2000).contains(&w) || !(150..=2000).contains(&h) {
        return input(format!(
            "--size {w}x{h}: expected 200 to 2000 by 150 to 2000 px"
        ));
    }
    let delay_cs = (100.0 / fps).round().max(1.0) as u16;
    let dt = delay_cs as f64 / 100.0 * speed;
    let frames = ((to - from) / dt + 1e-9).floor() as usize + 1;
    if frames > MAX_FRAMES {
        return input(format!(
            "{frames} frames (from {from} to {to} s at x{speed}, {fps} frames a second): at most {MAX_FRAMES}; raise --speed or lower --fps"
        ));
    }
    // The GIF's place first, before any work: in a run's folder (or any output folder of
    // mmauv's) it is claimed there, and replaces only an animation; anywhere else it is a new
    // file. The run is read under a shared lock, so no mmauv writes it meanwhile (unless the
    // GIF goes into the run's own folder, which the target holds locked already).
    let toml_path = run_dir.join("scenario.toml");
    if let Err(source) = std::fs::metadata(&toml_path) {
        return Err(AnimateError::Read {
            path: toml_path,
            source,
        });
    }
    let target = FileTarget::take(out, is_gif)?;
    let _reading = match target.holds_folder() {
        Some(held) if crate::outdir::absolute(run_dir) == held => None,
        _ => Some(crate::outdir::read_lock(run_dir)?),
    };
    let text = crate::input::read_input_file(&toml_path).map_err(|source| AnimateError::Read {
        path: toml_path.clone(),
        source,
    })?;
    let loaded = scenario::parse(&text, Origin::File(toml_path.clone()), run_dir, &[])
        .map_err(|e| AnimateError::Input(e.to_string()))?;
    let s = &loaded.scenario;
    let data = read(&run_dir.join("timeseries.csv"), from, to)?;
    let (r0, r1) = data.span;
    if from < r0 || to > r1 {
        return input(format!(
            "--from {from} --to {to}: the run spans t = {r0} to {r1} s"
        ));
    }
    if data.rows.len() < 2 {
        return input(format!(
            "the run has fewer than two samples between {from} and {to} s"
        ));
    }
    // A fixed camera on the stretch: the box of the hull, its fins and the thrust arrow over
    // every sample of it, with a margin.
    let (a, b) = (0.5 * s.hull.length, 0.5 * s.hull.diameter);
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for r in data.rows.iter().filter(|r| r[T] >= from && r[T] <= to) {
        if !(r[X].is_finite() && r[Y].is_finite() && r[THETA].is_finite()) {
            continue;
        }
        let (c, sn) = (libm::cos(r[THETA]), libm::sin(r[THETA]));
        for (bx, by) in [
            (1.05 * a, 0.0),
            (-1.7 * a, 0.0),
            (-a, 1.7 * b),
            (-a, -1.7 * b),
            (0.0, b),
            (0.0, -b),
        ] {
            let p = [r[X] + bx * c - by * sn, r[Y] + bx * sn + by * c];
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
    }
    if !(lo[0].is_finite() && lo[1].is_finite()) {
        return input(format!("no finite position between {from} and {to} s"));
    }
    let scene_h = (h as f64 * 0.72).round() as i32;
    let span_x = 1.1 * (hi[0] - lo[0]);
    let span_y = 1.1 * (hi[1] - lo[1]) + 50.0 / scene_h as f64 * (hi[1] - lo[1]);
    let scale = (w as f64 / span_x).min(scene_h as f64 / span_y);
    let scene = Scene {
        name: s.name.clone(),
        length: s.hull.length,
        diameter: s.hull.diameter,
        half_slot: 0.5 * s.model.moving_mass.slot_length,
        end_stops: s.end_stops,
        centre: (0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])),
        scale,
        size,
        scene_h,
        speed,
        stretch: (from, to),
    };

    register_fonts();
    let pal = palette();
    let transparent = pal.len() as u8;
    let mut flat: Vec<u8> = pal.iter().flatten().copied().collect();
    flat.resize(256 * 3, 0);
    let mut q = Quantizer {
        palette: pal,
        cache: HashMap::new(),
    };
    let mut gif_bytes = Vec::new();
    {
        let fail = |e: gif::EncodingError| {
            AnimateError::Output(OutputError {
                path: out.to_path_buf(),
                source: io::Error::other(e.to_string()),
            })
        };
        let mut enc = gif::Encoder::new(&mut gif_bytes, w as u16, h as u16, &flat).map_err(fail)?;
        enc.set_repeat(gif::Repeat::Infinite).map_err(fail)?;
        let mut rgb = vec![0u8; (w * h * 3) as usize];
        let mut previous: Option<Vec<u8>> = None;
        for k in 0..frames {
            let t = from + k as f64 * dt;
            draw_frame(
                &BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area(),
                &scene,
                &data,
                t,
            )
            .map_err(|e| {
                AnimateError::Output(OutputError {
                    path: out.to_path_buf(),
                    source: io::Error::other(format!("drawing failed: {e}")),
                })
            })?;
            let idx: Vec<u8> = rgb
                .chunks_exact(3)
                .map(|p| q.index([p[0], p[1], p[2]]))
                .collect();
            let frame = match &previous {
                None => gif::Frame {
                    width: w as u16,
                    height: h as u16,
                    buffer: Cow::Borrowed(&idx),
                    delay: delay_cs,
                    ..gif::Frame::default()
                },
                Some(prev) => changed(prev, &idx, w, h, transparent, delay_cs),
            };
            enc.write_frame(&frame).map_err(fail)?;
            drop(frame);
            previous = Some(idx);
        }
    }
    target.write(|f| io::Write::write_all(f, &gif_bytes))?;
    Ok(Animation {
        frames,
        delay_cs,
        bytes: gif_bytes.len(),
    })
}

/// True for a GIF file (its signature): the only kind of file of an output folder that
/// [`animate`] replaces.
fn is_gif(path: &Path) -> bool {
    let mut head = [0u8; 6];
    std::fs::File::open(path)
        .and_then(|mut f| io::Read::read_exact(&mut f, &mut head))
        .is_ok_and(|()| &head == b"GIF89a" || &head == b"GIF87a")
}

/// The frame that turns `prev` into `next`: the rectangle of changed pixels, the unchanged ones
/// in it transparent (a 1-pixel frame when nothing changed).
fn changed(
    prev: &[u8],
    next: &[u8],
    w: u32,
    h: u32,
    transparent: u8,
    delay: u16,
) -> gif::Frame<'static> {
    let (w, h) = (w as usize, h as usize);
    let (mut x0, mut y0, mut x1, mut y1) = (w, h, 0, 0);
    for y in 0..h {
        for x in 0..w {
            if prev[y * w + x] != next[y * w + x] {
                x0 = x0.min(x);
                x1 = x1.max(x + 1);
                y0 = y0.min(y);
                y1 = y1.max(y + 1);
            }
        }
    }
    if x0 >= x1 {
        (x0, y0, x1, y1) = (0, 0, 1, 1);
    }
    let mut buffer = Vec::with_capacity((x1 - x0) * (y1 - y0));
    for y in y0..y1 {
        for x in x0..x1 {
            let i = y * w + x;
            buffer.push(if prev[i] == next[i] {
                transparent
            } else {
                next[i]
            });
        }
    }
    gif::Frame {
        left: x0 as u16,
        top: y0 as u16,
        width: (x1 - x0) as u16,
        height: (y1 - y0) as u16,
        buffer: Cow::Owned(buffer),
        delay,
        dispose: gif::DisposalMethod::Keep,
        transparent: Some(transparent),
        ..gif::Frame::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_palette_fits_a_gif_and_maps_its_own_colours_to_themselves() {
        let pal = palette();
        assert!(pal.len() < 256);
        let mut q = Quantizer {
            palette: pal.clone(),
            cache: HashMap::new(),
        };
        for (i, c) in pal.iter().enumerate() {
            assert_eq!(q.index(*c) as usize, i);
        }
    }

    #[test]
    fn states_are_interpolated_between_rows() {
        let mut a = [0.0; NAMES.len()];
        let mut b = a;
        b[T] = 1.0;
        b[X] = 2.0;
        b[CONTACTS] = 1.0;
        a[CONTACTS] = 0.0;
        let st = state_at(&[a, b], 0.25);
        assert_eq!((st[T], st[X], st[CONTACTS]), (0.25, 0.5, 0.0));
        assert_eq!(state_at(&[a, b], 1.0)[X], 2.0);
        assert_eq!(nice_length(0.7), 0.5);
        assert_eq!(nice_length(3.0), 2.0);
    }
}
