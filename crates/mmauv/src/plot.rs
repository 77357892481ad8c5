//! Plots, PNG and SVG, with nothing taken from the host system: the DejaVu Sans font is embedded
//! (the `dejavu` crate) and registered with plotters' `ab_glyph` text renderer at first use.
//!
//! A [`Figure`] is a vertical stack of [`Panel`]s, each with line series, horizontal reference
//! lines and shaded bands; [`save`] renders it to `<stem>.png` and `<stem>.svg`, atomically.
//! [`run_plots`] makes the four plots of a run.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{FontStyle, register_font};

use crate::buffer::{Channel, PlotBuffer};
use crate::output::{OutputError, write_atomic};
use crate::scenario::Scenario;

/// Okabe-Ito colours, distinguishable with the common colour-vision deficiencies.
pub mod colors {
    use plotters::style::RGBColor;
    /// Blue.
    pub const BLUE: RGBColor = RGBColor(0, 114, 178);
    /// Orange.
    pub const ORANGE: RGBColor = RGBColor(230, 159, 0);
    /// Bluish green.
    pub const GREEN: RGBColor = RGBColor(0, 158, 115);
    /// Vermillion.
    pub const VERMILLION: RGBColor = RGBColor(213, 94, 0);
    /// Reddish purple.
    pub const PURPLE: RGBColor = RGBColor(204, 121, 167);
    /// Sky blue.
    pub const SKY: RGBColor = RGBColor(86, 180, 233);
    /// Grey for limits and references.
    pub const GREY: RGBColor = RGBColor(110, 110, 110);
}
use colors::{BLUE, GREEN, GREY, ORANGE, PURPLE, VERMILLION};

/// The family name the embedded fonts are registered under.
pub(crate) const FONT: &str = "sans-serif";

/// Dashed series with more points than this are drawn solid (see `draw_panel`).
const MAX_DASHED_POINTS: usize = 20_000;

/// Registers the embedded DejaVu Sans (regular and bold) with plotters, once.
pub(crate) fn register_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The embedded fonts are valid TrueType files; a failure here is a build defect.
        let fonts = [
            (FontStyle::Normal, dejavu::sans::regular()),
            (FontStyle::Bold, dejavu::sans::bold()),
        ];
        for (style, bytes) in fonts {
            assert!(
                register_font(FONT, style, bytes).is_ok(),
                "the embedded DejaVu font is valid"
            );
        }
    });
}

/// One line on a panel.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend text; empty for none.
    pub label: String,
    /// Colour.
    pub color: RGBColor,
    /// Dashed instead of solid.
    pub dashed: bool,
    /// Points `(x, y)`.
    pub points: Vec<(f64, f64)>,
}

impl Series {
    /// A solid line.
    pub fn line(label: &str, color: RGBColor, points: Vec<(f64, f64)>) -> Self {
        Series {
            label: label.into(),
            color,
            dashed: false,
            points,
        }
    }

    /// A dashed line.
    pub fn dashed(label: &str, color: RGBColor, points: Vec<(f64, f64)>) -> Self {
        Series {
            dashed: true,
            ..Series::line(label, color, points)
        }
    }
}

/// A shaded band between two curves over the same x values.
#[derive(Clone, Debug)]
pub struct Band {
    /// Legend text; empty for none.
    pub label: String,
    /// Colour (drawn translucent).
    pub color: RGBColor,
    /// `(x, low, high)`.
    pub points: Vec<(f64, f64, f64)>,
}

/// Filled rectangles `(x0, x1, y0, y1)` with a colour each (histograms, heat maps).
#[derive(Clone, Debug, Default)]
pub struct Cells {
    /// The rectangles and their colours.
    pub cells: Vec<([f64; 4], RGBColor)>,
    /// Legend entries for colours that mean something: `(label, colour)`, a filled swatch each.
    pub legend: Vec<(String, RGBColor)>,
}

