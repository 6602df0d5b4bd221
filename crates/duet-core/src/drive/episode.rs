//! The task as an environment for learning agents: an episode is one trial, or several in a
//! row with the placement rules of a sequence, driven by actions from outside rather than by a
//! controller. Each cycle runs exactly as in an evaluation (sense, act, step, score with the
//! phase the robots acted in), so the rewards of an episode add up to the trial scores F that
//! evolution gives the same behaviour. [`Batch`] steps many independent episodes at once, in
//! parallel, and starts the next episode of a world as soon as one ends.

use rayon::prelude::*;

use crate::config::{Config, ScSource};
use crate::controller::Action;
use crate::engine::Single;
use crate::error::Error;
use crate::rng::{Stream, StreamKey};
use crate::sim::{Environment, Phase, Readings};
use crate::task::evaluation::{Intervention, ScRule, TrialRecord};
use crate::task::trial::Outcome;

/// Stream keys of episodes use this generation number, apart from any evolution's and from the
/// post-evaluation's: episode `k` of seed `s` is keyed (s, EPISODE_GENERATION, k), its trial
/// `t` drawing from (s, EPISODE_GENERATION, k, t).
pub const EPISODE_GENERATION: u64 = u64::MAX - 1;

/// Random domain of the environments an episode draws for its trials.
const ENVIRONMENT_DOMAIN: u64 = 0x656E_7673;

/// Numbers in one robot's action: left and right wheel (cm/s), speaker, Sc.
pub const ACTION_SIZE: usize = 4;

/// The key of episode `episode` after seeding with `seed`.
pub fn episode_key(seed: u64, episode: u64) -> StreamKey {
    StreamKey::new(seed, EPISODE_GENERATION, episode, 0)
}

/// One robot's action from its four numbers: the speaker sounds and Sc is 1 from 0.5 up.
pub fn decode_action(row: [f64; ACTION_SIZE]) -> Action {
    Action {
        wheels: [row[0], row[1]],
        speaker: row[2] >= 0.5,
        sc: row[3] >= 0.5,
    }
}

/// Which environments an episode's trials are in.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Plan {
    /// One trial per entry, in this order.
    Order(Vec<Environment>),
    /// This many trials, each in an environment drawn uniformly from the episode's own stream.
    Random(u32),
}

impl Plan {
    /// A plan with at least one trial.
    pub fn checked(self) -> Result<Plan, Error> {
        match &self {
            Plan::Order(order) if order.is_empty() => Err(Error::invalid(
                "environment",
                "[]",
                "at least one environment",
            )),
            Plan::Random(0) => Err(Error::invalid("trials", 0, "an integer >= 1")),
            _ => Ok(self),
        }
    }

    /// The environments of the episode keyed `key`.
    pub fn environments(&self, key: StreamKey) -> Vec<Environment> {
        match self {
            Plan::Order(order) => order.clone(),
            Plan::Random(trials) => {
                let mut rng = Stream::for_domain(key.with_trial(0), ENVIRONMENT_DOMAIN);
                (0..*trials)
                    .map(|_| Environment::ALL[rng.below(4) as usize])
                    .collect()
            }
        }
    }
}

/// The state of an episode after a step (or at its start).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeInfo {
    pub environment: Environment,
    /// How the trial ended, at the step it ended.
    pub outcome: Option<Outcome>,
    /// The phase the trial is in now.
    pub phase: Phase,
    pub door_angle: f64,
    /// Index of the trial within the episode.
    pub trial: u64,
    /// Cycles done in the trial.
    pub cycle: u32,
}

/// What one step did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// The trial's score F at the step the trial ends, else 0.
    pub reward: f64,
    /// The trial that ended at this step, if one did; the next trial has then begun.
    pub trial_end: Option<TrialRecord>,
    /// Whether the episode's last trial ended.
    pub done: bool,
    /// The episode at the end of the step; when a trial ended, the trial that ended.
    pub info: EpisodeInfo,
}

impl StepReport {
    /// Ended by success, crash or trial-and-error (rather than by the cycle limit).
    pub fn terminated(&self) -> bool {
        self.done && !self.truncated()
    }

    /// Ended by the cycle limit.
    pub fn truncated(&self) -> bool {
        self.done && self.info.outcome == Some(Outcome::Timeout)
    }
}

