//! Evolution is deterministic: thread count never matters, and a resumed run equals an
//! uninterrupted one.

use duet_core::evolution::{Evolution, GenerationStats};
use duet_core::Config;

fn small() -> Config {
    let mut c = Config::default();
    c.ga.population = 12;
    c.ga.parents = 9;
    c.ga.elite = 2;
    c.evaluation.trials_per_environment = 1;
    c
}

fn run_on(threads: usize, evo: &mut Evolution, generations: usize) -> Vec<GenerationStats> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    (0..generations)
        .map(|_| pool.install(|| evo.step()))
        .collect()
}

#[test]
fn one_and_two_threads_give_identical_runs() {
    let mut a = Evolution::new(&small(), 9);
    let mut b = Evolution::new(&small(), 9);
    let (sa, sb) = (run_on(1, &mut a, 4), run_on(2, &mut b, 4));
    assert_eq!(sa, sb);
    assert_eq!(a.population, b.population);
    assert!(sa.iter().any(|s| s.best > 0.0));
}

#[test]
fn runs_side_by_side_on_one_pool_give_what_each_gives_alone() {
    // two runs stepping at once share the pool's threads (one engine each), as `duet
    // experiment` runs them
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let mut together = [Evolution::new(&small(), 4), Evolution::new(&small(), 5)];
    let stats: Vec<Vec<GenerationStats>> = std::thread::scope(|scope| {
        let pool = &pool;
        let handles: Vec<_> = together
            .iter_mut()
            .map(|evo| scope.spawn(move || (0..4).map(|_| pool.install(|| evo.step())).collect()))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (k, seed) in [4, 5].into_iter().enumerate() {
        let mut alone = Evolution::new(&small(), seed);
        assert_eq!(run_on(1, &mut alone, 4), stats[k], "seed {seed}");
        assert_eq!(alone.population, together[k].population, "seed {seed}");
    }
}

#[test]
fn a_resumed_run_equals_an_uninterrupted_one() {
    let mut straight = Evolution::new(&small(), 3);
    let all = run_on(2, &mut straight, 5);
    let mut first = Evolution::new(&small(), 3);
    let head = run_on(1, &mut first, 2);
    let mut resumed =
        Evolution::resume(&small(), 3, first.generation, first.population.clone()).unwrap();
    let tail = run_on(2, &mut resumed, 3);
    assert_eq!([head, tail].concat(), all);
    assert_eq!(resumed.population, straight.population);
}

#[test]
fn different_seeds_differ() {
    let (mut a, mut b) = (Evolution::new(&small(), 1), Evolution::new(&small(), 2));
    assert_ne!(run_on(1, &mut a, 1), run_on(1, &mut b, 1));
}

#[test]
fn resume_rejects_a_population_of_the_wrong_size() {
    let evo = Evolution::new(&small(), 1);
    let err = Evolution::resume(&Config::default(), 1, 1, evo.population).unwrap_err();
    assert!(err.to_string().contains("ga.population"), "{err}");
}
