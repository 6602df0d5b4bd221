//! MC and MM of both robots, one evaluation per lane (paper §3, equations 1 and 2): each
//! lane holds its own genotype's parameters, and both robots of a lane share them.

use crate::controller::ctrnn::NEURONS;
use crate::controller::reactive::INPUTS;
use crate::controller::Decoded;
use crate::exp::sigmoid_lanes;
use crate::lanes::Lanes;

/// MC's parameters and both robots' potentials and firing.
#[derive(Debug, Clone, Copy)]
pub(super) struct Mc<L: Lanes> {
    /// `weights[j][i]` = w_ji.
    weights: [[L; NEURONS]; NEURONS],
    /// dt / tau_i.
    rate: [L; NEURONS],
    bias: [L; NEURONS],
    gain: L,
    /// The neurons that take FS and SI, the same in every lane (one config).
    fs_neuron: usize,
    si_neuron: usize,
    y: [[L; NEURONS]; 2],
    /// sigma(y_j + beta_j) of the current potentials.
    firing: [[L; NEURONS]; 2],
}

/// MM's parameters and what it fires at rest (see `ReactiveParams::at_rest`).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Mm<L: Lanes> {
    weights: [[L; 2]; INPUTS],
    /// The sensed inputs' (all but Sc) bias, gain and firing at 0.
    bias: [L; INPUTS - 1],
    gain: [L; INPUTS - 1],
    at_zero: [L; INPUTS - 1],
    /// Sc = 1's share of the motor potentials beyond the share at rest.
    sc_change: [L; 2],
    base: [L; 2],
}

impl<L: Lanes> Mc<L> {
    pub fn new() -> Self {
        let zero = L::splat(0.0);
        Self {
            weights: [[zero; NEURONS]; NEURONS],
            rate: [zero; NEURONS],
            bias: [zero; NEURONS],
            gain: zero,
            fs_neuron: 0,
            si_neuron: 1,
            y: [[zero; NEURONS]; 2],
            firing: [[zero; NEURONS]; 2],
        }
    }

    /// Lane `k` takes a new network, its potentials at 0 (the start of an evaluation).
    #[inline(always)]
    pub fn install(&mut self, k: usize, d: &Decoded, dt: f64) {
        let p = &d.mc;
        for j in 0..NEURONS {
            for i in 0..NEURONS {
                self.weights[j][i] = self.weights[j][i].with_lane(k, p.weights[j][i]);
            }
            self.rate[j] = self.rate[j].with_lane(k, dt / p.tau[j]);
            self.bias[j] = self.bias[j].with_lane(k, p.bias[j]);
        }
        self.gain = self.gain.with_lane(k, p.gain);
        self.fs_neuron = p.fs_neuron;
        self.si_neuron = p.si_neuron;
        for r in 0..2 {
            for j in 0..NEURONS {
                self.y[r][j] = self.y[r][j].with_lane(k, 0.0);
            }
            // the firing of potentials 0, ready for the first step
            self.firing[r] = self.firing_of(&self.y[r]);
        }
    }

    /// Robot `r`'s cell potentials in lane `k`.
    pub fn potentials(&self, r: usize, k: usize) -> [f64; NEURONS] {
        self.y[r].map(|y| y.lane(k))
    }

    #[inline(always)]
    fn firing_of(&self, y: &[L; NEURONS]) -> [L; NEURONS] {
        let mut f = *y;
        for j in 0..NEURONS {
            f[j] = sigmoid_lanes(y[j] + self.bias[j]);
        }
        f
    }

    /// Robot `r`'s Euler step with floor `fs` and microphone `si`; the speaker and Sc of the
    /// new potentials (sigma(x) >= 0.5 exactly when x >= 0).
    #[inline(always)]
    pub fn step(&mut self, r: usize, fs: L, si: L) -> (L::Mask, L::Mask) {
        let zero = L::splat(0.0);
        let y = &mut self.y[r];
        let mut input = [zero; NEURONS];
        input[self.fs_neuron] = self.gain * fs;
        // assigned, not added, where the neurons differ: 0 + x would turn a -0 input into +0
        input[self.si_neuron] = if self.si_neuron == self.fs_neuron {
            input[self.si_neuron] + self.gain * si
        } else {
            self.gain * si
        };
        let mut drive = [zero; NEURONS];
        for i in 0..NEURONS {
            drive[i] = input[i] - y[i];
        }
        for j in 0..NEURONS {
            let f = self.firing[r][j];
            for i in 0..NEURONS {
                drive[i] = drive[i] + self.weights[j][i] * f;
            }
        }
        for i in 0..NEURONS {
            y[i] = y[i] + self.rate[i] * drive[i];
        }
        let outputs = (
            (y[4] + self.bias[4]).ge(zero),
            (y[5] + self.bias[5]).ge(zero),
        );
        let y = *y;
        self.firing[r] = self.firing_of(&y);
        outputs
    }
}

