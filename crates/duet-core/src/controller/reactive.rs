//! MM: the reactive network that drives the wheels (paper §3, equation 2 with tau = dt, so the
//! output potentials follow their input at once): y_k = sum_j w_jk sigma(g I_j + beta) over the
//! eight inputs IR1..IR5, AL1, AL2, Sc; wheel speed_k = 2 v_max sigma(y_k) - v_max.

use crate::controller::ctrnn::sigmoid;

pub const INPUTS: usize = 8;

/// MM's genetically set parameters.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ReactiveParams {
    /// `weights[j]` = (w_jL, w_jR) from input j to the left and right motor neurons.
    pub weights: [[f64; 2]; INPUTS],
    pub bias: f64,
    pub gain: f64,
}

impl ReactiveParams {
    /// Wheel speeds (left, right) for `inputs`, between -max_speed and +max_speed.
    pub fn wheels(&self, inputs: &[f64; INPUTS], max_speed: f64) -> [f64; 2] {
        let mut y = [0.0; 2];
        for (j, &input) in inputs.iter().enumerate() {
            let firing = sigmoid(self.gain * input + self.bias);
            y[0] += self.weights[j][0] * firing;
            y[1] += self.weights[j][1] * firing;
        }
        y.map(|v| 2.0 * max_speed * sigmoid(v) - max_speed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wheels_match_a_hand_computation() {
        let mut p = ReactiveParams { bias: -1.0, gain: 3.0, ..Default::default() };
        p.weights[2] = [2.0, -2.0]; // IR3
        p.weights[7] = [0.0, 5.0]; // Sc
        let mut inputs = [0.0; INPUTS];
        inputs[2] = 0.5;
        inputs[7] = 1.0;
        let w = p.wheels(&inputs, 6.5);
        let f_ir3 = sigmoid(3.0 * 0.5 - 1.0);
        let f_rest = sigmoid(-1.0);
        let f_sc = sigmoid(3.0 - 1.0);
        let y_left = 2.0 * f_ir3;
        let y_right = -2.0 * f_ir3 + 5.0 * f_sc;
        let _ = f_rest;
        assert!((w[0] - (13.0 * sigmoid(y_left) - 6.5)).abs() < 1e-12);
        assert!((w[1] - (13.0 * sigmoid(y_right) - 6.5)).abs() < 1e-12);
    }

    #[test]
    fn zero_weights_stand_still() {
        assert_eq!(ReactiveParams::default().wheels(&[1.0; INPUTS], 6.5), [0.0, 0.0]);
    }
}
