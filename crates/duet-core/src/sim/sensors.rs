//! The nine sensor readings of a robot (MODEL 3.3-3.4): five IR rays, two ambient-light
//! sensors, the floor sensor and the microphone.

use crate::config::Config;
use crate::geometry::{box_hit_in_frame, ray_circle_from, Vec2};
use crate::lanes::{F64x2, Lane};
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
    /// Unit vectors of the IR directions relative to the heading, as pairs of lanes of x and of
    /// y components (the last pair padded with the fifth), and of the light sensors'.
    ir_offset_pairs: [[[f64; 2]; 2]; 3],
    light_offsets: [Vec2; 2],
    ir_range: f64,
    light_range: f64,
    ir_noise: f64,
    light_noise: f64,
    noisy: bool,
    hear_own_voice: bool,
}

impl Sensors {
    pub fn new(c: &Config) -> Self {
        Self {
            ir_offset_pairs: {
                let o = c
                    .sensors
                    .ir_angles_deg
                    .map(|a| Vec2::from_angle(a.to_radians()));
                let at = |k: usize| o[k.min(4)];
                [0, 2, 4].map(|k| [[at(k).x, at(k + 1).x], [at(k).y, at(k + 1).y]])
            },
            light_offsets: c
                .sensors
                .light_angles_deg
                .map(|a| Vec2::from_angle(a.to_radians())),
            ir_range: c.sensors.ir_range,
            light_range: c.sensors.light_range,
            ir_noise: c.noise.ir,
            light_noise: c.noise.light,
            noisy: c.noise.enabled,
            hear_own_voice: c.sensors.hear_own_voice,
        }
    }

    /// A zero reading stays zero under multiplicative noise, so it draws nothing.
    #[inline]
    fn noisy(&self, value: f64, amplitude: f64, rng: &mut Stream) -> f64 {
        if self.noisy && value != 0.0 {
            unit_clamp(value * rng.noise_factor(amplitude))
        } else {
            value
        }
    }

    /// The five IR directions for heading `h`: `h.rotated(offset)` of each, two at a time.
    #[inline(always)]
    fn ray_directions(&self, h: Vec2) -> [Vec2; 5] {
        let (hx, hy) = (F64x2::splat(h.x), F64x2::splat(h.y));
        let mut out = [Vec2::default(); 6];
        for (pair, [ox, oy]) in out.chunks_exact_mut(2).zip(self.ir_offset_pairs) {
            let (ox, oy) = (F64x2::new(ox), F64x2::new(oy));
            let x = (hx * ox - hy * oy).lanes();
            let y = (hx * oy + hy * ox).lanes();
            pair[0] = Vec2::new(x[0], y[0]);
            pair[1] = Vec2::new(x[1], y[1]);
        }
        [out[0], out[1], out[2], out[3], out[4]]
    }

