//! The one place where core errors become Python exceptions.

use duet_core::Error;
use pyo3::exceptions::PyValueError;
use pyo3::PyErr;

pub fn to_py(err: Error) -> PyErr {
    PyValueError::new_err(err.to_string())
}

pub trait IntoPyResult<T> {
    fn py(self) -> pyo3::PyResult<T>;
}

impl<T> IntoPyResult<T> for Result<T, Error> {
    fn py(self) -> pyo3::PyResult<T> {
        self.map_err(to_py)
    }
}
