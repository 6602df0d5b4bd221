//! The trial rules (MODEL 5) and the fitness accumulators (MODEL 6) of one evaluation per
//! lane, cycle by cycle; a trial's score is worked out once by [`TrialScorer`] from the
//! lane's accumulators when it ends.

use super::body::{along_bar, bar_distance, max, norm, Body, Fixed};
use crate::config::Phase2Shaping;
use crate::lanes::{both, Lanes};
use crate::sim::Environment;
use crate::sim::Side;
use crate::task::fitness::{FitnessParams, TrialScorer};
use crate::task::trial::{Outcome, TrialRules, TrialState};

/// What each lane's trial has done so far (`TrialState`), counts as exact f64.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Rules<L: Lanes> {
    pub cycle: L,
    pub start_lower: [L::Mask; 2],
    pub zone_stay: [L; 2],
    pub zone_done: [L::Mask; 2],
    west: [L::Mask; 2],
    east: [L::Mask; 2],
    pub phase_two_start: L,
}

/// Each lane's outcome this cycle: a bit set per outcome, in the order of `Outcome::ALL`. The
/// rules give a lane one outcome at most.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Outcomes([u32; 4]);

impl Outcomes {
    pub fn any(&self) -> u32 {
        self.0.iter().fold(0, |all, bits| all | bits)
    }

    pub fn of(&self, k: usize) -> Option<Outcome> {
        let held = self.0.iter().position(|bits| bits >> k & 1 != 0);
        held.map(|o| Outcome::ALL[o])
    }
}

#[inline(always)]
fn xor<
    M: Copy + std::ops::BitAnd<Output = M> + std::ops::BitOr<Output = M> + std::ops::Not<Output = M>,
>(
    a: M,
    b: M,
) -> M {
    (a & !b) | (!a & b)
}

impl<L: Lanes> Rules<L> {
    /// Lane `k` begins a trial in phase 1 with the robots starting on `sides`.
    #[inline(always)]
    pub fn begin(&mut self, k: usize, sides: [Side; 2]) {
        let lane = L::from_bits(1 << k);
        let zero = L::splat(0.0);
        self.cycle = L::select(lane, zero, self.cycle);
        for i in 0..2 {
            let lower = L::every(sides[i] == Side::Lower);
            self.start_lower[i] = (lane & lower) | (!lane & self.start_lower[i]);
            self.zone_stay[i] = L::select(lane, zero, self.zone_stay[i]);
            self.zone_done[i] = !lane & self.zone_done[i];
            self.west[i] = !lane & self.west[i];
            self.east[i] = !lane & self.east[i];
        }
    }

    /// Lane `k`'s state, for the trial's score and for callers of [`super::Single`].
    pub fn state(&self, k: usize, outcome: Option<Outcome>, body_phase_two: bool) -> TrialState {
        let lane = |m: L::Mask| L::bits(m) >> k & 1 != 0;
        TrialState {
            cycle: self.cycle.lane(k) as u32,
            start_sides: both(|i| {
                if lane(self.start_lower[i]) {
                    Side::Lower
                } else {
                    Side::Upper
                }
            }),
            zone_stay: both(|i| self.zone_stay[i].lane(k) as u32),
            zone_done: both(|i| lane(self.zone_done[i])),
            arms_touched: both(|i| lane(self.west[i]) as u8 | (lane(self.east[i]) as u8) << 1),
            phase_two_start: body_phase_two.then(|| self.phase_two_start.lane(k) as u32),
            outcome,
        }
    }

    /// Lane `k`'s trial begins in phase 2, both zones done (a scene set up by hand).
    pub fn begin_in_phase_two(&mut self, k: usize) {
        let lane = L::from_bits(1 << k);
        self.zone_done = both(|i| lane | self.zone_done[i]);
        self.phase_two_start = L::select(lane, L::splat(0.0), self.phase_two_start);
    }

