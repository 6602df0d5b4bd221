//! Per-cycle traces of a sequence of trials, for analysis and replay.

use crate::sim::{Environment, Pose, Readings};
use crate::task::trial::Outcome;

/// What a robot's controller held during a cycle (zeros when the robots are driven by hand).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BrainState {
    /// The categorisation signal Sc (true = anticlockwise).
    pub sc: bool,
    /// MC's cell potentials y_1..y_6 after the cycle's step.
    pub neurons: [f64; 6],
}

/// The world after one cycle, with what the robots sensed and did during it.
#[derive(Debug, Clone, PartialEq)]
pub struct TraceRow {
    pub trial: u64,
    pub environment: Environment,
    /// Index of this cycle within its trial.
    pub cycle: u32,
    /// Phase during the cycle.
    pub phase: u8,
    pub lights: [bool; 3],
    pub readings: [Readings; 2],
    pub wheels: [[f64; 2]; 2],
    pub speakers: [bool; 2],
    pub brains: [BrainState; 2],
    /// Door angle and poses after the cycle.
    pub door_angle: f64,
    pub poses: [Pose; 2],
    pub zone_done: [bool; 2],
    /// Set on a trial's last row.
    pub outcome: Option<Outcome>,
}

/// Accumulates [`TraceRow`]s; `start_poses` keeps where each trial began.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    pub rows: Vec<TraceRow>,
    pub start_poses: Vec<(u64, [Pose; 2])>,
}

impl Trace {
    pub fn begin_trial(&mut self, trial: u64, poses: [Pose; 2]) {
        self.start_poses.push((trial, poses));
    }
}