/// One set of axes.
#[derive(Clone, Debug, Default)]
pub struct Panel {
    /// Axis label of x, with unit.
    pub x_label: String,
    /// Axis label of y, with unit.
    pub y_label: String,
    /// Lines.
    pub series: Vec<Series>,
    /// Shaded bands, drawn below the lines.
    pub bands: Vec<Band>,
    /// Filled cells, drawn first.
    pub cells: Option<Cells>,
    /// Horizontal reference lines `(y, label)`, dashed grey; each distinct label once in the
    /// legend.
    pub hlines: Vec<(f64, String)>,
    /// Fixed x range; otherwise the data's.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range; otherwise the data's, padded.
    pub y_range: Option<(f64, f64)>,
    /// Same metres per pixel on both axes (trajectory plots).
    pub equal_aspect: bool,
    /// Relative height in the figure (0 counts as 1).
    pub weight: u32,
    /// The x data are `log10` of the values: label the ticks with the values.
    pub x_log10: bool,
    /// No tick labels on y (colour bars).
    pub hide_y_ticks: bool,
    /// The legend may cover the data (a heat map, whose cells fill the axes); otherwise the y
    /// range is extended upwards to make room for it.
    pub legend_over_data: bool,
    /// The least span of the automatic y range, centred on the data (0: none): a resolution
    /// below which variations are drawn flat rather than magnified.
    pub y_min_span: f64,
}

/// A titled stack of panels.
#[derive(Clone, Debug)]
pub struct Figure {
    /// Title over the figure.
    pub title: String,
    /// Panels from top to bottom.
    pub panels: Vec<Panel>,
    /// Pixel size.
    pub size: (u32, u32),
}

fn span(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// Pads a range by 5% on each side, and widens a degenerate one.
fn padded((lo, hi): (f64, f64)) -> (f64, f64) {
    let w = hi - lo;
    if w <= 1e-12 * lo.abs().max(hi.abs()).max(1e-300) {
        let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        (lo - d, hi + d)
    } else {
        (lo - 0.05 * w, hi + 0.05 * w)
    }
}

impl Panel {
    /// The number of entries its legend has.
    fn legend_entries(&self) -> usize {
        let mut hline_labels: Vec<&str> = self
            .hlines
            .iter()
            .map(|h| h.1.as_str())
            .filter(|l| !l.is_empty())
            .collect();
        hline_labels.dedup();
        self.series.iter().filter(|s| !s.label.is_empty()).count()
            + self.cells.as_ref().map_or(0, |c| c.legend.len())
            + self.bands.iter().filter(|b| !b.label.is_empty()).count()
            + hline_labels.len()
    }

    fn data_x(&self) -> Option<(f64, f64)> {
        let xs = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.0));
        let bx = self.bands.iter().flat_map(|b| b.points.iter().map(|p| p.0));
        let cx = self
            .cells
            .iter()
            .flat_map(|c| c.cells.iter().flat_map(|(r, _)| [r[0], r[1]]));
        span(xs.chain(bx).chain(cx))
    }

    fn data_y(&self) -> Option<(f64, f64)> {
        let ys = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.1));
        let by = self
            .bands
            .iter()
            .flat_map(|b| b.points.iter().flat_map(|p| [p.1, p.2]));
        let cy = self
            .cells
            .iter()
            .flat_map(|c| c.cells.iter().flat_map(|(r, _)| [r[2], r[3]]));
        let hy = self.hlines.iter().map(|h| h.0);
        span(ys.chain(by).chain(cy).chain(hy))
    }
}

