//! Campaign text in, a validated campaign or an error out: never a panic (campaigns are not
//! run).

#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let _ = mmauv::campaign::spec::parse(&text, "fuzz", std::path::Path::new("/nonexistent"), &[]);
});
