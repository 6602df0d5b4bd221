//! Which compiled copy of the evaluation loop runs. The crate builds for any x86-64 (or other)
//! processor; on an x86-64 one with AVX2 and FMA it also holds a second copy of the loop,
//! compiled for them, whose IR ray casts take four rays to a register and whose networks run
//! in AVX registers. The processor is asked
//! once, at the first evaluation. Both copies give the same bits, so results never depend on
//! the machine; `DUET_SIMD=baseline` in the environment forces the portable copy, to compare.

use std::sync::OnceLock;

use crate::controller::{Action, Controller};
use crate::rng::Stream;
use crate::sim::sensors::Sensors;
use crate::sim::{Phase, Pose, Readings, Wheels, World};
use crate::task::fitness::TrialScorer;
use crate::task::sequence::Sequence;
use crate::task::trial::{Outcome, TrialRules, TrialState};

/// The copy of the evaluation loop in use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VectorPath {
    /// Compiled for the processor's AVX2 and FMA, found at run time.
    Avx2,
    /// The portable copy (SSE2 on x86-64).
    Baseline,
}

impl VectorPath {
    pub fn name(self) -> &'static str {
        match self {
            VectorPath::Avx2 => "avx2",
            VectorPath::Baseline => "baseline",
        }
    }
}

/// The environment variable that can force the portable copy.
pub const OVERRIDE_VARIABLE: &str = "DUET_SIMD";

/// Whether `DUET_SIMD` forces the portable copy (`baseline`; unset or `auto` do not), or a
/// one-line complaint about a value it does not know.
pub fn forced_baseline() -> Result<bool, String> {
    match std::env::var(OVERRIDE_VARIABLE).as_deref() {
        Err(_) | Ok("auto") => Ok(false),
        Ok("baseline") => Ok(true),
        Ok(other) => Err(format!(
            "{OVERRIDE_VARIABLE}={other:?}: expected one of auto, baseline"
        )),
    }
}

/// The copy this process uses: AVX2 where the processor has it, unless `DUET_SIMD=baseline`
/// (a value it does not know counts as `auto`; the command line refuses it first).
pub fn vector_path() -> VectorPath {
    static PATH: OnceLock<VectorPath> = OnceLock::new();
    *PATH.get_or_init(|| {
        if !forced_baseline().unwrap_or(false) && avx2_available() {
            VectorPath::Avx2
        } else {
            VectorPath::Baseline
        }
    })
}

/// Whether this processor has every feature the AVX2 copy is compiled for (see
/// `task::evaluation::evaluate_avx2`).
pub fn avx2_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        is_x86_feature_detected!("avx")
            && is_x86_feature_detected!("avx2")
            && is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// A compiled copy of the per-cycle code, chosen by type so that each copy is built once. The
/// AVX2 copy is the evaluation loop compiled for AVX2 and FMA, calling the AVX2 twins of the
/// functions the baseline loop calls (each twin inlines the same body), with the controller's
/// step and the robots' turn always inlined, which only the AVX2 copy gains from. FMA is never
/// used to fuse: Rust does not contract `a * b + c`, so every copy gives the baseline's bits.
pub(crate) trait Isa {
    /// Both robots' readings, robot 0's first.
    fn read_both(sensors: &Sensors, world: &World, rng: &mut Stream) -> [Readings; 2];
    fn act_both<C: Controller>(
        controllers: &mut [C; 2],
        readings: &[Readings; 2],
        clamp: Option<bool>,
    ) -> [Action; 2];
    fn move_world(world: &mut World, wheels: &Wheels, speakers: [bool; 2], rng: &mut Stream);
    fn turn_both(poses: &mut [Pose; 2], deltas: [f64; 2]);
    fn apply_rules(
        trial: &mut TrialState,
        world: &mut World,
        rules: &TrialRules,
    ) -> Option<Outcome>;
    fn score_cycle(scorer: &mut TrialScorer, seq: &Sequence, phase: Phase, sc: [bool; 2]);
}

/// The portable copy.
pub(crate) enum Baseline {}

impl Isa for Baseline {
    #[inline(always)]
    fn read_both(sensors: &Sensors, world: &World, rng: &mut Stream) -> [Readings; 2] {
        let first = sensors.read(world, 0, rng);
        [first, sensors.read(world, 1, rng)]
    }
    #[inline(always)]
    fn act_both<C: Controller>(
        controllers: &mut [C; 2],
        readings: &[Readings; 2],
        clamp: Option<bool>,
    ) -> [Action; 2] {
        C::act_both(controllers, readings, clamp)
    }
    #[inline(always)]
    fn move_world(world: &mut World, wheels: &Wheels, speakers: [bool; 2], rng: &mut Stream) {
        world.step(wheels, speakers, rng)
    }
    #[inline(always)]
    fn turn_both(poses: &mut [Pose; 2], deltas: [f64; 2]) {
        Pose::turn_both(poses, deltas)
    }
    #[inline(always)]
    fn apply_rules(
        trial: &mut TrialState,
        world: &mut World,
        rules: &TrialRules,
    ) -> Option<Outcome> {
        trial.after_step(world, rules)
    }
    #[inline(always)]
    fn score_cycle(scorer: &mut TrialScorer, seq: &Sequence, phase: Phase, sc: [bool; 2]) {
        scorer.after_cycle(seq, phase, sc)
    }
}

/// The AVX2 copy. It may only be used in code reached after [`avx2_available`] said yes.
#[cfg(target_arch = "x86_64")]
pub(crate) enum Avx2 {}

// SAFETY (every block below): `Avx2` is only used after `avx2_available`, so the processor has
// the features its twins are compiled for.
#[cfg(target_arch = "x86_64")]
impl Isa for Avx2 {
    #[inline(always)]
    fn read_both(sensors: &Sensors, world: &World, rng: &mut Stream) -> [Readings; 2] {
        unsafe { sensors.read_both_avx2(world, rng) }
    }
    #[inline(always)]
    fn act_both<C: Controller>(
        controllers: &mut [C; 2],
        readings: &[Readings; 2],
        clamp: Option<bool>,
    ) -> [Action; 2] {
        unsafe { C::act_both_avx2(controllers, readings, clamp) }
    }
    #[inline(always)]
    fn move_world(world: &mut World, wheels: &Wheels, speakers: [bool; 2], rng: &mut Stream) {
        unsafe { world.step_avx2(wheels, speakers, rng) }
    }
    // only ever called from the body of `World::step_avx2`, so compiled for AVX2 there
    #[inline(always)]
    fn turn_both(poses: &mut [Pose; 2], deltas: [f64; 2]) {
        Pose::turn_both_inline(poses, deltas)
    }
    #[inline(always)]
    fn apply_rules(
        trial: &mut TrialState,
        world: &mut World,
        rules: &TrialRules,
    ) -> Option<Outcome> {
        unsafe { trial.after_step_avx2(world, rules) }
    }
    #[inline(always)]
    fn score_cycle(scorer: &mut TrialScorer, seq: &Sequence, phase: Phase, sc: [bool; 2]) {
        unsafe { scorer.after_cycle_avx2(seq, phase, sc) }
    }
}
