//! The world of one evaluation per lane: both robots, the door, the sensors and a cycle's
//! motion (MODEL 2-3), the only place they are computed. Each `if` of the model is a select
//! that every lane computes on both sides, and each early exit a test of whether any lane
//! still needs the rest, so every lane does one evaluation's operations in the same order at
//! any width.

use crate::config::Config;
use crate::geometry::Vec2;
use crate::lanes::{both, Lanes};
use crate::rng::LaneStreams;
use crate::sim::robot::Motion;
use crate::sim::sensors::Sensors;
use crate::sim::sensors::{AL1, FS, IR1, READINGS, SI};
use crate::sim::{Arena, Door, Environment, Pose, Side};
use crate::trig::sin_cos_lanes;

/// The world's constants, the same in every lane.
#[derive(Debug, Clone, Copy)]
pub(super) struct Fixed {
    pub arena: Arena,
    pub door: Door,
    pub sensors: Sensors,
    pub motion: Motion,
    pub radius: f64,
}

impl Fixed {
    pub fn new(config: &Config) -> Self {
        Self {
            arena: Arena::new(&config.arena),
            door: Door::new(config),
            sensors: Sensors::new(config),
            motion: Motion::new(config),
            radius: config.robot.radius,
        }
    }
}

/// How a robot presses on the bar this cycle, in the lanes where `on`.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Press<L: Lanes> {
    pub on: L::Mask,
    pub torque_sign: L,
    pub normal_push: L,
    pub along: L,
    pub lever: L,
}

impl<L: Lanes> Press<L> {
    #[inline(always)]
    fn select(m: L::Mask, a: Self, b: Self) -> Self {
        Self {
            on: (m & a.on) | (!m & b.on),
            torque_sign: L::select(m, a.torque_sign, b.torque_sign),
            normal_push: L::select(m, a.normal_push, b.normal_push),
            along: L::select(m, a.along, b.along),
            lever: L::select(m, a.lever, b.lever),
        }
    }
}

/// Both robots, the door and the lights of each lane's trial.
#[derive(Debug, Clone, Copy)]
pub(super) struct Body<L: Lanes> {
    pub x: [L; 2],
    pub y: [L; 2],
    pub heading: [L; 2],
    pub dir: [[L; 2]; 2],
    pub door_angle: L,
    /// The bar's direction at `door_angle`.
    pub axis: [L; 2],
    pub phase_two: L::Mask,
    /// What each speaker did at the last cycle.
    pub speakers: [L::Mask; 2],
    /// How each robot pressed on the bar at the last step of phase 2.
    pub pressed: [Press<L>; 2],
    /// +1 where the door turns anticlockwise, -1 clockwise.
    pub rotation: L,
    /// The floor readings of the lower and the upper zone.
    pub colours: [L; 2],
}

#[inline(always)]
pub(super) fn clamp_between<L: Lanes>(x: L, lo: f64, hi: f64) -> L {
    let (lo, hi) = (L::splat(lo), L::splat(hi));
    let below = L::select(hi.lt(x), hi, x);
    L::select(lo.gt(below), lo, below)
}

#[inline(always)]
fn unit_clamp<L: Lanes>(x: L) -> L {
    clamp_between(x, 0.0, 1.0)
}

#[inline(always)]
pub(super) fn norm<L: Lanes>(x: L, y: L) -> L {
    (x * x + y * y).sqrt()
}

/// The larger of the two, lane by lane (`f64::max` of numbers).
#[inline(always)]
pub(super) fn max<L: Lanes>(a: L, b: L) -> L {
    L::select(a.gt(b), a, b)
}

/// Where along the bar lying along `axis` the point nearest `p` is.
#[inline(always)]
pub(super) fn along_bar<L: Lanes>(door: &Door, axis: [L; 2], p: [L; 2]) -> L {
    clamp_between(
        p[0] * axis[0] + p[1] * axis[1],
        -door.half_length,
        door.half_length,
    )
}

/// Distance from `p` to the bar lying along `axis`.
#[inline(always)]
pub(super) fn bar_distance<L: Lanes>(door: &Door, axis: [L; 2], p: [L; 2]) -> L {
    let s = along_bar(door, axis, p);
    norm(p[0] - axis[0] * s, p[1] - axis[1] * s)
}

/// e^(i angle) of each lane, as `Vec2::from_angle`.
#[inline(always)]
fn from_angle<L: Lanes>(angle: L) -> [L; 2] {
    let (s, c) = sin_cos_lanes(angle);
    [c, s]
}

