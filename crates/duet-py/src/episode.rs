//! The task as an environment: one episode (`Episode`, behind the PettingZoo env), many worlds
//! stepped in one call (`VectorEnv`), and the reference controller as a policy.

use std::borrow::Cow;
use std::sync::Arc;

use duet_core::controller::{Action, Controller, ScriptedController, ScriptedParams};
use duet_core::drive::episode::{
    decode_action, episode_key, Autoreset, Batch, Episode, EpisodeInfo, Plan, SlotReport,
    ACTION_SIZE, CHUNK,
};
use duet_core::drive::scripted::fitted;
use duet_core::engine::evaluate_group;
use duet_core::rng::StreamKey;
use duet_core::sim::{Environment, READINGS};
use duet_core::{Config, Error};
use numpy::{
    PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray2, PyReadonlyArray3,
    PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::IntoPyResult;
use crate::evolution::{evaluation_columns, pool};
use crate::simulation::{parse_config, state_dict};

/// The plan of an episode: the named environments in order, or `trials` random ones.
fn plan(environments: Option<Vec<String>>, trials: u32) -> Result<Plan, Error> {
    match environments {
        Some(names) => {
            let order: Result<Vec<Environment>, Error> =
                names.iter().map(|n| Environment::parse(n)).collect();
            Plan::Order(order?).checked()
        }
        None => Plan::Random(trials).checked(),
    }
}

/// Index of an environment in `Environment::ALL` (the order of `ad.ENVIRONMENTS`).
fn environment_code(e: Environment) -> i8 {
    Environment::ALL.iter().position(|&x| x == e).unwrap_or(0) as i8
}

/// Index of an outcome in `Outcome::ALL` (the order of `ad.OUTCOMES`), -1 while running.
fn outcome_code(info: &EpisodeInfo) -> i8 {
    info.outcome.map_or(-1, |o| {
        duet_core::task::Outcome::ALL
            .iter()
            .position(|&x| x == o)
            .unwrap_or(0) as i8
    })
}

/// Finite action rows (left, right, speaker, Sc) from a flat row-major run of numbers;
/// `prefix(i)` begins the name of an entry of pair i in a complaint.
fn decode_rows(flat: &[f64], prefix: impl Fn(usize) -> String) -> Result<Vec<[Action; 2]>, Error> {
    let mut out = Vec::with_capacity(flat.len() / (2 * ACTION_SIZE));
    for (i, pair) in flat.chunks_exact(2 * ACTION_SIZE).enumerate() {
        let mut actions = [decode_action([0.0; ACTION_SIZE]); 2];
        for (r, row) in pair.chunks_exact(ACTION_SIZE).enumerate() {
            if let Some(k) = row.iter().position(|x| !x.is_finite()) {
                return Err(Error::invalid(
                    format!("{}{r}, {k}]", prefix(i)),
                    row[k],
                    "a finite number",
                ));
            }
            actions[r] = decode_action(row.try_into().expect("rows of four"));
        }
        out.push(actions);
    }
    Ok(out)
}

fn info_dict<'py>(py: Python<'py>, info: &EpisodeInfo) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("outcome", info.outcome.map(|o| o.name()))?;
    d.set_item("environment", info.environment.name())?;
    d.set_item("phase", info.phase.number())?;
    d.set_item("door_angle", info.door_angle)?;
    d.set_item("trial", info.trial)?;
    d.set_item("cycle", info.cycle)?;
    Ok(d)
}

fn readings_array<'py>(
    py: Python<'py>,
    readings: &[[f64; READINGS]; 2],
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    PyArray1::from_iter(py, readings.iter().flatten().copied()).reshape([2, READINGS])
}

/// One episode of the task, stepped with both robots' actions at once.
#[pyclass(module = "acoustic_duet._core", name = "Episode")]
pub struct PyEpisode {
    config: Config,
    plan: Plan,
    episode: Episode,
}

