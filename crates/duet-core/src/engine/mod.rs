//! The evaluation engine: many evaluations in lock-step, one per lane of a vector of f64
//! (`lanes::Lanes`: 1, 2, 4 or 8 of them). Each lane is an independent evaluation of one genotype
//! with its own random streams, phase and outcome; a lane whose trial ends starts its next
//! trial, and a lane whose evaluation ends takes the next one, so lanes never wait on each
//! other. Every lane computes its evaluation with the same operations in the same order, so
//! the results do not depend on the width; at width 1 ([`Single`]) the engine is also what
//! runs episodes, the step-by-step simulation, the reference controller and traces.

mod body;
mod brain;
mod rules;
mod single;

use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

use crate::config::{Config, ScSources};
use crate::controller::{decode, Decoded, Genotype};
use crate::cpu::VectorPath;
use crate::lanes::{both, LaneKernel, Lanes};
use crate::rng::{LaneStreams, Stream, StreamKey};
use crate::sim::sensors::{FS, IR1, READINGS, SI};
use crate::sim::{Environment, Side};
use crate::task::evaluation::{
    all_orders, evaluation_sequences, Evaluation, Intervention, ScRule, TrialRecord,
    POST_EVALUATION_GENERATION,
};
use crate::task::fitness::{zone_gap, FitnessParams};
use crate::task::trial::{Outcome, PlacementRegion, TrialRules};
use body::{Body, Fixed};
use brain::{Mc, Mm};
use rules::{Rules, Scores};
#[cfg(test)]
pub(crate) use single::Brains;
pub use single::{evaluate_group, trace_sequence, Single};

/// One evaluation to run: a network, cloned into both robots, through `order`; trial k draws
/// from `key.with_trial(key.trial + k)`.
#[derive(Debug, Clone)]
pub struct Job<'a> {
    pub network: Decoded,
    pub key: StreamKey,
    pub order: &'a [Environment],
}

/// What every lane shares: the model's constants and the intervention.
#[derive(Debug, Clone)]
struct Setup {
    fixed: Fixed,
    rules: TrialRules,
    fitness: FitnessParams,
    region: PlacementRegion,
    dt: f64,
    max_speed: f64,
    /// Where Sc comes from in the oracle stage's trials, and in the others.
    sources: ScSources,
    config: crate::config::ControllerConfig,
    intervention: Intervention,
}

impl Setup {
    fn new(config: &Config, intervention: &Intervention) -> Self {
        Self {
            fixed: Fixed::new(config),
            rules: TrialRules::new(config),
            fitness: FitnessParams::new(config),
            region: PlacementRegion::new(config),
            dt: config.trial.dt,
            max_speed: config.robot.max_wheel_speed,
            sources: config.controller.sc_sources(),
            config: config.controller.clone(),
            intervention: *intervention,
        }
    }
}

/// The evaluations of `jobs`, in their order, on the widest lanes this processor has; the
/// results do not depend on the lanes nor on the number of threads.
pub fn evaluate(config: &Config, jobs: &[Job], intervention: &Intervention) -> Vec<Evaluation> {
    let setup = Setup::new(config, intervention);
    // one engine per thread, each lane taking the next job left: no thread waits for a share
    // of the work it was given, and only one tail of idle lanes per thread
    let next = AtomicUsize::new(0);
    let batch = Batch {
        setup: &setup,
        jobs,
        next: &next,
    };
    // evaluations running at once (runs side by side on one pool) share the threads: with as
    // many of them as threads each takes one engine, and its lanes one tail instead of two (a
    // count left high by a panic would only lower later engine counts, never change a result)
    let sharing = IN_FLIGHT.fetch_add(1, Ordering::Relaxed) + 1;
    let engines = rayon::current_num_threads()
        .div_ceil(sharing)
        .min(jobs.len())
        .max(1);
    let done: Vec<Vec<(usize, Evaluation)>> = (0..engines)
        .into_par_iter()
        .map(|_| crate::cpu::run_lanes(&batch))
        .collect();
    IN_FLIGHT.fetch_sub(1, Ordering::Relaxed);
    in_job_order(jobs.len(), done)
}

