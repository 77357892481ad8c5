//! Integration tests of mmauv, one binary split by topic (ripgrep's layout).
//!
//! - `paper`: `paper_*` tests of the paper's claims (Section 4) and of what it leaves out.
//! - `regress`: `regress_*` values pinned from our own earlier runs (how each was made is said).
//! - `report`: the HTML report's page, its data, its size bound and the comparison page.
//! - `runs`: determinism, divergence, open-loop and other trajectories through the library.
//! - `controllers`: the baseline controllers, `compare` and `tune`.
//! - `batch`: the batched campaign engine gives every run exactly the scalar path's record.
//! - `layers`: the library's modules import each other in layers, without circles (a scan of
//!   its source).
//! - `meanings`: every number of a scenario has the meaning (and unit) its reader gave it.
//! - `props`: property tests that no input panics: random `--set` overrides run or fail cleanly,
//!   mutated preset files parse or fail with key paths (the fuzz targets in `fuzz/` go further).

mod batch;
mod campaign;
mod controllers;
mod layers;
mod meanings;
mod paper;
mod props;
mod regress;
mod report;
mod runs;
mod util;
