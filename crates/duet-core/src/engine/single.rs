//! The engine at width 1, stepped from outside the lane loop: one pair of robots placed at
//! random or by hand, sensed, and moved with the wheels and speakers the caller gives, under
//! the trial rules and the fitness of an evaluation. Episodes, the step-by-step simulation and
//! any [`Controller`] (the reference controller) run here, on the cycle the evaluations run;
//! traces of genotypes run the lane loop itself at width 1.

use std::sync::atomic::AtomicUsize;

use super::body::Body;
use super::rules::{Rules, Scores};
use super::{in_job_order, trial_record, Engine, Job, Observer, Seen, Setup};
use crate::config::{Config, ScSource};
use crate::controller::{decode, Controller, Genotype};
use crate::error::Error;
use crate::geometry::{CentredSegment, Vec2};
use crate::lanes::both;
use crate::rng::{LaneStreams, Stream, StreamKey};
use crate::sim::{Environment, Phase, Pose, Readings, Side, Wheels};
use crate::task::evaluation::{
    Evaluation, Intervention, ScRule, TrialRecord, POST_EVALUATION_GENERATION,
};
use crate::task::fitness::zone_gap;
use crate::task::record::{BrainState, Trace, TraceRow};
use crate::task::trial::{Outcome, TrialState};

/// A sequence of trials on one pair of robots, with the placement rules of MODEL 5.5: placed
/// at random at the first trial and after every failure, left where they are after a success.
/// Trial `k` draws from `key.with_trial(k)`.
#[derive(Debug, Clone)]
pub struct Single {
    s: Setup,
    start_phase: Phase,
    key: StreamKey,
    trial_index: u64,
    environment: Environment,
    body: Body<f64>,
    rules: Rules<f64>,
    scores: Scores<f64>,
    streams: LaneStreams<f64>,
    outcome: Option<Outcome>,
}

impl Single {
    /// The first trial, robots placed at random, in `start_phase` (phase 2 with both zones
    /// done, for scenes set up by hand).
    pub fn new(
        config: &Config,
        key: StreamKey,
        environment: Environment,
        start_phase: Phase,
    ) -> Self {
        let mut single = Self {
            s: Setup::new(config, &Intervention::NONE),
            start_phase,
            key,
            trial_index: 0,
            environment,
            body: Body::new(),
            rules: Rules::new(),
            scores: Scores::new(),
            streams: LaneStreams::new(),
            outcome: None,
        };
        single.begin(true);
        single
    }

    fn begin(&mut self, place: bool) {
        let mut stream = Stream::new(self.key.with_trial(self.trial_index));
        let poses = place.then(|| self.s.region.draw(&mut stream));
        self.streams.set(0, &stream);
        self.body.begin_trial(0, self.environment, poses);
        self.outcome = None;
        self.restart();
    }

    /// The rules and scores from the start, for the robots where they stand.
    fn restart(&mut self) {
        let at = both(|i| self.body.pose(i, 0));
        let sides = at.map(Side::of);
        self.rules.begin(0, sides);
        let arena = &self.s.fixed.arena;
        self.scores
            .begin(0, [0, 1].map(|i| zone_gap(arena, at[i], sides[i])));
        if self.start_phase == Phase::Two {
            self.body.phase_two = true;
            self.rules.begin_in_phase_two(0);
            let (f, p) = (&self.s.fixed, &self.s.fitness);
            self.scores
                .begin_in_phase_two(0, p, f, &self.body, &self.rules);
        }
    }

    /// Starts the next trial in `environment`. Speakers keep their last state, so the first
    /// cycle's microphones hear the end of the previous trial (MODEL 3.3).
    pub fn next_trial(&mut self, environment: Environment) {
        self.trial_index += 1;
        self.environment = environment;
        self.begin(self.outcome != Some(Outcome::Success));
    }

    /// Moves robot `i` by hand; before the first cycle this also sets its start side.
    pub fn place(&mut self, i: usize, pose: Pose) -> Result<(), Error> {
        if i > 1 {
            return Err(Error::invalid("robot", i, "0 or 1"));
        }
        self.check_pose(i, pose, self.body.pose(1 - i, 0))?;
        self.set_pose(i, pose);
        if self.cycle() == 0 {
            self.restart();
        }
        Ok(())
    }