/// How many calls of [`evaluate`] are running.
static IN_FLIGHT: AtomicUsize = AtomicUsize::new(0);

fn in_job_order(count: usize, done: Vec<Vec<(usize, Evaluation)>>) -> Vec<Evaluation> {
    let mut results: Vec<Option<Evaluation>> = vec![None; count];
    for (j, e) in done.into_iter().flatten() {
        results[j] = Some(e);
    }
    results
        .into_iter()
        .map(|e| e.expect("every job run"))
        .collect()
}

/// One genotype, cloned into both robots, keyed as genotype `index` of `generation`.
pub fn evaluate_genotype(
    config: &Config,
    genes: &Genotype,
    seed: u64,
    generation: u64,
    index: u64,
    order: &[Environment],
) -> Evaluation {
    evaluate_genotypes(config, &[(genes, index)], seed, generation, order)
        .pop()
        .expect("one evaluation")
}

/// Genotypes of `generation`, each keyed by its index, through [`crate::engine`] in parallel
/// on the current rayon pool; results in the order given.
pub fn evaluate_genotypes(
    config: &Config,
    genotypes: &[(&Genotype, u64)],
    seed: u64,
    generation: u64,
    order: &[Environment],
) -> Vec<Evaluation> {
    let sequences = evaluation_sequences(config, order);
    let jobs: Vec<Job> = genotypes
        .iter()
        .flat_map(|&(genes, index)| {
            let network = decode(genes, &config.controller);
            sequences.iter().map(move |&(first, order)| Job {
                network,
                key: StreamKey::new(seed, generation, index, first),
                order,
            })
        })
        .collect();
    let mut parts = evaluate(config, &jobs, &Intervention::NONE).into_iter();
    (0..genotypes.len())
        .map(|_| Evaluation::joined(parts.by_ref().take(sequences.len()).collect()))
        .collect()
}

/// The post-evaluation of MODEL 5.7: for each of the 24 orders, `repetitions` evaluations of
/// four trials. Evaluation (order o, repetition r) is keyed (seed, POST_EVALUATION_GENERATION,
/// o * repetitions + r). Results in (order, repetition) order, computed in parallel.
pub fn post_evaluate(
    config: &Config,
    genes: &Genotype,
    seed: u64,
    repetitions: u32,
    intervention: &Intervention,
) -> Vec<Evaluation> {
    let orders = all_orders();
    let network = decode(genes, &config.controller);
    let jobs: Vec<Job> = (0..orders.len() as u64 * repetitions as u64)
        .map(|n| Job {
            network,
            key: StreamKey::new(seed, POST_EVALUATION_GENERATION, n, 0),
            order: &orders[(n / repetitions as u64) as usize],
        })
        .collect();
    evaluate(config, &jobs, intervention)
}

/// A whole population in parallel (on the current rayon pool); genotype i is keyed as index i.
pub fn evaluate_population(
    config: &Config,
    population: &[Genotype],
    seed: u64,
    generation: u64,
    order: &[Environment],
) -> Vec<Evaluation> {
    let indexed: Vec<(&Genotype, u64)> = population.iter().zip(0..).collect();
    evaluate_genotypes(config, &indexed, seed, generation, order)
}

/// The lane widths this processor can run, narrowest first: 1 and 2 everywhere, 4 with AVX2,
/// 8 with AVX-512.
pub fn widths() -> Vec<usize> {
    let copies = VectorPath::ALL.into_iter().filter(|p| p.available());
    std::iter::once(1)
        .chain(copies.map(VectorPath::width))
        .collect()
}

