//! MC: the six-neuron, fully connected continuous-time recurrent network that handles sound
//! and categorisation (paper §3, equation 1):
//!
//! tau_i dy_i/dt = -y_i + sum_j w_ji sigma(y_j + beta_j) + g I_i,  sigma(x) = 1 / (1 + e^-x),
//!
//! integrated with forward Euler. Neuron 1 takes the floor sensor and neuron 2 the microphone
//! (`controller.fs_neuron`, `controller.si_neuron`); neuron 5 drives the speaker and neuron 6
//! the categorisation signal Sc. Its parameters; the step itself is in [`crate::engine`].

use crate::exp::exp;

pub const NEURONS: usize = 6;

/// The logistic function, with the crate's portable [`exp`].
#[inline]
pub fn sigmoid(x: f64) -> f64 {
    1.0 / (1.0 + exp(-x))
}

/// MC's genetically set parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CtrnnParams {
    /// `weights[j][i]` = w_ji, from neuron j to neuron i.
    pub weights: [[f64; NEURONS]; NEURONS],
    pub tau: [f64; NEURONS],
    pub bias: [f64; NEURONS],
    pub gain: f64,
    /// The neurons (0-based) that take FS and SI.
    pub fs_neuron: usize,
    pub si_neuron: usize,
}

impl Default for CtrnnParams {
    /// All zeros, with the paper preset's inputs: FS to neuron 1, SI to neuron 2.
    fn default() -> Self {
        Self {
            weights: [[0.0; NEURONS]; NEURONS],
            tau: [0.0; NEURONS],
            bias: [0.0; NEURONS],
            gain: 0.0,
            fs_neuron: 0,
            si_neuron: 1,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sigmoid_saturates_cleanly() {
        assert_eq!(sigmoid(-800.0), 0.0);
        assert_eq!(sigmoid(800.0), 1.0);
        assert_eq!(sigmoid(0.0), 0.5);
    }
}
