//! Helpers shared by the integration tests.
#![allow(dead_code)]

use duet_core::rng::StreamKey;
use duet_core::sim::{Environment, Phase, Pose};
use duet_core::task::{Outcome, Sequence};
use duet_core::Config;

pub fn quiet() -> Config {
    let mut c = Config::default();
    c.noise.enabled = false;
    c
}

/// A noise-free sequence with both robots placed by hand.
pub fn scene(env: Environment, phase: Phase, poses: [Pose; 2]) -> Sequence {
    scene_with(&quiet(), env, phase, poses)
}

/// [`scene`] under a given config.
pub fn scene_with(config: &Config, env: Environment, phase: Phase, poses: [Pose; 2]) -> Sequence {
    let mut seq = Sequence::new(config, StreamKey::default(), env, phase);
    // move robot 0 out of the way first so that any two valid poses can be set
    seq.world.poses = [Pose::new(0.0, -200.0, 0.0), Pose::new(0.0, 200.0, 0.0)];
    seq.place(0, poses[0]).unwrap();
    seq.place(1, poses[1]).unwrap();
    seq
}

/// Steps with constant wheels until the trial ends; returns the outcome and the cycles taken.
pub fn run_constant(seq: &mut Sequence, wheels: [[f64; 2]; 2]) -> (Outcome, u32) {
    loop {
        if let Some(o) = seq.step(&wheels, [false; 2]) {
            return (o, seq.trial.cycle);
        }
    }
}
