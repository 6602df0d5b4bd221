//! Evaluations (MODEL 5.6): a group of two identical controllers through a sequence of trials,
//! reset only at the start; a population evaluated in parallel, results in index order, so that
//! nothing depends on the number of threads.

use crate::config::{Config, ScSource};
use crate::controller::{Controller, Genotype, Network};
use crate::rng::{Stream, StreamKey};
use crate::sim::sensors::SI;
use crate::sim::{Environment, Phase, Rotation, Side};
use crate::task::fitness::{FitnessParams, TrialScore, TrialScorer};
use crate::task::record::{BrainState, Trace};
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
    /// Side each robot started the trial in.
    pub start_sides: [Side; 2],
    /// Phase-2 cycles simulated, and in how many of them each robot's Sc was correct.
    pub phase_two_cycles: u32,
    pub sc_correct: [u32; 2],
}

/// Causal interventions on the sound channel and the categorisation, by the side each robot
/// starts a trial in (index 0 = lower, 1 = upper).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Intervention {
    /// The microphone always reads 0.
    pub deaf: [bool; 2],
    /// The speaker never sounds.
    pub mute: [bool; 2],
    /// Sc is forced to this value where the controller uses it.
    pub clamp_sc: Option<bool>,
}

impl Intervention {
    pub const NONE: Intervention = Intervention {
        deaf: [false; 2],
        mute: [false; 2],
        clamp_sc: None,
    };
}

/// Where MM's Sc comes from in one trial (MODEL 4.6): MC's, a value held through the trial,
/// or, for the phase-2 oracle, 0 in phase 1 and the category from phase 2 on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ScRule {
    Network,
    Held(bool),
    CategoryInPhaseTwo(bool),
}

impl ScRule {
    /// The rule of a trial in `env`; `oracle_trial` in the oracle stage of a run. An
    /// intervention's clamp overrides the oracle's category.
    pub(crate) fn of_trial(
        intervention: &Intervention,
        network_source: ScSource,
        oracle_trial: bool,
        env: Environment,
    ) -> Self {
        let category = env.rotation() == Rotation::Anticlockwise;
        let source = if oracle_trial {
            ScSource::Oracle
        } else {
            network_source
        };
        match (intervention.clamp_sc, source) {
            (Some(clamp), _) => ScRule::Held(clamp),
            (None, ScSource::Oracle) => ScRule::Held(category),
            (None, ScSource::OraclePhase2) => ScRule::CategoryInPhaseTwo(category),
            (None, ScSource::Network) => ScRule::Network,
        }
    }

    /// The Sc MM receives in place of MC's, if any.
    pub(crate) fn clamp(self, phase_two: bool) -> Option<bool> {
        match self {
            ScRule::Network => None,
            ScRule::Held(value) => Some(value),
            ScRule::CategoryInPhaseTwo(category) => Some(phase_two && category),
        }
    }
}

pub(crate) fn side_index(side: Side) -> usize {
    match side {
        Side::Lower => 0,
        Side::Upper => 1,
    }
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
    let mut order: Vec<Environment> = Environment::ALL
        .iter()
        .flat_map(|&e| std::iter::repeat_n(e, n))
        .collect();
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
    trace: Option<&mut Trace>,
) -> Evaluation {
    evaluate_group_with(config, controllers, key, order, &Intervention::NONE, trace)
}

/// [`evaluate_group`] under an intervention: the scalar loop, for any controller and with a
/// trace. Evaluations of genotypes without a trace go through [`crate::engine`], which gives
/// the same bits.
pub fn evaluate_group_with<C: Controller>(
    config: &Config,
    controllers: &mut [C; 2],
    key: StreamKey,
    order: &[Environment],
    intervention: &Intervention,
    mut trace: Option<&mut Trace>,
) -> Evaluation {
    let params = FitnessParams::new(config);
    let network_source = ScSource::parse(&config.controller.sc_source).expect("validated config");
    // incremental evolution: the first trials of an evaluation in the oracle stage of a run
    let oracle_trials = config.controller.oracle_trials(key.generation, order.len());
    let mut trials = Vec::with_capacity(order.len());
    let Some((&first, _)) = order.split_first() else {
        return Evaluation {
            fitness: 0.0,
            trials,
        };
    };
    controllers.iter_mut().for_each(|c| c.reset());
    let mut seq = Sequence::new(config, key, first, Phase::One);
    for (k, &env) in order.iter().enumerate() {
        if k > 0 {
            seq.next_trial(env);
            controllers.iter_mut().for_each(|c| c.trial_begins());
        }
        if let Some(t) = trace.as_deref_mut() {
            t.begin_trial(seq.trial_index, seq.world.poses);
        }
        let mut scorer = TrialScorer::begin(params, &seq);
        let sides = seq.trial.start_sides.map(side_index);
        // each robot's intervention for this trial, looked up once rather than every cycle
        let deaf = sides.map(|s| intervention.deaf[s]);
        let mute = sides.map(|s| intervention.mute[s]);
        let sc = ScRule::of_trial(intervention, network_source, k < oracle_trials, env);
        let clamp_in = |phase: Phase| sc.clamp(phase == Phase::Two);
        let outcome = loop {
            let mut readings = seq.sense();
            for i in 0..2 {
                if deaf[i] {
                    readings[i][SI] = 0.0;
                }
            }
            let mut actions = C::act_both(controllers, &readings, clamp_in(seq.world.phase));
            for i in 0..2 {
                actions[i].speaker &= !mute[i];
            }
            let [a0, a1] = actions;
            let (wheels, speakers) = ([a0.wheels, a1.wheels], [a0.speaker, a1.speaker]);
            let phase = seq.world.phase;
            let outcome = match trace.as_deref_mut() {
                Some(t) => {
                    let brains = [0, 1].map(|i| BrainState {
                        sc: actions[i].sc,
                        neurons: controllers[i].neurons(),
                    });
                    seq.step_recorded(readings, &wheels, speakers, brains, t)
                }
                None => seq.step(&wheels, speakers),
            };
            scorer.after_cycle(&seq, phase, [a0.sc, a1.sc]);
            if let Some(o) = outcome {
                break o;
            }
        };
        let (phase_two_cycles, sc_correct) = scorer.phase_two_counts();
        trials.push(TrialRecord {
            environment: env,
            outcome,
            cycles: seq.trial.cycle,
            score: scorer.finish(&seq),
            start_sides: seq.trial.start_sides,
            phase_two_cycles,
            sc_correct,
        });
    }
    let fitness = trials.iter().map(|t| t.score.f).sum::<f64>() / trials.len() as f64;
    Evaluation { fitness, trials }
}