/// A tick label: at most six decimals, no trailing zeros, no `-0`.
fn tick(v: &f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

/// The tick labels of a linear axis over `(lo, hi)`: as many decimals as tell neighbouring ticks
/// apart (about seven per axis), and powers of ten where that would take more than six; a tick
/// within rounding of zero reads 0.
fn ticker((lo, hi): (f64, f64)) -> impl Fn(&f64) -> String {
    let step = (hi - lo).abs() / 7.0;
    let decimals = if step > 0.0 && step.is_finite() {
        (1 - libm::floor(libm::log10(step)) as i32).max(0)
    } else {
        0
    };
    let largest = lo.abs().max(hi.abs());
    let scientific = decimals > 6;
    // Mantissa decimals that tell ticks apart at the axis's largest magnitude.
    let digits = (libm::floor(libm::log10(largest / step)) as i32).clamp(1, 6) as usize;
    move |v: &f64| {
        if v.abs() < 1e-9 * step {
            "0".into()
        } else if scientific {
            format!("{v:.digits$e}")
        } else {
            let d = decimals as usize;
            tick(&format!("{v:.d$}").parse().unwrap_or(*v))
        }
    }
}

/// The ticks of a `log10` axis over `(lo, hi)` (in log10 units): the values 1, 2 and 5 times a
/// power of ten inside the range, and the range's ends (to three significant digits), with
/// ticks too close to an end dropped. Returns `(position, label)`.
fn log_ticks((lo, hi): (f64, f64)) -> Vec<(f64, String)> {
    let value = |v: f64| {
        let x = libm::pow(10.0, v);
        let digits = (2 - libm::floor(libm::log10(x)) as i32).max(0) as usize;
        tick(&format!("{x:.digits$}").parse().unwrap_or(x))
    };
    let span = hi - lo;
    let mut out = vec![(lo, value(lo))];
    let (first, last) = (libm::floor(lo) as i32, libm::ceil(hi) as i32);
    for decade in first..=last {
        for m in [1.0, 2.0, 5.0] {
            let at = libm::log10(m) + f64::from(decade);
            if at > lo + 0.04 * span && at < hi - 0.04 * span {
                out.push((at, value(at)));
            }
        }
    }
    out.push((hi, value(hi)));
    out
}

/// A line cut into pieces at its sharp turns, so that no piece turns back on itself.
///
/// plotters joins the segments of a wide line with mitres, and a mitre at a near reversal (a
/// min-max decimated band zigzags between its extremes every pixel) reaches far beyond the
/// line, across the figure. The pieces meet at the turning points, so the line looks the same;
/// points within a third of a pixel of the last one kept are dropped (they draw nothing, and a
/// segment of no length has no direction to join at). `scale` is pixels per unit on x and y,
/// to measure lengths and angles as drawn.
fn pieces(points: &[(f64, f64)], scale: (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let px = |a: (f64, f64), b: (f64, f64)| ((b.0 - a.0) * scale.0, (b.1 - a.1) * scale.1);
    let mut out = Vec::new();
    let mut piece: Vec<(f64, f64)> = Vec::new();
    for (k, &p) in points.iter().enumerate() {
        match piece.as_slice() {
            [.., b]
                if k + 1 < points.len() && {
                    let d = px(*b, p);
                    libm::hypot(d.0, d.1) < 1.0 / 3.0
                } =>
            {
                continue;
            }
            [.., a, b] => {
                let (d1, d2) = (px(*a, *b), px(*b, p));
                let dot = d1.0 * d2.0 + d1.1 * d2.1;
                // A turn of more than 120 degrees: a mitre over twice the line's width.
                if dot < -0.5 * libm::hypot(d1.0, d1.1) * libm::hypot(d2.0, d2.1) {
                    let last = *b;
                    out.push(std::mem::take(&mut piece));
                    piece.push(last);
                }
            }
            _ => {}
        }
        piece.push(p);
    }
    out.push(piece);
    out
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    font: u32,
) -> DrawResult<DB> {
    // A range that is not finite (a panel of metrics no run has, such as the `_settled` ones of
    // runs that end before `settle_time`) is drawn as an empty unit range, not handed to
    // plotters, which asserts on it.
    let finite = |r: (f64, f64)| {
        if r.0.is_finite() && r.1.is_finite() {
            r
        } else {
            (0.0, 1.0)
        }
    };
    let x = finite(
        panel
            .x_range
            .unwrap_or_else(|| panel.data_x().unwrap_or((0.0, 1.0))),
    );
    let x = if x.1 > x.0 { x } else { padded(x) };
    let mut y = finite(panel.y_range.unwrap_or_else(|| {
        let (lo, hi) = panel.data_y().unwrap_or((0.0, 1.0));
        let short = panel.y_min_span - (hi - lo);
        padded(if short > 0.0 {
            (lo - 0.5 * short, hi + 0.5 * short)
        } else {
            (lo, hi)
        })
    }));
    let mut x = x;
    // Room for the longest tick label beside the axis description.
    let y_label_chars = [y.0, y.1, 0.5 * (y.0 + y.1)]
        .iter()
        .map(|v| ticker(y)(v).chars().count() as u32)
        .max()
        .unwrap_or(4)
        .max(4);
    let build = |x: (f64, f64), y: (f64, f64)| {
        ChartBuilder::on(area)
            .margin(12)
            .margin_right(font * 2)
            .x_label_area_size(font * 5 / 2)
            .y_label_area_size(font * 2 + y_label_chars * font * 3 / 5)
            .build_cartesian_2d(x.0..x.1, y.0..y.1)
    };
    if panel.equal_aspect {
        // Widen whichever range is short so that a metre is as long on both axes.
        let probe = build(x, y)?;
        let (pw, ph) = probe.plotting_area().dim_in_pixel();
        let per_px = ((x.1 - x.0) / pw as f64).max((y.1 - y.0) / ph as f64);
        let (cx, cy) = (0.5 * (x.0 + x.1), 0.5 * (y.0 + y.1));
        let (hw, hh) = (0.5 * per_px * pw as f64, 0.5 * per_px * ph as f64);
        x = (cx - hw, cx + hw);
        y = (cy - hh, cy + hh);
    }
    // Room above the data for the legend, so that it never covers a curve or a reference line.
    let entries = panel.legend_entries();
    if entries > 0 && !panel.legend_over_data && !panel.equal_aspect {
        let probe = build(x, y)?;
        let plot_h = probe.plotting_area().dim_in_pixel().1 as f64;
        let legend_h = entries as f64 * (f64::from(font) * 1.35) + 16.0;
        if plot_h > 2.0 * legend_h {
            let grow = (y.1 - y.0) * legend_h / (plot_h - legend_h);
            y = (y.0, y.1 + grow);
        }
    }
    let mut chart = build(x, y)?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .label_style((FONT, font))
        .axis_desc_style((FONT, font))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(205, 205, 205))
        .x_labels(if panel.x_log10 { 0 } else { 8 })
        .y_labels(if panel.hide_y_ticks { 0 } else { 7 })
        .x_label_formatter(&ticker(x))
        .y_label_formatter(&ticker(y))
        .draw()?;
    if panel.x_log10 {
        // Ticks at 1, 2 and 5 times the powers of ten, and at the range's ends.
        for (at, label) in log_ticks(x) {
            // Backend pixels, made relative to the panel's area, which the text is drawn on.
            let (px, py) = chart.backend_coord(&(at, y.0));
            let (bx, by) = area.get_base_pixel();
            let (px, py) = (px - bx, py - by);
            let style =
                TextStyle::from((FONT, font).into_font()).pos(Pos::new(HPos::Center, VPos::Top));
            area.draw(&Text::new(label, (px, py + 6), style))?;
            area.draw(&PathElement::new(
                vec![(px, py), (px, py + 4)],
                BLACK.stroke_width(1),
            ))?;
        }
    }
    let mut legend = false;
    if let Some(cells) = &panel.cells {
        chart.draw_series(
            cells
                .cells
                .iter()
                .map(|(r, c)| Rectangle::new([(r[0], r[2]), (r[1], r[3])], c.filled())),
        )?;
        for (label, color) in &cells.legend {
            legend = true;
            let color = *color;
            chart
                .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())?
                .label(label.as_str())
                .legend(move |(lx, ly)| {
                    Rectangle::new([(lx, ly - 7), (lx + 24, ly + 7)], color.filled())
                });
        }
    }
    for band in &panel.bands {
        let mut outline: Vec<(f64, f64)> = band.points.iter().map(|p| (p.0, p.2)).collect();
        outline.extend(band.points.iter().rev().map(|p| (p.0, p.1)));
        let color = band.color;
        let drawn = chart.draw_series(std::iter::once(Polygon::new(
            outline,
            color.mix(0.25).filled(),
        )))?;
        if !band.label.is_empty() {
            legend = true;
            drawn.label(band.label.as_str()).legend(move |(lx, ly)| {
                Rectangle::new([(lx, ly - 6), (lx + 24, ly + 6)], color.mix(0.25).filled())
            });
        }
    }
    let mut labelled: Vec<&str> = Vec::new();
    for (value, label) in &panel.hlines {
        let style = GREY.stroke_width(2);
        let drawn = chart.draw_series(DashedLineSeries::new(
            [(x.0, *value), (x.1, *value)],
            8,
            6,
            style,
        ))?;
        if !label.is_empty() && !labelled.contains(&label.as_str()) {
            labelled.push(label);
            legend = true;
            drawn.label(label.as_str()).legend(|(lx, ly)| {
                DashedPathElement::new(vec![(lx, ly), (lx + 24, ly)], 8, 6, GREY.stroke_width(3))
            });
        }
    }
    for s in &panel.series {
        let style = s.color.stroke_width(2);
        // A dense dashed line is drawn solid: its dashes would fill the band anyway, and each
        // one is an element of the SVG.
        let dashed = s.dashed && s.points.len() <= MAX_DASHED_POINTS;
        let drawn = if dashed {
            chart.draw_series(DashedLineSeries::new(
                s.points.iter().copied(),
                10,
                6,
                style,
            ))?
        } else {
            let (pw, ph) = chart.plotting_area().dim_in_pixel();
            let scale = (f64::from(pw) / (x.1 - x.0), f64::from(ph) / (y.1 - y.0));
            chart.draw_series(
                pieces(&s.points, scale)
                    .into_iter()
                    .map(|piece| PathElement::new(piece, style)),
            )?
        };
        if !s.label.is_empty() {
            legend = true;
            let color = s.color;
            drawn.label(s.label.as_str()).legend(move |(lx, ly)| {
                // The swatch looks like the line: dashes for a dashed one.
                let (dash, gap) = if dashed { (8, 6) } else { (24, 1) };
                DashedPathElement::new(
                    vec![(lx, ly), (lx + 24, ly)],
                    dash,
                    gap,
                    color.stroke_width(3),
                )
            });
        }
    }
    if legend {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font((FONT, font))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .draw()?;
    }
    Ok(())
}

