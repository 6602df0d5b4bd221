//! `Simulation`: one pair of robots stepped from Python, cycle by cycle, with a recorded trace.

use duet_core::engine::Single;
use duet_core::rng::StreamKey;
use duet_core::sim::{Environment, Phase, Pose, READINGS};
use duet_core::task::Trace;
use duet_core::{Config, Error};
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::IntoPyResult;
use crate::trace::trace_columns;

pub fn parse_config(config_json: Option<&str>) -> Result<Config, Error> {
    match config_json {
        None => Ok(Config::default()),
        Some(text) => Config::from_json(text),
    }
}

/// The world and the current trial as a dict: cycle, phase, lights, door angle, poses (2, 3),
/// zones done, outcome, environment, trial and the speakers of the last cycle.
pub fn state_dict<'py>(py: Python<'py>, s: &Single) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("cycle", s.cycle())?;
    d.set_item("phase", s.phase().number())?;
    d.set_item("lights", s.phase().lights())?;
    d.set_item("door_angle", s.door_angle())?;
    let poses = s
        .poses()
        .into_iter()
        .flat_map(|p| [p.position.x, p.position.y, p.heading()]);
    d.set_item("poses", PyArray1::from_iter(py, poses).reshape([2, 3])?)?;
    d.set_item("zone_done", s.zone_done())?;
    d.set_item("outcome", s.outcome().map(|o| o.name()))?;
    d.set_item("environment", s.environment().name())?;
    d.set_item("trial", s.trial_index())?;
    d.set_item("speakers", s.speakers())?;
    Ok(d)
}

#[pyclass(module = "acoustic_duet._core", name = "Simulation")]
pub struct PySimulation {
    seq: Single,
    readings: [[f64; READINGS]; 2],
    trace: Trace,
}

fn readings_array<'py>(
    py: Python<'py>,
    r: &[[f64; READINGS]; 2],
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    PyArray1::from_iter(py, r.iter().flatten().copied()).reshape([2, READINGS])
}

#[pymethods]
impl PySimulation {
    #[new]
    #[pyo3(signature = (environment, seed, noise, start_phase, config_json=None))]
    fn new(
        environment: &str,
        seed: u64,
        noise: bool,
        start_phase: u8,
        config_json: Option<&str>,
    ) -> PyResult<Self> {
        let env = Environment::parse(environment).py()?;
        let phase = match start_phase {
            1 => Phase::One,
            2 => Phase::Two,
            other => return Err(Error::invalid("start_phase", other, "1 or 2")).py(),
        };
        let mut config = parse_config(config_json).py()?;
        config.noise.enabled &= noise;
        let mut seq = Single::new(&config, StreamKey::new(seed, 0, 0, 0), env, phase);
        let readings = seq.sense();
        let mut trace = Trace::default();
        trace.begin_trial(0, seq.poses());
        Ok(Self {
            seq,
            readings,
            trace,
        })
    }

    fn place(&mut self, robot: usize, x: f64, y: f64, heading: f64) -> PyResult<()> {
        self.seq.place(robot, Pose::new(x, y, heading)).py()?;
        if self.seq.cycle() == 0 {
            if let Some(last) = self.trace.start_poses.last_mut() {
                last.1 = self.seq.poses();
            }
        }
        self.readings = self.seq.sense();
        Ok(())
    }

    fn observe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        readings_array(py, &self.readings)
    }

    fn step<'py>(
        &mut self,
        py: Python<'py>,
        wheels: [[f64; 2]; 2],
        speakers: [bool; 2],
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.seq.check_step(&wheels).py()?;
        self.seq.step_recorded(
            self.readings,
            &wheels,
            speakers,
            Default::default(),
            &mut self.trace,
        );
        self.readings = self.seq.sense();
        readings_array(py, &self.readings)
    }

    fn new_trial(&mut self, environment: &str) -> PyResult<()> {
        let env = Environment::parse(environment).py()?;
        self.seq.next_trial(env);
        self.trace
            .begin_trial(self.seq.trial_index(), self.seq.poses());
        self.readings = self.seq.sense();
        Ok(())
    }

    /// The state as a dict (the Python wrapper turns it into a `SimState`).
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        state_dict(py, &self.seq)
    }

    /// The recorded cycles so far, as columns.
    fn trace<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        trace_columns(py, &self.trace)
    }
}
