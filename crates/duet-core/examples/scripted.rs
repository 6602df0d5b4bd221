//! Runs the reference controller: `cargo run --release --example scripted -- [TRIALS] [SEED]`.

use std::collections::BTreeMap;

use duet_core::task::scripted::scripted_run;
use duet_core::task::Outcome;
use duet_core::Config;

fn main() {
    let mut args = std::env::args().skip(1);
    let trials = args.next().and_then(|a| a.parse().ok()).unwrap_or(100);
    let seed = args.next().and_then(|a| a.parse().ok()).unwrap_or(0);
    let results = scripted_run(&Config::default(), seed, trials);
    let mut table: BTreeMap<&str, [u32; 4]> = BTreeMap::new();
    for r in &results {
        let counts = table.entry(r.environment.name()).or_default();
        counts[Outcome::ALL.iter().position(|o| *o == r.outcome).unwrap()] += 1;
    }
    println!("env  success crash trial_and_error timeout");
    for (env, c) in table {
        println!("{env}  {:>7} {:>5} {:>15} {:>7}", c[0], c[1], c[2], c[3]);
    }
}
