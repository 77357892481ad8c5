//! Campaign text in, a validated campaign or an error out: never a panic (campaigns are not
//! run), and a campaign accepted never varies one value through two keys (a table and a key
//! inside it, or one key spelt two ways, such as `[0]` and `[00]`).

#![no_main]

use libfuzzer_sys::fuzz_target;
use mmauv::input::reader::paths_overlap;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let Ok(c) =
        mmauv::campaign::spec::parse(&text, "fuzz", std::path::Path::new("/nonexistent"), &[])
    else {
        return;
    };
    let keys: Vec<&str> = c
        .vary
        .iter()
        .flat_map(|v| v.keys.iter().map(String::as_str))
        .collect();
    for (i, a) in keys.iter().enumerate() {
        for b in &keys[..i] {
            assert_eq!(paths_overlap(a, b), None, "`{a}` and `{b}` both accepted");
        }
    }
});
