//! Campaign plots: for random campaigns the percentile envelope of the tracking errors and
//! histograms of the key metrics; for a 1-D sweep each metric against the swept value; for two
//! or more sweep axes a heat map of the plot metric over the first two, with the success
//! boundary drawn.

use std::path::{Path, PathBuf};

use plotters::style::{BLACK, RGBColor};

use super::stats::Envelope;
use super::{Campaign, Dist, RunRecord, RunStatus};
use crate::metrics::Summary;
use crate::output::OutputError;
use crate::plot::colors::{BLUE, GREY, VERMILLION};
use crate::plot::{Band, Cells, Figure, Panel, Series, save};

/// The shading of sweep points where a run fails the success criterion.
const FAILED: RGBColor = RGBColor(250, 222, 210);

/// Heat-map cells where no run has a value of the metric.
const NO_VALUE: RGBColor = RGBColor(200, 200, 200);

/// Every file [`campaign_plots`] may write.
pub const PLOT_FILES: [&str; 8] = [
    "envelope.png",
    "envelope.svg",
    "histograms.png",
    "histograms.svg",
    "sweep.png",
    "sweep.svg",
    "heatmap.png",
    "heatmap.svg",
];

/// Writes the plots that fit the campaign's shape; returns the files.
pub fn campaign_plots(
    dir: &Path,
    c: &Campaign,
    records: &[RunRecord],
    envelope: &Envelope,
) -> Result<Vec<PathBuf>, OutputError> {
    let axes: Vec<(usize, &Vec<toml::Value>)> = c
        .vary
        .iter()
        .enumerate()
        .filter_map(|(k, v)| match &v.dist {
            Dist::Axis(values) => Some((k, values)),
            _ => None,
        })
        .collect();
    let mut written = Vec::new();
    match axes.len() {
        0 => {
            written.extend(save(&envelope_figure(c, envelope), dir, "envelope")?);
            written.extend(save(&histogram_figure(c, records), dir, "histograms")?);
        }
        1 => written.extend(save(
            &sweep_figure(c, records, axes[0].0, axes[0].1),
            dir,
            "sweep",
        )?),
        _ => written.extend(save(&heatmap_figure(c, records, &axes), dir, "heatmap")?),
    }
    Ok(written)
}

fn envelope_figure(c: &Campaign, env: &Envelope) -> Figure {
    let panel = |signal: usize, label: &str| {
        let q = |p: f64| env.quantile(signal, p);
        let (p0, p5, p50, p95, p100) = (q(0.0), q(0.05), q(0.5), q(0.95), q(1.0));
        let band = |lo: &[f64], hi: &[f64]| -> Vec<(f64, f64, f64)> {
            env.times
                .iter()
                .zip(lo.iter().zip(hi))
                .filter(|(_, (a, b))| a.is_finite() && b.is_finite())
                .map(|(t, (a, b))| (*t, *a, *b))
                .collect()
        };
        Panel {
            x_label: "t (s)".into(),
            y_label: label.into(),
            bands: vec![
                Band {
                    label: "min to max".into(),
                    color: GREY,
                    points: band(&p0, &p100),
                },
                Band {
                    label: "5th to 95th percentile".into(),
                    color: BLUE,
                    points: band(&p5, &p95),
                },
            ],
            series: vec![Series::line(
                "median",
                BLUE,
                env.times
                    .iter()
                    .zip(&p50)
                    .filter(|(_, v)| v.is_finite())
                    .map(|(t, v)| (*t, *v))
                    .collect(),
            )],
            ..Panel::default()
        }
    };
    Figure {
        title: format!("{}: tracking errors over {} runs", c.name, c.total_runs()),
        size: (1400, 900),
        panels: vec![panel(0, "x - x_d (m)"), panel(1, "y - y_d (m)")],
    }
}