/// One episode: a [`Single`] through the plan's trials, scored as an evaluation scores them.
#[derive(Debug, Clone)]
pub struct Episode {
    single: Single,
    order: Vec<Environment>,
    /// Where the Sc that is scored comes from: the agents' actions or an oracle.
    sc_source: ScSource,
    /// The Sc rule of the current trial.
    sc: ScRule,
    readings: [Readings; 2],
    done: bool,
    total: f64,
}

impl Episode {
    /// The episode keyed `key`, its first readings sensed. `plan` must hold a trial
    /// ([`Plan::checked`]).
    pub fn new(config: &Config, key: StreamKey, plan: &Plan) -> Self {
        let order = plan.environments(key);
        let mut single = Single::new(config, key, order[0], Phase::One);
        let sc_source = ScSource::parse(&config.controller.sc_source).expect("validated config");
        let readings = single.sense();
        Self {
            sc: ScRule::of_trial(&Intervention::NONE, sc_source, order[0]),
            single,
            order,
            sc_source,
            readings,
            done: false,
            total: 0.0,
        }
    }

    /// What the robots sense now, robot 0 first.
    pub fn readings(&self) -> &[Readings; 2] {
        &self.readings
    }

    /// The world and the current trial.
    pub fn single(&self) -> &Single {
        &self.single
    }

    /// The environment of each trial.
    pub fn environments(&self) -> &[Environment] {
        &self.order
    }

    pub fn is_done(&self) -> bool {
        self.done
    }

    /// The sum of the rewards so far.
    pub fn total_reward(&self) -> f64 {
        self.total
    }

    pub fn info(&self) -> EpisodeInfo {
        let s = &self.single;
        EpisodeInfo {
            environment: s.environment(),
            outcome: s.outcome(),
            phase: s.phase(),
            door_angle: s.door_angle(),
            trial: s.trial_index(),
            cycle: s.cycle(),
        }
    }

    /// Why these actions cannot be taken now, if they cannot.
    pub fn check_step(&self, actions: &[Action; 2]) -> Result<(), Error> {
        if self.done {
            return Err(Error::State(
                "the episode has ended; call reset() to start the next one".to_string(),
            ));
        }
        self.single.check_step(&actions.map(|a| a.wheels))
    }

    /// One cycle with these actions (wheel speeds are clipped to the model's range).
    pub fn step(&mut self, actions: &[Action; 2]) -> Result<StepReport, Error> {
        self.check_step(actions)?;
        Ok(self.step_unchecked(actions))
    }

    #[inline(always)]
    fn step_unchecked(&mut self, actions: &[Action; 2]) -> StepReport {
        debug_assert!(!self.done, "a finished episode is never stepped");
        let [a0, a1] = actions;
        // the oracles of an evaluation, in the phase the robots act in
        let oracle = self.sc.clamp(self.single.phase() == Phase::Two);
        let sc = [a0.sc, a1.sc].map(|own| oracle.unwrap_or(own));
        let outcome = self
            .single
            .step(&[a0.wheels, a1.wheels], [a0.speaker, a1.speaker], sc);
        let mut report = StepReport {
            reward: 0.0,
            trial_end: None,
            done: false,
            info: self.info(),
        };
        if outcome.is_some() {
            let record = self.single.record();
            report.reward = record.score.f;
            report.trial_end = Some(record);
            self.total += record.score.f;
            let next = self.single.trial_index() as usize + 1;
            if let Some(&env) = self.order.get(next) {
                self.single.next_trial(env);
                self.sc = ScRule::of_trial(&Intervention::NONE, self.sc_source, env);
            } else {
                self.done = true;
                report.done = true;
            }
        }
        self.readings = self.single.sense();
        report
    }
}

/// When a [`Batch`] starts a world's next episode: Gymnasium's autoreset modes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Autoreset {
    /// At the step after the one that ended it, whose action is then ignored.
    NextStep,
    /// At the step that ended it, which reports the new episode's first readings and keeps the
    /// ended one's last readings and info in [`SlotReport::ended`].
    SameStep,
}

impl Autoreset {
    pub fn parse(name: &str) -> Result<Self, Error> {
        match name {
            "next_step" => Ok(Autoreset::NextStep),
            "same_step" => Ok(Autoreset::SameStep),
            other => Err(Error::invalid(
                "autoreset_mode",
                format!("{other:?}"),
                "one of \"next_step\", \"same_step\"",
            )),
        }
    }
}

