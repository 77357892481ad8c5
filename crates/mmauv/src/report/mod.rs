//! The HTML report: one self-contained page per run, campaign or comparison, that plays the
//! vehicle's motion in the vertical plane beside the run's plots.
//!
//! The page is the viewer in this folder (`viewer.html`, `viewer.css`, `viewer.js`, embedded
//! with `include_str!`) and one JSON object of data, put together as `FORMAT.md` says
//! ([`Page::html`]). No network, no external script, style or font: it opens from disk.
//!
//! - [`TrackRecorder`] records a run's [`Track`] as the run goes: synchronised rows of the
//!   columns the viewer plays, in bounded memory (at most [`MAX_ROWS`] rows, by a stride that
//!   doubles when full).
//! - [`Run`]: one playable run (its track, summary, resolved scenario and vehicle outline);
//!   [`Run::new`] makes it from what [`crate::run_to_dir`] has at the end of a run.
//! - [`Page`]: the data object, with [`Table`]s and [`Image`]s; [`Page::run`], [`compare`]
//!   and the campaign's own `campaign::page` make the three kinds.
//!
//! *Why a hand-written viewer and no plotting library:* every report carries its viewer, so a
//! library would be inlined into every page and have to be kept up to date; the viewer needs a
//! 2D canvas, four line plots with a cursor, and a few controls: about 900 lines of plain
//! JavaScript (42 KB, 4% of a 1000 s run's page), with no build step.

mod kinds;
mod track;

use std::io::Write;
use std::path::Path;

use serde::Serialize;

use crate::metrics::Summary;
use crate::output::{OutputError, at, write_atomic};
use crate::scenario::Scenario;

pub use kinds::{COMPARE_KEYS, PLAYABLE_RUNS, compare, compare_tables, rows_per_run};
pub(crate) use kinds::{STATS, cell, texts};
pub use track::{COLUMNS, MAX_ROWS, Track, TrackRecorder};

/// The `format` of the data object.
pub const FORMAT: &str = "mmauv-report";
/// The data format's version.
pub const VERSION: u32 = 1;

const TEMPLATE: &str = include_str!("viewer.html");
const CSS: &str = include_str!("viewer.css");
const JS: &str = include_str!("viewer.js");
const CSS_TOKEN: &str = "@@MMAUV_CSS@@";
const JS_TOKEN: &str = "@@MMAUV_JS@@";
const DATA_TOKEN: &str = "@@MMAUV_DATA@@";

/// What a page shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// One run (`mmauv run`).
    Run,
    /// A campaign: its tables, plots and kept runs.
    Campaign,
    /// Runs of one scenario side by side (one per controller or setting), overlaid.
    Compare,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::Run => "run",
            Kind::Campaign => "campaign",
            Kind::Compare => "compare",
        }
    }
}

/// A table shown above the viewer.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Table {
    /// Caption.
    pub title: String,
    /// Header cells.
    pub columns: Vec<String>,
    /// Cells: numbers, strings, booleans or `null` (shown as a dash); the first cell heads its
    /// row.
    pub rows: Vec<Vec<serde_json::Value>>,
    /// A line under the table.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
    /// Shown closed (long tables).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub collapsed: bool,
}

/// A static picture (a campaign's plot), embedded as a `data:` URI.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Image {
    /// Caption.
    pub title: String,
    /// `data:image/png;base64,...`.
    pub src: String,
    /// Text alternative.
    pub alt: String,
}

impl Image {
    /// A PNG image from its bytes.
    pub fn png(title: &str, bytes: &[u8]) -> Image {
        use base64::Engine;
        Image {
            title: title.into(),
            src: format!(
                "data:image/png;base64,{}",
                base64::engine::general_purpose::STANDARD.encode(bytes)
            ),
            alt: title.into(),
        }
    }

    /// The PNG files among `paths`, in their order, read back from disk and titled by their
    /// file stems (the plots a command just wrote, embedded in its report).
    pub fn pngs(paths: &[std::path::PathBuf]) -> Result<Vec<Image>, OutputError> {
        paths
            .iter()
            .filter(|p| p.extension().is_some_and(|e| e == "png"))
            .map(|png| {
                let bytes = std::fs::read(png).map_err(at(png))?;
                let title = png.file_stem().map(|s| s.to_string_lossy().into_owned());
                Ok(Image::png(&title.unwrap_or_default(), &bytes))
            })
            .collect()
    }
}