#[pymethods]
impl PyEpisode {
    #[new]
    #[pyo3(signature = (config_json, environments, trials))]
    fn new(
        config_json: Option<&str>,
        environments: Option<Vec<String>>,
        trials: u32,
    ) -> PyResult<Self> {
        let config = parse_config(config_json).py()?;
        let plan = plan(environments, trials).py()?;
        let episode = Episode::new(&config, episode_key(0, 0), &plan);
        Ok(Self {
            config,
            plan,
            episode,
        })
    }

    /// Starts episode `episode` of `seed`.
    fn reset(&mut self, seed: u64, episode: u64) {
        self.episode = Episode::new(&self.config, episode_key(seed, episode), &self.plan);
    }

    fn observe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        readings_array(py, self.episode.readings())
    }

    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        info_dict(py, &self.episode.info())
    }

    /// The world and the trial as a dict (poses, door angle, lights, speakers, ...).
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        state_dict(py, self.episode.single())
    }

    /// The environments of the episode's trials.
    fn environments(&self) -> Vec<&'static str> {
        self.episode
            .environments()
            .iter()
            .map(|e| e.name())
            .collect()
    }

    /// One cycle with `actions` (2, 4): returns (readings, reward, terminated, truncated, info).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f64>>,
        f64,
        bool,
        bool,
        Bound<'py, PyDict>,
    )> {
        let shape = actions.shape();
        if shape != [2, ACTION_SIZE] {
            return Err(Error::invalid(
                "actions",
                format!("an array of shape {shape:?}"),
                "shape (2, 4): left wheel, right wheel (cm/s), speaker, Sc per robot",
            ))
            .py();
        }
        let flat: Vec<f64> = actions.as_array().iter().copied().collect();
        let pair = decode_rows(&flat, |_| "actions[".to_string()).py()?[0];
        let report = self.episode.step(&pair).py()?;
        let info = info_dict(py, &report.info)?;
        if let Some(t) = report.trial_end {
            info.set_item("score", t.score.f)?;
        }
        Ok((
            readings_array(py, self.episode.readings())?,
            report.reward,
            report.terminated(),
            report.truncated(),
            info,
        ))
    }
}

/// Columns of the infos of many worlds: codes into `ad.OUTCOMES` (-1 running) and
/// `ad.ENVIRONMENTS`, phase, door angle, trial and cycle.
fn info_columns<'py>(py: Python<'py>, infos: &[EpisodeInfo]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item(
        "outcome",
        PyArray1::from_iter(py, infos.iter().map(outcome_code)),
    )?;
    d.set_item(
        "environment",
        PyArray1::from_iter(py, infos.iter().map(|i| environment_code(i.environment))),
    )?;
    d.set_item(
        "phase",
        PyArray1::from_iter(py, infos.iter().map(|i| i.phase.number())),
    )?;
    d.set_item(
        "door_angle",
        PyArray1::from_iter(py, infos.iter().map(|i| i.door_angle)),
    )?;
    d.set_item(
        "trial",
        PyArray1::from_iter(py, infos.iter().map(|i| i.trial as i64)),
    )?;
    d.set_item(
        "cycle",
        PyArray1::from_iter(py, infos.iter().map(|i| i.cycle as i64)),
    )?;
    Ok(d)
}

fn observations<'py>(
    py: Python<'py>,
    readings: impl Iterator<Item = [[f64; READINGS]; 2]>,
    worlds: usize,
) -> PyResult<Bound<'py, PyArray3<f64>>> {
    let mut flat = Vec::with_capacity(worlds * 2 * READINGS);
    readings.for_each(|[a, b]| {
        flat.extend_from_slice(&a);
        flat.extend_from_slice(&b);
    });
    PyArray1::from_vec(py, flat).reshape([worlds, 2, READINGS])
}

/// Many independent worlds, stepped in one call in parallel with the GIL released.
#[pyclass(module = "acoustic_duet._core", name = "VectorEnv")]
pub struct PyVectorEnv {
    batch: Batch,
    pool: Arc<rayon::ThreadPool>,
}

