//! `cargo bench -p duet-core`: one cycle of the width-1 stepper driven by the reference
//! controller, and one trial, one evaluation and one generation of the paper preset on the same
//! fixed population of evolved genotypes as `duet bench`.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use duet_core::controller::{Controller, Genotype, ScriptedController, ScriptedParams};
use duet_core::drive::scripted::fitted;
use duet_core::engine::{evaluate_genotype, evaluate_population, Single};
use duet_core::evolution::Evolution;
use duet_core::rng::StreamKey;
use duet_core::sim::{Environment, Phase};
use duet_core::task::generation_order;
use duet_core::Config;

const POPULATION: &[u8] = include_bytes!("../../../python/acoustic_duet/data/bench_population.f64");

fn population() -> Vec<Genotype> {
    duet_core::controller::genotypes_from_le_bytes(POPULATION)
}

fn benches(c: &mut Criterion) {
    let config = Config::default();
    let pop = population();
    let order = generation_order(&config, 1, 0);

    let mut group = c.benchmark_group("paper");
    group.throughput(Throughput::Elements(2));
    group.bench_function("world_cycle", |b| {
        let robot = ScriptedController::new(fitted(&config, ScriptedParams::default()));
        let mut robots = [robot.clone(), robot];
        let mut single = Single::new(
            &config,
            StreamKey::new(1, 0, 0, 0),
            Environment::E10,
            Phase::One,
        );
        b.iter(|| {
            let r = single.sense();
            let [a0, a1] = ScriptedController::act_both(&mut robots, &r, None);
            let (wheels, speakers) = ([a0.wheels, a1.wheels], [a0.speaker, a1.speaker]);
            if single.step(&wheels, speakers, [a0.sc, a1.sc]).is_some() {
                single.next_trial(Environment::E10);
                robots.iter_mut().for_each(|r| r.trial_begins());
            }
        })
    });
    group.throughput(Throughput::Elements(1));
    group.bench_function("trial", |b| {
        b.iter(|| {
            black_box(evaluate_genotype(
                &config,
                &pop[0],
                1,
                0,
                0,
                &[Environment::E01],
            ))
        })
    });
    group.bench_function("evaluation_8_trials", |b| {
        b.iter(|| black_box(evaluate_genotype(&config, &pop[3], 1, 0, 3, &order)))
    });
    group.sample_size(10);
    group.bench_function("generation_80_genotypes_1_thread", |b| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        b.iter(|| pool.install(|| black_box(evaluate_population(&config, &pop, 1, 0, &order))))
    });
    group.bench_function("generation_80_genotypes_all_threads_with_breeding", |b| {
        let mut evo = Evolution::resume(&config, 1, 1000, pop.clone()).unwrap();
        b.iter(|| black_box(evo.step()))
    });
    group.finish();
}

criterion_group!(core, benches);
criterion_main!(core);