fn draw_figure<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, fig: &Figure) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let font = (fig.size.0 / 50).clamp(14, 26);
    let body = root.titled(
        &fig.title,
        (FONT, font * 5 / 4).into_font().style(FontStyle::Bold),
    )?;
    let weights: Vec<u32> = fig.panels.iter().map(|p| p.weight.max(1)).collect();
    let total: u32 = weights.iter().sum();
    let height = body.dim_in_pixel().1 as f64;
    let mut rest = body;
    for (k, panel) in fig.panels.iter().enumerate() {
        let area = if k + 1 == fig.panels.len() {
            rest.clone()
        } else {
            let cut = (height * weights[k] as f64 / total as f64).round() as i32;
            let (top, bottom) = rest.split_vertically(cut);
            rest = bottom;
            top
        };
        draw_panel(&area, panel, font)?;
    }
    root.present()
}

/// Renders `fig` to `<dir>/<stem>.png` and `<dir>/<stem>.svg`.
pub fn save(fig: &Figure, dir: &Path, stem: &str) -> Result<Vec<PathBuf>, OutputError> {
    register_fonts();
    let (w, h) = fig.size;
    let fail = |path: &Path, e: String| OutputError {
        path: path.to_path_buf(),
        source: std::io::Error::other(e),
    };
    let png = dir.join(format!("{stem}.png"));
    let mut rgb = vec![0u8; (w * h * 3) as usize];
    draw_figure(
        BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area(),
        fig,
    )
    .map_err(|e| fail(&png, format!("drawing failed: {e}")))?;
    let mut encoded = Vec::new();
    image::codecs::png::PngEncoder::new(&mut encoded)
        .write_image(&rgb, w, h, image::ColorType::Rgb8)
        .map_err(|e| fail(&png, format!("PNG encoding failed: {e}")))?;
    write_atomic(&png, |f| std::io::Write::write_all(f, &encoded)).map_err(|source| {
        OutputError {
            path: png.clone(),
            source,
        }
    })?;
    let svg = dir.join(format!("{stem}.svg"));
    let mut text = String::new();
    draw_figure(
        SVGBackend::with_string(&mut text, (w, h)).into_drawing_area(),
        fig,
    )
    .map_err(|e| fail(&svg, format!("drawing failed: {e}")))?;
    write_atomic(&svg, |f| std::io::Write::write_all(f, text.as_bytes())).map_err(|source| {
        OutputError {
            path: svg.clone(),
            source,
        }
    })?;
    Ok(vec![png, svg])
}