fn histogram_figure(c: &Campaign, records: &[RunRecord]) -> Figure {
    let panels = c
        .metrics
        .iter()
        .take(6)
        .map(|m| {
            let values: Vec<f64> = records
                .iter()
                .filter(|r| r.status == RunStatus::Ok)
                .filter_map(|r| r.metric(m))
                .collect();
            let (lo, hi) = values
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                    (a.min(v), b.max(v))
                });
            let n_bins = 30;
            let (lo, hi) = if hi > lo {
                (lo, hi)
            } else {
                (lo - 0.5, lo + 0.5)
            };
            let width = (hi - lo) / n_bins as f64;
            let mut counts = vec![0u32; n_bins];
            for v in &values {
                let b = (((v - lo) / width) as usize).min(n_bins - 1);
                counts[b] += 1;
            }
            let mut cells = Cells {
                cells: counts
                    .iter()
                    .enumerate()
                    .filter(|(_, n)| **n > 0)
                    .map(|(b, n)| {
                        let x0 = lo + b as f64 * width;
                        ([x0, x0 + 0.92 * width, 0.0, *n as f64], BLUE)
                    })
                    .collect(),
                ..Cells::default()
            };
            if values.is_empty() {
                cells.cells.clear();
            }
            let bound = c.success.iter().find(|(s, _)| s == m).map(|(_, b)| *b);
            let top = counts.iter().copied().max().unwrap_or(1).max(1) as f64;
            Panel {
                x_label: Summary::label(m),
                y_label: "runs".into(),
                cells: Some(cells),
                series: bound
                    .filter(|b| (lo..=hi).contains(b))
                    .map(|b| {
                        vec![Series::dashed(
                            "success bound",
                            VERMILLION,
                            vec![(b, 0.0), (b, top)],
                        )]
                    })
                    .unwrap_or_default(),
                x_range: Some((lo, hi)),
                y_range: Some((0.0, top * 1.08)),
                ..Panel::default()
            }
        })
        .collect();
    Figure {
        title: format!("{}: metrics over {} runs", c.name, c.total_runs()),
        size: (1400, 350 * c.metrics.len().clamp(1, 6) as u32),
        panels,
    }
}

/// A number for an axis value: the number itself, or its position for non-numbers.
fn coordinate(v: &toml::Value, position: usize) -> f64 {
    match v {
        toml::Value::Float(x) => *x,
        toml::Value::Integer(i) => *i as f64,
        toml::Value::Boolean(b) => f64::from(u8::from(*b)),
        _ => position as f64,
    }
}

/// A short name for a key path: its last component (`controller.k_e` -> `k_e`), with the
/// array item when there is one (`disturbance.surge[0].phase` -> `surge[0].phase`).
fn short(key: &str) -> &str {
    let parts: Vec<(usize, &str)> = key.match_indices('.').collect();
    match parts.len() {
        0 => key,
        n => {
            let last = parts[n - 1].0;
            if n >= 2 && key[..last].ends_with(']') {
                &key[parts[n - 2].0 + 1..]
            } else {
                &key[last + 1..]
            }
        }
    }
}

/// The unit of a key the campaign varies, from where the key is declared (what it is, `"the
/// slot length, m"`: [`crate::scenario::Scenario::meaning`]); `""` for a key without one.
fn key_unit(c: &Campaign, key: &str) -> String {
    c.base
        .meaning(key)
        .and_then(crate::input::reader::unit_of)
        .unwrap_or("")
        .to_string()
}

/// An axis label for the `k`-th varied entry: its key path and unit, `initial.theta (rad)`, or
/// for tied keys their short names and units, `k_e = k_z = k_s (kg/s, kg^2/s, kg m^2/s)`.
fn axis_label(c: &Campaign, k: usize) -> String {
    let keys = &c.vary[k].keys;
    let units: Vec<String> = keys.iter().map(|key| key_unit(c, key)).collect();
    let name = match keys.as_slice() {
        [one] => one.clone(),
        many => many
            .iter()
            .map(|k| short(k))
            .collect::<Vec<_>>()
            .join(" = "),
    };
    let mut distinct = units.clone();
    distinct.dedup();
    if units.iter().all(String::is_empty) {
        name
    } else if distinct.len() == 1 {
        format!("{name} ({})", distinct[0])
    } else {
        format!("{name} ({})", units.join(", "))
    }
}