impl<L: Lanes> Mm<L> {
    #[inline(always)]
    pub fn install(&mut self, k: usize, d: &Decoded) {
        let (at_zero, sc_at_one, base) = d.mm.at_rest();
        let p = &d.mm;
        for j in 0..INPUTS {
            for m in 0..2 {
                self.weights[j][m] = self.weights[j][m].with_lane(k, p.weights[j][m]);
            }
        }
        let sc = INPUTS - 1;
        let sc_weights = p.weights[sc];
        for (m, (change, rest)) in self.sc_change.iter_mut().zip(&mut self.base).enumerate() {
            *change = change.with_lane(k, sc_weights[m] * (sc_at_one - at_zero[sc]));
            *rest = rest.with_lane(k, base[m]);
        }
        let sensed = self
            .bias
            .iter_mut()
            .zip(&mut self.gain)
            .zip(&mut self.at_zero);
        for (j, ((bias, gain), zero)) in sensed.enumerate() {
            *bias = bias.with_lane(k, p.bias[j]);
            *gain = gain.with_lane(k, p.gain[j]);
            *zero = zero.with_lane(k, at_zero[j]);
        }
    }

    /// Wheel speeds (left, right) from IR1..IR5, AL1, AL2 and Sc. Only the inputs that are not
    /// 0 in some lane cost a sigmoid; a lane whose input is 0 fires exactly `at_zero`, so its
    /// change is exactly 0.
    #[inline(always)]
    pub fn wheels(&self, sensed: &[L], sc: L::Mask, max_speed: f64) -> [L; 2] {
        let zero = L::splat(0.0);
        let mut y = self.base;
        for (k, &input) in sensed[..INPUTS - 1].iter().enumerate() {
            if L::any(!input.eq(zero)) {
                let change = sigmoid_lanes(self.gain[k] * input + self.bias[k]) - self.at_zero[k];
                for m in 0..2 {
                    y[m] = y[m] + self.weights[k][m] * change;
                }
            }
        }
        let (twice, max) = (L::splat(2.0 * max_speed), L::splat(max_speed));
        let mut wheels = y;
        for m in 0..2 {
            let y = L::select(sc, y[m] + self.sc_change[m], y[m]);
            wheels[m] = twice * sigmoid_lanes(y) - max;
        }
        wheels
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::ctrnn::{sigmoid, CtrnnParams};
    use crate::controller::reactive::ReactiveParams;

    fn mc(p: CtrnnParams) -> Mc<f64> {
        let mut mc = Mc::new();
        let d = Decoded {
            mc: p,
            mm: ReactiveParams::default(),
        };
        mc.install(0, &d, 0.1);
        mc
    }

    fn mm(p: ReactiveParams) -> Mm<f64> {
        let mut mm = Mm::default();
        let d = Decoded {
            mc: CtrnnParams::default(),
            mm: p,
        };
        mm.install(0, &d);
        mm
    }

    #[test]
    fn one_step_of_mc_matches_a_hand_computation() {
        let mut p = CtrnnParams {
            tau: [1.0; NEURONS],
            gain: 2.0,
            ..Default::default()
        };
        p.weights[0][4] = 3.0; // neuron 1 -> neuron 5
        p.weights[1][5] = -4.0; // neuron 2 -> neuron 6
        p.bias = [0.5, 0.0, 0.0, 0.0, -1.0, 0.2];
        let mut net = mc(p);
        let (speaker, sc) = net.step(1, 1.0, 1.0);
        // y starts at 0: firing_j = sigma(beta_j); y_i += 0.1 * (g I_i + sum_j w_ji firing_j)
        let y5 = 0.1 * 3.0 * sigmoid(0.5);
        let y6 = 0.1 * -4.0 * sigmoid(0.0);
        let expected = [0.1 * 2.0, 0.1 * 2.0, 0.0, 0.0, y5, y6];
        let y = net.potentials(1, 0);
        for (a, b) in y.iter().zip(expected) {
            assert!((a - b).abs() < 1e-15, "{y:?} vs {expected:?}");
        }
        assert_eq!(speaker, sigmoid(y5 - 1.0) >= 0.5);
        assert_eq!(sc, sigmoid(y6 + 0.2) >= 0.5);
        assert_eq!(
            net.potentials(0, 0),
            [0.0; NEURONS],
            "the other robot is apart"
        );
    }

    #[test]
    fn the_floor_sensor_drives_the_neuron_it_is_wired_to() {
        let params = |fs_neuron, si_neuron| CtrnnParams {
            tau: [1.0; NEURONS],
            gain: 2.0,
            bias: [0.0, 0.0, 0.0, 0.0, -1.0, 0.0],
            fs_neuron,
            si_neuron,
            ..Default::default()
        };
        let run = |p| {
            let mut net = mc(p);
            let speaker = (0..40).map(|_| net.step(0, 1.0, 0.5).0).last().unwrap();
            (speaker, net.potentials(0, 0))
        };
        // the paper preset's wiring: neuron 5 gets nothing, so its bias keeps the speaker off
        let (off, y) = run(params(0, 1));
        assert!(!off);
        assert!(y[0] > 1.9 && y[1] > 0.9 && y[4] == 0.0, "{y:?}");
        // FS on the speaker's neuron turns it on; SI on the same neuron adds to it
        let (on, y) = run(params(4, 1));
        assert!(on);
        assert!(y[0] == 0.0 && y[4] > 1.9 && y[4] < 2.0, "{y:?}");
        let (_, y) = run(params(4, 4));
        assert!(y[4] > 2.9 && y[1] == 0.0, "{y:?}");
    }

    #[test]
    fn a_slow_neuron_integrates_slowly() {
        let mut net = mc(CtrnnParams {
            tau: [100.0; NEURONS],
            gain: 1.0,
            ..Default::default()
        });
        net.step(0, 1.0, 0.0);
        assert!((net.potentials(0, 0)[0] - 0.001).abs() < 1e-15);
    }

    #[test]
    fn mm_matches_a_hand_computation_and_the_direct_sum() {
        let mut p = ReactiveParams {
            bias: [-1.0; INPUTS],
            gain: [3.0; INPUTS],
            ..Default::default()
        };
        p.weights[2] = [2.0, -2.0]; // IR3
        p.weights[7] = [0.0, 5.0]; // Sc
        let mut sensed = [0.0; INPUTS - 1];
        sensed[2] = 0.5;
        let w = mm(p).wheels(&sensed, true, 6.5);
        let f_ir3 = sigmoid(3.0 * 0.5 - 1.0);
        let (y_left, y_right) = (2.0 * f_ir3, -2.0 * f_ir3 + 5.0 * sigmoid(3.0 - 1.0));
        assert!((w[0] - (13.0 * sigmoid(y_left) - 6.5)).abs() < 1e-12);
        assert!((w[1] - (13.0 * sigmoid(y_right) - 6.5)).abs() < 1e-12);
        // the cached form against the plain sum over all eight inputs, each with its own
        // bias and gain (controller.mm_form = "per_input")
        let mut p = ReactiveParams {
            bias: std::array::from_fn(|j| 0.7 - 0.3 * j as f64),
            gain: std::array::from_fn(|j| 4.0 + 0.5 * j as f64),
            ..Default::default()
        };
        for (j, w) in p.weights.iter_mut().enumerate() {
            *w = [j as f64 - 3.5, 2.0 - j as f64 * 0.3];
        }
        let inputs = [0.0, 0.3, 1.0, 0.0, 0.9, 0.0, 0.45, 1.0];
        let mut y = [0.0; 2];
        for (j, &i) in inputs.iter().enumerate() {
            let f = sigmoid(p.gain[j] * i + p.bias[j]);
            y[0] += p.weights[j][0] * f;
            y[1] += p.weights[j][1] * f;
        }
        let direct = y.map(|v| 13.0 * sigmoid(v) - 6.5);
        let cached = mm(p).wheels(&inputs[..INPUTS - 1], true, 6.5);
        assert!((direct[0] - cached[0]).abs() < 1e-12 && (direct[1] - cached[1]).abs() < 1e-12);
    }

    #[test]
    fn zero_weights_stand_still() {
        let wheels = mm(ReactiveParams::default()).wheels(&[1.0; INPUTS - 1], true, 6.5);
        assert_eq!(wheels, [0.0, 0.0]);
    }
}