    /// Both robots by hand at once, wherever they stood.
    pub fn place_pair(&mut self, poses: [Pose; 2]) -> Result<(), Error> {
        self.check_pose(1, poses[1], Vec2::new(0.0, -1e6))?;
        self.check_pose(0, poses[0], poses[1].position)?;
        self.set_pose(1, poses[1]);
        self.place(0, poses[0])
    }

    fn check_pose(&self, i: usize, pose: Pose, other: Vec2) -> Result<(), Error> {
        match self.placement_problem(i, pose, other) {
            None => Ok(()),
            Some(problem) => Err(Error::rejected(
                format!("pose of robot {i}"),
                format!(
                    "({}, {}, {})",
                    pose.position.x,
                    pose.position.y,
                    pose.heading()
                ),
                &problem,
            )),
        }
    }

    fn set_pose(&mut self, i: usize, pose: Pose) {
        let b = &mut self.body;
        b.x[i] = pose.position.x;
        b.y[i] = pose.position.y;
        b.heading[i] = pose.heading();
        b.dir[i] = [pose.dir().x, pose.dir().y];
    }

    /// Why robot `i` cannot stand at `pose` with the other at `other`, if it cannot.
    fn placement_problem(&self, i: usize, pose: Pose, other: Vec2) -> Option<String> {
        let p = pose.position;
        if !(p.x.is_finite() && p.y.is_finite() && pose.heading().is_finite()) {
            return Some("x, y and heading must be finite numbers".into());
        }
        let (arena, radius) = (&self.s.fixed.arena, self.s.fixed.radius);
        let (hx, hy) = (arena.half_width - radius, arena.half_length - radius);
        if p.x.abs() >= hx || p.y.abs() >= hy {
            return Some(format!(
                "the body must lie inside the arena: |x| < {hx}, |y| < {hy}"
            ));
        }
        let door = &self.s.fixed.door;
        let axis = CentredSegment {
            dir: Vec2::new(self.body.axis[0], self.body.axis[1]),
            half_length: door.half_length,
        };
        let clearance = door.clearance;
        if axis.distance(p) < clearance {
            return Some(format!("the body overlaps the door: its centre must be at least {clearance} cm from the bar's axis"));
        }
        if (p - other).norm() < 2.0 * radius {
            return Some(format!(
                "the body overlaps robot {} at ({}, {}): centres must be at least {} cm apart",
                1 - i,
                other.x,
                other.y,
                2.0 * radius
            ));
        }
        None
    }

    /// What the robots sense now, robot 0 first (noise drawn from the trial's stream).
    pub fn sense(&mut self) -> [Readings; 2] {
        let first = self.body.read(&self.s.fixed, 0, &mut self.streams);
        [first, self.body.read(&self.s.fixed, 1, &mut self.streams)]
    }

    /// One cycle with these wheels and speakers, scored with these Sc; how the trial ended,
    /// if it did. The caller must not step a finished trial ([`Single::check_step`]).
    pub fn step(&mut self, wheels: &Wheels, speakers: [bool; 2], sc: [bool; 2]) -> Option<Outcome> {
        let (f, p) = (&self.s.fixed, &self.s.fitness);
        let during_two = self.body.phase_two;
        self.body.step(f, *wheels, speakers, &mut self.streams);
        let ended = self.rules.after_step(f, &self.s.rules, &mut self.body);
        self.scores
            .after_cycle(p, f, &self.body, &self.rules, during_two, sc);
        self.outcome = ended.of(0);
        self.outcome
    }

    /// [`Single::step`] with the brains' Sc, appending the cycle to `trace`; `readings` are
    /// what the robots sensed.
    pub fn step_recorded(
        &mut self,
        readings: [Readings; 2],
        wheels: &Wheels,
        speakers: [bool; 2],
        brains: [BrainState; 2],
        trace: &mut Trace,
    ) -> Option<Outcome> {
        let phase = self.phase();
        let outcome = self.step(wheels, speakers, brains.map(|b| b.sc));
        trace.rows.push(TraceRow {
            trial: self.trial_index,
            environment: self.environment,
            cycle: self.cycle() - 1,
            phase: phase.number(),
            lights: phase.lights(),
            readings,
            wheels: *wheels,
            speakers,
            brains,
            door_angle: self.door_angle(),
            poses: self.poses(),
            zone_done: self.rules.zone_done,
            outcome,
        });
        outcome
    }