    /// The rules applied to the world after a step (MODEL 5.1-5.4): a crash, then
    /// trial-and-error in phase 2, then success; otherwise the zones are timed in phase 1 and
    /// the phase switches when both are done, and the cycle limit is a timeout.
    #[inline(always)]
    pub fn after_step(&mut self, f: &Fixed, rules: &TrialRules, body: &mut Body<L>) -> Outcomes {
        let k = L::splat;
        let zero = k(0.0);
        self.cycle = self.cycle + k(1.0);
        let limit = k(f.radius + 1e-9);
        let (hw, hl) = (k(f.arena.half_width), k(f.arena.half_length));
        let mut crash = L::every(false);
        for i in 0..2 {
            crash = crash | (hw - body.x[i].abs()).le(limit) | (hl - body.y[i].abs()).le(limit);
        }
        let in_two = body.phase_two & !crash;
        let mut both = L::every(false);
        if L::any(in_two) {
            for i in 0..2 {
                let (west, east) = if rules.count_presses {
                    let p = &body.pressed[i];
                    let east = p.along.gt(zero);
                    (p.on & !east, p.on & east)
                } else {
                    touching(f, body, i)
                };
                self.west[i] = self.west[i] | (in_two & west);
                self.east[i] = self.east[i] | (in_two & east);
                both = both | (self.west[i] & self.east[i]);
            }
        }
        let trial_and_error = in_two & both;
        let l3 = f.arena.lights[2];
        let going = !crash & !trial_and_error;
        let mut success = going;
        for i in 0..2 {
            let lower = body.y[i].lt(zero);
            success = success
                & xor(lower, self.start_lower[i])
                & norm(body.x[i] - k(l3.x), body.y[i] - k(l3.y)).ge(k(rules.success_distance));
        }
        let rest = going & !success;
        let zones = rest & !body.phase_two;
        if L::any(zones) {
            for i in 0..2 {
                let on_zone = body.floor(f, i).gt(zero);
                let stay = L::select(on_zone, self.zone_stay[i] + k(1.0), zero);
                self.zone_stay[i] = L::select(zones, stay, self.zone_stay[i]);
                self.zone_done[i] =
                    self.zone_done[i] | (zones & self.zone_stay[i].ge(k(rules.zone_cycles as f64)));
            }
            let switch = zones & self.zone_done[0] & self.zone_done[1];
            body.phase_two = body.phase_two | switch;
            self.phase_two_start = L::select(switch, self.cycle, self.phase_two_start);
        }
        let timeout = rest & self.cycle.ge(k(rules.max_cycles as f64));
        let bits = L::bits;
        Outcomes([
            bits(success),
            bits(crash),
            bits(trial_and_error),
            bits(timeout),
        ])
    }
}

/// The arms robot `i` touches (MODEL 5.4): west, east.
#[inline(always)]
fn touching<L: Lanes>(f: &Fixed, body: &Body<L>, i: usize) -> (L::Mask, L::Mask) {
    let k = L::splat;
    let door = &f.door;
    let (x, y) = (body.x[i], body.y[i]);
    let [ax, ay] = body.axis;
    let apart = (x * -ay + y * ax).abs().gt(k(door.touch_distance + 1e-6));
    let s = along_bar(door, body.axis, [x, y]);
    let touch = !apart & !norm(x - ax * s, y - ay * s).gt(k(door.touch_distance));
    (touch & s.lt(k(0.0)), touch & s.gt(k(0.0)))
}

/// The fitness accumulators of each lane's trial (`TrialScorer`), counts as exact f64.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Scores<L: Lanes> {
    zone_d0: [L; 2],
    zone_dmin: [L; 2],
    longest_stay: [L; 2],
    phase_two_d0: [L; 2],
    phase_two_dmin: [L; 2],
    reached_goal: [L::Mask; 2],
    widest: L,
    beyond: L::Mask,
    beyond_g0: [L; 2],
    beyond_gmin: [L; 2],
    phase_two_cycles: L,
    sc_correct: [L; 2],
    sc_unbroken: [L; 2],
    press_stay: [L; 2],
    longest_press: [L; 2],
}