/// Stream keys of post-evaluations use this generation number, apart from any evolution's.
pub const POST_EVALUATION_GENERATION: u64 = u64::MAX;

/// The 24 orders of the four environments, in lexicographic order of `Environment::ALL`.
pub fn all_orders() -> Vec<[Environment; 4]> {
    let mut out = Vec::with_capacity(24);
    for a in 0..4 {
        for b in 0..4 {
            for c in 0..4 {
                for d in 0..4 {
                    let idx = [a, b, c, d];
                    let distinct = (0..4).all(|i| (i + 1..4).all(|j| idx[i] != idx[j]));
                    if distinct {
                        out.push(idx.map(|k| Environment::ALL[k]));
                    }
                }
            }
        }
    }
    out
}

/// One post-evaluation sequence of `genes`, traced: keyed like evaluation `index` of
/// [`crate::engine::post_evaluate`].
pub fn trace_sequence(
    config: &Config,
    genes: &Genotype,
    seed: u64,
    index: u64,
    order: &[Environment],
    intervention: &Intervention,
) -> (Evaluation, Trace) {
    let net = Network::from_genotype(genes, config);
    let mut trace = Trace::default();
    let key = StreamKey::new(seed, POST_EVALUATION_GENERATION, index, 0);
    let e = evaluate_group_with(
        config,
        &mut [net, net],
        key,
        order,
        intervention,
        Some(&mut trace),
    );
    (e, trace)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The first genotypes of the evolved population `duet bench` uses: they reach phase 2,
    /// push the door and talk, so every part of the loop runs.
    pub(crate) fn evolved(count: usize) -> Vec<Genotype> {
        let raw = include_bytes!("../../../../python/acoustic_duet/data/bench_population.f64");
        let mut all = crate::controller::genotypes_from_le_bytes(raw);
        all.truncate(count);
        all
    }

    #[test]
    fn the_generations_of_the_oracle_stage_are_evaluated_with_the_oracles_sc() {
        let mut staged = Config::default();
        (
            staged.controller.oracle_generations,
            staged.controller.oracle_handover,
        ) = (4, 3);
        let mut oracle = Config::default();
        oracle.controller.sc_source = "oracle".to_string();
        let network = Config::default();
        let population = evolved(8);
        let evaluations = |config: &Config, generation: u64| {
            let order = generation_order(&staged, 9, generation);
            crate::engine::evaluate_population(config, &population, 9, generation, &order)
        };
        assert_eq!(evaluations(&staged, 3), evaluations(&oracle, 3));
        assert_ne!(evaluations(&staged, 3), evaluations(&network, 3));
        assert_eq!(evaluations(&staged, 7), evaluations(&network, 7));
        // in the handover the first trials are the oracle's, the rest the network's, each
        // trial keyed as in the pure runs, so its record matches the one of the same source
        let handover = evaluations(&staged, 6); // ceil(8 / 3) = 3 oracle trials
        let (o, n) = (evaluations(&oracle, 6), evaluations(&network, 6));
        let first_differs = (0..8).find(|&g| o[g].trials[0] != n[g].trials[0]).unwrap();
        assert_eq!(
            handover[first_differs].trials[0],
            o[first_differs].trials[0]
        );
        assert_ne!(
            handover[first_differs].trials[0],
            n[first_differs].trials[0]
        );
    }

    #[test]
    fn the_oracle_hands_over_trial_by_trial() {
        let mut c = Config::default().controller;
        assert_eq!(c.oracle_trials(0, 8), 0);
        (c.oracle_generations, c.oracle_handover) = (10, 4);
        let shares: Vec<usize> = (8..16).map(|g| c.oracle_trials(g, 8)).collect();
        assert_eq!(shares, [8, 8, 8, 6, 4, 2, 0, 0]);
        assert_eq!(c.first_generation_without_oracle(), 14);
        assert_eq!(c.oracle_trials(POST_EVALUATION_GENERATION, 8), 0);
    }
}
