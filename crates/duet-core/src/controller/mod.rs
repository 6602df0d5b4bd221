//! The brains: controllers map one robot's readings to its wheels and speaker. They know
//! nothing of the world's state.

pub mod scripted;

pub use scripted::{ScriptedController, ScriptedParams};
