//! Which compiled copy of the evaluation loop runs. The crate builds for any x86-64 (or other)
//! processor. On an x86-64 one it also holds two vector copies of the same loop, whose IR ray
//! casts take four rays to a register and whose networks run in AVX registers: one compiled
//! for AVX2 and FMA, and one for those with AVX-512 as well (x86-64-v4), where the compiler
//! also has 32 vector registers and AVX-512's instructions at 128 and 256 bits. The processor
//! is asked once, at the first evaluation, and the widest copy it can run is used. Every copy
//! gives the same bits, so results never depend on the machine; `DUET_SIMD` in the environment
//! can ask for a narrower copy, to compare.

use std::sync::OnceLock;

use crate::lanes::LaneKernel;

use crate::controller::{Action, Controller};
use crate::rng::Stream;
use crate::sim::sensors::Sensors;
use crate::sim::{Phase, Pose, Readings, Wheels, World};
use crate::task::fitness::TrialScorer;
use crate::task::sequence::Sequence;
use crate::task::trial::{Outcome, TrialRules, TrialState};

/// The copy of the evaluation loop in use, narrowest first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum VectorPath {
    /// The portable copy (SSE2 on x86-64).
    Baseline,
    /// Compiled for the processor's AVX2 and FMA, found at run time.
    Avx2,
    /// The AVX2 copy compiled with AVX-512 F, VL, DQ, BW and CD as well.
    Avx512,
}

impl VectorPath {
    pub const ALL: [VectorPath; 3] = [VectorPath::Baseline, VectorPath::Avx2, VectorPath::Avx512];
    /// What `auto` allows.
    pub const WIDEST: VectorPath = VectorPath::Avx512;

    pub fn name(self) -> &'static str {
        match self {
            VectorPath::Avx512 => "avx512",
            VectorPath::Avx2 => "avx2",
            VectorPath::Baseline => "baseline",
        }
    }

    /// Whether this processor has every feature the copy is compiled for (see
    /// `task::evaluation::evaluate_avx2` and `evaluate_avx512`).
    pub fn available(self) -> bool {
        match self {
            VectorPath::Baseline => true,
            VectorPath::Avx2 => avx2_available(),
            VectorPath::Avx512 => avx512_available(),
        }
    }
}

/// The environment variable that can ask for a narrower copy.
pub const OVERRIDE_VARIABLE: &str = "DUET_SIMD";

/// The widest copy `DUET_SIMD` allows: `auto` (or unset) allows any; `avx512`, `avx2` and
/// `baseline` allow that copy and narrower ones. A value it does not know gives a one-line
/// complaint.
pub fn requested_path() -> Result<VectorPath, String> {
    parse_request(std::env::var(OVERRIDE_VARIABLE).ok().as_deref())
}

fn parse_request(value: Option<&str>) -> Result<VectorPath, String> {
    match value {
        None | Some("auto") => Ok(VectorPath::WIDEST),
        Some(name) => VectorPath::ALL
            .into_iter()
            .find(|p| p.name() == name)
            .ok_or_else(|| {
                format!(
                    "{OVERRIDE_VARIABLE}={name:?}: expected one of auto, avx512, avx2, baseline"
                )
            }),
    }
}

/// The widest copy that is no wider than `widest` and that this processor has.
fn widest_available(widest: VectorPath) -> VectorPath {
    VectorPath::ALL
        .into_iter()
        .rev()
        .find(|p| *p <= widest && p.available())
        .unwrap_or(VectorPath::Baseline)
}

/// The copy this process uses: the widest that the processor has and `DUET_SIMD` allows (a
/// value it does not know counts as `auto`; the command line refuses it first).
pub fn vector_path() -> VectorPath {
    static PATH: OnceLock<VectorPath> = OnceLock::new();
    *PATH.get_or_init(|| widest_available(requested_path().unwrap_or(VectorPath::WIDEST)))
}

/// Whether this processor has every feature the AVX2 copy is compiled for.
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

