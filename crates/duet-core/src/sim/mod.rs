//! The world: arena, lights, floor, door, robots and sensors. Knows nothing of networks,
//! trials or evolution.

pub mod arena;
pub mod door;
pub mod robot;
pub mod sensors;
pub mod world;

pub use arena::{Arena, Colour, Environment, Phase, Rotation, Side};
pub use door::{Arm, Door};
pub use robot::Pose;
pub use sensors::{Readings, READINGS};
pub use world::{Wheels, World};
