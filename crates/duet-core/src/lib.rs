//! # duet-core
//!
//! The simulation core of acoustic-duet, a re-creation of Tuci & Ampatzis (2007), "Evolution
//! of Acoustic Communication Between Two Cooperating Robots". Pure Rust, no Python.
//!
//! Module map:
//! - [`config`]: the configuration tree; `Config::default()` is the paper preset, and every
//!   field documents its unit and whether the paper states it or we chose it.
//! - [`error`]: the one error type, raised only where input enters.
//! - [`cpu`]: which compiled copy of the engine this processor runs (same bits).
//! - [`engine`]: the model's cycle, in one place: evaluations of genotypes in lock-step, one
//!   per vector lane, with the same bits at every width; at width 1 ([`engine::Single`]) the
//!   stepper of everything else (episodes, the simulation, the reference controller, traces).
//! - [`rng`]: xoshiro256++ streams keyed by (seed, generation, genotype, trial).
//! - [`geometry`]: vectors, segments and ray casts.
//! - [`sim`]: the world (arena, lights, floor, door, robots, sensors); knows nothing of brains.
//! - [`controller`]: brains that map one robot's readings to wheels and speaker.
//! - [`task`]: the protocol's data: trial rules and outcomes, placement, the fitness's
//!   constants and final score, records, interventions, trial orders, traces.
//! - [`drive`]: episodes stepped from outside and the reference controller's runs, on the
//!   engine's width-1 stepper.
//! - [`ga`]: selection, crossover and mutation; sees only genotypes and fitness numbers.
//! - [`evolution`]: a run: evaluate, record statistics, breed; resumable from any generation.
//!
//! Data flows one way: a validated `Config` builds an engine (or a `Single`: world, trial rules
//! and fitness); each cycle senses, decides and steps; the step itself never fails.

pub mod config;
pub mod controller;
pub mod cpu;
pub mod drive;
pub mod engine;
pub mod error;
pub mod evolution;
mod exp;
pub mod ga;
pub mod geometry;
mod lanes;
pub mod rng;
pub mod sim;
pub mod task;
mod trig;

pub use config::Config;
pub use error::Error;
