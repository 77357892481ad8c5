//! Campaign plots: for random campaigns the percentile envelope of the tracking errors and
//! histograms of the key metrics; for a 1-D sweep each metric against the swept value; for two
//! or more sweep axes a heat map of the plot metric over the first two, with the success
//! boundary drawn.

use std::path::{Path, PathBuf};

use plotters::style::RGBColor;

use super::stats::Envelope;
use super::{Campaign, Dist, RunRecord, RunStatus};
use crate::output::OutputError;
use crate::plot::colors::{BLUE, GREY, VERMILLION};
use crate::plot::{Band, Cells, Figure, Panel, Series, save};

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
            };
            if values.is_empty() {
                cells.cells.clear();
            }
            let bound = c.success.iter().find(|(s, _)| s == m).map(|(_, b)| *b);
            let top = counts.iter().copied().max().unwrap_or(1).max(1) as f64;
            Panel {
                x_label: m.to_string(),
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

fn axis_label(c: &Campaign, k: usize) -> String {
    match c.vary[k].keys.as_slice() {
        [one] => one.clone(),
        many => many
            .iter()
            .map(|k| short(k))
            .collect::<Vec<_>>()
            .join(" = "),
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
        .map(|m| {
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
            let label = if per_point > 1 { "mean over runs" } else { *m };
            let series = vec![Series::line(label, BLUE, mean)];
            // Points where a run fails the criterion: shaded behind the curve.
            let half = if xs.len() > 1 {
                0.5 * (x_of(xs[1]) - x_of(xs[0])).abs()
            } else {
                0.5
            };
            let pad = 0.05 * (hi - lo);
            let cells = Cells {
                cells: failed
                    .iter()
                    .map(|x| {
                        (
                            [x - half, x + half, lo - pad, hi + pad],
                            RGBColor(250, 222, 210),
                        )
                    })
                    .collect(),
            };
            let hlines = c
                .success
                .iter()
                .filter(|(s, b)| s == m && (lo..=hi).contains(b))
                .map(|(_, b)| (*b, "success bound".to_string()))
                .collect();
            Panel {
                x_label: x_label.clone(),
                y_label: m.to_string(),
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
            let color = value[i][j].map_or(RGBColor(200, 200, 200), |v| viridis(scale(v)));
            cells.push(([ex[i], ex[i + 1], ey[j], ey[j + 1]], color));
        }
    }
    let mut boundary = Vec::new();
    for i in 0..nx {
        for j in 0..ny {
            if i + 1 < nx && ok[i][j] != ok[i + 1][j] {
                boundary.push(Series::line(
                    "",
                    RGBColor(255, 255, 255),
                    vec![(ex[i + 1], ey[j]), (ex[i + 1], ey[j + 1])],
                ));
            }
            if j + 1 < ny && ok[i][j] != ok[i][j + 1] {
                boundary.push(Series::line(
                    "",
                    RGBColor(255, 255, 255),
                    vec![(ex[i], ey[j + 1]), (ex[i + 1], ey[j + 1])],
                ));
            }
        }
    }
    if let Some(first) = boundary.first_mut() {
        first.label = "success boundary".into();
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
            x_label: if log {
                format!("{}, mean per cell (log scale)", c.plot_metric)
            } else {
                format!("{}, mean per cell", c.plot_metric)
            },
            y_label: " ".into(),
            x_log10: log,
            hide_y_ticks: true,
            cells: Some(Cells { cells }),
            x_range: Some((a, b)),
            y_range: Some((0.0, 1.0)),
            weight: 1,
            ..Panel::default()
        }
    };
    let others = axes[2..]
        .iter()
        .map(|(k, _)| axis_label(c, *k))
        .collect::<Vec<_>>();
    let over = if others.is_empty() {
        String::new()
    } else {
        format!(" (mean over {})", others.join(", "))
    };
    Figure {
        title: format!(
            "{}: {}{over}{}",
            c.name,
            c.plot_metric,
            if finite.len() < nx * ny {
                "; grey: no value"
            } else {
                ""
            }
        ),
        size: (1300, 1200),
        panels: vec![
            Panel {
                x_label: axis_label(c, kx),
                y_label: axis_label(c, ky),
                cells: Some(Cells { cells }),
                series: boundary,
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
    #[test]
    fn key_paths_shorten_to_their_last_name() {
        assert_eq!(super::short("controller.k_e"), "k_e");
        assert_eq!(super::short("disturbance.surge[0].phase"), "surge[0].phase");
        assert_eq!(super::short("name"), "name");
    }
}