/// What one robot's IR rays can meet from where it stands: a ray reads 0 beyond `reach` from
/// the centre, so only obstacles within it are cast at, and skipping one leaves t = reach,
/// which is what min(reach, its hit) would have given.
struct RayScene<L: Lanes> {
    reach: f64,
    near_wall: L::Mask,
    near: [L::Mask; 4],
    /// Signed distances to the east, west, north and south walls' lines.
    to: [L; 4],
    near_door: L::Mask,
    axis: [L; 2],
    normal: [L; 2],
    /// The centre in the door's frame, and the bar's half extents.
    door_origin: [L; 2],
    door_half: [f64; 2],
    near_other: L::Mask,
    from_other: [L; 2],
    circle_c: L,
}

impl<L: Lanes> RayScene<L> {
    #[inline(always)]
    fn new(f: &Fixed, b: &Body<L>, i: usize) -> Self {
        let k = L::splat;
        let (x, y) = (b.x[i], b.y[i]);
        let reach = f.radius + f.sensors.ir_range;
        let (hw, hl) = (f.arena.half_width, f.arena.half_length);
        let to_east = k(hw) - x;
        let to_north = k(hl) - y;
        let near = [
            to_east.lt(k(reach)),
            (k(hw) + x).lt(k(reach)),
            to_north.lt(k(reach)),
            (k(hl) + y).lt(k(reach)),
        ];
        let axis = b.axis;
        let normal = [-axis[1], axis[0]];
        let half_thickness = f.door.half_thickness;
        let door_reach = reach + half_thickness;
        let door_origin = [x * axis[0] + y * axis[1], x * normal[0] + y * normal[1]];
        let near_door = door_origin[1].abs().lt(k(door_reach))
            & door_origin[0].abs().lt(k(f.door.half_length + door_reach));
        let other_reach = reach + f.radius;
        let from_other = [x - b.x[1 - i], y - b.y[1 - i]];
        let oc_sq = from_other[0] * from_other[0] + from_other[1] * from_other[1];
        Self {
            reach,
            near_wall: near[0] | near[1] | near[2] | near[3],
            near,
            to: [to_east, k(-hw) - x, to_north, k(-hl) - y],
            near_door,
            axis,
            normal,
            door_origin,
            door_half: [f.door.half_length, half_thickness],
            near_other: oc_sq.lt(k(other_reach * other_reach)),
            from_other,
            circle_c: oc_sq - k(f.radius * f.radius),
        }
    }

    fn anything_near(&self) -> bool {
        L::any(self.near_wall | self.near_door | self.near_other)
    }

    /// Distance along (dx, dy) to the first obstacle, or `reach` when none is nearer.
    #[inline(always)]
    fn distance(&self, dx: L, dy: L) -> L {
        let mut t = L::splat(self.reach);
        if L::any(self.near_wall) {
            // a lane not near any wall gets `reach` from both and keeps t
            let tx = self.wall(dx, [self.near[0], self.near[1]], [self.to[0], self.to[1]]);
            let ty = self.wall(dy, [self.near[2], self.near[3]], [self.to[2], self.to[3]]);
            t = min_non_negative(min_non_negative(t, tx), ty);
        }
        if L::any(self.near_door) {
            t = self.door(dx, dy, t);
        }
        if L::any(self.near_other) {
            t = self.other_robot(dx, dy, t);
        }
        t
    }

    #[inline(always)]
    fn wall(&self, d: L, near: [L::Mask; 2], to: [L; 2]) -> L {
        let k = L::splat;
        let positive = d.gt(k(1e-12)) & near[0];
        let negative = d.lt(k(-1e-12)) & near[1];
        let heading = positive | negative;
        if !L::any(heading) {
            return k(self.reach);
        }
        let hit = L::select(positive, to[0], to[1]) / d;
        L::select(heading, hit, k(self.reach))
    }

    #[inline(always)]
    fn door(&self, dx: L, dy: L, t: L) -> L {
        let k = L::splat;
        let (o, half) = (self.door_origin, self.door_half);
        let along = dx * self.axis[0] + dy * self.axis[1];
        let across = dx * self.normal[0] + dy * self.normal[1];
        let mut miss = !self.near_door
            | (o[1].gt(k(half[1])) & across.ge(k(0.0)))
            | (o[1].lt(k(-half[1])) & across.le(k(0.0)));
        if !L::any(!miss) {
            return t;
        }
        let (mut t_in, mut t_out) = (k(0.0), k(f64::INFINITY));
        for (d, o, h) in [(across, o[1], half[1]), (along, o[0], half[0])] {
            let parallel = d.abs().lt(k(1e-12));
            let a = (k(-h) - o) / d;
            let b = (k(h) - o) / d;
            let a_first = a.lt(b);
            let (near, far) = (L::select(a_first, a, b), L::select(a_first, b, a));
            t_in = L::select(!parallel & near.gt(t_in), near, t_in);
            t_out = L::select(!parallel & far.lt(t_out), far, t_out);
            miss = miss | (parallel & o.abs().gt(k(h))) | t_in.ge(t);
            if !L::any(!miss) {
                return t;
            }
        }
        L::select(miss | !t_in.le(t_out), t, t_in)
    }