    /// Robot `i`'s readings in the world as it is now.
    pub fn read(&self, world: &World, i: usize, rng: &mut Stream) -> Readings {
        let pose = world.poses[i];
        let origin = pose.position;
        let mut out = [0.0; READINGS];
        // a ray reads 0 beyond `reach` from the centre, so only obstacles within it are cast at;
        // skipping one leaves t = reach, which is what min(reach, its hit) would have given
        let reach = world.radius + self.ir_range;
        let arena = &world.arena;
        let near_east = arena.half_width - origin.x < reach;
        let near_west = arena.half_width + origin.x < reach;
        let near_north = arena.half_length - origin.y < reach;
        let near_south = arena.half_length + origin.y < reach;
        // `|` rather than `||`: four comparisons are cheaper than the branches between them
        let near_wall = near_east | near_west | near_north | near_south;
        let axis = world.door_axis();
        let normal = axis.dir.perp();
        let half_thickness = world.door.half_thickness;
        let door_reach = reach + half_thickness;
        // the box around the door's capsule of reach: cheaper than the capsule and still safe
        let door_o = [origin.dot(axis.dir), origin.dot(normal)];
        let near_door =
            door_o[1].abs() < door_reach && door_o[0].abs() < axis.half_length + door_reach;
        let door_half = [axis.half_length, half_thickness];
        let other = world.poses[1 - i].position;
        let other_reach = reach + world.radius;
        let oc = origin - other;
        let oc_sq = oc.norm_sq();
        let near_other = oc_sq < other_reach * other_reach;
        let circle_c = oc_sq - world.radius * world.radius;
        if near_wall | near_door | near_other {
            // obstacle by obstacle, each over all five rays: only the near ones are visited
            let dirs = self.ray_directions(pose.dir());
            let mut t = [reach; 5];
            if near_wall {
                for (t, dir) in t.iter_mut().zip(&dirs) {
                    // the wall a ray heads for is the only one it can meet
                    let tx = if dir.x > 1e-12 {
                        if near_east {
                            (arena.half_width - origin.x) / dir.x
                        } else {
                            reach
                        }
                    } else if dir.x < -1e-12 {
                        if near_west {
                            (-arena.half_width - origin.x) / dir.x
                        } else {
                            reach
                        }
                    } else {
                        reach
                    };
                    let ty = if dir.y > 1e-12 {
                        if near_north {
                            (arena.half_length - origin.y) / dir.y
                        } else {
                            reach
                        }
                    } else if dir.y < -1e-12 {
                        if near_south {
                            (-arena.half_length - origin.y) / dir.y
                        } else {
                            reach
                        }
                    } else {
                        reach
                    };
                    *t = min_non_negative(min_non_negative(*t, tx), ty);
                }
            }
            if near_door {
                let framed = in_frame(&dirs, axis.dir, normal);
                for (t, d) in t.iter_mut().zip(framed) {
                    if let Some(hit) = box_hit_in_frame(door_o, d, door_half, *t) {
                        *t = hit;
                    }
                }
            }
            if near_other {
                for (t, dir) in t.iter_mut().zip(&dirs) {
                    if let Some(hit) = ray_circle_from(oc, circle_c, *dir) {
                        if hit < *t {
                            *t = hit;
                        }
                    }
                }
            }
            for (k, &t) in t.iter().enumerate() {
                if t < reach {
                    let value = unit_clamp(1.0 - (t - world.radius) / self.ir_range);
                    out[IR1 + k] = self.noisy(value, self.ir_noise, rng);
                }
            }
        }
        let lit = world.phase.lights();
        let mut light_sum = [0.0; 2];
        for (l, &light) in world.arena.lights.iter().enumerate() {
            if !lit[l] || !world.arena.light_visible(l, origin) {
                continue;
            }
            let to_light = light - origin;
            let dist = to_light.norm();
            let strength = 1.0 - dist / self.light_range;
            if !(strength > 0.0) {
                continue;
            }
            let towards = if dist > 0.0 {
                to_light * (1.0 / dist)
            } else {
                pose.dir()
            };
            for (k, offset) in self.light_offsets.iter().enumerate() {
                let cos = pose.dir().rotated(*offset).dot(towards);
                // adding strength * 0 would change nothing
                if cos > 0.0 {
                    light_sum[k] += strength * cos;
                }
            }
        }
        for k in 0..2 {
            // the sum of non-negative terms needs only the upper bound
            let value = if light_sum[k] > 1.0 {
                1.0
            } else {
                light_sum[k]
            };
            out[AL1 + k] = self.noisy(value, self.light_noise, rng);
        }
        out[FS] = world.arena.floor(world.environment, origin);
        out[SI] = if world.heard(i, self.hear_own_voice) {
            1.0
        } else {
            0.0
        };
        out
    }
}

/// Each direction's components along `axis` and `normal` (`dir.dot(axis)`, `dir.dot(normal)`),
/// two directions at a time.
#[inline(always)]
fn in_frame(dirs: &[Vec2; 5], axis: Vec2, normal: Vec2) -> [[f64; 2]; 5] {
    let mut out = [[0.0; 2]; 6];
    let at = |k: usize| dirs[k.min(4)];
    for (p, pair) in out.chunks_exact_mut(2).enumerate() {
        let (a, b) = (at(2 * p), at(2 * p + 1));
        let (x, y) = (F64x2::new([a.x, b.x]), F64x2::new([a.y, b.y]));
        let along = (x * F64x2::splat(axis.x) + y * F64x2::splat(axis.y)).lanes();
        let across = (x * F64x2::splat(normal.x) + y * F64x2::splat(normal.y)).lanes();
        pair[0] = [along[0], across[0]];
        pair[1] = [along[1], across[1]];
    }
    [out[0], out[1], out[2], out[3], out[4]]
}

/// `x` clamped to [0, 1]; plain comparisons, as the readings are finite.
#[inline]
fn unit_clamp(x: f64) -> f64 {
    if x < 0.0 {
        0.0
    } else if x > 1.0 {
        1.0
    } else {
        x
    }
}

/// min(t, max(wall, 0)): a wall hit behind the origin counts as touching.
#[inline]
fn min_non_negative(t: f64, wall: f64) -> f64 {
    let wall = if wall > 0.0 { wall } else { 0.0 };
    if wall < t {
        wall
    } else {
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lane_ray_directions_and_door_frame_give_the_bits_of_the_plain_forms() {
        let c = Config::default();
        let sensors = Sensors::new(&c);
        let offsets = c
            .sensors
            .ir_angles_deg
            .map(|a| Vec2::from_angle(a.to_radians()));
        let (axis, normal) = (Vec2::from_angle(0.3), Vec2::from_angle(0.3).perp());
        let bits = |v: Vec2| (v.x.to_bits(), v.y.to_bits());
        for i in 0..20_000 {
            let h = Vec2::from_angle(i as f64 * 3.1e-4 - 3.1);
            let dirs = sensors.ray_directions(h);
            for (dir, offset) in dirs.iter().zip(offsets) {
                assert_eq!(bits(*dir), bits(h.rotated(offset)));
            }
            for (d, dir) in in_frame(&dirs, axis, normal).iter().zip(dirs) {
                assert_eq!(d[0].to_bits(), dir.dot(axis).to_bits());
                assert_eq!(d[1].to_bits(), dir.dot(normal).to_bits());
            }
        }
    }
}
