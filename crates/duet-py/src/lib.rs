//! PyO3 glue for duet-core: conversions, errors and releasing the GIL. No simulation logic.

mod episode;
mod errors;
mod evolution;
mod simulation;
mod trace;

use duet_core::controller::{ScriptedParams, Strategy};
use duet_core::drive::scripted::{scripted_evaluations, scripted_run};
use duet_core::{Config, Error};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::IntoPyResult;

/// "avx512", "avx2" or "baseline": the compiled copy of the evaluation loop this process runs.
#[pyfunction]
fn vector_path() -> &'static str {
    duet_core::cpu::vector_path().name()
}

/// What is wrong with the DUET_SIMD setting, if anything.
#[pyfunction]
fn simd_setting_problem() -> Option<String> {
    duet_core::cpu::requested_path().err()
}

/// The paper preset as JSON.
#[pyfunction]
fn default_config_json() -> String {
    Config::default().to_json()
}

/// Parses and validates a configuration; returns it resolved (every field present) as JSON.
#[pyfunction]
fn resolve_config_json(text: &str) -> PyResult<String> {
    Ok(Config::from_json(text).py()?.to_json())
}

/// The first generation of a run that can give its champion: the first after the oracle's stage
/// and handover (0 for a run with neither).
#[pyfunction]
fn first_champion_generation(config_json: &str) -> PyResult<u64> {
    Ok(Config::from_json(config_json)
        .py()?
        .controller
        .first_champion_generation())
}

/// Every configuration field: (section, name, unit, origin, doc).
#[pyfunction]
fn config_schema() -> Vec<(
    &'static str,
    &'static str,
    &'static str,
    &'static str,
    &'static str,
)> {
    Config::schema()
        .into_iter()
        .map(|f| (f.section, f.name, f.unit, f.origin, f.doc))
        .collect()
}

/// Runs the reference controller: `trials` trials per environment. Returns columns
/// environment, trial, outcome, cycles.
#[pyfunction]
#[pyo3(signature = (trials, seed, config_json=None))]
fn run_scripted<'py>(
    py: Python<'py>,
    trials: u32,
    seed: u64,
    config_json: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let config = simulation::parse_config(config_json).py()?;
    let results = py.detach(|| scripted_run(&config, seed, trials));
    let d = PyDict::new(py);
    d.set_item(
        "environment",
        results
            .iter()
            .map(|r| r.environment.name())
            .collect::<Vec<_>>(),
    )?;
    d.set_item(
        "trial",
        (0..results.len())
            .map(|k| k as u32 % trials.max(1))
            .collect::<Vec<_>>(),
    )?;
    d.set_item(
        "outcome",
        results.iter().map(|r| r.outcome.name()).collect::<Vec<_>>(),
    )?;
    d.set_item(
        "cycles",
        results.iter().map(|r| r.cycles).collect::<Vec<_>>(),
    )?;
    Ok(d)
}

/// The names of the reference controller's strategies, for [`scripted_strategy_evaluations`].
#[pyfunction]
fn scripted_strategies() -> Vec<String> {
    Strategy::catalogue()
        .into_iter()
        .map(|(name, _)| name)
        .collect()
}

/// `evaluations` paper-protocol evaluations (8 trials each) of two reference controllers
/// following `strategy`; the columns of `evaluate`, with evaluation k as genotype k.
#[pyfunction]
#[pyo3(signature = (strategy, evaluations, seed, config_json=None))]
fn scripted_strategy_evaluations<'py>(
    py: Python<'py>,
    strategy: &str,
    evaluations: u32,
    seed: u64,
    config_json: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let config = simulation::parse_config(config_json).py()?;
    let catalogue = Strategy::catalogue();
    let Some(&(_, strategy)) = catalogue.iter().find(|(name, _)| name == strategy) else {
        let names: Vec<&str> = catalogue.iter().map(|(n, _)| n.as_str()).collect();
        return Err(Error::invalid(
            "strategy",
            strategy,
            &format!("one of {}", names.join(", ")),
        ))
        .py();
    };
    let params = ScriptedParams {
        strategy,
        told_of_new_trials: true,
        ..ScriptedParams::default()
    };
    let results = py.detach(|| scripted_evaluations(&config, params, seed, evaluations));
    let indices: Vec<u64> = (0..results.len() as u64).collect();
    evolution::evaluation_columns(py, &results, &indices)
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("GENOTYPE_LENGTH", duet_core::controller::GENOTYPE_LENGTH)?;
    m.add_class::<simulation::PySimulation>()?;
    m.add_class::<evolution::PyEvolution>()?;
    m.add_class::<episode::PyEpisode>()?;
    m.add_class::<episode::PyVectorEnv>()?;
    m.add_class::<episode::PyScriptedPair>()?;
    m.add_function(wrap_pyfunction!(episode::scripted_evaluation, m)?)?;
    m.add(
        "EPISODE_GENERATION",
        duet_core::drive::episode::EPISODE_GENERATION,
    )?;
    m.add_function(wrap_pyfunction!(evolution::decode, m)?)?;
    m.add_function(wrap_pyfunction!(evolution::evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(evolution::trial_order, m)?)?;
    m.add_function(wrap_pyfunction!(evolution::post_evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(evolution::trace_sequence, m)?)?;
    m.add_function(wrap_pyfunction!(default_config_json, m)?)?;
    m.add_function(wrap_pyfunction!(vector_path, m)?)?;
    m.add_function(wrap_pyfunction!(simd_setting_problem, m)?)?;
    m.add_function(wrap_pyfunction!(resolve_config_json, m)?)?;
    m.add_function(wrap_pyfunction!(first_champion_generation, m)?)?;
    m.add_function(wrap_pyfunction!(config_schema, m)?)?;
    m.add_function(wrap_pyfunction!(run_scripted, m)?)?;
    m.add_function(wrap_pyfunction!(scripted_strategies, m)?)?;
    m.add_function(wrap_pyfunction!(scripted_strategy_evaluations, m)?)?;
    Ok(())
}