    #[inline(always)]
    fn other_robot(&self, dx: L, dy: L, t: L) -> L {
        let k = L::splat;
        let b = self.from_other[0] * dx + self.from_other[1] * dy;
        let c = self.circle_c;
        let disc = b * b - c;
        let miss = !self.near_other | (b.gt(k(0.0)) & c.gt(k(0.0))) | disc.lt(k(0.0));
        if !L::any(!miss) {
            return t;
        }
        let root = disc.sqrt();
        let near = -b - root;
        let ahead = near.ge(k(0.0));
        let inside = (-b + root).ge(k(0.0));
        let hit = L::select(ahead, near, k(0.0));
        L::select(!miss & (ahead | inside) & hit.lt(t), hit, t)
    }
}

#[inline(always)]
fn min_non_negative<L: Lanes>(t: L, wall: L) -> L {
    let wall = L::select(wall.gt(L::splat(0.0)), wall, L::splat(0.0));
    L::select(wall.lt(t), wall, t)
}

impl<L: Lanes> Body<L> {
    pub fn new() -> Self {
        let zero = L::splat(0.0);
        Self {
            x: [zero; 2],
            y: [zero; 2],
            heading: [zero; 2],
            dir: [[L::splat(1.0), zero]; 2],
            door_angle: zero,
            axis: [L::splat(1.0), zero],
            phase_two: L::every(false),
            speakers: [L::every(false); 2],
            pressed: [Press::default(); 2],
            rotation: zero,
            colours: [zero; 2],
        }
    }

    /// Lane `k` begins a trial in `env` with the robots placed at `poses`, or where they
    /// stand: phase 1, the door shut and nothing pressed; the speakers
    /// keep their last state.
    #[inline(always)]
    pub fn begin_trial(&mut self, k: usize, env: Environment, poses: Option<[Pose; 2]>) {
        for (i, pose) in poses.iter().flatten().enumerate() {
            self.place(i, k, *pose);
        }
        let lane = L::from_bits(1 << k);
        let shut = Vec2::from_angle(0.0);
        self.door_angle = L::select(lane, L::splat(0.0), self.door_angle);
        self.axis = both(|j| L::select(lane, L::splat([shut.x, shut.y][j]), self.axis[j]));
        self.phase_two = !lane & self.phase_two;
        for p in &mut self.pressed {
            p.on = !lane & p.on;
        }
        self.rotation = self.rotation.with_lane(k, env.rotation().sign());
        for (side, colour) in [Side::Lower, Side::Upper]
            .into_iter()
            .zip(&mut self.colours)
        {
            *colour = colour.with_lane(k, env.colour(side).reading());
        }
    }

    /// Robot `i` of lane `k` at `pose`.
    #[inline(always)]
    pub fn place(&mut self, i: usize, k: usize, pose: Pose) {
        self.x[i] = self.x[i].with_lane(k, pose.position.x);
        self.y[i] = self.y[i].with_lane(k, pose.position.y);
        self.heading[i] = self.heading[i].with_lane(k, pose.heading());
        let d = pose.dir();
        self.dir[i] = both(|j| self.dir[i][j].with_lane(k, [d.x, d.y][j]));
    }

    /// The lanes whose door turns anticlockwise, where Sc = 1 is right.
    #[inline(always)]
    pub fn anticlockwise(&self) -> L::Mask {
        self.rotation.gt(L::splat(0.0))
    }

    /// Lane `k`'s speakers off (a new evaluation).
    #[inline(always)]
    pub fn silence(&mut self, k: usize) {
        let lane = L::from_bits(1 << k);
        self.speakers = both(|i| !lane & self.speakers[i]);
    }

    pub fn pose(&self, i: usize, k: usize) -> Vec2 {
        Vec2::new(self.x[i].lane(k), self.y[i].lane(k))
    }

    /// Both robots' poses in lane `k`.
    pub fn poses(&self, k: usize) -> [Pose; 2] {
        both(|i| {
            let dir = Vec2::new(self.dir[i][0].lane(k), self.dir[i][1].lane(k));
            Pose::from_parts(self.pose(i, k), self.heading[i].lane(k), dir)
        })
    }