    /// Why a step with these wheel speeds cannot be taken now, if it cannot.
    pub fn check_step(&self, wheels: &Wheels) -> Result<(), Error> {
        if let Some(done) = self.outcome {
            return Err(Error::State(format!(
                "trial {} has already ended ({}); call new_trial(environment) to start the next one",
                self.trial_index,
                done.name()
            )));
        }
        match wheels.iter().flatten().find(|w| !w.is_finite()) {
            Some(bad) => Err(Error::invalid("wheels", bad, "finite speeds in cm/s")),
            None => Ok(()),
        }
    }

    /// The record of the trial, once it has ended.
    pub fn record(&self) -> TrialRecord {
        let outcome = self.outcome.expect("an ended trial");
        let (b, r, sc) = (&self.body, &self.rules, &self.scores);
        trial_record(0, &self.s, b, r, sc, self.environment, outcome)
    }

    /// What the trial has done so far.
    pub fn trial(&self) -> TrialState {
        self.rules.state(0, self.outcome, self.body.phase_two)
    }

    pub fn poses(&self) -> [Pose; 2] {
        self.body.poses(0)
    }

    /// Radians from horizontal, anticlockwise positive.
    pub fn door_angle(&self) -> f64 {
        self.body.door_angle
    }

    pub fn phase(&self) -> Phase {
        if self.body.phase_two {
            Phase::Two
        } else {
            Phase::One
        }
    }

    pub fn environment(&self) -> Environment {
        self.environment
    }

    /// What each speaker did at the last cycle.
    pub fn speakers(&self) -> [bool; 2] {
        self.body.speakers
    }

    /// Index of the current trial within the sequence.
    pub fn trial_index(&self) -> u64 {
        self.trial_index
    }

    /// Cycles completed in this trial.
    pub fn cycle(&self) -> u32 {
        self.rules.cycle as u32
    }

    /// Whether each robot has completed its zone.
    pub fn zone_done(&self) -> [bool; 2] {
        self.rules.zone_done
    }

    /// How the trial ended, if it has.
    pub fn outcome(&self) -> Option<Outcome> {
        self.outcome
    }
}

/// Runs `controllers` (one per robot) through the trials of `order` on a [`Single`]; trial k
/// draws from `key.with_trial(k)`, and Sc comes from an oracle where the config says so.
/// `trace`, when given, records every cycle. Genotypes are evaluated by [`super::evaluate`].
pub fn evaluate_group<C: Controller>(
    config: &Config,
    controllers: &mut [C; 2],
    key: StreamKey,
    order: &[Environment],
    mut trace: Option<&mut Trace>,
) -> Evaluation {
    let network_source = ScSource::parse(&config.controller.sc_source).expect("validated config");
    // incremental evolution: the first trials of an evaluation in the oracle stage of a run
    let oracle_trials = config.controller.oracle_trials(key.generation, order.len());
    let mut trials = Vec::with_capacity(order.len());
    let Some(&first) = order.first() else {
        return Evaluation {
            fitness: 0.0,
            trials,
        };
    };
    controllers.iter_mut().for_each(|c| c.reset());
    let mut single = Single::new(config, key, first, Phase::One);
    for (k, &env) in order.iter().enumerate() {
        if k > 0 {
            single.next_trial(env);
            controllers.iter_mut().for_each(|c| c.trial_begins());
        }
        if let Some(t) = trace.as_deref_mut() {
            t.begin_trial(single.trial_index, single.poses());
        }
        let rule = ScRule::of_trial(&Intervention::NONE, network_source, k < oracle_trials, env);
        loop {
            let readings = single.sense();
            let clamp = rule.clamp(single.phase() == Phase::Two);
            let [a0, a1] = C::act_both(controllers, &readings, clamp);
            let (wheels, speakers) = ([a0.wheels, a1.wheels], [a0.speaker, a1.speaker]);
            let outcome = match trace.as_deref_mut() {
                Some(t) => {
                    let brains =
                        [(a0.sc, &controllers[0]), (a1.sc, &controllers[1])].map(|(sc, c)| {
                            BrainState {
                                sc,
                                neurons: c.neurons(),
                            }
                        });
                    single.step_recorded(readings, &wheels, speakers, brains, t)
                }
                None => single.step(&wheels, speakers, [a0.sc, a1.sc]),
            };
            if outcome.is_some() {
                break;
            }
        }
        trials.push(single.record());
    }
    let fitness = trials.iter().map(|t| t.score.f).sum::<f64>() / trials.len() as f64;
    Evaluation { fitness, trials }
}

