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
    ir_offsets: [f64; 5],
    light_offsets: [f64; 2],
    ir_range: f64,
    light_range: f64,
    ir_noise: f64,
    light_noise: f64,
    noisy: bool,
}

impl Sensors {
    pub fn new(c: &Config) -> Self {
        Self {
            ir_offsets: c.sensors.ir_angles_deg.map(f64::to_radians),
            light_offsets: c.sensors.light_angles_deg.map(f64::to_radians),
            ir_range: c.sensors.ir_range,
            light_range: c.sensors.light_range,
            ir_noise: c.noise.ir,
            light_noise: c.noise.light,
            noisy: c.noise.enabled,
        }
    }

    fn noisy(&self, value: f64, amplitude: f64, rng: &mut Stream) -> f64 {
        if self.noisy {
            (value * rng.noise_factor(amplitude)).clamp(0.0, 1.0)
        } else {
            value
        }
    }

    /// Distance (cm) from robot `i`'s centre along `dir` to the first wall, door or robot.
    fn ray_length(&self, world: &World, i: usize, dir: Vec2) -> f64 {
        let origin = world.poses[i].position;
        let arena = &world.arena;
        let mut t = ray_inner_box(origin, dir, arena.half_width, arena.half_length);
        let axis = world.door.axis(world.door_angle);
        if let Some(hit) = ray_centred_box(origin, dir, axis.dir, axis.half_length, world.door.half_thickness) {
            t = t.min(hit);
        }
        let other = world.poses[1 - i].position;
        if let Some(hit) = ray_circle(origin, dir, other, world.radius) {
            t = t.min(hit);
        }
        t
    }

    /// Robot `i`'s readings in the world as it is now.
    pub fn read(&self, world: &World, i: usize, rng: &mut Stream) -> Readings {
        let pose = world.poses[i];
        let mut out = [0.0; READINGS];
        for (k, offset) in self.ir_offsets.iter().enumerate() {
            let gap = self.ray_length(world, i, Vec2::from_angle(pose.heading + offset)) - world.radius;
            let value = (1.0 - gap / self.ir_range).clamp(0.0, 1.0);
            out[IR1 + k] = self.noisy(value, self.ir_noise, rng);
        }
        let lit = world.phase.lights();
        for (k, offset) in self.light_offsets.iter().enumerate() {
            let axis = Vec2::from_angle(pose.heading + offset);
            let mut value = 0.0;
            for (l, &light) in world.arena.lights.iter().enumerate() {
                if !lit[l] || !world.arena.light_visible(l, pose.position) {
                    continue;
                }
                let to_light = light - pose.position;
                let dist = to_light.norm();
                let cos = if dist > 0.0 { axis.dot(to_light) / dist } else { 1.0 };
                value += (1.0 - dist / self.light_range).max(0.0) * cos.max(0.0);
            }
            out[AL1 + k] = self.noisy(value.clamp(0.0, 1.0), self.light_noise, rng);
        }
        out[FS] = world.arena.floor(world.environment, pose.position);
        out[SI] = if world.heard() { 1.0 } else { 0.0 };
        out
    }
}