fn sweep_figure(c: &Campaign, records: &[RunRecord], k: usize, values: &[toml::Value]) -> Figure {
    let per_point = c.runs as usize;
    let xs: Vec<f64> = values
        .iter()
        .enumerate()
        .map(|(i, v)| coordinate(v, i))
        .collect();
    let log_x = xs.iter().all(|x| *x > 0.0) && xs.len() > 2 && {
        let r = (xs[2] - xs[1]) / (xs[1] - xs[0]);
        (r - 1.0).abs() > 0.01 && (xs[1] / xs[0] - xs[2] / xs[1]).abs() < 1e-6
    };
    let x_of = |x: f64| if log_x { x.log10() } else { x };
    let x_label = if log_x {
        format!("{} (log scale)", axis_label(c, k))
    } else {
        axis_label(c, k)
    };
    let panels = c
        .metrics
        .iter()
        .take(6)
        .enumerate()
        .map(|(panel, m)| {
            let mut mean = Vec::new();
            let mut band = Vec::new();
            let mut failed = Vec::new();
            for (p, x) in xs.iter().enumerate() {
                let runs = &records[p * per_point..((p + 1) * per_point).min(records.len())];
                let vals: Vec<f64> = runs
                    .iter()
                    .filter(|r| r.status == RunStatus::Ok)
                    .filter_map(|r| r.metric(m))
                    .collect();
                if !vals.is_empty() {
                    mean.push((x_of(*x), vals.iter().sum::<f64>() / vals.len() as f64));
                    let lo = vals.iter().copied().fold(f64::INFINITY, f64::min);
                    let hi = vals.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                    band.push((x_of(*x), lo, hi));
                }
                if runs.iter().any(|r| !r.success(c)) {
                    failed.push(x_of(*x));
                }
            }
            let (lo, hi) = band
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                    (a.min(p.1), b.max(p.2))
                });
            let (lo, hi) = if hi > lo {
                (lo, hi)
            } else {
                (lo - 1.0, lo + 1.0)
            };
            let label = if per_point > 1 { "mean over runs" } else { "" };
            let series = vec![Series::line(label, BLUE, mean)];
            // Points where a run fails the criterion: shaded behind the curve.
            let half = if xs.len() > 1 {
                0.5 * (x_of(xs[1]) - x_of(xs[0])).abs()
            } else {
                0.5
            };
            let pad = 0.05 * (hi - lo);
            // The axis spans the swept values exactly, so that its end ticks are the first and
            // last value; the shading stops there too.
            let x_range = (xs.len() > 1).then(|| {
                let (a, b) = (x_of(xs[0]), x_of(xs[xs.len() - 1]));
                (a.min(b), a.max(b))
            });
            let clip = |v: f64| x_range.map_or(v, |(a, b)| v.clamp(a, b));
            let cells = Cells {
                cells: failed
                    .iter()
                    .map(|x| ([clip(x - half), clip(x + half), lo - pad, hi + pad], FAILED))
                    .collect(),
                // Said once, in the first panel.
                legend: if failed.is_empty() || panel > 0 {
                    Vec::new()
                } else {
                    vec![("a run fails the success criterion".into(), FAILED)]
                },
            };
            let hlines = c
                .success
                .iter()
                .filter(|(s, b)| s == m && (lo..=hi).contains(b))
                .map(|(_, b)| (*b, "success bound".to_string()))
                .collect();
            Panel {
                x_label: x_label.clone(),
                y_label: Summary::label(m),
                series,
                bands: if per_point > 1 {
                    vec![Band {
                        label: "min to max over runs".into(),
                        color: BLUE,
                        points: band,
                    }]
                } else {
                    Vec::new()
                },
                hlines,
                cells: Some(cells),
                y_range: Some((lo - pad, hi + pad)),
                x_range,
                x_log10: log_x,
                ..Panel::default()
            }
        })
        .collect::<Vec<_>>();
    let failures = xs
        .iter()
        .enumerate()
        .filter(|(p, _)| {
            records[p * per_point..((p + 1) * per_point).min(records.len())]
                .iter()
                .any(|r| !r.success(c))
        })
        .count();
    Figure {
        title: format!(
            "{}: {} of {} points fail the success criterion (shaded)",
            c.name,
            failures,
            xs.len()
        ),
        size: (1400, 350 * panels.len().clamp(1, 6) as u32),
        panels,
    }
}

