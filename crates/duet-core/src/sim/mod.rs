//! The world's constants: arena, lights, floor, door, robots and sensors. Knows nothing of
//! networks, trials or evolution; the world moves in [`crate::engine`].

pub mod arena;
pub mod door;
pub mod robot;
pub mod sensors;

pub use arena::{Arena, Colour, Environment, Phase, Rotation, Side};
pub use door::Door;
pub use robot::{Pose, Wheels};
pub use sensors::{Readings, READINGS};