/// [`evaluate`] at one of [`widths`] on one thread, to compare widths.
pub fn evaluate_at(width: usize, config: &Config, jobs: &[Job]) -> Vec<Evaluation> {
    assert!(
        widths().contains(&width),
        "{width} lanes: not on this processor"
    );
    let setup = Setup::new(config, &Intervention::NONE);
    let next = AtomicUsize::new(0);
    let batch = Batch {
        setup: &setup,
        jobs,
        next: &next,
    };
    let done = match VectorPath::ALL.into_iter().find(|p| p.width() == width) {
        Some(copy) => crate::cpu::run_copy(&batch, copy),
        None => batch.run::<f64>(),
    };
    in_job_order(jobs.len(), vec![done])
}

/// Jobs for the engines of one evaluation; `next` is the first job no lane has taken.
pub(crate) struct Batch<'s, 'j> {
    setup: &'s Setup,
    jobs: &'j [Job<'j>],
    next: &'j AtomicUsize,
}

impl LaneKernel for Batch<'_, '_> {
    /// The jobs this engine ran, by index.
    type Output = Vec<(usize, Evaluation)>;
    #[inline(always)]
    fn run<L: Lanes>(&self) -> Vec<(usize, Evaluation)> {
        Engine::<L>::new(self.setup).run(self.jobs, self.next, &mut Unobserved)
    }
}

/// What a run shows of itself: the evaluations show nothing, at no cost (every call is to an
/// empty function, inlined away), and a traced run at width 1 records every cycle.
trait Observer<L: Lanes> {
    /// Lane `k` begins trial `trial` of its evaluation, in `env`.
    #[inline(always)]
    fn trial_begins(&mut self, _k: usize, _trial: usize, _env: Environment, _body: &Body<L>) {}

    /// After each cycle.
    #[inline(always)]
    fn cycle(&mut self, _seen: &Seen<L>) {}
}

struct Unobserved;

impl<L: Lanes> Observer<L> for Unobserved {}

/// One cycle as an observer sees it: what was sensed (after any deafening) and done, and the
/// world and rules after it.
struct Seen<'a, L: Lanes> {
    readings: &'a [[L; READINGS]; 2],
    wheels: &'a [[L; 2]; 2],
    speakers: &'a [L::Mask; 2],
    sc: &'a [L::Mask; 2],
    during_two: L::Mask,
    mc: &'a Mc<L>,
    body: &'a Body<L>,
    rules: &'a Rules<L>,
    outcomes: &'a rules::Outcomes,
}

/// The record of lane `k`'s trial in `environment`, which has ended with `outcome`.
fn trial_record<L: Lanes>(
    k: usize,
    s: &Setup,
    body: &Body<L>,
    rules: &Rules<L>,
    scores: &Scores<L>,
    environment: Environment,
    outcome: Outcome,
) -> TrialRecord {
    let started_two = L::bits(body.phase_two) >> k & 1 != 0;
    let state = rules.state(k, Some(outcome), started_two);
    let scorer = scores.scorer(k, s.fitness, environment, &state, started_two);
    TrialRecord {
        environment,
        outcome,
        cycles: state.cycle,
        score: scorer.score(&state),
        start_sides: state.start_sides,
        phase_two_cycles: scorer.phase_two_cycles,
        sc_correct: scorer.sc_correct,
    }
}

/// The bookkeeping of one lane, kept in scalars.
#[derive(Debug, Clone)]
struct Slot {
    job: usize,
    trial: usize,
    records: Vec<TrialRecord>,
    oracle_trials: usize,
}

struct Engine<'s, L: Lanes> {
    s: &'s Setup,
    mc: Mc<L>,
    mm: Mm<L>,
    body: Body<L>,
    rules: Rules<L>,
    scores: Scores<L>,
    streams: LaneStreams<L>,
    slots: Vec<Option<Slot>>,
    deaf: [u32; 2],
    mute: [u32; 2],
    /// Lanes whose Sc is not MC's, and what it is there: a fixed value, or the category in
    /// phase 2 only.
    clamped: u32,
    clamp_value: u32,
    clamp_in_phase_two: u32,
    /// How each lane's trial ended at the last cycle.
    last: rules::Outcomes,
}