    /// The floor under robot `i` (MODEL 3.3, `Arena::floor`).
    #[inline(always)]
    pub fn floor(&self, f: &Fixed, i: usize) -> L {
        let k = L::splat;
        let r2 = k(f.arena.zone_radius * f.arena.zone_radius);
        let [l1, l2, _] = f.arena.lights;
        let (dx, dy) = (self.x[i] - k(l1.x), self.y[i] - k(l1.y));
        let lower = (dx * dx + dy * dy).le(r2);
        let (dx, dy) = (self.x[i] - k(l2.x), self.y[i] - k(l2.y));
        let upper = (dx * dx + dy * dy).le(r2);
        L::select(
            lower,
            self.colours[0],
            L::select(upper, self.colours[1], k(0.0)),
        )
    }

    /// Robot `i`'s nine readings (MODEL 3.3-3.4); each lane draws its noise from its own
    /// stream, IR rays first, then the lights. A zero reading stays zero under multiplicative
    /// noise and draws nothing; additive noise reaches every reading.
    #[inline(always)]
    pub fn read(&self, f: &Fixed, i: usize, streams: &mut LaneStreams<L>) -> [L; READINGS] {
        let k = L::splat;
        let zero = k(0.0);
        let s = &f.sensors;
        let mut out = [zero; READINGS];
        let [hx, hy] = self.dir[i];
        let scene = RayScene::new(f, self, i);
        let multiplicative = s.noisy && !s.additive;
        if scene.anything_near() {
            for (ray, offset) in s.ir_offsets.iter().enumerate() {
                let dx = hx * k(offset.x) - hy * k(offset.y);
                let dy = hx * k(offset.y) + hy * k(offset.x);
                let t = scene.distance(dx, dy);
                let hit = t.lt(k(scene.reach));
                let value = L::select(
                    hit,
                    unit_clamp(k(1.0) - (t - k(f.radius)) / k(s.ir_range)),
                    zero,
                );
                out[IR1 + ray] = noisy(multiplicative, value, s.ir_noise, streams);
            }
        }
        let (x, y) = (self.x[i], self.y[i]);
        let [l1, l2, l3] = f.arena.lights;
        let lower = y.lt(zero);
        let light_x = L::select(self.phase_two, k(l3.x), L::select(lower, k(l1.x), k(l2.x)));
        let light_y = L::select(self.phase_two, k(l3.y), L::select(lower, k(l1.y), k(l2.y)));
        let to_light = [light_x - x, light_y - y];
        let dist = norm(to_light[0], to_light[1]);
        let strength = k(1.0) - dist / k(s.light_range);
        let lit = strength.gt(zero);
        let mut light_sum = [zero; 2];
        if L::any(lit) {
            let inverse = k(1.0) / dist;
            let away = dist.gt(zero);
            let towards = both(|j| L::select(away, to_light[j] * inverse, self.dir[i][j]));
            for (sum, offset) in light_sum.iter_mut().zip(&s.light_offsets) {
                let rx = hx * k(offset.x) - hy * k(offset.y);
                let ry = hx * k(offset.y) + hy * k(offset.x);
                let cos = rx * towards[0] + ry * towards[1];
                *sum = L::select(lit & cos.gt(zero), strength * cos, zero);
            }
        }
        for (j, sum) in light_sum.into_iter().enumerate() {
            let value = L::select(sum.gt(k(1.0)), k(1.0), sum);
            out[AL1 + j] = noisy(multiplicative, value, s.light_noise, streams);
        }
        if s.noisy && s.additive {
            add_noise(s, &mut out, streams);
        }
        out[FS] = self.floor(f, i);
        let heard = if s.hear_own_voice {
            self.speakers[0] | self.speakers[1]
        } else {
            self.speakers[1 - i]
        };
        out[SI] = L::select(heard, k(1.0), zero);
        out
    }

    /// Commanded displacement and heading change of robot `i`, noise included.
    #[inline(always)]
    fn displacement(
        &self,
        f: &Fixed,
        i: usize,
        wheels: [L; 2],
        streams: &mut LaneStreams<L>,
    ) -> [L; 3] {
        let m = &f.motion;
        let max = m.max_wheel_speed;
        let mut speed = both(|j| clamp_between(wheels[j], -max, max));
        let all = L::every(true);
        if m.noisy && m.additive_motor_noise {
            let k = L::splat;
            let scale = k(m.motor_noise * 2.0 * max);
            for w in &mut speed {
                *w = *w + scale * (k(2.0) * streams.uniform(all) - k(1.0));
            }
        } else if m.noisy {
            for w in &mut speed {
                *w = *w * streams.noise_factor(all, m.motor_noise);
            }
        }
        let forward = L::splat(0.5) * (speed[0] + speed[1]);
        let turn_rate = (speed[1] - speed[0]) / L::splat(m.wheel_separation);
        let step = forward * L::splat(m.dt);
        let (mut dx, mut dy) = (self.dir[i][0] * step, self.dir[i][1] * step);
        let mut dh = turn_rate * L::splat(m.dt);
        if m.noisy {
            let moved = streams.noise_factor(all, m.position_noise);
            let turned = streams.noise_factor(all, m.position_noise);
            (dx, dy, dh) = (dx * moved, dy * moved, dh * turned);
        }
        [dx, dy, dh]
    }

