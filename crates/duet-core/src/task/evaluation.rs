//! Evaluations (MODEL 5.6-5.7): what they record, the interventions and Sc rules they run
//! under, and the orders of their trials. They run in [`crate::engine`].

use crate::config::{Config, ScSource, Sequences};
use crate::rng::{Stream, StreamKey};
use crate::sim::{Environment, Rotation, Side};
use crate::task::fitness::TrialScore;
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
    /// The rule of a trial in `env` whose Sc comes from `source`. An intervention's clamp
    /// overrides the oracle's category.
    pub(crate) fn of_trial(
        intervention: &Intervention,
        source: ScSource,
        env: Environment,
    ) -> Self {
        let category = env.rotation() == Rotation::Anticlockwise;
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

#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// Mean trial score.
    pub fitness: f64,
    pub trials: Vec<TrialRecord>,
}

impl Evaluation {
    /// An evaluation of these trials: F is the mean of their scores (MODEL 5.6), 0 for none.
    pub fn of_trials(trials: Vec<TrialRecord>) -> Evaluation {
        let fitness = trials.iter().map(|t| t.score.f).sum::<f64>() / trials.len().max(1) as f64;
        Evaluation { fitness, trials }
    }

    /// The evaluations of consecutive sequences as one: their trials in order, F the mean of
    /// all their scores.
    pub fn joined(mut parts: Vec<Evaluation>) -> Evaluation {
        if parts.len() == 1 {
            return parts.pop().expect("one part");
        }
        Evaluation::of_trials(parts.into_iter().flat_map(|p| p.trials).collect())
    }
}

/// Length of a round: one trial in each environment.
const ROUND: usize = Environment::ALL.len();

/// The environments of one evaluation, shuffled once per generation and shared by the whole
/// population: `trials_per_environment` of each; under `evaluation.sequences = per_round`,
/// that many rounds of the four, each in an order of its own.
pub fn generation_order(config: &Config, seed: u64, generation: u64) -> Vec<Environment> {
    let n = config.evaluation.trials_per_environment as usize;
    let mut rng = Stream::for_domain(StreamKey::new(seed, generation, 0, 0), ORDER_DOMAIN);
    if sequences(config) == Sequences::PerRound {
        let mut order = Vec::with_capacity(n * ROUND);
        for _ in 0..n {
            let mut round = Environment::ALL;
            shuffle(&mut round, &mut rng);
            order.extend(round);
        }
        return order;
    }
    let mut order: Vec<Environment> = Environment::ALL
        .iter()
        .flat_map(|&e| std::iter::repeat_n(e, n))
        .collect();
    shuffle(&mut order, &mut rng);
    order
}

fn shuffle(order: &mut [Environment], rng: &mut Stream) {
    for i in (1..order.len()).rev() {
        let j = rng.below(i as u64 + 1) as usize;
        order.swap(i, j);
    }
}

fn sequences(config: &Config) -> Sequences {
    Sequences::parse(&config.evaluation.sequences).expect("validated config")
}

