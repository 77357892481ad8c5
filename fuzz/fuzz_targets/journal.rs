//! A campaign journal's bytes in (what a crash, a full disk or an editor may leave of
//! `runs.jsonl`), its records out: never a panic, every index at most once, and a journal read
//! back after it is written again holds the same records with nothing skipped. Read as the
//! journal of `paper-robustness-mc` (`Shape::Of`), every record kept has that campaign's
//! shape (an index of its runs, its values for that run, every metric, a whole envelope, a
//! status that agrees with its reason) and is one the shape of any campaign (`Shape::Any`)
//! keeps too.

#![no_main]

use libfuzzer_sys::fuzz_target;
use mmauv::campaign::journal::{Shape, scan_reader};
use mmauv::campaign::{Campaign, RunRecord, RunStatus};
use mmauv::metrics::Summary;
use std::path::Path;
use std::sync::OnceLock;

fn campaign() -> &'static Campaign {
    static C: OnceLock<Campaign> = OnceLock::new();
    C.get_or_init(|| {
        mmauv::campaign::load("paper-robustness-mc", &[])
            .expect("the preset loads")
            .campaign
    })
}

/// The records `shape` reads from `data`, with the lines kept (each with a newline).
fn read(data: &[u8], shape: Shape) -> Option<(Vec<RunRecord>, Vec<u8>)> {
    let mut records = Vec::new();
    let mut lines = Vec::new();
    scan_reader(data, Path::new("fuzz.jsonl"), shape, |r, line| {
        records.push(r);
        lines.extend_from_slice(line);
        lines.push(b'\n');
        Ok(())
    })
    .ok()?;
    Some((records, lines))
}

fuzz_target!(|data: &[u8]| {
    let c = campaign();
    for shape in [Shape::Any, Shape::Of(c)] {
        let Some((records, lines)) = read(data, shape) else {
            return;
        };
        let mut seen = std::collections::HashSet::new();
        assert!(records.iter().all(|r| seen.insert(r.i)), "an index twice");
        // What the resume writes back (each kept line and a newline) reads back whole.
        let mut again = Vec::new();
        let skipped = scan_reader(&lines[..], Path::new("fuzz.jsonl"), shape, |r, _| {
            again.push(r);
            Ok(())
        })
        .expect("reading bytes cannot fail");
        assert_eq!(skipped, 0);
        assert_eq!(again, records);
        for r in &records {
            assert!(shape.admits(r) && Shape::Any.admits(r));
            assert_eq!(r.metrics.len(), Summary::METRICS.len() + Summary::TAIL.len());
            assert_eq!(r.reason.is_none(), r.status == RunStatus::Ok);
            if let Shape::Of(c) = shape {
                assert!(r.i < c.total_runs(), "an index of no run");
                assert_eq!(r.values.len(), c.vary.len(), "values of no entry");
            }
        }
    }
});