    /// How robot `i` commanding (dx, dy) presses on the bar (MODEL 2.4).
    #[inline(always)]
    fn press(&self, door: &Door, i: usize, d: [L; 2]) -> Press<L> {
        let k = L::splat;
        let zero = k(0.0);
        let (x, y) = (self.x[i], self.y[i]);
        let [ax, ay] = self.axis;
        let (nx, ny) = (-ay, ax);
        let apart = (x * nx + y * ny).abs().gt(k(door.touch_distance + 1e-6));
        let s = along_bar(door, self.axis, [x, y]);
        let contact = [ax * s, ay * s];
        let towards = [contact[0] - x, contact[1] - y];
        let dist = norm(towards[0], towards[1]);
        let torque = contact[0] * d[1] - contact[1] * d[0];
        let on = !apart
            & !dist.gt(k(door.touch_distance))
            & !dist.eq(zero)
            & !(d[0] * towards[0] + d[1] * towards[1]).le(zero)
            & !torque.eq(zero);
        let lever = s.abs();
        Press {
            on,
            torque_sign: L::select(torque.gt(zero), k(1.0), k(-1.0)),
            normal_push: (d[0] * nx + d[1] * ny).abs(),
            along: s,
            lever: max(lever, k(door.min_lever)),
        }
    }

    /// A pressing robot's displacement after contact friction (MODEL 2.9): its motion along
    /// the bar is cut by `friction` times its motion into the bar, so that within the friction
    /// cone it does not slide.
    #[inline(always)]
    fn with_friction(&self, door: &Door, p: &Press<L>, d: [L; 2]) -> [L; 2] {
        let k = L::splat;
        let [ax, ay] = self.axis;
        let along = d[0] * ax + d[1] * ay;
        let grip = k(door.friction) * p.normal_push;
        let signed = L::select(along.lt(k(0.0)), -grip, grip);
        let kept = L::select(along.abs().le(grip), k(0.0), along - signed);
        let cut = along - kept;
        both(|j| L::select(p.on, d[j] - self.axis[j] * cut, d[j]))
    }

    /// The door's angle after this cycle's presses, in the lanes of `turning`. It turns only
    /// when both robots press with the torque sign the rotation allows and, with a hinge
    /// threshold, far enough from the pivot together; as far as the slower contact point goes,
    /// never past `max_angle` and never sweeping into a robot's body.
    #[inline(always)]
    fn turn(&self, door: &Door, turning: L::Mask, presses: &[Press<L>; 2]) -> L {
        let k = L::splat;
        let [a, b] = presses;
        let sign = self.rotation;
        let angle = self.door_angle;
        let mut active = turning
            & a.on
            & b.on
            & a.torque_sign.eq(sign)
            & b.torque_sign.eq(sign)
            & !(angle * sign).ge(k(door.max_angle))
            & !(a.along.abs() + b.along.abs()).lt(k(door.min_lever_sum));
        if !L::any(active) {
            return angle;
        }
        let limit = sign * k(door.max_angle);
        let (sa, sb) = (a.normal_push / a.lever, b.normal_push / b.lever);
        let mut step = L::select(sa.lt(sb), sa, sb);
        let positive = sign.gt(k(0.0));
        let mut result = angle;
        for _ in 0..=door.sweep_halvings {
            let up = angle + step;
            let down = angle - step;
            let candidate = L::select(
                positive,
                L::select(up.lt(limit), up, limit),
                L::select(down.gt(limit), down, limit),
            );
            let axis = from_angle(candidate);
            let mut clear = L::every(true);
            for i in 0..2 {
                let centre = [self.x[i], self.y[i]];
                let d = bar_distance(door, axis, centre);
                clear = clear
                    & (d.ge(k(door.clearance - 1e-9))
                        | d.ge(bar_distance(door, self.axis, centre)));
            }
            result = L::select(active & clear, candidate, result);
            active = active & !clear;
            if !L::any(active) {
                break;
            }
            step = step * k(0.5);
        }
        result
    }

