//! Times generations of the paper preset:
//! `cargo run --release --example generation -- [GENS] [THREADS] [bench | POPULATION_FILE]`;
//! with `bench` it starts from the fixed evolved population that `duet bench` uses, with a
//! file from the population in it (little-endian f64 rows of 67 genes, as a store's
//! checkpoint).

use std::time::Instant;

use duet_core::evolution::Evolution;
use duet_core::Config;

fn main() {
    let mut args = std::env::args().skip(1);
    let gens: u32 = args.next().and_then(|a| a.parse().ok()).unwrap_or(5);
    let threads: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let population = args.next();
    let mut evo = if let Some(source) = population {
        let raw = match source.as_str() {
            "bench" => {
                include_bytes!("../../../python/acoustic_duet/data/bench_population.f64").to_vec()
            }
            path => std::fs::read(path).unwrap_or_else(|e| panic!("population file {path}: {e}")),
        };
        let pop = duet_core::controller::genotypes_from_le_bytes(&raw);
        Evolution::resume(&Config::default(), 1, 1000, pop).unwrap()
    } else {
        Evolution::new(&Config::default(), 1)
    };
    let start = Instant::now();
    let mut cycles = 0;
    for _ in 0..gens {
        let s = pool.install(|| evo.step());
        cycles += s.cycles;
        // full precision, so that comparing two builds' output compares their bits
        println!("gen {} best {:?} mean {:?}", s.generation, s.best, s.mean);
    }
    let secs = start.elapsed().as_secs_f64();
    println!(
        "{:.4} s/generation, {} robot-cycles, {:.3e} robot-cycles/s on {threads} thread(s)",
        secs / gens as f64,
        2 * cycles,
        2.0 * cycles as f64 / secs
    );
}
