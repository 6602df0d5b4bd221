//! The per-trial fitness (MODEL 6, reconstructed where the paper's formula is lost):
//! F = w_a (a_1 + a_2) + w_b (b_1 + b_2) + w_c (c_1 + c_2), at most 3.4 with the paper's weights.
//! a_i scores phase 1 (the zone), b_i phase 2 (through the door), c_i the categorisation Sc.

use crate::config::{CategorisationSpan, Config, Phase2Shaping, TrialAndErrorCredit};
use crate::geometry::Vec2;
use crate::sim::{Arena, Environment, Side};
use crate::task::trial::{Outcome, TrialState};

/// Constants of the fitness, derived once from the config.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitnessParams {
    pub(crate) weights: [f64; 3],
    pub(crate) shaping: Phase2Shaping,
    pub(crate) categorisation_span: CategorisationSpan,
    pub(crate) unbroken_share: f64,
    /// c_i scores MC's own Sc rather than the one MM receives.
    pub(crate) scores_network_sc: bool,
    pub(crate) trial_and_error_credit: TrialAndErrorCredit,
    pub(crate) push_along: f64,
    pub(crate) push_off: f64,
    pub(crate) opening_target: f64,
    pub(crate) press_cycles: u32,
    pub(crate) zone_cycles: u32,
    pub(crate) max_cycles: u32,
    pub(crate) success_distance: f64,
}

impl FitnessParams {
    pub fn new(c: &Config) -> Self {
        let f = &c.fitness;
        Self {
            weights: [f.phase1_weight, f.phase2_weight, f.categorisation_weight],
            shaping: Phase2Shaping::parse(&f.phase2_shaping).expect("validated config"),
            categorisation_span: CategorisationSpan::parse(&f.categorisation_span)
                .expect("validated config"),
            unbroken_share: f.categorisation_unbroken_share,
            scores_network_sc: f.scores_network_sc(),
            trial_and_error_credit: TrialAndErrorCredit::parse(&f.trial_and_error_b)
                .expect("validated config"),
            push_along: f.push_point_along,
            push_off: f.push_point_off,
            opening_target: f.opening_target_deg.to_radians(),
            press_cycles: f.press_cycles,
            zone_cycles: c.trial.zone_cycles,
            max_cycles: c.trial.max_cycles,
            success_distance: c.trial.success_distance,
        }
    }
}

/// One robot's components, each in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Components {
    pub a: f64,
    pub b: f64,
    pub c: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TrialScore {
    pub robots: [Components; 2],
    pub f: f64,
}

/// 1 - d_min / d_0, clipped to [0, 1]; full credit when the robot started on target.
fn progress(d0: f64, dmin: f64) -> f64 {
    if d0 <= 0.0 {
        1.0
    } else {
        (1.0 - dmin / d0).clamp(0.0, 1.0)
    }
}

/// Distance from `p` to the zone of `side`'s light, 0 on it.
pub(crate) fn zone_gap(arena: &Arena, p: Vec2, side: Side) -> f64 {
    let light = arena.lights[if side == Side::Lower { 0 } else { 1 }];
    ((p - light).norm() - arena.zone_radius).max(0.0)
}

/// What the fitness of one trial needs, accumulated cycle by cycle in [`crate::engine`].
#[derive(Debug, Clone, PartialEq)]
pub struct TrialScorer {
    pub(crate) p: FitnessParams,
    pub(crate) environment: Environment,
    pub(crate) start_sides: [Side; 2],
    pub(crate) zone_d0: [f64; 2],
    pub(crate) zone_dmin: [f64; 2],
    pub(crate) longest_stay: [u32; 2],
    pub(crate) phase_two_d0: Option<[f64; 2]>,
    pub(crate) phase_two_dmin: [f64; 2],
    pub(crate) reached_goal: [bool; 2],
    pub(crate) widest: f64,
    pub(crate) beyond_g0: Option<[f64; 2]>,
    pub(crate) beyond_gmin: [f64; 2],
    pub(crate) phase_two_cycles: u32,
    pub(crate) sc_correct: [u32; 2],
    /// Phase-2 cycles before each robot's Sc was first wrong (all of them while it never was).
    pub(crate) sc_unbroken: [u32; 2],
    /// Current and longest unbroken press of each robot on the arm the rotation needs.
    pub(crate) press_stay: [u32; 2],
    pub(crate) longest_press: [u32; 2],
}