    /// Off the bar by the clearance where `p` is too close to it: the motion into the bar is
    /// removed, so a robot slides along (MODEL 2.6).
    #[inline(always)]
    fn slide(&self, door: &Door, p: [L; 2]) -> [L; 2] {
        let k = L::splat;
        let [ax, ay] = self.axis;
        let s = along_bar(door, self.axis, p);
        let nearest = [ax * s, ay * s];
        let out = [p[0] - nearest[0], p[1] - nearest[1]];
        let d = norm(out[0], out[1]);
        let keep = d.ge(k(door.clearance)) | d.eq(k(0.0));
        let scale = k(door.clearance) / d;
        both(|j| L::select(keep, p[j], nearest[j] + out[j] * scale))
    }

    /// Where robot `i` heading for `target` ends up: slid along the door, kept out of the other
    /// robot and stopped at the walls (touching one is a crash, judged by the rules), or left
    /// where it was when these cannot all be met.
    #[inline(always)]
    fn reachable(&self, f: &Fixed, i: usize, target: [L; 2]) -> [L; 2] {
        let k = L::splat;
        let from = [self.x[i], self.y[i]];
        let other = [self.x[1 - i], self.y[1 - i]];
        let apart = 2.0 * f.radius;
        let apart_sq_safe = (apart + 1e-6) * (apart + 1e-6);
        let (hx, hy) = (
            f.arena.half_width - f.radius,
            f.arena.half_length - f.radius,
        );
        let [ax, ay] = self.axis;
        let normal = [-ay, ax];
        let clearance = f.door.clearance;
        let mut p = target;
        let mut result = from;
        let mut active = L::every(true);
        for _ in 0..4 {
            let near_bar = (p[0] * normal[0] + p[1] * normal[1])
                .abs()
                .lt(k(clearance + 1e-6));
            if L::any(near_bar) {
                let slid = self.slide(&f.door, p);
                p = both(|j| L::select(near_bar, slid[j], p[j]));
            }
            let gap = [p[0] - other[0], p[1] - other[1]];
            let gap_sq = gap[0] * gap[0] + gap[1] * gap[1];
            let close = gap_sq.lt(k(apart_sq_safe));
            if L::any(close) {
                let d = gap_sq.sqrt();
                let overlap = close & d.lt(k(apart));
                let stuck = overlap & d.eq(k(0.0));
                active = active & !stuck;
                let scale = k(apart) / d;
                p = both(|j| L::select(overlap, other[j] + gap[j] * scale, p[j]));
            }
            p = [clamp_between(p[0], -hx, hx), clamp_between(p[1], -hy, hy)];
            // the exact distances only where the cheap tests fail, as `||` does
            let mut door_ok = (p[0] * normal[0] + p[1] * normal[1]).abs().ge(k(clearance));
            if L::any(!door_ok) {
                door_ok = door_ok | bar_distance(&f.door, self.axis, p).ge(k(clearance - 1e-9));
            }
            let gap = [p[0] - other[0], p[1] - other[1]];
            let gap_sq = gap[0] * gap[0] + gap[1] * gap[1];
            let mut apart_ok = gap_sq.ge(k(apart * apart));
            if L::any(!apart_ok) {
                apart_ok = apart_ok | gap_sq.sqrt().ge(k(apart - 1e-9));
            }
            let fits = active & door_ok & apart_ok;
            result = both(|j| L::select(fits, p[j], result[j]));
            active = active & !fits;
            if !L::any(active) {
                break;
            }
        }
        result
    }

