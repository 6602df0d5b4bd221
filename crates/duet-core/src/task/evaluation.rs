//! Evaluations (MODEL 5.6): a group of two identical controllers through a sequence of trials,
//! reset only at the start; a population evaluated in parallel, results in index order, so that
//! nothing depends on the number of threads.

use rayon::prelude::*;

use crate::config::Config;
use crate::controller::{Controller, Genotype, Network};
use crate::rng::{Stream, StreamKey};
use crate::sim::{Environment, Phase};
use crate::task::fitness::{FitnessParams, TrialScore, TrialScorer};
use crate::task::record::Trace;
use crate::task::sequence::Sequence;
use crate::task::trial::Outcome;

/// Random domain of the per-generation trial order.
const ORDER_DOMAIN: u64 = 0x6F72_6465;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrialRecord {
    pub environment: Environment,
    pub outcome: Outcome,
    pub cycles: u32,
    pub score: TrialScore,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// Mean trial score.
    pub fitness: f64,
    pub trials: Vec<TrialRecord>,
}

/// The environments of one evaluation, shuffled once per generation and shared by the whole
/// population: `trials_per_environment` of each.
pub fn generation_order(config: &Config, seed: u64, generation: u64) -> Vec<Environment> {
    let n = config.evaluation.trials_per_environment as usize;
    let mut order: Vec<Environment> = Environment::ALL.iter().flat_map(|&e| std::iter::repeat_n(e, n)).collect();
    let mut rng = Stream::for_domain(StreamKey::new(seed, generation, 0, 0), ORDER_DOMAIN);
    for i in (1..order.len()).rev() {
        let j = rng.below(i as u64 + 1) as usize;
        order.swap(i, j);
    }
    order
}

/// Runs `controllers` (one per robot) through the trials of `order`; trial k draws from
/// `key.with_trial(k)`. `trace`, when given, records every cycle.
pub fn evaluate_group<C: Controller>(
    config: &Config,
    controllers: &mut [C; 2],
    key: StreamKey,
    order: &[Environment],
    mut trace: Option<&mut Trace>,
) -> Evaluation {
    let params = FitnessParams::new(config);
    let mut trials = Vec::with_capacity(order.len());
    let Some((&first, _)) = order.split_first() else {
        return Evaluation { fitness: 0.0, trials };
    };
    controllers.iter_mut().for_each(|c| c.reset());
    let mut seq = Sequence::new(config, key, first, Phase::One);
    for (k, &env) in order.iter().enumerate() {
        if k > 0 {
            seq.next_trial(env);
        }
        if let Some(t) = trace.as_deref_mut() {
            t.begin_trial(seq.trial_index, &seq.world);
        }
        let mut scorer = TrialScorer::begin(params, &seq);
        let outcome = loop {
            let readings = seq.sense();
            let a0 = controllers[0].act(&readings[0]);
            let a1 = controllers[1].act(&readings[1]);
            let (wheels, speakers) = ([a0.wheels, a1.wheels], [a0.speaker, a1.speaker]);
            let phase = seq.world.phase;
            let outcome = match trace.as_deref_mut() {
                Some(t) => seq.step_recorded(readings, &wheels, speakers, t),
                None => seq.step(&wheels, speakers),
            };
            scorer.after_cycle(&seq, phase, [a0.sc, a1.sc]);
            if let Some(o) = outcome {
                break o;
            }
        };
        trials.push(TrialRecord { environment: env, outcome, cycles: seq.trial.cycle, score: scorer.finish(&seq) });
    }
    let fitness = trials.iter().map(|t| t.score.f).sum::<f64>() / trials.len() as f64;
    Evaluation { fitness, trials }
}

/// One genotype, cloned into both robots, keyed as genotype `index` of `generation`.
pub fn evaluate_genotype(config: &Config, genes: &Genotype, seed: u64, generation: u64, index: u64, order: &[Environment]) -> Evaluation {
    let net = Network::from_genotype(genes, config);
    evaluate_group(config, &mut [net, net], StreamKey::new(seed, generation, index, 0), order, None)
}

/// A whole population in parallel (on the current rayon pool); genotype i is keyed as index i.
pub fn evaluate_population(config: &Config, population: &[Genotype], seed: u64, generation: u64, order: &[Environment]) -> Vec<Evaluation> {
    population
        .par_iter()
        .enumerate()
        .map(|(i, g)| evaluate_genotype(config, g, seed, generation, i as u64, order))
        .collect()
}