use image::ImageEncoder;

/// The files [`run_plots`] writes.
pub const RUN_PLOT_FILES: [&str; 8] = [
    "trajectory.png",
    "trajectory.svg",
    "errors.png",
    "errors.svg",
    "mass.png",
    "mass.svg",
    "thrust.png",
    "thrust.svg",
];

/// The four plots of a run: `trajectory`, `errors`, `mass`, `thrust`, drawn from the bounded
/// buffer of the run's samples.
pub fn run_plots(
    dir: &Path,
    scenario: &Scenario,
    buffer: &PlotBuffer,
) -> Result<Vec<PathBuf>, OutputError> {
    let name = &scenario.name;
    let time = "t (s)".to_string();
    let mut written = Vec::new();

    let trajectory = Figure {
        title: format!("{name}: trajectory in the vertical plane"),
        size: (1400, 800),
        panels: vec![Panel {
            x_label: "x (m)".into(),
            y_label: "y (m), up".into(),
            series: vec![
                Series::dashed("desired q_d", GREY, buffer.desired_path()),
                Series::line("vehicle q", BLUE, buffer.path()),
            ],
            equal_aspect: true,
            ..Panel::default()
        }],
    };
    written.extend(save(&trajectory, dir, "trajectory")?);

    let panels = vec![
        Panel {
            x_label: time.clone(),
            y_label: "inertial error (m)".into(),
            series: vec![
                Series::line("x - x_d", BLUE, buffer.points(Channel::Ex)),
                Series::line("y - y_d", VERMILLION, buffer.points(Channel::Ey)),
            ],
            ..Panel::default()
        },
        Panel {
            x_label: time.clone(),
            y_label: "body-frame error (m)".into(),
            series: vec![
                Series::line("e1 (surge)", GREEN, buffer.points(Channel::E1)),
                Series::line("e2 (heave)", PURPLE, buffer.points(Channel::E2)),
            ],
            ..Panel::default()
        },
    ];
    let errors = Figure {
        title: format!("{name}: tracking errors"),
        size: (1400, 900),
        panels,
    };
    written.extend(save(&errors, dir, "errors")?);

    let half = 0.5 * scenario.model.moving_mass.slot_length;
    let mass_panel = |points: &dyn Fn(Channel) -> Vec<(f64, f64)>, y_label: String| {
        // The command first, so that the mass's own line is drawn over it.
        let mut series = Vec::new();
        if buffer.has_offset() {
            series.push(Series::dashed(
                "s_c (commanded)",
                ORANGE,
                points(Channel::Sc),
            ));
        }
        series.push(Series::line("s", BLUE, points(Channel::S)));
        Panel {
            x_label: time.clone(),
            y_label,
            series,
            hlines: vec![
                (half, "slot ends ±l/2".into()),
                (-half, "slot ends ±l/2".into()),
            ],
            ..Panel::default()
        }
    };
    let mut panels = vec![mass_panel(
        &|c| buffer.points(c),
        "offset along the slot (m)".into(),
    )];
    let tail = buffer.tail_points(Channel::S);
    if let (true, Some(first), Some(last)) = (buffer.tail_is_detail(), tail.first(), tail.last()) {
        let mut zoom = mass_panel(
            &|c| buffer.tail_points(c),
            format!("offset (m), last {} s", tick(&(last.0 - first.0))),
        );
        // The slot ends would flatten the detail: the zoom scales to the signal alone, down to
        // a millimetre (finer motion is drawn flat, not magnified into noise).
        zoom.hlines.clear();
        zoom.y_min_span = 1e-3;
        panels.push(zoom);
    }
    let mass = Figure {
        title: format!("{name}: point-mass offset"),
        size: (1400, 350 + 350 * panels.len() as u32),
        panels,
    };
    written.extend(save(&mass, dir, "mass")?);

    let th = scenario.thruster;
    let f_series = || Series::line("F (applied)", BLUE, buffer.points(Channel::F));
    let thrust = Figure {
        title: format!("{name}: thrust"),
        size: (1400, 900),
        panels: vec![
            Panel {
                x_label: time.clone(),
                y_label: "F (N), full range".into(),
                series: vec![f_series()],
                hlines: vec![
                    (th.f_min, "limits f_min, f_max".into()),
                    (th.f_max, "limits f_min, f_max".into()),
                ],
                ..Panel::default()
            },
            Panel {
                x_label: time,
                y_label: "F (N), detail".into(),
                series: vec![f_series()],
                ..Panel::default()
            },
        ],
    };
    written.extend(save(&thrust, dir, "thrust")?);
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_zigzag_is_cut_at_every_reversal_and_a_smooth_line_not_at_all() {
        // A min-max band: up and down every step.
        let zigzag: Vec<(f64, f64)> = (0..100)
            .map(|i| (f64::from(i), if i % 2 == 0 { 1.0 } else { -1.0 }))
            .collect();
        let cut = pieces(&zigzag, (10.0, 100.0));
        assert_eq!(cut.len(), 99, "one piece per segment");
        assert!(cut.iter().all(|p| p.len() == 2));
        // The pieces meet: together they pass through every point, in order.
        let mut joined: Vec<(f64, f64)> = cut[0].clone();
        for p in &cut[1..] {
            assert_eq!(p[0], *joined.last().unwrap());
            joined.extend(&p[1..]);
        }
        assert_eq!(joined, zigzag);

        let smooth: Vec<(f64, f64)> = (0..100)
            .map(|i| (f64::from(i), (f64::from(i) * 0.05).sin()))
            .collect();
        assert_eq!(pieces(&smooth, (10.0, 100.0)), vec![smooth]);
    }

    #[test]
    fn points_closer_than_a_third_of_a_pixel_are_dropped_but_not_the_last() {
        let points = [(0.0, 0.0), (0.01, 0.0), (1.0, 0.0), (1.001, 0.0)];
        assert_eq!(
            pieces(&points, (1.0, 1.0)),
            vec![vec![(0.0, 0.0), (1.0, 0.0), (1.001, 0.0)]]
        );
    }

    #[test]
    fn tick_labels_tell_neighbouring_ticks_apart() {
        let t = ticker((0.0, 0.001));
        assert_eq!(t(&0.0002), "0.0002");
        assert_eq!(t(&1e-20), "0", "rounding noise reads 0");
        let t = ticker((-7e-11, -3e-11));
        assert_eq!(t(&-4e-11), "-4.0e-11");
        assert_eq!(t(&-7e-11), "-7.0e-11", "one mantissa precision per axis");
        assert_eq!(ticker((0.0, 1000.0))(&200.0), "200");
        let ends = log_ticks((libm::log10(3.0), libm::log10(300.0)));
        assert_eq!(ends.first().unwrap().1, "3");
        assert_eq!(ends.last().unwrap().1, "300");
    }
}
