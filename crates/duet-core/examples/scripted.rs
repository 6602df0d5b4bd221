//! Runs the reference controller: `cargo run --release --example scripted -- [TRIALS] [SEED]`.

use std::collections::BTreeMap;

use duet_core::drive::scripted::scripted_run;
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
    println!("env  success crash trial_and_error timeout  cycles(min..max)  mean F");
    for (env, c) in table {
        let mine: Vec<_> = results
            .iter()
            .filter(|r| r.environment.name() == env)
            .collect();
        let lo = mine.iter().map(|r| r.cycles).min().unwrap_or(0);
        let hi = mine.iter().map(|r| r.cycles).max().unwrap_or(0);
        let f = mine.iter().map(|r| r.score.f).sum::<f64>() / mine.len().max(1) as f64;
        println!(
            "{env}  {:>7} {:>5} {:>15} {:>7}  {lo:>6}..{hi:<6}  {f:.3}",
            c[0], c[1], c[2], c[3]
        );
    }
}
