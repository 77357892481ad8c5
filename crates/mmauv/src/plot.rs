//! Plots, PNG and SVG, with nothing taken from the host system: the DejaVu Sans font is embedded
//! (the `dejavu` crate) and registered with plotters' `ab_glyph` text renderer at first use.
//!
//! A [`Figure`] is a vertical stack of [`Panel`]s, each with line series, horizontal reference
//! lines and shaded bands; [`save`] renders it to `<stem>.png` and `<stem>.svg`, atomically.
//! [`run_plots`] makes the four plots of a run.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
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
#[derive(Clone, Debug)]
pub struct Cells {
    /// The rectangles and their colours.
    pub cells: Vec<([f64; 4], RGBColor)>,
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

/// A tick label for a `log10` axis: the value itself, to three significant digits.
fn log_tick(v: &f64) -> String {
    let x = libm::pow(10.0, *v);
    let digits = (2 - x.log10().floor() as i32).max(0) as usize;
    tick(&format!("{x:.digits$}").parse().unwrap_or(x))
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    font: u32,
) -> DrawResult<DB> {
    let x = panel
        .x_range
        .unwrap_or_else(|| panel.data_x().unwrap_or((0.0, 1.0)));
    let x = if x.1 > x.0 { x } else { padded(x) };
    let mut y = panel
        .y_range
        .unwrap_or_else(|| padded(panel.data_y().unwrap_or((0.0, 1.0))));
    let mut x = x;
    let build = |x: (f64, f64), y: (f64, f64)| {
        ChartBuilder::on(area)
            .margin(12)
            .margin_right(font * 2)
            .x_label_area_size(font * 5 / 2)
            .y_label_area_size(font * 4)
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
    let mut chart = build(x, y)?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .label_style((FONT, font))
        .axis_desc_style((FONT, font))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(205, 205, 205))
        .x_labels(8)
        .y_labels(if panel.hide_y_ticks { 0 } else { 7 })
        .x_label_formatter(if panel.x_log10 { &log_tick } else { &tick })
        .y_label_formatter(&tick)
        .draw()?;
    let mut legend = false;
    if let Some(cells) = &panel.cells {
        chart.draw_series(
            cells
                .cells
                .iter()
                .map(|(r, c)| Rectangle::new([(r[0], r[2]), (r[1], r[3])], c.filled())),
        )?;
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
                PathElement::new(vec![(lx, ly), (lx + 24, ly)], GREY.stroke_width(3))
            });
        }
    }
    for s in &panel.series {
        let style = s.color.stroke_width(2);
        let drawn = if s.dashed {
            chart.draw_series(DashedLineSeries::new(
                s.points.iter().copied(),
                10,
                6,
                style,
            ))?
        } else {
            chart.draw_series(LineSeries::new(s.points.iter().copied(), style))?
        };
        if !s.label.is_empty() {
            legend = true;
            let color = s.color;
            drawn.label(s.label.as_str()).legend(move |(lx, ly)| {
                PathElement::new(vec![(lx, ly), (lx + 24, ly)], color.stroke_width(3))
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
    let mut mass_series = vec![Series::line("s", BLUE, buffer.points(Channel::S))];
    if buffer.has_offset() {
        mass_series.push(Series::dashed(
            "s_c (commanded)",
            ORANGE,
            buffer.points(Channel::Sc),
        ));
    }
    let mass = Figure {
        title: format!("{name}: point-mass offset"),
        size: (1400, 700),
        panels: vec![Panel {
            x_label: time.clone(),
            y_label: "offset along the slot (m)".into(),
            series: mass_series,
            hlines: vec![
                (half, "slot ends ±l/2".into()),
                (-half, "slot ends ±l/2".into()),
            ],
            ..Panel::default()
        }],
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