/// Whether this processor has every feature the AVX-512 copy is compiled for.
fn avx512_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        avx2_available()
            && is_x86_feature_detected!("avx512f")
            && is_x86_feature_detected!("avx512vl")
            && is_x86_feature_detected!("avx512dq")
            && is_x86_feature_detected!("avx512bw")
            && is_x86_feature_detected!("avx512cd")
    }
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// `kernel` run at the widest lanes this process uses ([`vector_path`]): eight lanes with
/// AVX-512, four with AVX2, two (SSE2) in the portable copy; each compiled for its features.
pub(crate) fn run_lanes<K: LaneKernel>(kernel: &K) -> K::Output {
    #[cfg(target_arch = "x86_64")]
    match vector_path() {
        // SAFETY (both): the processor has what the copy is compiled for
        VectorPath::Avx512 => return unsafe { lanes_avx512(kernel) },
        VectorPath::Avx2 => return unsafe { lanes_avx2(kernel) },
        VectorPath::Baseline => {}
    }
    kernel.run::<crate::lanes::F64x2>()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx,avx2,fma")]
unsafe fn lanes_avx2<K: LaneKernel>(kernel: &K) -> K::Output {
    kernel.run::<crate::lanes::F64x4>()
}

/// `kernel` at four lanes, or eight (two AVX registers to a value), compiled for AVX2.
#[cfg(target_arch = "x86_64")]
pub(crate) fn run_avx2_width<K: LaneKernel>(kernel: &K, eight: bool) -> K::Output {
    assert!(avx2_available(), "four and eight lanes need AVX2");
    #[target_feature(enable = "avx,avx2,fma")]
    unsafe fn eight_lanes<K: LaneKernel>(kernel: &K) -> K::Output {
        kernel.run::<crate::lanes::F64x8>()
    }
    // SAFETY: checked above
    unsafe {
        if eight {
            eight_lanes(kernel)
        } else {
            lanes_avx2(kernel)
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx,avx2,fma,avx512f,avx512vl,avx512dq,avx512bw,avx512cd")]
unsafe fn lanes_avx512<K: LaneKernel>(kernel: &K) -> K::Output {
    kernel.run::<crate::lanes::F64x8>()
}

/// The per-cycle code of a copy of the loop, chosen by type. The vector copies are the
/// evaluation loop compiled for their target features with every per-cycle body inlined into
/// it, the controller's step and the robots' turn included, which only they gain from. FMA is
/// never used to fuse: Rust does not contract `a * b + c`, so every copy gives the baseline's
/// bits.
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

/// Defines a function twice, once for each vector copy of the loop: the first name compiled
/// for AVX2 and FMA, the second for those and AVX-512 (F, VL, DQ, BW, CD). The only place the
/// two copies' features are written: `evaluate_avx2` and `evaluate_avx512` are twins too. The
/// body is the same always-inlined code. A boundary
/// with its own features, inlined later, compiles better than inlining the body straight into
/// the loop: 1.2% fewer instructions in the AVX2 copy.
macro_rules! vector_twins {
    ($(#[$attr:meta])* $vis:vis unsafe fn [$avx2:ident, $avx512:ident] $($rest:tt)*) => {
        $crate::cpu::vector_twins!(@both [$(#[$attr])*] [$vis unsafe] $avx2 $avx512 $($rest)*);
    };
    ($(#[$attr:meta])* $vis:vis fn [$avx2:ident, $avx512:ident] $($rest:tt)*) => {
        $crate::cpu::vector_twins!(@both [$(#[$attr])*] [$vis] $avx2 $avx512 $($rest)*);
    };
    (@both [$($attr:tt)*] [$($head:tt)*] $avx2:ident $avx512:ident $($rest:tt)*) => {
        $($attr)*
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx,avx2,fma")]
        $($head)* fn $avx2 $($rest)*

        $($attr)*
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx,avx2,fma,avx512f,avx512vl,avx512dq,avx512bw,avx512cd")]
        $($head)* fn $avx512 $($rest)*
    };
}
pub(crate) use vector_twins;

/// The two vector copies' per-cycle code: each calls its own twins ([`vector_twins`]), whose
/// bodies are the same. They may only be used in code reached after [`avx2_available`] (and
/// for `Avx512`, [`avx512_available`]) said yes.
macro_rules! vector_isa {
    ($isa:ident: $read:ident, $act:ident, $step:ident, $rules:ident, $score:ident) => {
        #[cfg(target_arch = "x86_64")]
        pub(crate) enum $isa {}

        // SAFETY (every block below): the type is only used after the processor was found to
        // have the features its twins are compiled for.
        #[cfg(target_arch = "x86_64")]
        impl Isa for $isa {
            #[inline(always)]
            fn read_both(sensors: &Sensors, world: &World, rng: &mut Stream) -> [Readings; 2] {
                unsafe { sensors.$read(world, rng) }
            }
            #[inline(always)]
            fn act_both<C: Controller>(
                controllers: &mut [C; 2],
                readings: &[Readings; 2],
                clamp: Option<bool>,
            ) -> [Action; 2] {
                unsafe { C::$act(controllers, readings, clamp) }
            }
            #[inline(always)]
            fn move_world(
                world: &mut World,
                wheels: &Wheels,
                speakers: [bool; 2],
                rng: &mut Stream,
            ) {
                unsafe { world.$step(wheels, speakers, rng) }
            }
            // only ever called from the body of the world's twins, so compiled for them there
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
                unsafe { trial.$rules(world, rules) }
            }
            #[inline(always)]
            fn score_cycle(scorer: &mut TrialScorer, seq: &Sequence, phase: Phase, sc: [bool; 2]) {
                unsafe { scorer.$score(seq, phase, sc) }
            }
        }
    };
}

vector_isa!(Avx2: read_both_avx2, act_both_avx2, step_avx2, after_step_avx2, after_cycle_avx2);
vector_isa!(
    Avx512: read_both_avx512,
    act_both_avx512,
    step_avx512,
    after_step_avx512,
    after_cycle_avx512
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_setting_names_the_widest_copy_allowed() {
        assert_eq!(parse_request(None), Ok(VectorPath::Avx512));
        assert_eq!(parse_request(Some("auto")), Ok(VectorPath::Avx512));
        for path in VectorPath::ALL {
            assert_eq!(parse_request(Some(path.name())), Ok(path));
        }
        let complaint = parse_request(Some("avx9000")).unwrap_err();
        assert!(complaint.contains("DUET_SIMD") && complaint.contains("avx9000"));
    }

    #[test]
    fn the_copy_chosen_is_never_wider_than_asked_nor_than_the_processor_has() {
        assert_eq!(widest_available(VectorPath::Baseline), VectorPath::Baseline);
        for asked in VectorPath::ALL {
            let chosen = widest_available(asked);
            assert!(
                chosen <= asked && chosen.available(),
                "{asked:?} gave {chosen:?}"
            );
            // nothing wider that is allowed was left unused
            assert!(VectorPath::ALL
                .into_iter()
                .all(|p| p <= chosen || p > asked || !p.available()));
        }
        assert_eq!(
            avx512_available(),
            widest_available(VectorPath::Avx512) == VectorPath::Avx512
        );
    }
}
