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
//! - [`engine`]: evaluations of genotypes in lock-step, one per vector lane, with the bits of
//!   the scalar loop in [`task`] at every width: a population, or a post-evaluation.
//! - [`rng`]: xoshiro256++ streams keyed by (seed, generation, genotype, trial).
//! - [`geometry`]: vectors, segments and ray casts.
//! - [`sim`]: the world (arena, lights, floor, door, robots, sensors); knows nothing of brains.
//! - [`controller`]: brains that map one robot's readings to wheels and speaker.
//! - [`task`]: the protocol: trial rules, sequences with placement rules, fitness, the scalar
//!   evaluation loop of any controller, traces, episodes, and the reference controller's runner.
//! - [`drive`]: episodes stepped from outside and the reference controller's runs, on the
//!   engine's width-1 stepper.
//! - [`ga`]: selection, crossover and mutation; sees only genotypes and fitness numbers.
//! - [`evolution`]: a run: evaluate, record statistics, breed; resumable from any generation.
//!
//! Data flows one way: a validated `Config` builds a `Sequence` (world + trial rules); each
//! cycle the caller senses, decides and steps; the step itself never fails.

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
