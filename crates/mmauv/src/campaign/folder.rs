//! A campaign folder: what identifies it (`campaign.toml`, `base.toml`, `state.json`), loading
//! a campaign from a preset, a file or a folder, and preparing a folder to run into.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use toml::Value;

use super::spec::{self, Campaign, CampaignError};
use super::{CampaignFailure, io_at};
use crate::outdir::{Holds, OutputDir};
use crate::presets;
use crate::scenario::{InputKind, Origin, Override};

/// What identifies a campaign folder.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct State {
    /// mmauv's version.
    pub version: String,
    /// FNV-1a of the version, `campaign.toml` and `base.toml`.
    pub fingerprint: String,
    /// Runs in the whole campaign.
    pub total_runs: u64,
    /// `[I, N]`: this folder holds the runs with `i % N == I`.
    pub shard: [u64; 2],
}

fn fnv1a(parts: &[&[u8]]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for part in parts {
        for &b in *part {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
        h = (h ^ 0xff).wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// A campaign loaded for running: the campaign and the texts that identify it.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The campaign.
    pub campaign: Campaign,
    /// The campaign file's text.
    pub text: String,
    /// The resolved base scenario.
    pub base_toml: String,
}

impl Loaded {
    /// The state of a folder holding shard `shard` of this campaign.
    pub fn state(&self, shard: [u64; 2]) -> State {
        let version = env!("CARGO_PKG_VERSION").to_string();
        State {
            fingerprint: fnv1a(&[
                version.as_bytes(),
                self.text.as_bytes(),
                self.base_toml.as_bytes(),
            ]),
            version,
            total_runs: self.campaign.total_runs(),
            shard,
        }
    }
}

/// Loads a campaign preset or file; `extra` overrides the base scenario.
pub fn load(spec: &str, extra: &[Override]) -> Result<Loaded, CampaignError> {
    let (text, origin, dir) = match presets::campaign(spec) {
        Some(p) => (p.toml.to_string(), p.name.to_string(), PathBuf::from(".")),
        None => {
            let path = PathBuf::from(spec);
            let text =
                crate::input::read_input_file(&path).map_err(|source| CampaignError::Io {
                    path: path.clone(),
                    source,
                })?;
            if let Ok(root) = text.parse::<toml::Table>() {
                check_kind(&root, Some(&text), &Origin::File(path.clone()))?;
            }
            let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
            (text, spec.to_string(), dir)
        }
    };
    let campaign = spec::parse(&text, &origin, &dir, extra)?;
    let base_toml = campaign.base.to_toml();
    Ok(Loaded {
        campaign,
        text,
        base_toml,
    })
}

/// Refuses `root` (from `text`, when it has one) when it is another kind of input than a
/// campaign, a scenario, a tune or a compare file, saying so at the key that tells
/// ([`scenario::kind_problem`](crate::scenario::kind_problem)) rather than listing its keys as
/// unknown.
pub fn check_kind(
    root: &toml::Table,
    text: Option<&str>,
    origin: &Origin,
) -> Result<(), CampaignError> {
    match crate::scenario::kind_problem(root, text, origin, InputKind::Campaign) {
        Some(p) => Err(CampaignError::Invalid {
            origin: origin.to_string(),
            problems: vec![p],
        }),
        None => Ok(()),
    }
}

/// Loads the campaign of a folder written by [`super::run`] (its `campaign.toml` with `base.toml`).
pub fn load_dir(dir: &Path) -> Result<(Loaded, State), CampaignFailure> {
    let read = |name: &str| {
        fs::read_to_string(dir.join(name)).map_err(|e| {
            CampaignFailure::Input(format!(
                "{} is not a campaign folder: cannot read {name}: {e}",
                dir.display()
            ))
        })
    };
    let (text, base_toml, state) = (
        read("campaign.toml")?,
        read("base.toml")?,
        read("state.json")?,
    );
    let state: State = serde_json::from_str(&state).map_err(|e| {
        CampaignFailure::Input(format!(
            "{}: state.json: {e}",
            dir.join("state.json").display()
        ))
    })?;
    let mut table: toml::Table = toml::from_str(&text).map_err(|e| {
        CampaignFailure::Input(format!("{}: {e}", dir.join("campaign.toml").display()))
    })?;
    let base: toml::Table = toml::from_str(&base_toml)
        .map_err(|e| CampaignFailure::Input(format!("{}: {e}", dir.join("base.toml").display())))?;
    table.insert("base".into(), Value::Table(base));
    table.remove("set");
    let inline = toml::to_string(&table).map_err(|e| {
        CampaignFailure::Input(format!("{}: {e}", dir.join("campaign.toml").display()))
    })?;
    let origin = dir.join("campaign.toml").display().to_string();
    let campaign = spec::parse(&inline, &origin, dir, &[])
        .map_err(|e| CampaignFailure::Input(e.to_string()))?;
    let loaded = Loaded {
        campaign,
        text,
        base_toml,
    };
    if loaded.state(state.shard).fingerprint != state.fingerprint {
        return Err(CampaignFailure::Input(format!(
            "{}: the campaign files do not match their fingerprint (edited, or written by another mmauv version)",
            dir.display()
        )));
    }
    Ok((loaded, state))
}

/// Takes `dir` for the campaign (or shard) of `state` and writes the files that identify it.
/// A folder holding a campaign needs `resume` (the same campaign: its journal is kept) or `force`
/// (which removes mmauv's files of it, and never anything mmauv did not write). The folder stays
/// locked while the returned [`OutputDir`] lives.
pub(super) fn prepare(
    loaded: &Loaded,
    state: &State,
    dir: &Path,
    opts: &super::Options,
) -> Result<OutputDir, CampaignFailure> {
    let (resume, force) = (opts.resume, opts.force);
    let will_write = super::own_files(opts.plots);
    let mut out = OutputDir::open(dir, Holds::Campaign, force, &will_write)?;
    let journal_path = dir.join("runs.jsonl");
    let state_path = dir.join("state.json");
    let has_state = out.owns("state.json") && state_path.exists();
    if has_state && !force {
        let existing: Option<State> = fs::read_to_string(&state_path)
            .ok()
            .and_then(|s| serde_json::from_str(&s).ok());
        if !resume {
            return Err(CampaignFailure::Input(format!(
                "{} already holds a campaign: add --resume to continue it, --force to start it again, or choose another --out",
                dir.display()
            )));
        }
        if existing.as_ref() != Some(state) {
            return Err(CampaignFailure::Input(format!(
                "{} holds a different campaign (or shard) than the one given: cannot resume it; use --force to start this one there instead, or choose another --out",
                dir.display()
            )));
        }
    }
    if !has_state && out.owns("runs.jsonl") && journal_path.exists() && !force {
        return Err(CampaignFailure::Input(format!(
            "{} holds a runs.jsonl without its state.json: not a folder this campaign can continue; use --force to start again or choose another --out",
            dir.display()
        )));
    }
    // First aggregate.json, whose presence says the outputs are complete, and the journal when
    // the campaign starts again: no run of the earlier campaign is mixed with the new ones.
    // The identity files are replaced where they are. The other outputs of an earlier finish
    // are written again only at the end: they go meanwhile, on a thread of their own, while
    // the runs compute (unlinking a large file waits on the disk).
    out.remove("aggregate.json")?;
    if force {
        out.remove("runs.jsonl")?;
    }
    out.remove_meanwhile(&["campaign.toml", "base.toml", "state.json", "runs.jsonl"])?;
    write_identity(loaded, state, &mut out)?;
    Ok(out)
}

/// Writes `campaign.toml`, `base.toml` and `state.json` into `out`.
pub(super) fn write_identity(
    loaded: &Loaded,
    state: &State,
    out: &mut OutputDir,
) -> Result<(), CampaignFailure> {
    let state_json = serde_json::to_string_pretty(state)
        .map_err(|e| io_at(&out.path().join("state.json"))(e.into()))?;
    for (name, text) in [
        ("campaign.toml", loaded.text.as_str()),
        ("base.toml", loaded.base_toml.as_str()),
        ("state.json", state_json.as_str()),
    ] {
        out.write(name, |f| f.write_all(text.as_bytes()))?;
    }
    Ok(())
}
