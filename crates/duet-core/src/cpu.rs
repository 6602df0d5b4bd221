//! Which compiled copy of the evaluation engine runs. The crate builds for any x86-64 (or
//! other) processor. On an x86-64 one it also holds two vector copies of the engine's kernel:
//! four lanes compiled for AVX2 and FMA, and eight compiled with AVX-512 as well (x86-64-v4);
//! the portable copy runs two (SSE2). The processor is asked once, at the first evaluation,
//! and the widest copy it can run is used. Every copy gives the same bits, so results never
//! depend on the machine; `DUET_SIMD` in the environment can ask for a narrower copy, to
//! compare. This module knows only `lanes`: it chooses, and knows nothing of what it runs.

use std::sync::OnceLock;

use crate::lanes::LaneKernel;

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

    /// Its lanes: two (SSE2), four (AVX2) or eight (AVX-512).
    pub fn width(self) -> usize {
        match self {
            VectorPath::Baseline => 2,
            VectorPath::Avx2 => 4,
            VectorPath::Avx512 => 8,
        }
    }

    /// Whether this processor has every feature the copy is compiled for (see [`run_lanes`]).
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
pub(crate) fn avx512_available() -> bool {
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
    run_copy(kernel, vector_path())
}

/// `kernel` on the copy `path`, which this processor must have, whatever `DUET_SIMD` allows.
pub(crate) fn run_copy<K: LaneKernel>(kernel: &K, path: VectorPath) -> K::Output {
    assert!(
        path.available(),
        "{} lanes: not on this processor",
        path.width()
    );
    #[cfg(target_arch = "x86_64")]
    match path {
        // SAFETY (both): checked above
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

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx,avx2,fma,avx512f,avx512vl,avx512dq,avx512bw,avx512cd")]
unsafe fn lanes_avx512<K: LaneKernel>(kernel: &K) -> K::Output {
    kernel.run::<crate::lanes::F64x8>()
}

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