/// Records every cycle of a width-1 run.
struct Tracer {
    trace: Trace,
    trial: u64,
    environment: Environment,
}

impl Observer<f64> for Tracer {
    fn trial_begins(&mut self, _: usize, trial: usize, env: Environment, body: &Body<f64>) {
        self.trial = trial as u64;
        self.environment = env;
        self.trace.start_poses.push((self.trial, body.poses(0)));
    }

    fn cycle(&mut self, seen: &Seen<f64>) {
        let phase = if seen.during_two {
            Phase::Two
        } else {
            Phase::One
        };
        let brains = both(|i| BrainState {
            sc: seen.sc[i],
            neurons: seen.mc.potentials(i, 0),
        });
        self.trace.rows.push(TraceRow {
            trial: self.trial,
            environment: self.environment,
            cycle: seen.rules.cycle as u32 - 1,
            phase: phase.number(),
            lights: phase.lights(),
            readings: *seen.readings,
            wheels: *seen.wheels,
            speakers: *seen.speakers,
            brains,
            door_angle: seen.body.door_angle,
            poses: seen.body.poses(0),
            zone_done: seen.rules.zone_done,
            outcome: seen.outcomes.of(0),
        });
    }
}

/// One post-evaluation sequence of `genes`, traced: keyed like evaluation `index` of
/// [`super::post_evaluate`], and run by the same loop at width 1.
pub fn trace_sequence(
    config: &Config,
    genes: &Genotype,
    seed: u64,
    index: u64,
    order: &[Environment],
    intervention: &Intervention,
) -> (Evaluation, Trace) {
    let setup = Setup::new(config, intervention);
    let jobs = [Job {
        network: decode(genes, &config.controller),
        key: StreamKey::new(seed, POST_EVALUATION_GENERATION, index, 0),
        order,
    }];
    let mut tracer = Tracer {
        trace: Trace::default(),
        trial: 0,
        environment: Environment::E10,
    };
    let done = Engine::<f64>::new(&setup).run_observed(&jobs, &AtomicUsize::new(0), &mut tracer);
    let evaluation = in_job_order(1, vec![done]).pop().expect("one evaluation");
    (evaluation, tracer.trace)
}

