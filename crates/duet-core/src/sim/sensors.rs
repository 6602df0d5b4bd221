//! The nine sensor readings of a robot (MODEL 3.3-3.4): five IR rays, two ambient-light
//! sensors, the floor sensor and the microphone.

use crate::config::Config;
use crate::geometry::{ray_centred_box, ray_circle, ray_inner_box, Vec2};
use crate::rng::Stream;
use crate::sim::world::World;

/// Number of readings per robot.
pub const READINGS: usize = 9;
/// Indices into [`Readings`].
pub const IR1: usize = 0;
pub const IR3: usize = 2;
pub const IR5: usize = 4;
pub const AL1: usize = 5;
pub const AL2: usize = 6;
pub const FS: usize = 7;
pub const SI: usize = 8;

/// IR1..IR5, AL1, AL2, FS, SI.
pub type Readings = [f64; READINGS];

/// Sensor geometry, derived once from the config.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensors {
    /// Unit vectors of the IR and light directions relative to the heading.
    ir_offsets: [Vec2; 5],
    light_offsets: [Vec2; 2],
    ir_range: f64,
    light_range: f64,
    ir_noise: f64,
    light_noise: f64,
    noisy: bool,
}

impl Sensors {
    pub fn new(c: &Config) -> Self {
        Self {
            ir_offsets: c.sensors.ir_angles_deg.map(|a| Vec2::from_angle(a.to_radians())),
            light_offsets: c.sensors.light_angles_deg.map(|a| Vec2::from_angle(a.to_radians())),
            ir_range: c.sensors.ir_range,
            light_range: c.sensors.light_range,
            ir_noise: c.noise.ir,
            light_noise: c.noise.light,
            noisy: c.noise.enabled,
        }
    }

    /// A zero reading stays zero under multiplicative noise, so it draws nothing.
    fn noisy(&self, value: f64, amplitude: f64, rng: &mut Stream) -> f64 {
        if self.noisy && value != 0.0 {
            (value * rng.noise_factor(amplitude)).clamp(0.0, 1.0)
        } else {
            value
        }
    }

    /// Robot `i`'s readings in the world as it is now.
    pub fn read(&self, world: &World, i: usize, rng: &mut Stream) -> Readings {
        let pose = world.poses[i];
        let origin = pose.position;
        let mut out = [0.0; READINGS];
        // a ray reads 0 beyond `reach` from the centre, so only obstacles within it are cast at
        let reach = world.radius + self.ir_range;
        let arena = &world.arena;
        let near_wall = arena.wall_clearance(origin) < reach;
        let axis = world.door_axis();
        let half_thickness = world.door.half_thickness;
        let door_reach = reach + half_thickness;
        let near_door = axis.distance_sq(origin) < door_reach * door_reach;
        let other = world.poses[1 - i].position;
        let other_reach = reach + world.radius;
        let near_other = (other - origin).norm_sq() < other_reach * other_reach;
        for (k, offset) in self.ir_offsets.iter().enumerate() {
            let dir = pose.dir().rotated(*offset);
            let mut t = reach;
            if near_wall {
                t = t.min(ray_inner_box(origin, dir, arena.half_width, arena.half_length));
            }
            if near_door {
                if let Some(hit) = ray_centred_box(origin, dir, axis.dir, axis.half_length, half_thickness) {
                    t = t.min(hit);
                }
            }
            if near_other {
                if let Some(hit) = ray_circle(origin, dir, other, world.radius) {
                    t = t.min(hit);
                }
            }
            let value = if t >= reach { 0.0 } else { (1.0 - (t - world.radius) / self.ir_range).clamp(0.0, 1.0) };
            out[IR1 + k] = self.noisy(value, self.ir_noise, rng);
        }
        let lit = world.phase.lights();
        let mut light_sum = [0.0; 2];
        for (l, &light) in world.arena.lights.iter().enumerate() {
            if !lit[l] || !world.arena.light_visible(l, origin) {
                continue;
            }
            let to_light = light - origin;
            let dist = to_light.norm();
            let strength = (1.0 - dist / self.light_range).max(0.0);
            if strength == 0.0 {
                continue;
            }
            let towards = if dist > 0.0 { to_light * (1.0 / dist) } else { pose.dir() };
            for (k, offset) in self.light_offsets.iter().enumerate() {
                let cos = pose.dir().rotated(*offset).dot(towards);
                light_sum[k] += strength * cos.max(0.0);
            }
        }
        for k in 0..2 {
            out[AL1 + k] = self.noisy(light_sum[k].clamp(0.0, 1.0), self.light_noise, rng);
        }
        out[FS] = world.arena.floor(world.environment, origin);
        out[SI] = if world.heard() { 1.0 } else { 0.0 };
        out
    }
}
