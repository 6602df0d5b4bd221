//! Helpers shared by the integration tests.
#![allow(dead_code)]

use duet_core::engine::Single;
use duet_core::rng::StreamKey;
use duet_core::sim::{Environment, Phase, Pose};
use duet_core::task::Outcome;
use duet_core::Config;

pub fn quiet() -> Config {
    let mut c = Config::default();
    c.noise.enabled = false;
    c
}

/// A noise-free sequence with both robots placed by hand.
pub fn scene(env: Environment, phase: Phase, poses: [Pose; 2]) -> Single {
    scene_with(&quiet(), env, phase, poses)
}

/// [`scene`] under a given config.
pub fn scene_with(config: &Config, env: Environment, phase: Phase, poses: [Pose; 2]) -> Single {
    let mut seq = Single::new(config, StreamKey::default(), env, phase);
    seq.place_pair(poses).unwrap();
    seq
}

/// Steps with constant wheels until the trial ends; returns the outcome and the cycles taken.
pub fn run_constant(seq: &mut Single, wheels: [[f64; 2]; 2]) -> (Outcome, u32) {
    loop {
        if let Some(o) = seq.step(&wheels, [false; 2], [false; 2]) {
            return (o, seq.cycle());
        }
    }
}
