//! Running the reference controller: each trial is its own evaluation (fresh placement, fresh
//! controller memory), with noise as configured.

use crate::config::Config;
use crate::controller::{ScriptedController, ScriptedParams};
use crate::rng::StreamKey;
use crate::sim::{Environment, Phase};
use crate::task::record::Trace;
use crate::task::sequence::Sequence;
use crate::task::trial::Outcome;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScriptedTrial {
    pub environment: Environment,
    pub outcome: Outcome,
    pub cycles: u32,
}

/// Runs one trial of two reference controllers; `trace` records it when given.
pub fn scripted_trial(config: &Config, key: StreamKey, environment: Environment, trace: Option<&mut Trace>) -> ScriptedTrial {
    scripted_trial_with(config, ScriptedParams::default(), key, environment, trace)
}

/// [`scripted_trial`] with the controller's parameters given (its body's dt and wheel
/// separation are taken from `config`).
pub fn scripted_trial_with(
    config: &Config,
    params: ScriptedParams,
    key: StreamKey,
    environment: Environment,
    trace: Option<&mut Trace>,
) -> ScriptedTrial {
    let params = ScriptedParams { dt: config.trial.dt, wheel_separation: config.robot.wheel_separation, ..params };
    let mut robots = [ScriptedController::new(params), ScriptedController::new(params)];
    let mut seq = Sequence::new(config, key, environment, Phase::One);
    let mut trace = trace;
    if let Some(t) = trace.as_deref_mut() {
        t.begin_trial(0, &seq.world);
    }
    loop {
        let readings = seq.sense();
        let (w0, s0) = robots[0].act(&readings[0]);
        let (w1, s1) = robots[1].act(&readings[1]);
        let wheels = [w0, w1];
        let outcome = match trace.as_deref_mut() {
            Some(t) => seq.step_recorded(readings, &wheels, [s0, s1], t),
            None => seq.step(&wheels, [s0, s1]),
        };
        if let Some(outcome) = outcome {
            return ScriptedTrial { environment, outcome, cycles: seq.trial.cycle };
        }
    }
}

/// `trials` trials in each environment; trial k of environment e uses key (seed, 0, e, k).
pub fn scripted_run(config: &Config, seed: u64, trials: u32) -> Vec<ScriptedTrial> {
    let mut out = Vec::with_capacity(4 * trials as usize);
    for (e, env) in Environment::ALL.into_iter().enumerate() {
        for k in 0..trials {
            out.push(scripted_trial(config, StreamKey::new(seed, 0, e as u64, k as u64), env, None));
        }
    }
    out
}