/// Viridis, from its published end and middle points, interpolated.
fn viridis(f: f64) -> RGBColor {
    const STOPS: [(f64, [f64; 3]); 5] = [
        (0.0, [68.0, 1.0, 84.0]),
        (0.25, [59.0, 82.0, 139.0]),
        (0.5, [33.0, 145.0, 140.0]),
        (0.75, [94.0, 201.0, 98.0]),
        (1.0, [253.0, 231.0, 37.0]),
    ];
    let f = f.clamp(0.0, 1.0);
    let k = STOPS.iter().position(|(s, _)| *s >= f).unwrap_or(4).max(1);
    let ((a, ca), (b, cb)) = (STOPS[k - 1], STOPS[k]);
    let w = (f - a) / (b - a);
    let mix = |i: usize| (ca[i] + w * (cb[i] - ca[i])).round() as u8;
    RGBColor(mix(0), mix(1), mix(2))
}

fn heatmap_figure(
    c: &Campaign,
    records: &[RunRecord],
    axes: &[(usize, &Vec<toml::Value>)],
) -> Figure {
    let (kx, xv) = axes[0];
    let (ky, yv) = axes[1];
    let xs: Vec<f64> = xv
        .iter()
        .enumerate()
        .map(|(i, v)| coordinate(v, i))
        .collect();
    let ys: Vec<f64> = yv
        .iter()
        .enumerate()
        .map(|(i, v)| coordinate(v, i))
        .collect();
    // Sizes of the axes after the first two, and runs per grid point.
    let inner: usize = axes[2..].iter().map(|(_, v)| v.len()).product::<usize>() * c.runs as usize;
    let (nx, ny) = (xs.len(), ys.len());
    let mut value = vec![vec![None; ny]; nx];
    let mut ok = vec![vec![false; ny]; nx];
    for i in 0..nx {
        for j in 0..ny {
            let start = (i * ny + j) * inner;
            let cell = &records[start.min(records.len())..(start + inner).min(records.len())];
            let vals: Vec<f64> = cell
                .iter()
                .filter(|r| r.status == RunStatus::Ok)
                .filter_map(|r| r.metric(c.plot_metric))
                .collect();
            if !vals.is_empty() {
                value[i][j] = Some(vals.iter().sum::<f64>() / vals.len() as f64);
            }
            let good = cell.iter().filter(|r| r.success(c)).count();
            ok[i][j] = 2 * good >= cell.len().max(1);
        }
    }
    let finite: Vec<f64> = value.iter().flatten().flatten().copied().collect();
    let (lo, hi) = finite
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let log = lo > 0.0 && hi / lo > 100.0;
    let scale = |v: f64| {
        if hi <= lo {
            0.5
        } else if log {
            (v.log10() - lo.log10()) / (hi.log10() - lo.log10())
        } else {
            (v - lo) / (hi - lo)
        }
    };
    let edges = |v: &[f64]| -> Vec<f64> {
        let n = v.len();
        let mut e = Vec::with_capacity(n + 1);
        let step = |k: usize| {
            if n > 1 {
                v[k.min(n - 1)] - v[k.saturating_sub(1).min(n - 2)]
            } else {
                1.0
            }
        };
        e.push(v[0] - 0.5 * step(1));
        for k in 1..n {
            e.push(0.5 * (v[k - 1] + v[k]));
        }
        e.push(v[n - 1] + 0.5 * step(n - 1));
        e
    };
    let (ex, ey) = (edges(&xs), edges(&ys));
    let mut cells = Vec::new();
    for i in 0..nx {
        for j in 0..ny {
            let color = value[i][j].map_or(NO_VALUE, |v| viridis(scale(v)));
            cells.push(([ex[i], ex[i + 1], ey[j], ey[j + 1]], color));
        }
    }
    let mut boundary = Vec::new();
    for i in 0..nx {
        for j in 0..ny {
            if i + 1 < nx && ok[i][j] != ok[i + 1][j] {
                boundary.push(Series::line(
                    "",
                    BLACK,
                    vec![(ex[i + 1], ey[j]), (ex[i + 1], ey[j + 1])],
                ));
            }
            if j + 1 < ny && ok[i][j] != ok[i][j + 1] {
                boundary.push(Series::line(
                    "",
                    BLACK,
                    vec![(ex[i], ey[j + 1]), (ex[i + 1], ey[j + 1])],
                ));
            }
        }
    }
    if let Some(first) = boundary.first_mut() {
        first.label = "success boundary (half of a cell's runs succeed)".into();
    }
    let colorbar = {
        let n = 60;
        let cells = (0..n)
            .map(|k| {
                let f0 = k as f64 / n as f64;
                let f1 = (k + 1) as f64 / n as f64;
                let v = |f: f64| {
                    if log {
                        libm::pow(
                            10.0,
                            libm::log10(lo) + f * (libm::log10(hi) - libm::log10(lo)),
                        )
                    } else {
                        lo + f * (hi - lo)
                    }
                };
                let (a, b) = if log {
                    (v(f0).log10(), v(f1).log10())
                } else {
                    (v(f0), v(f1))
                };
                ([a, b, 0.0, 1.0], viridis(0.5 * (f0 + f1)))
            })
            .collect();
        let (a, b) = if !finite.is_empty() && hi > lo {
            if log {
                (lo.log10(), hi.log10())
            } else {
                (lo, hi)
            }
        } else {
            (0.0, 1.0)
        };
        Panel {
            x_label: format!(
                "{}, mean per cell{}",
                Summary::label(c.plot_metric),
                if log { " (log scale)" } else { "" }
            ),
            y_label: " ".into(),
            x_log10: log,
            hide_y_ticks: true,
            cells: Some(Cells {
                cells,
                ..Cells::default()
            }),
            x_range: Some((a, b)),
            y_range: Some((0.0, 1.0)),
            weight: 1,
            ..Panel::default()
        }
    };
    let empty_cells = nx * ny - finite.len();
    // What each cell's colour averages: the runs of the cell that have a value.
    let others = axes[2..]
        .iter()
        .map(|(k, v)| format!("the {} values of {}", v.len(), c.vary[*k].keys.join(" = ")))
        .chain((c.runs > 1).then(|| format!("{} runs", c.runs)))
        .collect::<Vec<_>>();
    let over = if others.is_empty() {
        String::new()
    } else {
        format!(
            ", mean over {} (the runs with a value)",
            others.join(" and ")
        )
    };
    Figure {
        title: format!("{}: {}{over}", c.name, c.plot_metric),
        size: (1300, 1200),
        panels: vec![
            Panel {
                x_label: axis_label(c, kx),
                y_label: axis_label(c, ky),
                cells: Some(Cells {
                    cells,
                    legend: if empty_cells > 0 {
                        vec![(
                            format!(
                                "{} in every run: {empty_cells} of {} cells",
                                Summary::undefined_means(c.plot_metric),
                                nx * ny
                            ),
                            NO_VALUE,
                        )]
                    } else {
                        Vec::new()
                    },
                }),
                series: boundary,
                legend_over_data: true,
                x_range: Some((ex[0], ex[nx])),
                y_range: Some((ey[0], ey[ny])),
                weight: 5,
                ..Panel::default()
            },
            colorbar,
        ],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn campaign(text: &str) -> Campaign {
        super::super::spec::parse(text, "test", Path::new("."), &[]).expect("a valid campaign")
    }

    #[test]
    fn axes_carry_the_units_of_their_keys() {
        let c = campaign(
            r#"
            name = "units"
            base = "paper-robustness"
            [[vary]]
            key = "initial.theta"
            values = [0.0, 0.1]
            [[vary]]
            keys = ["controller.k_e", "controller.k_z"]
            values = [10.0, 20.0]
            [[vary]]
            key = "disturbance.surge[0].phase"
            values = [0.0, 1.0]
            [[vary]]
            key = "controller.delta[0]"
            values = [-0.02, -0.01]
            [[vary]]
            key = "moving_mass.restitution"
            values = [0.0, 0.5]
            [[vary]]
            keys = ["vehicle.m11", "vehicle.m22"]
            values = [300.0, 400.0]
            "#,
        );
        assert_eq!(axis_label(&c, 0), "initial.theta (rad)");
        assert_eq!(axis_label(&c, 1), "k_e = k_z (kg/s, kg^2/s)");
        assert_eq!(axis_label(&c, 2), "disturbance.surge[0].phase (rad)");
        assert_eq!(axis_label(&c, 3), "controller.delta[0] (m/s)");
        assert_eq!(
            axis_label(&c, 4),
            "moving_mass.restitution",
            "a pure number"
        );
        assert_eq!(axis_label(&c, 5), "m11 = m22 (kg)", "one unit said once");
    }

    #[test]
    fn key_paths_shorten_to_their_last_name() {
        assert_eq!(super::short("controller.k_e"), "k_e");
        assert_eq!(super::short("disturbance.surge[0].phase"), "surge[0].phase");
        assert_eq!(super::short("name"), "name");
    }
}