impl<'s, L: Lanes> Engine<'s, L> {
    fn new(s: &'s Setup) -> Self {
        Self {
            s,
            mc: Mc::new(),
            mm: Mm::default(),
            body: Body::new(),
            rules: Rules::default(),
            scores: Scores::default(),
            streams: LaneStreams::new(),
            slots: vec![None; L::WIDTH],
            deaf: [0; 2],
            mute: [0; 2],
            clamped: 0,
            clamp_value: 0,
            clamp_in_phase_two: 0,
            last: rules::Outcomes::default(),
        }
    }

    /// One cycle of every lane (sense, MC, MM, move, the rules, the scores); returns the lanes
    /// whose trial ended.
    #[inline(always)]
    fn cycle<O: Observer<L>>(&mut self, observer: &mut O) -> u32 {
        let f = &self.s.fixed;
        let zero = L::splat(0.0);
        let mut r = [
            self.body.read(f, 0, &mut self.streams),
            self.body.read(f, 1, &mut self.streams),
        ];
        for (readings, &deaf) in r.iter_mut().zip(&self.deaf) {
            if deaf != 0 {
                readings[SI] = L::pick(deaf, zero, readings[SI]);
            }
        }
        let during_two = self.body.phase_two;
        let clamp = (self.clamped != 0).then(|| {
            let in_two =
                L::from_bits(self.clamp_in_phase_two) & during_two & self.body.anticlockwise();
            (
                L::from_bits(self.clamped),
                L::from_bits(self.clamp_value) | in_two,
            )
        });
        // what c_i counts: the Sc MM acts on, or MC's own (`fitness.categorisation_sc`)
        let own_counts = L::every(self.s.fitness.scores_network_sc);
        let mut sc = [L::every(false); 2];
        let (mut speakers, mut counted) = (sc, sc);
        for i in 0..2 {
            let (speaker, own) = self.mc.step(i, r[i][FS], r[i][SI]);
            sc[i] = match clamp {
                Some((on, value)) => (on & value) | (!on & own),
                None => own,
            };
            counted[i] = (own_counts & own) | (!own_counts & sc[i]);
            speakers[i] = speaker & !L::from_bits(self.mute[i]);
        }
        let wheels = [
            self.mm.wheels(&r[0][IR1..], sc[0], self.s.max_speed),
            self.mm.wheels(&r[1][IR1..], sc[1], self.s.max_speed),
        ];
        self.body.step(f, wheels, speakers, &mut self.streams);
        self.last = self.rules.after_step(f, &self.s.rules, &mut self.body);
        let (body, rules) = (&self.body, &self.rules);
        self.scores
            .after_cycle(&self.s.fitness, f, body, rules, during_two, counted);
        observer.cycle(&Seen {
            readings: &r,
            wheels: &wheels,
            speakers: &speakers,
            sc: &sc,
            during_two,
            mc: &self.mc,
            body: &self.body,
            rules: &self.rules,
            outcomes: &self.last,
        });
        self.last.any()
    }

    #[inline(always)]
    fn run<O: Observer<L>>(
        mut self,
        jobs: &[Job],
        next: &AtomicUsize,
        observer: &mut O,
    ) -> Vec<(usize, Evaluation)> {
        let mut results = Vec::new();
        for k in 0..L::WIDTH {
            self.start_job(k, jobs, next, &mut results, observer);
        }
        let mut active = self.active();
        while active != 0 {
            let ended = self.cycle(observer) & active;
            if ended != 0 {
                for k in 0..L::WIDTH {
                    if ended >> k & 1 != 0 {
                        self.end_trial(k, jobs, next, &mut results, observer);
                    }
                }
                active = self.active();
            }
        }
        results
    }

    /// The lanes with a job.
    fn active(&self) -> u32 {
        let lanes = self.slots.iter().enumerate();
        lanes.fold(0, |bits, (k, s)| bits | (s.is_some() as u32) << k)
    }