/// The episode a same-step reset has just closed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ended {
    pub readings: [Readings; 2],
    pub info: EpisodeInfo,
    /// Sum of the episode's rewards.
    pub total_reward: f64,
}

/// What one world reports after a batch step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlotReport {
    /// What the robots sense now (after a same-step reset, the new episode's first readings).
    pub readings: [Readings; 2],
    pub reward: f64,
    pub terminated: bool,
    pub truncated: bool,
    pub info: EpisodeInfo,
    pub ended: Option<Ended>,
}

impl SlotReport {
    fn start(episode: &Episode) -> Self {
        SlotReport {
            readings: episode.readings,
            reward: 0.0,
            terminated: false,
            truncated: false,
            info: episode.info(),
            ended: None,
        }
    }
}

/// One world of a batch: its seed, and which episode of that seed it is in.
#[derive(Debug, Clone)]
struct Slot {
    episode: Episode,
    seed: u64,
    index: u64,
    /// Next-step mode: the episode has ended and the next step starts the next one.
    pending: bool,
}

impl Slot {
    fn begin(&mut self, config: &Config, plan: &Plan, index: u64) -> SlotReport {
        self.index = index;
        self.pending = false;
        self.episode = Episode::new(config, episode_key(self.seed, index), plan);
        SlotReport::start(&self.episode)
    }

    #[inline(always)]
    fn step(
        &mut self,
        config: &Config,
        plan: &Plan,
        autoreset: Autoreset,
        actions: &[Action; 2],
    ) -> SlotReport {
        if self.pending {
            return self.begin(config, plan, self.index + 1);
        }
        let r = self.episode.step_unchecked(actions);
        let mut report = SlotReport {
            readings: self.episode.readings,
            reward: r.reward,
            terminated: r.terminated(),
            truncated: r.truncated(),
            info: r.info,
            ended: None,
        };
        if r.done {
            match autoreset {
                Autoreset::NextStep => self.pending = true,
                Autoreset::SameStep => {
                    let ended = Ended {
                        readings: report.readings,
                        info: r.info,
                        total_reward: self.episode.total,
                    };
                    let start = self.begin(config, plan, self.index + 1);
                    report.readings = start.readings;
                    report.info = start.info;
                    report.ended = Some(ended);
                }
            }
        }
        report
    }
}

/// Worlds a rayon task steps at least; a batch of no more runs on the calling thread alone.
pub const CHUNK: usize = 32;

/// Many independent worlds stepped together. World `i` seeded with `s` plays episodes 0, 1,
/// 2, ... of `s` (keyed by [`episode_key`]), the next one starting when one ends, so its
/// trajectory is that of one [`Episode`] after another with the same keys and actions.
#[derive(Debug, Clone)]
pub struct Batch {
    config: Config,
    plan: Plan,
    autoreset: Autoreset,
    slots: Vec<Slot>,
    reports: Vec<SlotReport>,
}

impl Batch {
    /// One world per seed, each at episode 0 of its seed.
    pub fn new(config: Config, plan: Plan, autoreset: Autoreset, seeds: &[u64]) -> Self {
        let slots: Vec<Slot> = seeds
            .iter()
            .map(|&seed| Slot {
                episode: Episode::new(&config, episode_key(seed, 0), &plan),
                seed,
                index: 0,
                pending: false,
            })
            .collect();
        let reports = slots
            .iter()
            .map(|s| SlotReport::start(&s.episode))
            .collect();
        Self {
            config,
            plan,
            autoreset,
            slots,
            reports,
        }
    }