/// The sequences an evaluation through `order` runs as, each from reset controllers and a
/// fresh placement, with the index of its first trial in `order` (its trials keep the keys of
/// their places in the whole order): the whole order, or under `per_round` each round of four.
pub fn evaluation_sequences<'a>(
    config: &Config,
    order: &'a [Environment],
) -> Vec<(u64, &'a [Environment])> {
    match sequences(config) {
        Sequences::PerRound if !order.is_empty() => {
            (0..).step_by(ROUND).zip(order.chunks(ROUND)).collect()
        }
        _ => vec![(0, order)],
    }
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

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::config::FIRST_GENERATION_APART;
    use crate::controller::Genotype;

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
    fn kept_oracle_trials_are_the_handovers_and_stop_at_the_evaluations_apart() {
        // 3 trials of 8 kept to the run's end, and a handover that gives 3 at generation 20
        // (stage 15, handover 8: k = 5, ceil(8 * 3 / 8) = 3)
        let mut kept = Config::default();
        kept.controller.oracle_kept = 3;
        let mut handed = Config::default();
        (
            handed.controller.oracle_generations,
            handed.controller.oracle_handover,
        ) = (15, 8);
        let population = evolved(8);
        let evaluations = |config: &Config, generation: u64| {
            let order = generation_order(config, 9, generation);
            crate::engine::evaluate_population(config, &population, 9, generation, &order)
        };
        assert_eq!(evaluations(&kept, 20), evaluations(&handed, 20));
        assert_ne!(evaluations(&kept, 20), evaluations(&Config::default(), 20));
        let apart = FIRST_GENERATION_APART + 1;
        assert_eq!(
            evaluations(&kept, apart),
            evaluations(&Config::default(), apart)
        );
        kept.evaluation.sequences = "per_round".to_string();
        let complaint = kept.validate().unwrap_err().to_string();
        assert!(complaint.contains("evaluation.sequences"), "{complaint}");
    }

    #[test]
    fn the_oracle_stage_can_take_the_phase_two_oracle() {
        let mut staged = Config::default();
        staged.controller.oracle_generations = 4;
        staged.controller.oracle_stage_source = "oracle_phase2".to_string();
        let mut phase_two = Config::default();
        phase_two.controller.sc_source = "oracle_phase2".to_string();
        let mut whole_trial = Config::default();
        whole_trial.controller.sc_source = "oracle".to_string();
        let population = evolved(8);
        let evaluations = |config: &Config, generation: u64| {
            let order = generation_order(&staged, 9, generation);
            crate::engine::evaluate_population(config, &population, 9, generation, &order)
        };
        assert_eq!(evaluations(&staged, 2), evaluations(&phase_two, 2));
        assert_ne!(evaluations(&staged, 2), evaluations(&whole_trial, 2));
        assert_eq!(evaluations(&staged, 5), evaluations(&Config::default(), 5));
        staged.controller.oracle_stage_source = "network".to_string();
        let complaint = staged.validate().unwrap_err().to_string();
        assert!(
            complaint.contains("controller.oracle_stage_source"),
            "{complaint}"
        );
    }

    #[test]
    fn c_can_score_mcs_own_sc_while_mm_acts_on_the_oracles() {
        let population = evolved(8);
        let run = |source: &str, scored: &str| {
            let mut c = Config::default();
            c.controller.sc_source = source.to_string();
            c.fitness.categorisation_sc = scored.to_string();
            let order = generation_order(&c, 9, 3);
            crate::engine::evaluate_population(&c, &population, 9, 3, &order)
        };
        assert_eq!(run("network", "network"), run("network", "received"));
        let (mcs, oracles) = (
            run("oracle_phase2", "network"),
            run("oracle_phase2", "received"),
        );
        let mut c_differs = false;
        for (m, o) in mcs.iter().zip(&oracles) {
            for (tm, to) in m.trials.iter().zip(&o.trials) {
                // the same trial, robots and door: only c_i (and F with it) may differ
                assert_eq!(
                    (tm.outcome, tm.cycles, tm.score.robots.map(|r| (r.a, r.b))),
                    (to.outcome, to.cycles, to.score.robots.map(|r| (r.a, r.b)))
                );
                c_differs |= tm.score.robots.map(|r| r.c) != to.score.robots.map(|r| r.c);
            }
        }
        assert!(
            c_differs,
            "MC's own Sc is never the oracle's in these evaluations"
        );
        let mut bad = Config::default();
        bad.fitness.categorisation_sc = "mine".to_string();
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("fitness.categorisation_sc"));
    }

    #[test]
    fn the_oracle_hands_over_trial_by_trial() {
        let mut c = Config::default().controller;
        assert_eq!(c.oracle_trials(0, 8), 0);
        (c.oracle_generations, c.oracle_handover) = (10, 4);
        let shares: Vec<usize> = (8..16).map(|g| c.oracle_trials(g, 8)).collect();
        assert_eq!(shares, [8, 8, 8, 6, 4, 2, 0, 0]);
        assert_eq!(c.first_champion_generation(), 14);
        assert_eq!(c.oracle_trials(POST_EVALUATION_GENERATION, 8), 0);
        c.oracle_kept = 3;
        let shares: Vec<usize> = (8..16).map(|g| c.oracle_trials(g, 8)).collect();
        assert_eq!(
            shares,
            [8, 8, 8, 6, 4, 3, 3, 3],
            "three trials kept to the run's end"
        );
        assert_eq!(c.oracle_trials(u64::from(u32::MAX), 8), 3);
        assert_eq!(c.first_champion_generation(), 14);
        for apart in [
            FIRST_GENERATION_APART,
            FIRST_GENERATION_APART + 7,
            POST_EVALUATION_GENERATION,
        ] {
            assert_eq!(c.oracle_trials(apart, 8), 0, "generation {apart}");
        }
        c.oracle_kept = 20;
        assert_eq!(
            c.oracle_trials(14, 8),
            8,
            "never more than the evaluation's trials"
        );
    }
}