/// The hull and slot the animation draws, m, with what the scenario says of the thruster and
/// the slot's ends.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Vehicle {
    /// Hull length (`vehicle.length`), m.
    pub length: f64,
    /// Hull diameter (`vehicle.diameter`), m.
    pub diameter: f64,
    /// The moving mass's slot (`moving_mass.slot_length`), m.
    pub slot_length: f64,
    /// Largest thrust (`thruster.f_max`), N.
    pub f_max: f64,
    /// True when the slot has ends (`moving_mass.end_stops`).
    pub end_stops: bool,
}

/// One playable run.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    /// Stable identifier: the scenario's name, or the run's folder in a campaign.
    pub id: String,
    /// Shown in the run selector and the legends.
    pub label: String,
    /// The scenario's name.
    pub name: String,
    /// The scenario's description.
    pub description: String,
    /// What the animation draws.
    pub vehicle: Vehicle,
    /// Keys the scenario did not give whose defaults the drawing uses.
    pub assumed: Vec<String>,
    /// The run's `summary.json`.
    pub summary: Summary,
    /// The resolved scenario (`scenario.toml`).
    pub scenario_toml: String,
    /// The time series.
    pub track: Track,
}

impl Run {
    /// The run of `scenario` that ended with `summary`, recorded as `track`; `id` and `label`
    /// are the scenario's name.
    pub fn new(scenario: &Scenario, summary: &Summary, track: Track) -> Run {
        Run {
            id: scenario.name.clone(),
            label: scenario.name.clone(),
            name: scenario.name.clone(),
            description: scenario.description.clone(),
            vehicle: Vehicle {
                length: scenario.hull.length,
                diameter: scenario.hull.diameter,
                slot_length: scenario.model.moving_mass.slot_length,
                f_max: scenario.thruster.f_max,
                end_stops: scenario.end_stops,
            },
            assumed: scenario
                .hull
                .assumed
                .iter()
                .map(|k| k.to_string())
                .collect(),
            summary: summary.clone(),
            scenario_toml: scenario.to_toml(),
            track,
        }
    }

    /// The same run under another label (a controller's name, a campaign's rank).
    pub fn labelled(mut self, id: &str, label: &str) -> Run {
        self.id = id.into();
        self.label = label.into();
        self
    }

    fn write_json(&self, o: &mut String) {
        let t = &self.track;
        o.push('{');
        field(o, "id", &json(&self.id));
        field(o, "label", &json(&self.label));
        field(o, "name", &json(&self.name));
        field(o, "description", &json(&self.description));
        field(o, "vehicle", &json(&self.vehicle));
        field(o, "assumed", &json(&self.assumed));
        field(o, "summary", &json(&self.summary));
        field(o, "scenario_toml", &json(&self.scenario_toml));
        field(o, "rows", &t.len().to_string());
        #[derive(Serialize)]
        struct Decimated {
            rows_in: usize,
            stride: usize,
            note: String,
        }
        let decimated = match t.decimation_note() {
            Some(note) => json(&Decimated {
                rows_in: t.samples(),
                stride: t.stride(),
                note,
            }),
            None => "null".into(),
        };
        field(o, "decimated", &decimated);
        field(o, "columns", t.columns_json());
        o.pop();
        o.push('}');
    }
}

/// A report's data object (`FORMAT.md`), which [`Page::html`] puts into the viewer.
#[derive(Clone, Debug, PartialEq)]
pub struct Page {
    /// What it shows.
    pub kind: Kind,
    /// The page's heading.
    pub title: String,
    /// One line beside it.
    pub subtitle: String,
    /// Tables above the viewer.
    pub tables: Vec<Table>,
    /// Static plots above the viewer.
    pub images: Vec<Image>,
    /// The playable runs, in selector order.
    pub runs: Vec<Run>,
    /// Plots overlay every run, and the animation outlines the other runs' hulls.
    pub overlay: bool,
}

impl Page {
    /// The page of one run.
    pub fn run(run: Run) -> Page {
        Page {
            kind: Kind::Run,
            title: format!("Run {}", run.name),
            subtitle: run.description.clone(),
            tables: Vec::new(),
            images: Vec::new(),
            runs: vec![run],
            overlay: false,
        }
    }

