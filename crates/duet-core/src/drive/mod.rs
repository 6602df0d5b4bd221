//! Runs stepped one cycle at a time on the engine's width-1 stepper ([`crate::engine::Single`]):
//! episodes driven by actions from outside (the environments' core), and the reference
//! controller's trials and evaluations.

pub mod episode;
pub mod scripted;