    pub fn len(&self) -> usize {
        self.slots.len()
    }

    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }

    pub fn config(&self) -> &Config {
        &self.config
    }

    /// What the last reset or step reported, world by world.
    pub fn reports(&self) -> &[SlotReport] {
        &self.reports
    }

    /// World `i`'s current episode.
    pub fn episode(&self, i: usize) -> &Episode {
        &self.slots[i].episode
    }

    /// World `i`'s seed and the index of its current episode.
    pub fn key_of(&self, i: usize) -> (u64, u64) {
        (self.slots[i].seed, self.slots[i].index)
    }

    /// Every world to episode 0 of a new seed (one per world), or, with `None`, to its seed's
    /// next episode.
    pub fn reset(&mut self, seeds: Option<&[u64]>) -> Result<&[SlotReport], Error> {
        if let Some(seeds) = seeds {
            if seeds.len() != self.slots.len() {
                return Err(Error::invalid(
                    "seed",
                    format!("{} seeds", seeds.len()),
                    &format!("one per world ({})", self.slots.len()),
                ));
            }
        }
        let (config, plan) = (&self.config, &self.plan);
        for (k, (slot, report)) in self.slots.iter_mut().zip(&mut self.reports).enumerate() {
            let index = match seeds {
                Some(seeds) => {
                    slot.seed = seeds[k];
                    0
                }
                None => slot.index + 1,
            };
            *report = slot.begin(config, plan, index);
        }
        Ok(&self.reports)
    }

    /// One cycle of every world, `actions[i]` for world `i`, in parallel on the current rayon
    /// pool. Wheel speeds must be finite.
    pub fn step(&mut self, actions: &[[Action; 2]]) -> Result<&[SlotReport], Error> {
        if actions.len() != self.slots.len() {
            return Err(Error::invalid(
                "actions",
                format!("actions for {} worlds", actions.len()),
                &format!("one row per world ({})", self.slots.len()),
            ));
        }
        for (i, pair) in actions.iter().enumerate() {
            for (r, a) in pair.iter().enumerate() {
                if let Some(bad) = a.wheels.iter().find(|w| !w.is_finite()) {
                    return Err(Error::invalid(
                        format!("actions[{i}, {r}] wheels"),
                        bad,
                        "finite speeds in cm/s",
                    ));
                }
            }
        }
        let (config, plan, autoreset) = (&self.config, &self.plan, self.autoreset);
        let run = |slots: &mut [Slot], actions: &[[Action; 2]], out: &mut [SlotReport]| {
            for ((slot, a), report) in slots.iter_mut().zip(actions).zip(out) {
                *report = slot.step(config, plan, autoreset, a);
            }
        };
        if self.slots.len() <= CHUNK {
            run(&mut self.slots, actions, &mut self.reports);
        } else {
            self.slots
                .par_chunks_mut(CHUNK)
                .zip(actions.par_chunks(CHUNK))
                .zip(self.reports.par_chunks_mut(CHUNK))
                .for_each(|((slots, actions), out)| run(slots, actions, out));
        }
        Ok(&self.reports)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::{Controller, ScriptedController};
    use crate::drive::scripted::fitted;
    use crate::engine::{evaluate_genotypes, evaluate_group, Brains};
    use crate::sim::Rotation;

    use crate::task::evaluation::tests::evolved;

    fn scripted(config: &Config) -> [ScriptedController; 2] {
        let robot = ScriptedController::new(fitted(config, Default::default()));
        [robot.clone(), robot]
    }

    /// Both robots' brains, as an evaluation drives them.
    trait Pair {
        fn act(&mut self, readings: &[Readings; 2]) -> [Action; 2];
        fn trial_begins(&mut self) {}
    }

    impl<C: Controller> Pair for [C; 2] {
        fn act(&mut self, readings: &[Readings; 2]) -> [Action; 2] {
            C::act_both(self, readings, None)
        }
        fn trial_begins(&mut self) {
            self.iter_mut().for_each(|c| c.trial_begins());
        }
    }

    impl Pair for Brains {
        fn act(&mut self, readings: &[Readings; 2]) -> [Action; 2] {
            Brains::act(self, readings, None)
        }
    }

    /// Drives an episode with `brains` as an evaluation drives them; returns the trials'
    /// records and the rewards of every step.
    fn play(
        config: &Config,
        brains: &mut impl Pair,
        key: StreamKey,
        plan: &Plan,
    ) -> (Vec<TrialRecord>, Vec<f64>) {
        let mut episode = Episode::new(config, key, plan);
        let (mut trials, mut rewards) = (Vec::new(), Vec::new());
        while !episode.is_done() {
            let actions = brains.act(episode.readings());
            let report = episode.step(&actions).unwrap();
            rewards.push(report.reward);
            if let Some(t) = report.trial_end {
                trials.push(t);
                if !report.done {
                    brains.trial_begins();
                }
            } else {
                assert_eq!(report.reward, 0.0);
            }
        }
        (trials, rewards)
    }

    #[test]
    fn an_episode_scores_exactly_what_the_evaluation_scores() {
        let config = Config::default();
        let order = vec![
            Environment::E10,
            Environment::E11,
            Environment::E01,
            Environment::E00,
            Environment::E00,
        ];
        let plan = Plan::Order(order.clone());
        let mut successes = 0;
        for n in 0..6u64 {
            let key = StreamKey::new(7, 3, n, 0);
            let (trials, rewards) = play(&config, &mut scripted(&config), key, &plan);
            let evaluation = evaluate_group(&config, &mut scripted(&config), key, &order, None);
            assert_eq!(trials, evaluation.trials, "scripted, sequence {n}");
            let total: f64 = rewards.iter().sum();
            let f: f64 = evaluation.trials.iter().map(|t| t.score.f).sum();
            assert_eq!(total.to_bits(), f.to_bits());
            successes += trials
                .iter()
                .filter(|t| t.outcome == Outcome::Success)
                .count();
        }
        assert!(
            successes > 20,
            "the reference controller succeeds: {successes} of 30"
        );
        // the evolved network, driven from outside, scores what the lane loop gives it
        for (n, genes) in evolved(6).iter().enumerate() {
            let key = StreamKey::new(1, 2, n as u64, 0);
            let (trials, _) = play(&config, &mut Brains::new(&config, genes), key, &plan);
            let evaluation = &evaluate_genotypes(&config, &[(genes, n as u64)], 1, 2, &order)[0];
            assert_eq!(trials, evaluation.trials, "evolved genotype {n}");
        }
    }

    #[test]
    fn the_oracles_score_the_category_whatever_sc_the_agents_give() {
        let genes = evolved(1)[0];
        let order = [Environment::E01, Environment::E11, Environment::E10];
        for source in ["oracle", "oracle_phase2"] {
            let mut config = Config::default();
            config.controller.sc_source = source.to_string();
            let evaluation = &evaluate_genotypes(&config, &[(&genes, 0)], 4, 0, &order)[0];
            // the oracle's network sees the oracle's Sc; the episode's agents say the opposite
            let mut brains = Brains::new(&config, &genes);
            let key = StreamKey::new(4, 0, 0, 0);
            let mut episode = Episode::new(&config, key, &Plan::Order(order.to_vec()));
            let mut trials = Vec::new();
            while !episode.is_done() {
                let single = episode.single();
                let truth = single.environment().rotation() == Rotation::Anticlockwise;
                let sc = truth && (source == "oracle" || single.phase() == Phase::Two);
                let mut actions = brains.act(episode.readings(), Some(sc));
                actions.iter_mut().for_each(|a| a.sc = !sc);
                trials.extend(episode.step(&actions).unwrap().trial_end);
            }
            assert_eq!(trials, evaluation.trials, "{source}");
            assert!(
                evaluation.trials.iter().any(|t| t.phase_two_cycles > 0),
                "{source}"
            );
        }
    }

    #[test]
    fn random_plans_are_keyed_and_cover_every_environment() {
        let plan = Plan::Random(3);
        let a = plan.environments(episode_key(5, 9));
        assert_eq!(a, plan.environments(episode_key(5, 9)));
        assert_eq!(a.len(), 3);
        let seen: std::collections::HashSet<_> = (0..64)
            .map(|k| Plan::Random(1).environments(episode_key(5, k))[0])
            .collect();
        assert_eq!(seen.len(), 4);
        assert!(Plan::Random(0).checked().is_err());
        assert!(Plan::Order(vec![]).checked().is_err());
    }

    #[test]
    fn a_finished_episode_and_bad_wheels_are_refused() {
        let config = Config::default();
        let mut episode = Episode::new(&config, episode_key(0, 0), &Plan::Random(1));
        let nan = decode_action([f64::NAN, 0.0, 0.0, 0.0]);
        let err = episode.step(&[nan, nan]).unwrap_err().to_string();
        assert!(err.contains("wheels") && err.contains("NaN"), "{err}");
        // straight into a wall: a crash ends the episode
        let go = decode_action([6.5, 6.5, 1.0, 0.0]);
        let report = loop {
            let r = episode.step(&[go, go]).unwrap();
            if r.done {
                break r;
            }
        };
        assert!(report.terminated() != report.truncated());
        assert_eq!(report.reward, episode.total_reward());
        let err = episode.step(&[go, go]).unwrap_err().to_string();
        assert!(err.contains("reset()"), "{err}");
    }

    /// Actions that vary from cycle to cycle and world to world, ending episodes often.
    fn actions_at(t: u64, worlds: usize) -> Vec<[Action; 2]> {
        let mut rng = Stream::new(StreamKey::new(t, 0, 0, 0));
        (0..worlds)
            .map(|_| {
                [0, 1].map(|_| {
                    let mut row = [0.0; ACTION_SIZE];
                    row.iter_mut().for_each(|x| *x = rng.uniform());
                    row[0] = 13.0 * row[0] - 5.0;
                    row[1] = 13.0 * row[1] - 5.0;
                    decode_action(row)
                })
            })
            .collect()
    }

    #[test]
    fn a_batch_plays_world_by_world_the_episodes_of_its_seeds() {
        let mut config = Config::default();
        config.trial.max_cycles = 60; // timeouts and so truncations too
        let plan = Plan::Random(2);
        let seeds: Vec<u64> = (0..40).map(|i| 100 + 3 * i).collect();
        for autoreset in [Autoreset::SameStep, Autoreset::NextStep] {
            let mut batch = Batch::new(config.clone(), plan.clone(), autoreset, &seeds);
            let mut alone: Vec<Episode> = seeds
                .iter()
                .map(|&s| Episode::new(&config, episode_key(s, 0), &plan))
                .collect();
            let mut index = vec![0u64; seeds.len()];
            let mut pending = vec![false; seeds.len()];
            let (mut ends, mut truncations) = (0, 0);
            for t in 0..400 {
                let actions = actions_at(t, seeds.len());
                let reports = batch.step(&actions).unwrap().to_vec();
                for (i, r) in reports.iter().enumerate() {
                    if pending[i] {
                        pending[i] = false;
                        index[i] += 1;
                        alone[i] = Episode::new(&config, episode_key(seeds[i], index[i]), &plan);
                        assert_eq!(r.readings, *alone[i].readings());
                        assert_eq!((r.reward, r.terminated, r.truncated), (0.0, false, false));
                        continue;
                    }
                    let step = alone[i].step(&actions[i]).unwrap();
                    assert_eq!(r.reward.to_bits(), step.reward.to_bits());
                    assert_eq!(
                        (r.terminated, r.truncated),
                        (step.terminated(), step.truncated())
                    );
                    if !step.done {
                        assert_eq!((r.readings, r.info), (*alone[i].readings(), step.info));
                        continue;
                    }
                    ends += 1;
                    truncations += step.truncated() as u32;
                    match autoreset {
                        Autoreset::NextStep => {
                            assert_eq!(r.readings, *alone[i].readings());
                            pending[i] = true;
                        }
                        Autoreset::SameStep => {
                            let ended = r.ended.expect("the ended episode is reported");
                            assert_eq!(ended.readings, *alone[i].readings());
                            assert_eq!(ended.info, step.info);
                            assert_eq!(ended.total_reward, alone[i].total_reward());
                            index[i] += 1;
                            alone[i] =
                                Episode::new(&config, episode_key(seeds[i], index[i]), &plan);
                            assert_eq!(r.readings, *alone[i].readings());
                            assert_eq!(r.info, alone[i].info());
                        }
                    }
                }
                for (i, &k) in index.iter().enumerate() {
                    assert_eq!(batch.key_of(i), (seeds[i], k));
                }
            }
            assert!(
                ends > 100 && truncations > 0,
                "{ends} episodes ended, {truncations} by timeout"
            );
        }
    }

    #[test]
    fn a_batch_refuses_bad_actions_and_seeds_and_resets_to_the_next_episode() {
        let config = Config::default();
        let mut batch = Batch::new(config, Plan::Random(1), Autoreset::SameStep, &[3, 4]);
        let err = batch.step(&actions_at(0, 3)).unwrap_err().to_string();
        assert!(err.contains("actions") && err.contains('2'), "{err}");
        let mut actions = actions_at(0, 2);
        actions[1][0].wheels[1] = f64::INFINITY;
        let err = batch.step(&actions).unwrap_err().to_string();
        assert!(err.contains("actions[1, 0]"), "{err}");
        assert!(batch.reset(Some(&[1])).is_err());
        batch.reset(None).unwrap();
        assert_eq!(batch.key_of(1), (4, 1));
        let first = *batch.reset(Some(&[9, 9])).unwrap().first().unwrap();
        assert_eq!(batch.key_of(0), (9, 0));
        assert_eq!(
            first.readings,
            *Episode::new(batch.config(), episode_key(9, 0), &Plan::Random(1)).readings()
        );
    }
}
