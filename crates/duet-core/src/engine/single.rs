//! The engine at width 1, stepped from outside the lane loop: one pair of robots placed at
//! random or by hand, sensed, and moved with the wheels and speakers the caller gives, under
//! the trial rules and the fitness of an evaluation. Episodes, the step-by-step simulation and
//! any [`Controller`] (the reference controller) run here, on the cycle the evaluations run;
//! traces of genotypes run the lane loop itself at width 1.

use std::sync::atomic::AtomicUsize;

use super::body::{bar_distance, Body};
use super::rules::{Rules, Scores};
use super::{in_job_order, trial_record, Engine, Job, Observer, Seen, Setup};
use crate::config::Config;
use crate::controller::{decode, Controller, Genotype};
use crate::error::Error;
use crate::geometry::Vec2;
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
/// at random at the first trial and after every failure, left where they are after a success
/// (unless `trial.after_success` says to place them again).
/// Trial `k` draws from `key.with_trial(key.trial + k)`.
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
            rules: Rules::default(),
            scores: Scores::default(),
            streams: LaneStreams::new(),
            outcome: None,
        };
        single.begin(true);
        single
    }

    fn begin(&mut self, place: bool) {
        let mut stream = Stream::new(self.key.with_trial(self.key.trial + self.trial_index));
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
        let place = self.outcome.map_or(true, |o| self.s.region.places_after(o));
        self.begin(place);
    }

    /// Moves robot `i` by hand; before the first cycle this also sets its start side.
    pub fn place(&mut self, i: usize, pose: Pose) -> Result<(), Error> {
        if i > 1 {
            return Err(Error::invalid("robot", i, "0 or 1"));
        }
        self.check_pose(i, pose, self.body.pose(1 - i, 0))?;
        self.body.place(i, 0, pose);
        if self.cycle() == 0 {
            self.restart();
        }
        Ok(())
    }

    /// Both robots by hand at once, wherever they stood.
    pub fn place_pair(&mut self, poses: [Pose; 2]) -> Result<(), Error> {
        self.check_pose(1, poses[1], Vec2::new(0.0, -1e6))?;
        self.check_pose(0, poses[0], poses[1].position)?;
        self.body.place(1, 0, poses[1]);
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
        let clearance = door.clearance;
        if bar_distance(door, self.body.axis, [p.x, p.y]) < clearance {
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
        both(|i| self.body.read(&self.s.fixed, i, &mut self.streams))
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
    let sources = config.controller.sc_sources();
    // incremental evolution: the first trials of an evaluation in the oracle stage of a run
    let oracle_trials = config.controller.oracle_trials(key.generation, order.len());
    let mut trials = Vec::with_capacity(order.len());
    let Some(&first) = order.first() else {
        return Evaluation::of_trials(trials);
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
        let source = sources.of_trial(k < oracle_trials);
        let rule = ScRule::of_trial(&Intervention::NONE, source, env);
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
    Evaluation::of_trials(trials)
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
    let done = Engine::<f64>::new(&setup).run(&jobs, &AtomicUsize::new(0), &mut tracer);
    let evaluation = in_job_order(1, vec![done]).pop().expect("one evaluation");
    (evaluation, tracer.trace)
}

/// Both robots' MC and MM of one genotype at width 1, as the lane loop steps them: for tests
/// that drive a [`Single`] or an episode as an evaluation would.
#[cfg(test)]
pub(crate) struct Brains {
    mc: super::brain::Mc<f64>,
    mm: super::brain::Mm<f64>,
    max_speed: f64,
}

#[cfg(test)]
impl Brains {
    pub fn new(config: &Config, genes: &Genotype) -> Self {
        let d = decode(genes, &config.controller);
        let (mut mc, mut mm) = (super::brain::Mc::new(), super::brain::Mm::default());
        mc.install(0, &d, config.trial.dt);
        mm.install(0, &d);
        let max_speed = config.robot.max_wheel_speed;
        Self { mc, mm, max_speed }
    }

    /// Both robots' actions, Sc forced to `clamp` where given.
    pub fn act(
        &mut self,
        r: &[Readings; 2],
        clamp: Option<bool>,
    ) -> [crate::controller::Action; 2] {
        use crate::sim::sensors::{FS, IR1, SI};
        both(|i| {
            let (speaker, own) = self.mc.step(i, r[i][FS], r[i][SI]);
            let sc = clamp.unwrap_or(own);
            let wheels = self.mm.wheels(&r[i][IR1..], sc, self.max_speed);
            crate::controller::Action {
                wheels,
                speaker,
                sc,
            }
        })
    }
}