    /// One cycle (MODEL 2.4): both displacements, the door, robot 0, robot 1, the turns.
    #[inline(always)]
    pub fn step(
        &mut self,
        f: &Fixed,
        wheels: [[L; 2]; 2],
        speakers: [L::Mask; 2],
        streams: &mut LaneStreams<L>,
    ) {
        let [d0x, d0y, h0] = self.displacement(f, 0, wheels[0], streams);
        let [d1x, d1y, h1] = self.displacement(f, 1, wheels[1], streams);
        let (mut d0, mut d1) = ([d0x, d0y], [d1x, d1y]);
        let turning = self.phase_two;
        let door = &f.door;
        if L::any(turning) || door.has_friction() {
            let presses = [self.press(door, 0, d0), self.press(door, 1, d1)];
            if door.has_friction() {
                d0 = self.with_friction(door, &presses[0], d0);
                d1 = self.with_friction(door, &presses[1], d1);
            }
            if L::any(turning) {
                for (kept, now) in self.pressed.iter_mut().zip(presses) {
                    *kept = Press::select(turning, now, *kept);
                }
                let angle = self.turn(door, turning, &presses);
                let moved = !angle.eq(self.door_angle);
                if L::any(moved) {
                    let axis = from_angle(angle);
                    self.axis = both(|j| L::select(moved, axis[j], self.axis[j]));
                    self.door_angle = angle;
                }
            }
        }
        for (i, d) in [d0, d1].into_iter().enumerate() {
            let [x, y] = self.reachable(f, i, [self.x[i] + d[0], self.y[i] + d[1]]);
            self.x[i] = x;
            self.y[i] = y;
        }
        for (i, delta) in [h0, h1].into_iter().enumerate() {
            let turns = !delta.eq(L::splat(0.0));
            if L::any(turns) {
                let heading = wrap_near(self.heading[i] + delta);
                let dir = from_angle(heading);
                self.heading[i] = L::select(turns, heading, self.heading[i]);
                self.dir[i] = both(|j| L::select(turns, dir[j], self.dir[i][j]));
            }
        }
        self.speakers = speakers;
    }
}

/// An angle at most one turn outside (-pi, pi] back into it, lane by lane.
#[inline(always)]
fn wrap_near<L: Lanes>(a: L) -> L {
    use std::f64::consts::{PI, TAU};
    let k = L::splat;
    L::select(
        a.gt(k(PI)),
        a - k(TAU),
        L::select(a.le(k(-PI)), a + k(TAU), a),
    )
}

/// Multiplicative noise where `on`, on the lanes whose reading is not 0 (a 0 stays 0 and
/// draws nothing).
#[inline(always)]
fn noisy<L: Lanes>(on: bool, value: L, amplitude: f64, streams: &mut LaneStreams<L>) -> L {
    let draw = !value.eq(L::splat(0.0));
    if !on || !L::any(draw) {
        return value;
    }
    let factor = streams.noise_factor(draw, amplitude);
    L::select(draw, unit_clamp(value * factor), value)
}