    /// The data object as JSON text (before the page's escaping).
    pub fn json(&self) -> String {
        let rows: usize = self.runs.iter().map(|r| r.track.len()).sum();
        let mut o = String::with_capacity(rows * 130 + 20_000);
        o.push('{');
        field(&mut o, "format", &json(FORMAT));
        field(&mut o, "version", &VERSION.to_string());
        field(&mut o, "kind", &json(self.kind.name()));
        field(&mut o, "title", &json(&self.title));
        field(&mut o, "subtitle", &json(&self.subtitle));
        let generator = format!("mmauv {}", env!("CARGO_PKG_VERSION"));
        field(&mut o, "generator", &json(&generator));
        field(&mut o, "tables", &json(&self.tables));
        field(&mut o, "images", &json(&self.images));
        o.push_str("\"runs\":[");
        for (k, run) in self.runs.iter().enumerate() {
            if k > 0 {
                o.push(',');
            }
            run.write_json(&mut o);
        }
        o.push_str("],");
        field(
            &mut o,
            "overlay",
            if self.overlay { "true" } else { "false" },
        );
        o.pop();
        o.push('}');
        o
    }

    /// The whole page: `viewer.html` with the CSS, the JavaScript and the data put in.
    pub fn html(&self) -> String {
        assemble(&self.json())
    }

    /// Writes the page to `path`, atomically.
    pub fn write(&self, path: &Path) -> Result<(), OutputError> {
        let html = self.html();
        write_atomic(path, |f| f.write_all(html.as_bytes())).map_err(at(path))
    }
}

/// Appends `"key":value,` (the caller removes the last comma).
fn field(o: &mut String, key: &str, value: &str) {
    o.push('"');
    o.push_str(key);
    o.push_str("\":");
    o.push_str(value);
    o.push(',');
}

/// `value` as JSON. Nothing written here can fail to serialise (strings, numbers, and structs
/// and maps of them with string keys); `null` stands in if it ever did.
fn json<T: Serialize + ?Sized>(value: &T) -> String {
    serde_json::to_string(value).unwrap_or_else(|_| "null".into())
}

/// `viewer.html` with `viewer.css`, `viewer.js` and `data` (JSON text, every `<` written
/// `\u003c` so that the page's HTML parser never sees `</script>` in it) put in place of the
/// three placeholders (`FORMAT.md`, "Assembling the page").
pub fn assemble(data: &str) -> String {
    let payload = data.replace('<', "\\u003c");
    let mut out = String::with_capacity(TEMPLATE.len() + CSS.len() + JS.len() + payload.len());
    // Each placeholder occurs once in the template (tested below); fill them in the order
    // they occur, so that no inserted text is searched.
    let mut parts: Vec<(usize, &str, &str)> =
        [(CSS_TOKEN, CSS), (JS_TOKEN, JS), (DATA_TOKEN, &payload)]
            .into_iter()
            .filter_map(|(token, text)| TEMPLATE.find(token).map(|at| (at, token, text)))
            .collect();
    parts.sort_by_key(|p| p.0);
    let mut from = 0;
    for (at, token, text) in parts {
        out.push_str(&TEMPLATE[from..at]);
        out.push_str(text);
        from = at + token.len();
    }
    out.push_str(&TEMPLATE[from..]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_template_holds_each_placeholder_once_and_the_assets_none() {
        let at: Vec<usize> = [CSS_TOKEN, JS_TOKEN, DATA_TOKEN]
            .iter()
            .map(|t| {
                assert_eq!(TEMPLATE.matches(t).count(), 1, "{t}");
                assert!(!CSS.contains(t) && !JS.contains(t), "{t}");
                TEMPLATE.find(t).unwrap()
            })
            .collect();
        assert!(at.iter().all(|&a| a > 0));
        assert!(!CSS.to_ascii_lowercase().contains("</style"));
        assert!(!JS.to_ascii_lowercase().contains("</script"));
    }

    #[test]
    fn the_data_cannot_close_its_script_element() {
        let html = assemble(r#"{"title":"</script><!-- a < b"}"#);
        let start = html.find(r#"id="mmauv-data">"#).unwrap();
        let data = &html[start + 16..];
        let end = data.find("</script>").unwrap();
        assert_eq!(
            &data[..end],
            r#"{"title":"\u003c/script>\u003c!-- a \u003c b"}"#
        );
        let back: serde_json::Value = serde_json::from_str(&data[..end]).unwrap();
        assert_eq!(back["title"], "</script><!-- a < b");
        assert!(html.contains(CSS) && html.contains(JS));
        assert!(!html.contains("@@MMAUV_"));
    }
}