impl PyVectorEnv {
    fn infos<'py>(&self, py: Python<'py>, reports: &[SlotReport]) -> PyResult<Bound<'py, PyDict>> {
        let infos: Vec<EpisodeInfo> = reports.iter().map(|r| r.info).collect();
        let d = info_columns(py, &infos)?;
        let n = self.batch.len();
        d.set_item(
            "episode",
            PyArray1::from_iter(py, (0..n).map(|i| self.batch.key_of(i).1 as i64)),
        )?;
        // as in Gymnasium, only when an episode has ended; worlds whose episode did not end
        // hold their current values there, masked out
        if reports.iter().any(|r| r.ended.is_some()) {
            let mask: Vec<bool> = reports.iter().map(|r| r.ended.is_some()).collect();
            let last = observations(
                py,
                reports
                    .iter()
                    .map(|r| r.ended.map_or(r.readings, |e| e.readings)),
                n,
            )?;
            let last_infos: Vec<EpisodeInfo> = reports
                .iter()
                .map(|r| r.ended.map_or(r.info, |e| e.info))
                .collect();
            let final_info = info_columns(py, &last_infos)?;
            final_info.set_item(
                "return",
                PyArray1::from_iter(
                    py,
                    reports
                        .iter()
                        .map(|r| r.ended.map_or(0.0, |e| e.total_reward)),
                ),
            )?;
            d.set_item("final_obs", last)?;
            d.set_item("_final_obs", PyArray1::from_vec(py, mask.clone()))?;
            d.set_item("final_info", final_info)?;
            d.set_item("_final_info", PyArray1::from_vec(py, mask))?;
        }
        Ok(d)
    }
}

#[pymethods]
impl PyVectorEnv {
    #[new]
    #[pyo3(signature = (seeds, config_json, environments, trials, autoreset_mode, threads))]
    fn new(
        seeds: Vec<u64>,
        config_json: Option<&str>,
        environments: Option<Vec<String>>,
        trials: u32,
        autoreset_mode: &str,
        threads: usize,
    ) -> PyResult<Self> {
        let config = parse_config(config_json).py()?;
        let plan = plan(environments, trials).py()?;
        let autoreset = Autoreset::parse(autoreset_mode).py()?;
        if seeds.is_empty() {
            return Err(Error::invalid("num_envs", 0, "an integer >= 1")).py();
        }
        Ok(Self {
            batch: Batch::new(config, plan, autoreset, &seeds),
            pool: pool(threads)?,
        })
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.batch.len()
    }

    #[getter]
    fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    /// Each world's (seed, episode).
    fn keys(&self) -> Vec<(u64, u64)> {
        (0..self.batch.len())
            .map(|i| self.batch.key_of(i))
            .collect()
    }

    /// World `i`'s state as a dict, as `Episode.state`.
    fn state<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyDict>> {
        if i >= self.batch.len() {
            return Err(Error::invalid(
                "world",
                i,
                &format!("an index below {}", self.batch.len()),
            ))
            .py();
        }
        state_dict(py, self.batch.episode(i).single())
    }

    /// Every world to episode 0 of its seed in `seeds`, or (None) to its next episode; returns
    /// (observations (N, 2, 9), infos).
    #[pyo3(signature = (seeds=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seeds: Option<Vec<u64>>,
    ) -> PyResult<(Bound<'py, PyArray3<f64>>, Bound<'py, PyDict>)> {
        let reports = self.batch.reset(seeds.as_deref()).py()?.to_vec();
        let obs = observations(py, reports.iter().map(|r| r.readings), reports.len())?;
        let infos = self.infos(py, &reports)?;
        Ok((obs, infos))
    }

    /// One cycle of every world with `actions` (N, 2, 4); returns (observations, rewards,
    /// terminated, truncated, infos).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray3<'py, f64>,
    ) -> PyResult<(
        Bound<'py, PyArray3<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyDict>,
    )> {
        let n = self.batch.len();
        let shape = actions.shape();
        if shape != [n, 2, ACTION_SIZE] {
            return Err(Error::invalid(
                "actions",
                format!("an array of shape {shape:?}"),
                &format!("shape ({n}, 2, 4): per world and robot left wheel, right wheel (cm/s), speaker, Sc"),
            ))
            .py();
        }
        let flat: Cow<[f64]> = match actions.as_slice() {
            Ok(s) => Cow::Borrowed(s),
            Err(_) => Cow::Owned(actions.as_array().iter().copied().collect()),
        };
        let rows = decode_rows(&flat, |i| format!("actions[{i}, ")).py()?;
        let Self { batch, pool } = self;
        py.detach(|| {
            // handing a small batch to the pool costs more than stepping it here
            if n <= CHUNK {
                batch.step(&rows).map(|_| ())
            } else {
                pool.install(|| batch.step(&rows).map(|_| ()))
            }
        })
        .py()?;
        let reports = self.batch.reports();
        let obs = observations(py, reports.iter().map(|r| r.readings), n)?;
        let rewards = PyArray1::from_iter(py, reports.iter().map(|r| r.reward));
        let terminated = PyArray1::from_iter(py, reports.iter().map(|r| r.terminated));
        let truncated = PyArray1::from_iter(py, reports.iter().map(|r| r.truncated));
        let infos = self.infos(py, reports)?;
        Ok((obs, rewards, terminated, truncated, infos))
    }
}