    /// Lane `k` takes the next job with trials, if any is left.
    #[inline(always)]
    fn start_job<O: Observer<L>>(
        &mut self,
        k: usize,
        jobs: &[Job],
        next: &AtomicUsize,
        results: &mut Vec<(usize, Evaluation)>,
        observer: &mut O,
    ) {
        self.slots[k] = None;
        loop {
            let j = next.fetch_add(1, Ordering::Relaxed);
            let Some(job) = jobs.get(j) else { return };
            if job.order.is_empty() {
                results.push((j, Evaluation::of_trials(Vec::new())));
                continue;
            }
            self.mc.install(k, &job.network, self.s.dt);
            self.mm.install(k, &job.network);
            self.body.silence(k);
            self.slots[k] = Some(Slot {
                job: j,
                trial: 0,
                records: Vec::with_capacity(job.order.len()),
                oracle_trials: self
                    .s
                    .config
                    .oracle_trials(job.key.generation, job.order.len()),
            });
            self.begin_trial(k, job, true, observer);
            return;
        }
    }

    /// Lane `k` begins its slot's current trial, the robots placed at random when `place`.
    #[inline(always)]
    fn begin_trial<O: Observer<L>>(&mut self, k: usize, job: &Job, place: bool, observer: &mut O) {
        let slot = self.slots[k].as_mut().expect("a lane with a job");
        let env = job.order[slot.trial];
        let mut stream = Stream::new(job.key.with_trial(job.key.trial + slot.trial as u64));
        let poses = place.then(|| self.s.region.draw(&mut stream));
        self.streams.set(k, &stream);
        self.body.begin_trial(k, env, poses);
        observer.trial_begins(k, slot.trial, env, &self.body);
        let at = both(|i| self.body.pose(i, k));
        let sides = at.map(Side::of);
        self.rules.begin(k, sides);
        let arena = &self.s.fixed.arena;
        self.scores
            .begin(k, [0, 1].map(|i| zone_gap(arena, at[i], sides[i])));
        let bit = 1u32 << k;
        let set = |bits: &mut u32, on: bool| *bits = *bits & !bit | (on as u32) << k;
        let iv = &self.s.intervention;
        for i in 0..2 {
            set(&mut self.deaf[i], iv.deaf[sides[i] as usize]);
            set(&mut self.mute[i], iv.mute[sides[i] as usize]);
        }
        let source = self.s.sources.of_trial(slot.trial < slot.oracle_trials);
        let rule = ScRule::of_trial(iv, source, env);
        let (clamped, value, in_two) = match rule {
            ScRule::Network => (false, false, false),
            ScRule::Held(value) => (true, value, false),
            // the category is the lane's anticlockwise flag, taken at each cycle
            ScRule::CategoryInPhaseTwo(_) => (true, false, true),
        };
        set(&mut self.clamped, clamped);
        set(&mut self.clamp_value, value);
        set(&mut self.clamp_in_phase_two, in_two);
    }