/// Additive noise on IR1..IR5 and AL1, AL2, each reading clipped to [0, 1] again.
#[inline(always)]
fn add_noise<L: Lanes>(s: &Sensors, out: &mut [L; READINGS], streams: &mut LaneStreams<L>) {
    let k = L::splat;
    for j in 0..7 {
        let amplitude = if j < 5 { s.ir_noise } else { s.light_noise };
        let noise = k(amplitude) * (k(2.0) * streams.uniform(L::every(true)) - k(1.0));
        out[IR1 + j] = unit_clamp(out[IR1 + j] + noise);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{Stream, StreamKey};

    #[test]
    fn the_clamps_are_the_plain_comparisons_bit_for_bit() {
        let plain = |x: f64, lo: f64, hi: f64| {
            if x < lo {
                lo
            } else if x > hi {
                hi
            } else {
                x
            }
        };
        for x in [
            3.5,
            -3.5,
            2.0,
            1.0,
            0.75,
            0.0,
            -0.0,
            -0.25,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ] {
            assert_eq!(unit_clamp(x).to_bits(), plain(x, 0.0, 1.0).to_bits(), "{x}");
            let got = clamp_between(x, -2.0, 2.0);
            assert_eq!(got.to_bits(), plain(x, -2.0, 2.0).to_bits(), "{x}");
        }
        assert!(unit_clamp(f64::NAN).is_nan());
        assert_eq!(
            clamp_between(-1.0, -0.0, 0.0).to_bits(),
            (-0.0f64).to_bits()
        );
    }

    #[test]
    fn bar_distance_inside_and_past_the_tips() {
        let door = Door::new(&Config::default());
        let close = |a: f64, b: f64| (a - b).abs() < 1e-9;
        let flat = [1.0, 0.0];
        assert!(close(bar_distance(&door, flat, [10.0, 3.0]), 3.0));
        assert!(close(bar_distance(&door, flat, [27.0, 4.0]), 5.0));
        assert!(close(along_bar(&door, flat, [-30.0, 1.0]), -24.0));
        let up = Vec2::from_angle(std::f64::consts::FRAC_PI_2);
        assert!(close(bar_distance(&door, [up.x, up.y], [2.0, 10.0]), 2.0));
    }

    /// Distance along a ray to a circle from a point outside it (`oc` = origin - centre, `c` =
    /// |oc|^2 - radius^2), if it hits with t >= 0: the textbook form, branch by branch.
    fn ray_circle_from(oc: Vec2, c: f64, dir: Vec2) -> Option<f64> {
        let b = oc.dot(dir);
        if b > 0.0 && c > 0.0 {
            return None;
        }
        let disc = b * b - c;
        if disc < 0.0 {
            return None;
        }
        let root = disc.sqrt();
        let near = -b - root;
        if near >= 0.0 {
            Some(near)
        } else if -b + root >= 0.0 {
            Some(0.0)
        } else {
            None
        }
    }

    /// The slab test of a ray against the bar in its own frame (along, across), thin axis
    /// first; only a hit nearer than `limit` counts.
    fn box_hit_in_frame(o: [f64; 2], d: [f64; 2], half: [f64; 2], limit: f64) -> Option<f64> {
        if (o[1] > half[1] && d[1] >= 0.0) || (o[1] < -half[1] && d[1] <= 0.0) {
            return None;
        }
        let (mut t_in, mut t_out) = (0.0f64, f64::INFINITY);
        for k in [1, 0] {
            if d[k].abs() < 1e-12 {
                if o[k].abs() > half[k] {
                    return None;
                }
            } else {
                let a = (-half[k] - o[k]) / d[k];
                let b = (half[k] - o[k]) / d[k];
                let (near, far) = if a < b { (a, b) } else { (b, a) };
                if near > t_in {
                    t_in = near;
                }
                if far < t_out {
                    t_out = far;
                }
            }
            if t_in >= limit {
                return None;
            }
        }
        (t_in <= t_out).then_some(t_in)
    }

    /// The cast of a ray, branch by branch, with the textbook ray functions.
    fn reference(s: &RayScene<f64>, dir: Vec2) -> f64 {
        let mut t = s.reach;
        if s.near_wall {
            let wall = |d: f64, near: [bool; 2], to: [f64; 2]| {
                if d > 1e-12 && near[0] {
                    to[0] / d
                } else if d < -1e-12 && near[1] {
                    to[1] / d
                } else {
                    s.reach
                }
            };
            let tx = wall(dir.x, [s.near[0], s.near[1]], [s.to[0], s.to[1]]);
            let ty = wall(dir.y, [s.near[2], s.near[3]], [s.to[2], s.to[3]]);
            t = t.min(tx.max(0.0)).min(ty.max(0.0));
        }
        if s.near_door {
            let d = [
                dir.x * s.axis[0] + dir.y * s.axis[1],
                dir.x * s.normal[0] + dir.y * s.normal[1],
            ];
            if let Some(hit) = box_hit_in_frame(s.door_origin, d, s.door_half, t) {
                t = hit;
            }
        }
        if s.near_other {
            let oc = Vec2::new(s.from_other[0], s.from_other[1]);
            if let Some(hit) = ray_circle_from(oc, s.circle_c, dir) {
                t = t.min(hit);
            }
        }
        t
    }

    #[test]
    fn the_ray_casts_give_the_bits_of_the_textbook_ray_functions() {
        let c = Config::default();
        let f = Fixed::new(&c);
        let mut b = Body::<f64>::new();
        let mut rng = Stream::new(StreamKey::new(7, 0, 0, 0));
        let mut near = [0usize; 3];
        for n in 0..200_000 {
            // headings on multiples of 45 degrees give rays exactly along an axis
            let heading = if n % 7 == 0 {
                (rng.below(8) as f64) * std::f64::consts::FRAC_PI_4
            } else {
                rng.range(-3.2, 3.2)
            };
            let (x, y) = (rng.range(-19.0, 19.0), rng.range(-54.0, 54.0));
            (b.x, b.y) = (
                [x, x + rng.range(-25.0, 25.0)],
                [y, y + rng.range(-25.0, 25.0)],
            );
            let h = Vec2::from_angle(heading);
            b.dir[0] = [h.x, h.y];
            let angle = if n % 3 == 0 {
                0.0
            } else {
                rng.range(-0.2, 1.8)
            };
            let axis = Vec2::from_angle(angle);
            (b.door_angle, b.axis) = (angle, [axis.x, axis.y]);
            let scene = RayScene::new(&f, &b, 0);
            near[0] += scene.near_wall as usize;
            near[1] += scene.near_door as usize;
            near[2] += scene.near_other as usize;
            for (k, offset) in f.sensors.ir_offsets.iter().enumerate() {
                let dir = Vec2::new(
                    h.x * offset.x - h.y * offset.y,
                    h.x * offset.y + h.y * offset.x,
                );
                let expected = reference(&scene, dir).to_bits();
                assert_eq!(
                    scene.distance(dir.x, dir.y).to_bits(),
                    expected,
                    "ray {k} of {n}"
                );
            }
        }
        assert!(
            near.iter().all(|&m| m > 20_000),
            "every obstacle tried often: {near:?}"
        );
    }
}