/// Two reference controllers, one per robot, fitted to a config.
#[pyclass(module = "acoustic_duet._core", name = "ScriptedPair")]
pub struct PyScriptedPair {
    robots: [ScriptedController; 2],
    max_wheel_speed: f64,
}

fn scripted_robots(config: &Config) -> [ScriptedController; 2] {
    let robot = ScriptedController::new(fitted(config, ScriptedParams::default()));
    [robot.clone(), robot]
}

#[pymethods]
impl PyScriptedPair {
    #[new]
    #[pyo3(signature = (config_json=None))]
    fn new(config_json: Option<&str>) -> PyResult<Self> {
        let config = parse_config(config_json).py()?;
        Ok(Self {
            robots: scripted_robots(&config),
            max_wheel_speed: config.robot.max_wheel_speed,
        })
    }

    fn reset(&mut self) {
        self.robots.iter_mut().for_each(|r| r.reset());
    }

    /// Both robots' actions (2, 4) for their readings (2, 9).
    fn act<'py>(
        &mut self,
        py: Python<'py>,
        readings: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let shape = readings.shape();
        if shape != [2, READINGS] {
            return Err(Error::invalid(
                "observations",
                format!("an array of shape {shape:?}"),
                "shape (2, 9): IR1..IR5, AL1, AL2, FS, SI per robot",
            ))
            .py();
        }
        let view = readings.as_array();
        let mut r = [[0.0; READINGS]; 2];
        for (i, row) in r.iter_mut().enumerate() {
            for (k, x) in row.iter_mut().enumerate() {
                *x = view[[i, k]];
                if !x.is_finite() {
                    return Err(Error::invalid(
                        format!("observations[{i}, {k}]"),
                        *x,
                        "a finite number",
                    ))
                    .py();
                }
            }
        }
        let actions = ScriptedController::act_both(&mut self.robots, &r, None);
        // clipped as the world clips them, so that the actions lie in the action space
        let max = self.max_wheel_speed;
        let flat = actions.iter().flat_map(|a| {
            [
                a.wheels[0].clamp(-max, max),
                a.wheels[1].clamp(-max, max),
                a.speaker as u8 as f64,
                a.sc as u8 as f64,
            ]
        });
        PyArray1::from_iter(py, flat).reshape([2, ACTION_SIZE])
    }
}

/// The evaluation of two reference controllers through `order`, keyed (seed, generation,
/// genotype): the columns of `evaluate`.
#[pyfunction]
#[pyo3(signature = (order, seed, generation, genotype, config_json=None))]
pub fn scripted_evaluation<'py>(
    py: Python<'py>,
    order: Vec<String>,
    seed: u64,
    generation: u64,
    genotype: u64,
    config_json: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let config = parse_config(config_json).py()?;
    let order = match plan(Some(order), 0).py()? {
        Plan::Order(order) => order,
        Plan::Random(_) => unreachable!("an order was given"),
    };
    let key = StreamKey::new(seed, generation, genotype, 0);
    let evaluation =
        py.detach(|| evaluate_group(&config, &mut scripted_robots(&config), key, &order, None));
    evaluation_columns(py, &[evaluation], &[genotype])
}