    /// Records lane `k`'s trial and starts what comes next.
    #[inline(always)]
    fn end_trial<O: Observer<L>>(
        &mut self,
        k: usize,
        jobs: &[Job],
        next: &AtomicUsize,
        results: &mut Vec<(usize, Evaluation)>,
        observer: &mut O,
    ) {
        let outcome = self.last.of(k).expect("an ended lane");
        let slot = self.slots[k].as_mut().expect("a lane with a job");
        let environment = jobs[slot.job].order[slot.trial];
        let (s, body, rules, scores) = (self.s, &self.body, &self.rules, &self.scores);
        let record = trial_record(k, s, body, rules, scores, environment, outcome);
        slot.records.push(record);
        slot.trial += 1;
        let job = &jobs[slot.job];
        if slot.trial < job.order.len() {
            self.begin_trial(k, job, self.s.region.places_after(outcome), observer);
            return;
        }
        let slot = self.slots[k].take().expect("a lane with a job");
        results.push((slot.job, Evaluation::of_trials(slot.records)));
        self.start_job(k, jobs, next, results, observer);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::{decode, Genotype};
    use crate::task::evaluation::{generation_order, tests::evolved};

    /// Every number of an evaluation, as bits.
    fn bits(e: &Evaluation) -> Vec<u64> {
        let mut out = vec![e.fitness.to_bits()];
        for t in &e.trials {
            out.extend([t.cycles as u64, t.outcome as u64, t.phase_two_cycles as u64]);
            out.extend(t.sc_correct.map(u64::from));
            out.push(t.score.f.to_bits());
            for r in t.score.robots {
                out.extend([r.a, r.b, r.c].map(f64::to_bits));
            }
        }
        out
    }

    struct At<'a>(&'a Setup, &'a [Job<'a>]);

    impl LaneKernel for At<'_> {
        type Output = Vec<Evaluation>;
        fn run<L: Lanes>(&self) -> Vec<Evaluation> {
            let done = Engine::<L>::new(self.0).run(self.1, &AtomicUsize::new(0), &mut Unobserved);
            in_job_order(self.1.len(), vec![done])
        }
    }

    /// The jobs' evaluations at width 1, the reference of every other width.
    fn at_width_one(config: &Config, jobs: &[Job], iv: &Intervention) -> Vec<Evaluation> {
        At(&Setup::new(config, iv), jobs).run::<f64>()
    }

    fn check(
        config: &Config,
        genotypes: &[Genotype],
        iv: &Intervention,
        orders: &[Vec<Environment>],
    ) {
        let jobs: Vec<Job> = genotypes
            .iter()
            .enumerate()
            .map(|(i, g)| Job {
                network: decode(g, &config.controller),
                key: StreamKey::new(3, 7, i as u64, 0),
                order: &orders[i % orders.len()],
            })
            .collect();
        let reference = at_width_one(config, &jobs, iv);
        let expected: Vec<Vec<u64>> = reference.iter().map(bits).collect();
        // lanes whose trials end at different cycles, so that lanes begin trials and jobs at
        // different times
        let mut ends: Vec<u32> = reference
            .iter()
            .flat_map(|e| e.trials.iter().map(|t| t.cycles))
            .collect();
        ends.sort_unstable();
        ends.dedup();
        assert!(ends.len() * 4 > jobs.len(), "trials ending at {ends:?}");
        let setup = Setup::new(config, iv);
        let at = At(&setup, &jobs);
        let widths: Vec<(&str, Vec<Evaluation>)> = {
            let mut w = vec![
                ("2", at.run::<crate::lanes::F64x2>()),
                ("2, portable", at.run::<crate::lanes::Plain<2>>()),
                ("4, portable", at.run::<crate::lanes::Plain<4>>()),
                ("8, portable", at.run::<crate::lanes::Plain<8>>()),
            ];
            #[cfg(target_arch = "x86_64")]
            if crate::cpu::avx2_available() {
                w.push(("4", at.run::<crate::lanes::F64x4>()));
            }
            #[cfg(target_arch = "x86_64")]
            if crate::cpu::avx512_available() {
                w.push(("8", at.run::<crate::lanes::F64x8>()));
            }
            w
        };
        // and the entry point, on the widest lanes and the rayon pool
        let widths = widths
            .into_iter()
            .chain([("widest, pooled", evaluate(config, &jobs, iv))]);
        for (width, got) in widths {
            for (n, (e, want)) in got.iter().zip(&expected).enumerate() {
                assert_eq!(&bits(e), want, "job {n} at width {width}");
            }
        }
    }

    #[test]
    fn the_entry_points_and_a_traced_run_give_the_bits_of_width_one() {
        let config = Config::default();
        let order = generation_order(&config, 3, 5);
        let population = evolved(12);
        let engine = evaluate_population(&config, &population, 3, 5, &order);
        let jobs: Vec<Job> = population
            .iter()
            .enumerate()
            .map(|(n, g)| Job {
                network: decode(g, &config.controller),
                key: StreamKey::new(3, 5, n as u64, 0),
                order: &order,
            })
            .collect();
        assert_eq!(engine, at_width_one(&config, &jobs, &Intervention::NONE));
        let deaf = Intervention {
            deaf: [true, false],
            clamp_sc: Some(true),
            ..Intervention::NONE
        };
        let post = post_evaluate(&config, &population[2], 3, 2, &deaf);
        let orders = all_orders();
        let mut phase_two_cycles = 0;
        for (n, e) in post.iter().enumerate() {
            let (traced, trace) =
                trace_sequence(&config, &population[2], 3, n as u64, &orders[n / 2], &deaf);
            assert_eq!(bits(&traced), bits(e), "post-evaluation {n}");
            let cycles: u32 = e.trials.iter().map(|t| t.cycles).sum();
            assert_eq!(trace.rows.len() as u32, cycles);
            assert_eq!(trace.start_poses.len(), e.trials.len());
            let last = trace.rows.iter().filter(|r| r.outcome.is_some());
            let outcomes: Vec<_> = last.map(|r| r.outcome.unwrap()).collect();
            assert_eq!(
                outcomes,
                e.trials.iter().map(|t| t.outcome).collect::<Vec<_>>()
            );
        }
        for e in &engine {
            phase_two_cycles += e.trials.iter().map(|t| t.phase_two_cycles).sum::<u32>();
        }
        assert!(
            phase_two_cycles > 5_000,
            "the door was reached: {phase_two_cycles} phase-2 cycles"
        );
    }

    #[test]
    fn per_round_evaluations_run_each_round_as_an_evaluation_of_its_own() {
        let mut continued = Config::default();
        continued.evaluation.trials_per_environment = 3;
        let mut rounds = continued.clone();
        rounds.evaluation.sequences = "per_round".into();
        let order = generation_order(&rounds, 3, 5);
        assert_eq!(order.len(), 12);
        for round in order.chunks(4) {
            for e in Environment::ALL {
                assert!(round.contains(&e), "{round:?} lacks {e:?}");
            }
        }
        let population = evolved(6);
        let got = evaluate_population(&rounds, &population, 3, 5, &order);
        let carried = evaluate_population(&continued, &population, 3, 5, &order);
        for (n, (g, e)) in population.iter().zip(&got).enumerate() {
            assert_eq!(e.trials.len(), 12);
            for r in 0..3 {
                // a four-trial evaluation from reset controllers whose trials keep their keys
                let job = Job {
                    network: decode(g, &rounds.controller),
                    key: StreamKey::new(3, 5, n as u64, 4 * r as u64),
                    order: &order[4 * r..4 * r + 4],
                };
                let alone = at_width_one(&rounds, &[job], &Intervention::NONE);
                assert_eq!(
                    alone[0].trials[..],
                    e.trials[4 * r..4 * r + 4],
                    "{n}, round {r}"
                );
            }
            let mean = e.trials.iter().map(|t| t.score.f).sum::<f64>() / 12.0;
            assert_eq!(e.fitness.to_bits(), mean.to_bits());
            assert_eq!(
                carried[n].trials[..4],
                e.trials[..4],
                "the first round alike"
            );
        }
        // in one sequence the later trials go on from where the earlier ones left off
        assert!(carried
            .iter()
            .zip(&got)
            .any(|(a, b)| a.trials[4..] != b.trials[4..]));
    }

    #[test]
    fn replaced_after_success_every_trial_starts_near_l3_in_trace_and_engine_alike() {
        let near_l3 = |p: &crate::sim::Pose| {
            p.position.x.abs() <= 15.0 && (12.0..=20.0).contains(&p.position.y.abs())
        };
        let population = evolved(12);
        let orders = all_orders();
        let mut after_success = [0, 0];
        for (rule, n) in [("stay", 0), ("replace", 1)] {
            let mut config = Config::default();
            config.trial.after_success = rule.into();
            let g = &population[2];
            let post = post_evaluate(&config, g, 3, 1, &Intervention::NONE);
            for (i, (e, order)) in post.iter().zip(&orders).enumerate() {
                let (traced, trace) =
                    trace_sequence(&config, g, 3, i as u64, order, &Intervention::NONE);
                assert_eq!(bits(&traced), bits(e), "{rule}: trace and engine agree");
                for (k, (_, poses)) in trace.start_poses.iter().enumerate().skip(1) {
                    if e.trials[k - 1].outcome == Outcome::Success {
                        after_success[n] += 1;
                        let placed = poses.iter().all(near_l3);
                        assert_eq!(placed, rule == "replace", "{rule}, trial {k}: {poses:?}");
                    }
                }
            }
        }
        assert!(
            after_success.iter().all(|&n| n > 5),
            "successes to follow: {after_success:?}"
        );
    }

    #[test]
    fn every_width_gives_the_bits_of_width_one() {
        let config = Config::default();
        let mut genotypes = evolved(24);
        genotypes.extend(random(8, 4));
        let order = generation_order(&config, 3, 7);
        check(&config, &genotypes, &Intervention::NONE, &[order]);
    }

    /// Genotypes drawn uniformly: many crash or wander, so trials end at scattered cycles.
    fn random(count: usize, seed: u64) -> Vec<Genotype> {
        let mut rng = Stream::new(StreamKey::new(seed, 0, 0, 0));
        (0..count)
            .map(|_| std::array::from_fn(|_| rng.uniform()))
            .collect()
    }

    #[test]
    fn every_width_gives_the_bits_of_width_one_under_every_variant_and_intervention() {
        let mut genotypes = evolved(6);
        genotypes.extend(random(4, 9));
        let orders: Vec<Vec<Environment>> = crate::task::evaluation::all_orders()
            .iter()
            .step_by(5)
            .map(|o| o.to_vec())
            .collect();
        let variants: &[&[(&str, &str)]] = &[
            &[("noise.form", "\"additive\"")],
            &[("noise.enabled", "false")],
            &[("door.min_lever_sum", "20.0"), ("door.friction", "0.5")],
            &[("trial.trial_and_error", "\"press\"")],
            &[
                ("fitness.phase2_shaping", "\"press_credit\""),
                ("fitness.categorisation_span", "\"unbroken\""),
            ],
            &[
                ("fitness.phase2_shaping", "\"door\""),
                ("fitness.categorisation_span", "\"to_trial_end\""),
            ],
            &[
                ("fitness.phase2_shaping", "\"goal_distance\""),
                ("fitness.trial_and_error_b", "\"earned\""),
            ],
            &[("controller.sc_source", "\"oracle\"")],
            &[
                ("controller.sc_source", "\"oracle_phase2\""),
                ("sensors.hear_own_voice", "false"),
            ],
            &[
                ("controller.oracle_generations", "5"),
                ("controller.oracle_handover", "4"),
            ],
            &[
                ("controller.oracle_generations", "5"),
                ("controller.oracle_stage_source", "\"oracle_phase2\""),
                ("fitness.categorisation_sc", "\"network\""),
            ],
            &[
                ("controller.oracle_generations", "2"),
                ("controller.oracle_kept", "2"),
                ("controller.oracle_stage_source", "\"oracle_phase2\""),
            ],
            &[("arena.side_light_y", "40.0")],
            &[("trial.after_success", "\"replace\"")],
        ];
        for variant in variants {
            let mut tree: serde_json::Value =
                serde_json::from_str(&Config::default().to_json()).expect("json");
            for (field, value) in *variant {
                let (section, name) = field.split_once('.').expect("section.name");
                tree[section][name] = serde_json::from_str(value).expect("a json value");
            }
            let config = Config::from_json(&tree.to_string()).expect("a valid config");
            check(&config, &genotypes, &Intervention::NONE, &orders);
        }
        let config = Config::default();
        for iv in [
            Intervention {
                deaf: [true, false],
                ..Intervention::NONE
            },
            Intervention {
                mute: [false, true],
                ..Intervention::NONE
            },
            Intervention {
                clamp_sc: Some(true),
                ..Intervention::NONE
            },
            Intervention {
                clamp_sc: Some(false),
                deaf: [true, true],
                mute: [true, true],
            },
        ] {
            check(&config, &genotypes, &iv, &orders);
        }
    }
}