/// Checks the width-1 stepper and everything moved onto it against the scalar loop it
/// replaces, bit for bit (compared through `Debug`, which prints every f64 exactly).
#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::{Network, ScriptedController, ScriptedParams, Strategy};
    use crate::drive::scripted::fitted;
    use crate::task::evaluation::tests::evolved;
    use crate::task::{FitnessParams, Sequence, TrialScorer};

    fn dbg<T: std::fmt::Debug>(x: &T) -> String {
        format!("{x:?}")
    }

    fn variants() -> Vec<Config> {
        let variants: &[&[(&str, &str)]] = &[
            &[],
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
            &[("arena.side_light_y", "40.0")],
        ];
        variants
            .iter()
            .map(|variant| {
                let mut tree: serde_json::Value =
                    serde_json::from_str(&Config::default().to_json()).expect("json");
                for (field, value) in *variant {
                    let (section, name) = field.split_once('.').expect("section.name");
                    tree[section][name] = serde_json::from_str(value).expect("a json value");
                }
                Config::from_json(&tree.to_string()).expect("a valid config")
            })
            .collect()
    }

    /// Drives a `Single` and a `Sequence` with a TrialScorer with the same actions: the
    /// reference controller's, disturbed at random, with hand placements and trials begun
    /// mid-way now and then.
    fn compare_stepping(config: &Config, seed: u64, start: Phase) -> (u32, u32) {
        let key = StreamKey::new(seed, 3, seed * 7, 0);
        let mut rng = Stream::new(StreamKey::new(seed, 99, 0, 0));
        let params = FitnessParams::new(config);
        let env = |rng: &mut Stream| Environment::ALL[rng.below(4) as usize];
        let first = env(&mut rng);
        let mut old = Sequence::new(config, key, first, start);
        let mut new = Single::new(config, key, first, start);
        let robot = ScriptedController::new(fitted(config, ScriptedParams::default()));
        let mut robots = [robot.clone(), robot];
        let (mut cycles, mut phase_two) = (0, 0);
        for trial in 0..5 {
            if trial > 0 {
                let e = env(&mut rng);
                old.next_trial(e);
                new.next_trial(e);
                robots.iter_mut().for_each(|r| r.trial_begins());
            }
            if rng.below(4) == 0 {
                let pose = Pose::new(
                    rng.range(-18.0, 18.0),
                    rng.range(7.0, 50.0),
                    rng.range(-3.0, 3.0),
                );
                let i = rng.below(2) as usize;
                let pose = Pose::new(
                    pose.position.x,
                    pose.position.y
                        * if old.world.poses[i].position.y < 0.0 {
                            -1.0
                        } else {
                            1.0
                        },
                    pose.heading(),
                );
                assert_eq!(dbg(&old.place(i, pose)), dbg(&new.place(i, pose)));
            }
            let mut scorer = TrialScorer::begin(params, &old);
            let stop_at = if rng.below(3) == 0 {
                rng.below(400) as u32
            } else {
                u32::MAX
            };
            loop {
                let (a, b) = (old.sense(), new.sense());
                assert_eq!(dbg(&a), dbg(&b), "readings, seed {seed} cycle {cycles}");
                let mut actions = ScriptedController::act_both(&mut robots, &a, None);
                if rng.below(5) == 0 {
                    for action in &mut actions {
                        action.wheels = [rng.range(-8.0, 8.0), rng.range(-8.0, 8.0)];
                        action.speaker = rng.below(2) == 0;
                        action.sc = rng.below(2) == 0;
                    }
                }
                let wheels = [actions[0].wheels, actions[1].wheels];
                let speakers = [actions[0].speaker, actions[1].speaker];
                let sc = [actions[0].sc, actions[1].sc];
                let phase = old.world.phase;
                phase_two += (phase == Phase::Two) as u32;
                let o = old.step(&wheels, speakers);
                scorer.after_cycle(&old, phase, sc);
                let n = new.step(&wheels, speakers, sc);
                cycles += 1;
                assert_eq!(o, n, "seed {seed} cycle {cycles}");
                assert_eq!(dbg(&old.world.poses), dbg(&new.poses()));
                assert_eq!(old.world.door_angle().to_bits(), new.door_angle().to_bits());
                assert_eq!(old.world.phase, new.phase());
                assert_eq!(old.world.speakers, new.speakers());
                assert_eq!(dbg(&old.trial), dbg(&new.trial()));
                assert_eq!(
                    old.check_step(&wheels).is_ok(),
                    new.check_step(&wheels).is_ok()
                );
                if let Some(outcome) = o {
                    let (p2, sc_correct) = scorer.phase_two_counts();
                    let record = TrialRecord {
                        environment: old.world.environment,
                        outcome,
                        cycles: old.trial.cycle,
                        score: scorer.finish(&old),
                        start_sides: old.trial.start_sides,
                        phase_two_cycles: p2,
                        sc_correct,
                    };
                    assert_eq!(dbg(&record), dbg(&new.record()), "seed {seed}");
                    break;
                }
                if old.trial.cycle >= stop_at {
                    break;
                }
            }
        }
        (cycles, phase_two)
    }

    #[test]
    fn the_stepper_gives_the_bits_of_the_sequence_and_its_scorer() {
        let (mut cycles, mut phase_two) = (0, 0);
        for (v, config) in variants().iter().enumerate() {
            for seed in 0..12 {
                for start in [Phase::One, Phase::Two] {
                    let (c, p) = compare_stepping(config, 100 * v as u64 + seed, start);
                    cycles += c;
                    phase_two += p;
                }
            }
        }
        assert!(
            cycles > 200_000 && phase_two > 50_000,
            "{cycles} {phase_two}"
        );
    }

    #[test]
    fn hand_placement_is_checked_as_before() {
        let config = Config::default();
        let key = StreamKey::new(1, 0, 0, 0);
        let mut rng = Stream::new(key);
        for _ in 0..2000 {
            let mut old = Sequence::new(&config, key, Environment::E10, Phase::One);
            let mut new = Single::new(&config, key, Environment::E10, Phase::One);
            let i = rng.below(3) as usize;
            let pose = Pose::new(
                rng.range(-30.0, 30.0),
                rng.range(-65.0, 65.0),
                rng.range(-4.0, 4.0),
            );
            let (a, b) = (old.place(i, pose), new.place(i, pose));
            assert_eq!(dbg(&a), dbg(&b));
            assert_eq!(dbg(&old.world.poses), dbg(&new.poses()));
            assert_eq!(dbg(&old.trial), dbg(&new.trial()));
        }
    }

    #[test]
    fn episodes_give_the_bits_of_the_scalar_episodes() {
        use crate::drive::episode as new;
        use crate::task::episode as old;
        let mut ended = 0;
        for (v, config) in variants().iter().enumerate() {
            for n in 0..6u64 {
                let plan = if n % 2 == 0 {
                    new::Plan::Random(3)
                } else {
                    new::Plan::Order(vec![Environment::E11, Environment::E01, Environment::E10])
                };
                let old_plan = match &plan {
                    new::Plan::Random(t) => old::Plan::Random(*t),
                    new::Plan::Order(o) => old::Plan::Order(o.clone()),
                };
                let key = new::episode_key(v as u64, n);
                let mut a = old::Episode::new(config, key, &old_plan);
                let mut b = new::Episode::new(config, key, &plan);
                let robot = ScriptedController::new(fitted(config, ScriptedParams::default()));
                let mut robots = [robot.clone(), robot];
                let mut rng = Stream::new(key);
                while !a.is_done() {
                    assert_eq!(dbg(a.readings()), dbg(b.readings()));
                    assert_eq!(dbg(&a.info()), dbg(&b.info()));
                    let mut actions = ScriptedController::act_both(&mut robots, a.readings(), None);
                    if rng.below(8) == 0 {
                        actions[0] = new::decode_action([
                            rng.range(-9.0, 9.0),
                            rng.range(-9.0, 9.0),
                            rng.uniform(),
                            rng.uniform(),
                        ]);
                    }
                    let (ra, rb) = (a.step(&actions).unwrap(), b.step(&actions).unwrap());
                    assert_eq!(dbg(&ra), dbg(&rb));
                    if ra.trial_end.is_some() {
                        ended += 1;
                        robots.iter_mut().for_each(|r| r.trial_begins());
                    }
                }
                assert!(b.is_done());
                assert_eq!(a.total_reward().to_bits(), b.total_reward().to_bits());
            }
        }
        assert!(ended > 150, "{ended}");
        // and batches, with random actions
        let mut config = Config::default();
        config.trial.max_cycles = 80;
        let seeds: Vec<u64> = (0..40).collect();
        for (ao, an) in [
            (old::Autoreset::SameStep, new::Autoreset::SameStep),
            (old::Autoreset::NextStep, new::Autoreset::NextStep),
        ] {
            let mut a = old::Batch::new(config.clone(), old::Plan::Random(2), ao, &seeds);
            let mut b = new::Batch::new(config.clone(), new::Plan::Random(2), an, &seeds);
            for t in 0..300 {
                let mut rng = Stream::new(StreamKey::new(t, 0, 0, 0));
                let actions: Vec<[crate::controller::Action; 2]> = (0..seeds.len())
                    .map(|_| {
                        [0, 1].map(|_| {
                            new::decode_action([
                                13.0 * rng.uniform() - 6.5,
                                13.0 * rng.uniform() - 6.5,
                                rng.uniform(),
                                rng.uniform(),
                            ])
                        })
                    })
                    .collect();
                let (ra, rb) = (a.step(&actions).unwrap(), b.step(&actions).unwrap());
                assert_eq!(dbg(&ra), dbg(&rb), "step {t}");
            }
        }
    }

    #[test]
    fn controllers_give_the_bits_of_the_scalar_loop_traced_or_not() {
        let mut trials = 0;
        for config in variants() {
            for (s, (_, strategy)) in Strategy::catalogue().into_iter().enumerate().step_by(2) {
                let params = fitted(
                    &config,
                    ScriptedParams {
                        strategy,
                        ..ScriptedParams::default()
                    },
                );
                let robot = ScriptedController::new(params);
                let key = StreamKey::new(s as u64, 4, 2, 0);
                let order = crate::task::generation_order(&config, 5, s as u64);
                let (mut ta, mut tb) = (Trace::default(), Trace::default());
                let a = crate::task::evaluate_group(
                    &config,
                    &mut [robot.clone(), robot.clone()],
                    key,
                    &order,
                    Some(&mut ta),
                );
                let b = evaluate_group(
                    &config,
                    &mut [robot.clone(), robot.clone()],
                    key,
                    &order,
                    Some(&mut tb),
                );
                assert_eq!(dbg(&a), dbg(&b));
                assert_eq!(dbg(&ta), dbg(&tb));
                let c = evaluate_group(&config, &mut [robot.clone(), robot], key, &order, None);
                assert_eq!(dbg(&a), dbg(&c));
                trials += a.trials.len();
            }
            let mut genotypes = evolved(4);
            genotypes.extend((0..3).map(|n| {
                let mut rng = Stream::new(StreamKey::new(n, 0, 0, 0));
                std::array::from_fn(|_| rng.uniform())
            }));
            for (n, g) in genotypes.iter().enumerate() {
                let net = Network::from_genotype(g, &config);
                let key = StreamKey::new(2, 6, n as u64, 0);
                let order = crate::task::generation_order(&config, 2, 6);
                let (mut ta, mut tb) = (Trace::default(), Trace::default());
                let a = crate::task::evaluate_group(
                    &config,
                    &mut [net, net],
                    key,
                    &order,
                    Some(&mut ta),
                );
                let b = evaluate_group(&config, &mut [net, net], key, &order, Some(&mut tb));
                assert_eq!(dbg(&a), dbg(&b));
                assert_eq!(dbg(&ta), dbg(&tb));
            }
        }
        assert!(trials > 300, "{trials}");
    }

    #[test]
    fn scripted_runs_give_the_bits_of_the_scalar_ones() {
        use crate::drive::scripted as new;
        use crate::task::scripted as old;
        let config = Config::default();
        assert_eq!(
            dbg(&old::scripted_run(&config, 4, 6)),
            dbg(&new::scripted_run(&config, 4, 6))
        );
        for (_, strategy) in Strategy::catalogue() {
            let params = ScriptedParams {
                strategy,
                told_of_new_trials: true,
                ..ScriptedParams::default()
            };
            assert_eq!(
                dbg(&old::scripted_evaluations(&config, params, 3, 4)),
                dbg(&new::scripted_evaluations(&config, params, 3, 4))
            );
        }
        for env in Environment::ALL {
            let (mut ta, mut tb) = (Trace::default(), Trace::default());
            let key = StreamKey::new(7, 0, 0, 0);
            let a = old::scripted_trial(&config, key, env, Some(&mut ta));
            let b = new::scripted_trial(&config, key, env, Some(&mut tb));
            assert_eq!(dbg(&a), dbg(&b));
            assert_eq!(dbg(&ta), dbg(&tb));
        }
    }

    #[test]
    fn genotype_traces_give_the_bits_of_the_scalar_traces() {
        let ivs = [
            Intervention::NONE,
            Intervention {
                deaf: [true, false],
                ..Intervention::NONE
            },
            Intervention {
                deaf: [false, true],
                mute: [true, false],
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
        ];
        let mut genotypes = evolved(6);
        genotypes.extend((0..4).map(|n| {
            let mut rng = Stream::new(StreamKey::new(n + 50, 0, 0, 0));
            std::array::from_fn(|_| rng.uniform())
        }));
        let orders = crate::task::all_orders();
        let mut rows = 0;
        for (v, config) in variants().iter().enumerate() {
            for (n, g) in genotypes.iter().enumerate() {
                let iv = &ivs[(n + v) % ivs.len()];
                let order = &orders[(n * 5 + v) % 24];
                let a = crate::task::trace_sequence(config, g, 3, n as u64, order, iv);
                let b = trace_sequence(config, g, 3, n as u64, order, iv);
                assert_eq!(dbg(&a), dbg(&b), "variant {v} genotype {n}");
                rows += a.1.rows.len();
            }
        }
        for iv in &ivs {
            for (n, g) in genotypes.iter().enumerate() {
                let order = &orders[n];
                let config = Config::default();
                let a = crate::task::trace_sequence(&config, g, 9, n as u64, order, iv);
                let b = trace_sequence(&config, g, 9, n as u64, order, iv);
                assert_eq!(dbg(&a), dbg(&b), "{iv:?} genotype {n}");
            }
        }
        let empty = trace_sequence(
            &Config::default(),
            &genotypes[0],
            1,
            0,
            &[],
            &Intervention::NONE,
        );
        assert_eq!(
            dbg(&empty),
            dbg(&crate::task::trace_sequence(
                &Config::default(),
                &genotypes[0],
                1,
                0,
                &[],
                &Intervention::NONE
            ))
        );
        assert!(rows > 100_000, "{rows}");
    }
}
