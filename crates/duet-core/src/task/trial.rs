//! What a trial is (MODEL 5.1-5.5): its outcomes, its rules' constants, the state it reaches
//! and where random placement puts the robots. The rules themselves are applied cycle by cycle
//! in [`crate::engine`].

use std::f64::consts::PI;

use crate::config::{AfterSuccess, Config, TrialAndErrorRule};
use crate::rng::Stream;
use crate::sim::{Pose, Side};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Outcome {
    Success,
    Crash,
    TrialAndError,
    Timeout,
}

impl Outcome {
    pub const ALL: [Outcome; 4] = [
        Outcome::Success,
        Outcome::Crash,
        Outcome::TrialAndError,
        Outcome::Timeout,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Outcome::Success => "success",
            Outcome::Crash => "crash",
            Outcome::TrialAndError => "trial_and_error",
            Outcome::Timeout => "timeout",
        }
    }
}

/// Trial constants, derived once from the config.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrialRules {
    pub max_cycles: u32,
    pub zone_cycles: u32,
    pub success_distance: f64,
    /// Trial-and-error counts the arms pressed on rather than touched.
    pub count_presses: bool,
}

impl TrialRules {
    pub fn new(c: &Config) -> Self {
        Self {
            max_cycles: c.trial.max_cycles,
            zone_cycles: c.trial.zone_cycles,
            success_distance: c.trial.success_distance,
            count_presses: TrialAndErrorRule::parse(&c.trial.trial_and_error)
                == Ok(TrialAndErrorRule::Press),
        }
    }
}

/// What a trial has done so far, as the engine reports it.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialState {
    /// Cycles completed in this trial.
    pub cycle: u32,
    /// Side each robot started the trial in.
    pub start_sides: [Side; 2],
    /// Current unbroken stay of each robot on a painted zone, in cycles.
    pub zone_stay: [u32; 2],
    /// Whether each robot has completed its zone (latched).
    pub zone_done: [bool; 2],
    /// Arms each robot has touched in phase 2: bit 1 the west arm, bit 2 the east.
    pub arms_touched: [u8; 2],
    /// First cycle of phase 2 (t_c), once it has started.
    pub phase_two_start: Option<u32>,
    pub outcome: Option<Outcome>,
}

/// Where random placement may put a robot: |x| <= x_max, y_min <= |y| <= y_max; and when it
/// does (MODEL 5.5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PlacementRegion {
    x_max: f64,
    y_min: f64,
    y_max: f64,
    replace_after_success: bool,
}

impl PlacementRegion {
    /// One robot per side, which one where at random, headings uniform.
    pub(crate) fn new(config: &Config) -> Self {
        Self {
            x_max: config.trial.place_x_max,
            y_min: config.trial.place_y_min,
            y_max: config.trial.place_y_max,
            replace_after_success: AfterSuccess::parse(&config.trial.after_success)
                .expect("validated config")
                == AfterSuccess::Replace,
        }
    }

    /// Whether the trial after one that ended in `outcome` starts from a fresh placement.
    pub(crate) fn places_after(&self, outcome: Outcome) -> bool {
        outcome != Outcome::Success || self.replace_after_success
    }

    pub(crate) fn draw(&self, rng: &mut Stream) -> [Pose; 2] {
        let lower_first = rng.below(2) == 0;
        let mut pose = |sign: f64| {
            let x = rng.range(-self.x_max, self.x_max);
            let y = sign * rng.range(self.y_min, self.y_max);
            Pose::new(x, y, rng.range(-PI, PI))
        };
        let (lower, upper) = (pose(-1.0), pose(1.0));
        if lower_first {
            [lower, upper]
        } else {
            [upper, lower]
        }
    }
}
