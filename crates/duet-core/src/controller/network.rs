//! The evolved controller: MC (categorisation and sound) feeding Sc to MM (the wheels).

use crate::config::Config;
use crate::controller::ctrnn::{Ctrnn, CtrnnOutput};
use crate::controller::genotype::{decode, Genotype};
use crate::controller::reactive::{Reactive, INPUTS};
use crate::controller::{Action, Controller};
use crate::sim::sensors::{Readings, AL1, FS, IR1, SI};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Network {
    pub mc: Ctrnn,
    pub mm: Reactive,
    max_speed: f64,
}

impl Network {
    pub fn from_genotype(genes: &Genotype, config: &Config) -> Self {
        let d = decode(genes, &config.controller);
        Self {
            mc: Ctrnn::new(d.mc, config.trial.dt),
            mm: Reactive::new(d.mm),
            max_speed: config.robot.max_wheel_speed,
        }
    }

    /// MM's wheels from the readings and MC's outputs.
    #[inline(always)]
    fn drive(&self, r: &Readings, out: CtrnnOutput, clamp: Option<bool>) -> Action {
        let (inputs, sc) = mm_inputs(r, out, clamp);
        Action {
            wheels: self.mm.wheels(&inputs, self.max_speed),
            speaker: out.speaker,
            sc,
        }
    }

    /// Both robots' actions, MC and MM interleaved (see [`Controller::act_both`]); with `AVX`,
    /// in AVX registers, which only code compiled for AVX2 may ask for.
    #[inline(always)]
    fn act_pair<const AVX: bool>(
        nets: &mut [Self; 2],
        r: &[Readings; 2],
        clamp: Option<bool>,
    ) -> [Action; 2] {
        let [a, b] = nets;
        let mc = [&mut a.mc, &mut b.mc];
        let sensed = [[r[0][FS], r[0][SI]], [r[1][FS], r[1][SI]]];
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `AVX` is asked for only by `act_both_avx2`, compiled for AVX2
        let out = if AVX {
            unsafe { Ctrnn::step_both_avx2(mc, sensed) }
        } else {
            Ctrnn::step_both(mc, sensed)
        };
        #[cfg(not(target_arch = "x86_64"))]
        let out = Ctrnn::step_both(mc, sensed);
        let [(inputs_a, sc_a), (inputs_b, sc_b)] = [0, 1].map(|i| mm_inputs(&r[i], out[i], clamp));
        let (mm, inputs) = ([&a.mm, &b.mm], [&inputs_a, &inputs_b]);
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above
        let wheels = if AVX {
            unsafe { Reactive::wheels_both_avx2(mm, inputs, a.max_speed) }
        } else {
            Reactive::wheels_both(mm, inputs, a.max_speed)
        };
        #[cfg(not(target_arch = "x86_64"))]
        let wheels = Reactive::wheels_both(mm, inputs, a.max_speed);
        let sc = [sc_a, sc_b];
        [0, 1].map(|i| Action {
            wheels: wheels[i],
            speaker: out[i].speaker,
            sc: sc[i],
        })
    }
}

/// MM's inputs: the five IR and two light readings, then Sc (clamped when asked).
#[inline(always)]
fn mm_inputs(r: &Readings, out: CtrnnOutput, clamp: Option<bool>) -> ([f64; INPUTS], bool) {
    let sc = clamp.unwrap_or(out.sc);
    let mut inputs = [0.0; INPUTS];
    inputs[..7].copy_from_slice(&r[IR1..=AL1 + 1]);
    inputs[7] = if sc { 1.0 } else { 0.0 };
    (inputs, sc)
}

impl Controller for Network {
    fn reset(&mut self) {
        self.mc.reset();
    }

    /// Sense, MC's Euler step, then MM with this cycle's Sc (MODEL 3.3, timing).
    fn act(&mut self, r: &Readings) -> Action {
        self.act_clamped(r, None)
    }

    /// MC still runs; MM receives the clamped Sc.
    fn act_clamped(&mut self, r: &Readings, clamp: Option<bool>) -> Action {
        let out = self.mc.step(r[FS], r[SI]);
        self.drive(r, out, clamp)
    }

    fn act_both(nets: &mut [Self; 2], r: &[Readings; 2], clamp: Option<bool>) -> [Action; 2] {
        Self::act_pair::<false>(nets, r, clamp)
    }

    // the body always inlined here; the portable copy runs faster leaving it to the compiler
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx,avx2,fma")]
    unsafe fn act_both_avx2(
        nets: &mut [Self; 2],
        r: &[Readings; 2],
        clamp: Option<bool>,
    ) -> [Action; 2] {
        Self::act_pair::<true>(nets, r, clamp)
    }

    fn neurons(&self) -> [f64; 6] {
        self.mc.y()
    }
}
