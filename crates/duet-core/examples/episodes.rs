//! Times a batch of environment episodes stepped with random actions, the core alone (what
//! `ad.VectorEnv` runs without its Python and NumPy around it):
//! `cargo run --release --example episodes -- [WORLDS] [STEPS] [THREADS]`.

use std::time::Instant;

use duet_core::drive::episode::{decode_action, Autoreset, Batch, Plan};
use duet_core::rng::{Stream, StreamKey};
use duet_core::Config;

fn main() {
    let mut args = std::env::args().skip(1);
    let mut next = |default: usize| args.next().and_then(|a| a.parse().ok()).unwrap_or(default);
    let (worlds, steps, threads) = (next(1024), next(400), next(0));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let seeds: Vec<u64> = (0..worlds as u64).collect();
    let mut batch = Batch::new(
        Config::default(),
        Plan::Random(1),
        Autoreset::SameStep,
        &seeds,
    );
    // wheels uniform over the model's range, speaker and Sc on half the time, as `duet bench-env`
    let mut rng = Stream::new(StreamKey::default());
    let actions: Vec<Vec<_>> = (0..16)
        .map(|_| {
            (0..worlds)
                .map(|_| {
                    [0, 1].map(|_| {
                        let mut wheel = || 13.0 * rng.uniform() - 6.5;
                        let (l, r) = (wheel(), wheel());
                        decode_action([l, r, rng.uniform(), rng.uniform()])
                    })
                })
                .collect()
        })
        .collect();
    let start = Instant::now();
    let mut ended = 0usize;
    pool.install(|| {
        for k in 0..steps {
            let reports = batch.step(&actions[k % actions.len()]).unwrap();
            ended += reports.iter().filter(|r| r.ended.is_some()).count();
        }
    });
    let seconds = start.elapsed().as_secs_f64();
    println!(
        "{worlds} worlds, {} threads: {:.2} M robot-steps/s, {:.1} us per step, {ended} episodes ended",
        pool.current_num_threads(),
        2.0 * (worlds * steps) as f64 / seconds / 1e6,
        seconds / steps as f64 * 1e6
    );
}