impl<L: Lanes> Scores<L> {
    /// Lane `k` begins scoring a trial in phase 1.
    #[inline(always)]
    pub fn begin(&mut self, k: usize, zone_d0: [f64; 2]) {
        let lane = L::from_bits(1 << k);
        let zero = L::splat(0.0);
        let clear = |v: &mut L| *v = L::select(lane, zero, *v);
        for i in 0..2 {
            self.zone_d0[i] = self.zone_d0[i].with_lane(k, zone_d0[i]);
            self.zone_dmin[i] = self.zone_dmin[i].with_lane(k, zone_d0[i]);
            for v in [
                &mut self.longest_stay[i],
                &mut self.phase_two_d0[i],
                &mut self.phase_two_dmin[i],
                &mut self.beyond_g0[i],
                &mut self.beyond_gmin[i],
                &mut self.sc_correct[i],
                &mut self.sc_unbroken[i],
                &mut self.press_stay[i],
                &mut self.longest_press[i],
            ] {
                clear(v);
            }
            self.reached_goal[i] = !lane & self.reached_goal[i];
        }
        clear(&mut self.widest);
        clear(&mut self.phase_two_cycles);
        self.beyond = !lane & self.beyond;
    }

    /// Lane `k` scores its trial from phase 2 on, as if it had just switched.
    pub fn begin_in_phase_two(
        &mut self,
        k: usize,
        p: &FitnessParams,
        f: &Fixed,
        body: &Body<L>,
        rules: &Rules<L>,
    ) {
        let lane = L::from_bits(1 << k);
        for i in 0..2 {
            let d0 = self.approach(p, f, body, rules, i);
            self.phase_two_d0[i] = L::select(lane, d0, self.phase_two_d0[i]);
            self.phase_two_dmin[i] = L::select(lane, d0, self.phase_two_dmin[i]);
        }
    }

    /// Lane `k`'s accumulators, for its trial in `environment`, for its score.
    pub fn scorer(
        &self,
        k: usize,
        p: FitnessParams,
        environment: Environment,
        t: &TrialState,
        started_two: bool,
    ) -> TrialScorer {
        let lane = |m: L::Mask| L::bits(m) >> k & 1 != 0;
        let counts = |v: [L; 2]| both(|i| v[i].lane(k) as u32);
        let values = |v: [L; 2]| both(|i| v[i].lane(k));
        let beyond = lane(self.beyond);
        TrialScorer {
            p,
            environment,
            start_sides: t.start_sides,
            zone_d0: values(self.zone_d0),
            zone_dmin: values(self.zone_dmin),
            longest_stay: counts(self.longest_stay),
            phase_two_d0: started_two.then(|| values(self.phase_two_d0)),
            phase_two_dmin: values(self.phase_two_dmin),
            reached_goal: self.reached_goal.map(lane),
            widest: self.widest.lane(k),
            beyond_g0: beyond.then(|| values(self.beyond_g0)),
            beyond_gmin: values(self.beyond_gmin),
            phase_two_cycles: self.phase_two_cycles.lane(k) as u32,
            sc_correct: counts(self.sc_correct),
            sc_unbroken: counts(self.sc_unbroken),
            press_stay: counts(self.press_stay),
            longest_press: counts(self.longest_press),
        }
    }