impl TrialScorer {
    /// The score of the trial `t` describes, once it has ended.
    pub(crate) fn score(&self, t: &TrialState) -> TrialScore {
        let outcome = t.outcome.expect("a finished trial");
        let forfeits_b = match outcome {
            Outcome::Crash => true,
            Outcome::TrialAndError => self.p.trial_and_error_credit == TrialAndErrorCredit::Zero,
            _ => false,
        };
        let mut robots = [Components::default(); 2];
        for (i, r) in robots.iter_mut().enumerate() {
            r.a = if t.zone_done[i] {
                1.0
            } else {
                let stay = (self.longest_stay[i] as f64 / self.p.zone_cycles as f64).min(1.0);
                0.5 * progress(self.zone_d0[i], self.zone_dmin[i]) + 0.5 * stay
            };
            let Some(start) = t.phase_two_start else {
                continue;
            };
            r.b = if forfeits_b {
                0.0
            } else if self.reached_goal[i] {
                1.0
            } else {
                self.partial_phase_two(i)
            };
            // after a success the remaining cycles count as correct, after a failure as wrong
            let to_900 = self.p.max_cycles.saturating_sub(start);
            let after_success = if outcome == Outcome::Success {
                self.p.max_cycles.saturating_sub(t.cycle)
            } else {
                0
            };
            // a stretch of correct Sc counts as unbroken only if it starts at t_c
            let never_wrong = self.sc_unbroken[i] == self.phase_two_cycles;
            let unbroken = self.sc_unbroken[i] + never_wrong as u32 * after_success;
            let (span, correct) = match self.p.categorisation_span {
                CategorisationSpan::ToCycle900 => (to_900, self.sc_correct[i] + after_success),
                CategorisationSpan::ToTrialEnd => {
                    (t.cycle.saturating_sub(start), self.sc_correct[i])
                }
                CategorisationSpan::Unbroken => (to_900, unbroken),
            };
            if span > 0 {
                r.c = correct as f64 / span as f64;
            }
            let share = self.p.unbroken_share;
            if share > 0.0 && to_900 > 0 {
                r.c = (1.0 - share) * r.c + share * (unbroken as f64 / to_900 as f64);
            }
        }
        let [wa, wb, wc] = self.p.weights;
        let f = robots.iter().map(|r| wa * r.a + wb * r.b + wc * r.c).sum();
        TrialScore { robots, f }
    }

    fn partial_phase_two(&self, i: usize) -> f64 {
        let d0 = self.phase_two_d0.map_or(0.0, |d| d[i]);
        let approach = progress(d0, self.phase_two_dmin[i]);
        let opening = (self.widest / self.p.opening_target).min(1.0);
        let beyond = self
            .beyond_g0
            .map_or(0.0, |g0| progress(g0[i], self.beyond_gmin[i]));
        match self.p.shaping {
            Phase2Shaping::PushPoint => 0.25 * approach + 0.25 * opening + 0.25 * beyond,
            Phase2Shaping::PressCredit => {
                let press = (self.longest_press[i] as f64 / self.p.press_cycles as f64).min(1.0);
                0.2 * (approach + press + opening + beyond)
            }
            Phase2Shaping::Door => 0.25 * approach + 0.5 * opening,
            Phase2Shaping::GoalDistance => 0.5 * approach,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn progress_is_clipped_and_full_when_starting_on_target() {
        assert_eq!(progress(10.0, 5.0), 0.5);
        assert_eq!(progress(10.0, 12.0), 0.0);
        assert_eq!(progress(0.0, 0.0), 1.0);
    }
}
