//! The world: arena, door and two robots, advanced one 0.1 s cycle at a time (MODEL 2.4).
//! It knows nothing of controllers or of the trial's rules; [`crate::task`] drives it.

use crate::config::{Config, NoiseForm};
use crate::geometry::{clamp_symmetric, CentredSegment, Vec2};
use crate::rng::Stream;
use crate::sim::arena::{Arena, Environment, Phase};
use crate::sim::door::{Arm, Door, Press};
use crate::sim::robot::{drive, Pose};
use crate::sim::sensors::{Readings, Sensors};

/// Wheel speeds (left, right) in cm/s for each robot.
pub type Wheels = [[f64; 2]; 2];

/// Motion constants, derived once from the config.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Motion {
    pub(crate) wheel_separation: f64,
    pub(crate) max_wheel_speed: f64,
    pub(crate) dt: f64,
    pub(crate) motor_noise: f64,
    pub(crate) position_noise: f64,
    pub(crate) noisy: bool,
    /// Motor noise added (as a fraction of the wheels' full range) rather than multiplied.
    pub(crate) additive_motor_noise: bool,
}

impl Motion {
    pub(crate) fn new(config: &Config) -> Self {
        Self {
            wheel_separation: config.robot.wheel_separation,
            max_wheel_speed: config.robot.max_wheel_speed,
            dt: config.trial.dt,
            motor_noise: config.noise.motor,
            position_noise: config.noise.position,
            noisy: config.noise.enabled,
            additive_motor_noise: NoiseForm::parse(&config.noise.form) == Ok(NoiseForm::Additive),
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct World {
    pub arena: Arena,
    pub door: Door,
    pub sensors: Sensors,
    pub(crate) motion: Motion,
    pub radius: f64,
    pub environment: Environment,
    pub phase: Phase,
    /// Radians from horizontal, anticlockwise positive.
    door_angle: f64,
    /// The bar's axis at `door_angle`, kept so that sensing and contacts need no trigonometry.
    door_axis: CentredSegment,
    pub poses: [Pose; 2],
    /// What each speaker did at the last cycle: the microphones hear it at this one.
    pub speakers: [bool; 2],
    /// How each robot pressed on the bar at the last step of phase 2, if it did.
    pub pressed: [Option<Press>; 2],
}

impl World {
    /// A world with the door closed, silent speakers and both robots at the origin's
    /// ends; place them before stepping.
    pub fn new(config: &Config, environment: Environment) -> Self {
        let arena = Arena::new(&config.arena);
        let far = arena.half_length / 2.0;
        let door = Door::new(config);
        Self {
            arena,
            door_axis: door.axis(0.0),
            door,
            sensors: Sensors::new(config),
            motion: Motion::new(config),
            radius: config.robot.radius,
            environment,
            phase: Phase::One,
            door_angle: 0.0,
            poses: [Pose::new(0.0, -far, 0.0), Pose::new(0.0, far, 0.0)],
            speakers: [false; 2],
            pressed: [None; 2],
        }
    }

    pub fn door_angle(&self) -> f64 {
        self.door_angle
    }

    pub fn door_axis(&self) -> &CentredSegment {
        &self.door_axis
    }

    #[inline(always)]
    pub fn set_door_angle(&mut self, angle: f64) {
        self.door_angle = angle;
        self.door_axis = self.door.axis(angle);
    }

    /// The arm of the door robot `i` touches, if any.
    pub fn touching_arm(&self, i: usize) -> Option<Arm> {
        self.door
            .touching_arm(&self.door_axis, self.poses[i].position)
    }

    /// Robot `i`'s microphone: its partner's speaker, and its own when `own_voice`, on at the
    /// last cycle.
    pub fn heard(&self, i: usize, own_voice: bool) -> bool {
        self.speakers[1 - i] || (own_voice && self.speakers[i])
    }

    pub fn sense(&self, rng: &mut Stream) -> [Readings; 2] {
        let first = self.sensors.read(self, 0, rng);
        [first, self.sensors.read(self, 1, rng)]
    }

    /// Whether robot `i` touches a wall (MODEL 5.4).
    pub fn crashed(&self, i: usize) -> bool {
        let p = self.poses[i].position;
        let limit = self.radius + 1e-9;
        self.arena.half_width - p.x.abs() <= limit || self.arena.half_length - p.y.abs() <= limit
    }

    /// Why robot `i` cannot stand at `pose`, if it cannot.
    pub fn placement_problem(&self, i: usize, pose: Pose) -> Option<String> {
        let p = pose.position;
        if !(p.x.is_finite() && p.y.is_finite() && pose.heading().is_finite()) {
            return Some("x, y and heading must be finite numbers".into());
        }
        let (hx, hy) = (
            self.arena.half_width - self.radius,
            self.arena.half_length - self.radius,
        );
        if p.x.abs() >= hx || p.y.abs() >= hy {
            return Some(format!(
                "the body must lie inside the arena: |x| < {hx}, |y| < {hy}"
            ));
        }
        let clearance = self.door.clearance;
        if self.door_axis.distance(p) < clearance {
            return Some(format!("the body overlaps the door: its centre must be at least {clearance} cm from the bar's axis"));
        }
        let other = self.poses[1 - i].position;
        if (p - other).norm() < 2.0 * self.radius {
            return Some(format!(
                "the body overlaps robot {} at ({}, {}): centres must be at least {} cm apart",
                1 - i,
                other.x,
                other.y,
                2.0 * self.radius
            ));
        }
        None
    }

    /// Commanded displacement and heading change of robot `i` this cycle, noise included.
    #[inline(always)]
    fn displacement(&self, i: usize, wheels: [f64; 2], rng: &mut Stream) -> (Vec2, f64) {
        let m = &self.motion;
        let max = m.max_wheel_speed;
        let mut speed = wheels.map(|w| clamp_symmetric(w, max));
        if m.noisy && m.additive_motor_noise {
            self.add_motor_noise(&mut speed, rng);
        } else if m.noisy {
            speed = speed.map(|w| w * rng.noise_factor(m.motor_noise));
        }
        let (d, dh) = drive(
            self.poses[i].dir(),
            speed[0],
            speed[1],
            m.wheel_separation,
            m.dt,
        );
        if m.noisy {
            (
                d * rng.noise_factor(m.position_noise),
                dh * rng.noise_factor(m.position_noise),
            )
        } else {
            (d, dh)
        }
    }

    /// Additive motor noise: a fraction of the wheels' full range, added to each speed.
    #[cold]
    fn add_motor_noise(&self, speed: &mut [f64; 2], rng: &mut Stream) {
        let m = &self.motion;
        let range = 2.0 * m.max_wheel_speed;
        for w in speed.iter_mut() {
            *w += m.motor_noise * range * (2.0 * rng.uniform() - 1.0);
        }
    }

    /// Where robot `i` ends up heading for `target`: slid along the door, kept out of the other
    /// robot and stopped at the walls (touching one is a crash, judged by the trial), or left
    /// where it was when these cannot all be met.
    #[inline]
    fn reachable(&self, i: usize, target: Vec2) -> Vec2 {
        let from = self.poses[i].position;
        let other = self.poses[1 - i].position;
        let apart = 2.0 * self.radius;
        // beyond these squared distances the exact tests below cannot fail, so no sqrt is needed
        let apart_sq_safe = (apart + 1e-6) * (apart + 1e-6);
        let (hx, hy) = (
            self.arena.half_width - self.radius,
            self.arena.half_length - self.radius,
        );
        let axis = &self.door_axis;
        let normal = axis.dir.perp();
        let clearance = self.door.clearance;
        let fits = |p: Vec2| {
            // the distance to the bar is at least the distance to its line
            let door_ok = p.dot(normal).abs() >= clearance || axis.distance(p) >= clearance - 1e-9;
            let gap_sq = (p - other).norm_sq();
            door_ok && (gap_sq >= apart * apart || (p - other).norm() >= apart - 1e-9)
        };
        let mut p = target;
        for _ in 0..4 {
            if p.dot(normal).abs() < clearance + 1e-6 {
                p = self.door.slide(axis, p);
            }
            let gap = p - other;
            if gap.norm_sq() < apart_sq_safe {
                let d = gap.norm();
                if d < apart {
                    if d == 0.0 {
                        return from;
                    }
                    p = other + gap * (apart / d);
                }
            }
            p = Vec2::new(clamp_symmetric(p.x, hx), clamp_symmetric(p.y, hy));
            if fits(p) {
                return p;
            }
        }
        from
    }

    /// One cycle (MODEL 2.4): both displacements, then the door, then robot 0, then robot 1.
    pub fn step(&mut self, wheels: &Wheels, speakers: [bool; 2], rng: &mut Stream) {
        let (mut d0, h0) = self.displacement(0, wheels[0], rng);
        let (mut d1, h1) = self.displacement(1, wheels[1], rng);
        let turning = self.phase == Phase::Two;
        if turning || self.door.has_friction() {
            let centres = [self.poses[0].position, self.poses[1].position];
            let presses = self.door.presses(&self.door_axis, centres, [d0, d1]);
            if self.door.has_friction() {
                d0 = self.door.with_friction(&self.door_axis, presses[0], d0);
                d1 = self.door.with_friction(&self.door_axis, presses[1], d1);
            }
            if turning {
                self.pressed = presses;
                let angle = self.door.turn(
                    self.door_angle,
                    &self.door_axis,
                    self.environment.rotation(),
                    centres,
                    presses,
                );
                if angle != self.door_angle {
                    self.set_door_angle(angle);
                }
            }
        }
        for (i, d) in [d0, d1].into_iter().enumerate() {
            let target = self.poses[i].position + d;
            self.poses[i].position = self.reachable(i, target);
        }
        // where a robot can go does not depend on either heading, so both turn afterwards
        Pose::turn_both(&mut self.poses, [h0, h1]);
        self.speakers = speakers;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::StreamKey;
    use crate::sim::sensors::{AL1, AL2, FS, IR1, IR3, IR5, SI};
    use std::f64::consts::FRAC_PI_2;

    fn quiet() -> Config {
        let mut c = Config::default();
        c.noise.enabled = false;
        c
    }

    fn world(poses: [Pose; 2]) -> World {
        let mut w = World::new(&quiet(), Environment::E10);
        w.poses = poses;
        w
    }

    fn rng() -> Stream {
        Stream::new(StreamKey::default())
    }

    #[test]
    fn ir_reads_the_door_ahead_and_the_wall_beside() {
        // facing the door from 3 cm off its surface; the east wall 4 cm from the body on the right
        let w = world([
            Pose::new(25.0 - 5.8 - 4.0 - 0.001, -(5.8 + 0.5 + 3.0), FRAC_PI_2),
            Pose::new(0.0, 40.0, 0.0),
        ]);
        let r = w.sensors.read(&w, 0, &mut rng());
        assert!((r[IR3] - 0.7).abs() < 1e-9, "{r:?}");
        assert!((r[IR5] - 0.6).abs() < 1e-3, "{r:?}");
        assert_eq!(r[IR1], 0.0);
    }

    #[test]
    fn ir_sees_the_other_robot() {
        let w = world([Pose::new(0.0, 20.0, 0.0), Pose::new(13.6, 20.0, 0.0)]);
        let r = w.sensors.read(&w, 0, &mut rng());
        assert!((r[IR3] - 0.8).abs() < 1e-9, "{r:?}");
    }

    #[test]
    fn ambient_light_follows_distance_and_bearing() {
        // 30 cm below L2 facing it: each sensor at 45 degrees reads (1 - 30/130) cos 45
        let w = world([Pose::new(0.0, -40.0, 0.0), Pose::new(0.0, 30.0, FRAC_PI_2)]);
        let r = w.sensors.read(&w, 1, &mut rng());
        let expected = (1.0 - 30.0 / 130.0) * std::f64::consts::FRAC_1_SQRT_2;
        assert!(
            (r[AL1] - expected).abs() < 1e-9 && (r[AL2] - expected).abs() < 1e-9,
            "{r:?}"
        );
        // facing away, nothing
        let w = world([Pose::new(0.0, -40.0, 0.0), Pose::new(0.0, 30.0, -FRAC_PI_2)]);
        let r = w.sensors.read(&w, 1, &mut rng());
        assert_eq!((r[AL1], r[AL2]), (0.0, 0.0));
    }

    #[test]
    fn l3_is_dark_in_phase_one_and_lit_in_phase_two() {
        let mut w = world([
            Pose::new(0.0, -30.0, FRAC_PI_2),
            Pose::new(0.0, 30.0, -FRAC_PI_2),
        ]);
        let r = w.sensors.read(&w, 0, &mut rng());
        assert_eq!((r[AL1], r[AL2]), (0.0, 0.0), "L1 is behind, L3 off");
        w.phase = Phase::Two;
        let r = w.sensors.read(&w, 0, &mut rng());
        let expected = (1.0 - 30.0 / 130.0) * std::f64::consts::FRAC_1_SQRT_2;
        assert!((r[AL1] - expected).abs() < 1e-9);
    }

    #[test]
    fn floor_and_sound_sensors() {
        let mut w = world([Pose::new(0.0, -50.0, 0.0), Pose::new(0.0, 50.0, 0.0)]);
        let [a, b] = w.sense(&mut rng());
        assert_eq!((a[FS], b[FS]), (1.0, 0.5));
        assert_eq!((a[SI], b[SI]), (0.0, 0.0));
        w.step(&[[0.0; 2]; 2], [false, true], &mut rng());
        let [a, b] = w.sense(&mut rng());
        assert_eq!(
            (a[SI], b[SI]),
            (1.0, 1.0),
            "heard by both, the speaker's own included"
        );
        w.step(&[[0.0; 2]; 2], [false, false], &mut rng());
        assert_eq!(w.sense(&mut rng())[0][SI], 0.0);
    }

    #[test]
    fn without_its_own_voice_a_robot_hears_only_its_partner() {
        let mut c = quiet();
        c.sensors.hear_own_voice = false;
        let mut w = World::new(&c, Environment::E10);
        w.poses = [Pose::new(0.0, -50.0, 0.0), Pose::new(0.0, 50.0, 0.0)];
        w.step(&[[0.0; 2]; 2], [false, true], &mut rng());
        let [a, b] = w.sense(&mut rng());
        assert_eq!((a[SI], b[SI]), (1.0, 0.0));
    }

    #[test]
    fn additive_noise_reaches_zero_readings_and_multiplicative_does_not() {
        let mut c = Config::default();
        // far from every wall, the door and the other robot: every IR ray reads 0
        let poses = [Pose::new(0.0, -35.0, 0.0), Pose::new(0.0, 35.0, 0.0)];
        let mut rng = rng();
        let mut w = World::new(&c, Environment::E10);
        w.poses = poses;
        for _ in 0..50 {
            let r = w.sense(&mut rng)[0];
            assert!(r[IR1..=IR5].iter().all(|&x| x == 0.0), "{r:?}");
        }
        c.noise.form = "additive".into();
        let mut w = World::new(&c, Environment::E10);
        w.poses = poses;
        let mut lit = 0;
        for _ in 0..50 {
            let r = w.sense(&mut rng)[0];
            assert!(
                r[IR1..=IR5].iter().all(|&x| (0.0..=0.1).contains(&x)),
                "{r:?}"
            );
            lit += r[IR1..=IR5].iter().filter(|&&x| x > 0.0).count();
        }
        assert!(
            lit > 50,
            "about half the rays read a little noise: {lit} of 250"
        );
    }

    #[test]
    fn robots_slide_along_the_locked_door() {
        let mut w = world([
            Pose::new(5.0, -6.5, FRAC_PI_2 + 0.3),
            Pose::new(0.0, 40.0, 0.0),
        ]);
        for _ in 0..20 {
            w.step(&[[6.5, 6.5], [0.0, 0.0]], [false; 2], &mut rng());
        }
        let p = w.poses[0].position;
        assert!((p.y + 6.3).abs() < 1e-9 && p.x < 5.0 - 1.0, "{p:?}");
        assert_eq!(w.door_angle(), 0.0);
    }

    #[test]
    fn robots_never_overlap() {
        let mut w = world([
            Pose::new(0.0, 20.0, 0.0),
            Pose::new(12.0, 20.0, std::f64::consts::PI),
        ]);
        for _ in 0..30 {
            w.step(&[[6.5, 6.5], [6.5, 6.5]], [false; 2], &mut rng());
            assert!((w.poses[0].position - w.poses[1].position).norm() >= 11.6 - 1e-9);
        }
    }

    #[test]
    fn wall_contact_is_a_crash() {
        let mut w = world([Pose::new(18.9, 0.0 - 20.0, 0.0), Pose::new(0.0, 30.0, 0.0)]);
        assert!(!w.crashed(0));
        w.step(&[[6.5, 6.5], [0.0, 0.0]], [false; 2], &mut rng());
        assert!(w.crashed(0));
    }

    #[test]
    fn placement_problems_name_what_is_wrong() {
        let w = world([Pose::new(0.0, -20.0, 0.0), Pose::new(0.0, 20.0, 0.0)]);
        assert!(w
            .placement_problem(0, Pose::new(30.0, -20.0, 0.0))
            .unwrap()
            .contains("inside the arena"));
        assert!(w
            .placement_problem(0, Pose::new(3.0, -2.0, 0.0))
            .unwrap()
            .contains("door"));
        assert!(w
            .placement_problem(0, Pose::new(3.0, 18.0, 0.0))
            .unwrap()
            .contains("robot 1"));
        assert!(w.placement_problem(0, Pose::new(3.0, -18.0, 0.0)).is_none());
    }
}