    /// Goal distance of robot `i` (`fitness::goal_distance`).
    #[inline(always)]
    fn goal(p: &FitnessParams, body: &Body<L>, rules: &Rules<L>, i: usize) -> L {
        let k = L::splat;
        let zero = k(0.0);
        let radius = p.success_distance;
        let sign = L::select(rules.start_lower[i], k(1.0), k(-1.0));
        let (qx, qy) = (body.x[i], body.y[i] * sign);
        let across = max(k(radius) - norm(qx, qy), zero);
        let negative_x = qx.lt(zero) | (qx.eq(zero) & (k(1.0) / qx).lt(zero));
        let corner = L::select(negative_x, k(-radius), k(radius));
        let beside = norm(qx - corner, qy - zero);
        L::select(
            qy.ge(zero),
            across,
            L::select(qx.abs().ge(k(radius)), -qy, beside),
        )
    }

    #[inline(always)]
    fn push_point(p: &FitnessParams, body: &Body<L>, rules: &Rules<L>, i: usize) -> [L; 2] {
        let k = L::splat;
        let side = L::select(rules.start_lower[i], k(-1.0), k(1.0));
        let along = L::select(body.anticlockwise(), k(-p.push_along), k(p.push_along));
        [along * side, k(p.push_off) * side]
    }

    #[inline(always)]
    fn approach(
        &self,
        p: &FitnessParams,
        f: &Fixed,
        body: &Body<L>,
        rules: &Rules<L>,
        i: usize,
    ) -> L {
        let k = L::splat;
        let (x, y) = (body.x[i], body.y[i]);
        match p.shaping {
            Phase2Shaping::PushPoint | Phase2Shaping::PressCredit => {
                let [px, py] = Self::push_point(p, body, rules, i);
                norm(x - px, y - py)
            }
            Phase2Shaping::Door => max(
                bar_distance(&f.door, body.axis, [x, y]) - k(f.door.clearance),
                k(0.0),
            ),
            Phase2Shaping::GoalDistance => Self::goal(p, body, rules, i),
        }
    }

