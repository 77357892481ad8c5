//! Runs a preset's closed loop a number of times without recording, for profilers:
//! `valgrind --tool=callgrind target/release/examples/profile_run paper-robustness 5`.
fn main() {
    let mut args = std::env::args().skip(1);
    let name = args.next().unwrap_or_else(|| "paper-nominal".into());
    let n: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(5);
    let s = match mmauv::scenario::load(&name, &[]) {
        Ok(l) => l.scenario,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    for _ in 0..n {
        if let Err(e) = mmauv::sim::simulate(&s, &mut ()) {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}
