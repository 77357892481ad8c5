//! A campaign journal's bytes in (what a crash, a full disk or an editor may leave of
//! `runs.jsonl`), its records out: never a panic, every index at most once, and a journal read
//! back after it is written again holds the same records with nothing skipped.

#![no_main]

use libfuzzer_sys::fuzz_target;
use mmauv::campaign::journal::scan_reader;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let mut records = Vec::new();
    let mut lines = Vec::new();
    let path = Path::new("fuzz.jsonl");
    let Ok(_) = scan_reader(data, path, |r, line| {
        records.push(r);
        lines.extend_from_slice(line);
        lines.push(b'\n');
        Ok(())
    }) else {
        return;
    };
    let mut seen = std::collections::HashSet::new();
    assert!(records.iter().all(|r| seen.insert(r.i)), "an index twice");
    // What the resume writes back (each kept line and a newline) reads back whole.
    let mut again = Vec::new();
    let skipped = scan_reader(&lines[..], path, |r, _| {
        again.push(r);
        Ok(())
    })
    .expect("reading bytes cannot fail");
    assert_eq!(skipped, 0);
    assert_eq!(again, records);
});