    /// After each cycle (MODEL 6): `during_two` is the phase the robots
    /// acted in, `sc` their Sc.
    #[inline(always)]
    pub fn after_cycle(
        &mut self,
        p: &FitnessParams,
        f: &Fixed,
        body: &Body<L>,
        rules: &Rules<L>,
        during_two: L::Mask,
        sc: [L::Mask; 2],
    ) {
        let k = L::splat;
        let zero = k(0.0);
        let during_one = !during_two;
        if L::any(during_one) {
            let [l1, l2, _] = f.arena.lights;
            let zr = f.arena.zone_radius;
            for i in 0..2 {
                let lower = rules.start_lower[i];
                let (lx, ly) = (
                    L::select(lower, k(l1.x), k(l2.x)),
                    L::select(lower, k(l1.y), k(l2.y)),
                );
                let (dx, dy) = (body.x[i] - lx, body.y[i] - ly);
                let reach = self.zone_dmin[i] + k(zr);
                let near = during_one & (dx * dx + dy * dy).le(reach * reach * k(1.0 + 1e-9));
                if L::any(near) {
                    let d = max(norm(dx, dy) - k(zr), zero);
                    self.zone_dmin[i] =
                        L::select(near & d.lt(self.zone_dmin[i]), d, self.zone_dmin[i]);
                }
                self.longest_stay[i] = L::select(
                    during_one,
                    max(self.longest_stay[i], rules.zone_stay[i]),
                    self.longest_stay[i],
                );
            }
        }
        if L::any(during_two) {
            self.phase_two_cycles = L::select(
                during_two,
                self.phase_two_cycles + k(1.0),
                self.phase_two_cycles,
            );
            let angle = body.door_angle.abs();
            self.widest = L::select(during_two & angle.gt(self.widest), angle, self.widest);
            let newly = during_two & !self.beyond & self.widest.ge(k(p.opening_target));
            if L::any(newly) {
                for i in 0..2 {
                    let g = Self::goal(p, body, rules, i);
                    self.beyond_g0[i] = L::select(newly, g, self.beyond_g0[i]);
                    self.beyond_gmin[i] = L::select(newly, g, self.beyond_gmin[i]);
                }
                self.beyond = self.beyond | newly;
            }
            if p.shaping == Phase2Shaping::PressCredit {
                for i in 0..2 {
                    let pr = &body.pressed[i];
                    let right = pr.on & pr.torque_sign.eq(body.rotation);
                    let stay = L::select(right, self.press_stay[i] + k(1.0), zero);
                    self.press_stay[i] = L::select(during_two, stay, self.press_stay[i]);
                    self.longest_press[i] = L::select(
                        during_two,
                        max(self.longest_press[i], self.press_stay[i]),
                        self.longest_press[i],
                    );
                }
            }
            let one = k(1.0);
            for i in 0..2 {
                let right = during_two & !xor(sc[i], body.anticlockwise());
                self.sc_correct[i] = L::select(right, self.sc_correct[i] + one, self.sc_correct[i]);
                let unbroken = right & (self.sc_unbroken[i] + one).eq(self.phase_two_cycles);
                self.sc_unbroken[i] =
                    L::select(unbroken, self.sc_unbroken[i] + one, self.sc_unbroken[i]);
                let may = match p.shaping {
                    Phase2Shaping::PushPoint | Phase2Shaping::PressCredit => {
                        let [px, py] = Self::push_point(p, body, rules, i);
                        let (dx, dy) = (body.x[i] - px, body.y[i] - py);
                        let best = self.phase_two_dmin[i];
                        (dx * dx + dy * dy).le(best * best * k(1.0 + 1e-9))
                    }
                    _ => L::every(true),
                };
                let closer = during_two & may;
                if L::any(closer) {
                    let d = self.approach(p, f, body, rules, i);
                    self.phase_two_dmin[i] = L::select(
                        closer & d.lt(self.phase_two_dmin[i]),
                        d,
                        self.phase_two_dmin[i],
                    );
                }
                let sign = L::select(rules.start_lower[i], one, -one);
                let own_side = (body.y[i] * sign).lt(zero);
                let counted = during_two & !(own_side & !self.beyond);
                if L::any(counted) {
                    let g = Self::goal(p, body, rules, i);
                    self.reached_goal[i] = self.reached_goal[i] | (counted & g.eq(zero));
                    self.beyond_gmin[i] = L::select(
                        counted & self.beyond & g.lt(self.beyond_gmin[i]),
                        g,
                        self.beyond_gmin[i],
                    );
                }
            }
        }
        let started = during_one & body.phase_two;
        if L::any(started) {
            for i in 0..2 {
                let d0 = self.approach(p, f, body, rules, i);
                self.phase_two_d0[i] = L::select(started, d0, self.phase_two_d0[i]);
                self.phase_two_dmin[i] = L::select(started, d0, self.phase_two_dmin[i]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;

    #[test]
    fn goal_distance_measures_to_the_far_side_beyond_the_radius() {
        let mut config = Config::default();
        config.trial.success_distance = 24.0;
        let p = FitnessParams::new(&config);
        let goal = |x: f64, y: f64, start: Side| {
            let mut body = Body::<f64>::new();
            body.x[0] = x;
            body.y[0] = y;
            let mut rules = Rules::<f64>::default();
            rules.begin(0, [start; 2]);
            Scores::goal(&p, &body, &rules, 0)
        };
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        // from the lower side, the nearest goal points are the ends (+-24, 0)
        assert!(close(goal(0.0, -10.0, Side::Lower), 26.0));
        assert!(close(goal(24.0, -10.0, Side::Lower), 10.0));
        // across, inside the radius: radial distance to it
        assert!(close(goal(0.0, 10.0, Side::Lower), 14.0));
        assert_eq!(goal(0.0, 30.0, Side::Lower), 0.0);
        // the mirror for a robot that started above
        assert_eq!(goal(3.0, -30.0, Side::Upper), 0.0);
        assert!(close(goal(0.0, 10.0, Side::Upper), 26.0));
    }
}
