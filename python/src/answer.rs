//! An answer as Python sees it: the Rust client's answer kept as it came, its figures read
//! through properties and its point lists made into Python lists the first time they are
//! read (a path of a few hundred cells costs more as Python objects than the whole call;
//! a program that reads the cells does not pay for the metres, nor the other way round).

use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyList;
use twinstar_client as rust;
use twinstar_client::Status;

/// A planned query: a path (`found`) or none on that map version.
#[pyclass(frozen, module = "twinstar_client._native")]
pub struct Answer {
    inner: rust::Answer,
    path: PyOnceLock<Py<PyList>>,
    path_m: PyOnceLock<Py<PyList>>,
    smooth: PyOnceLock<Option<Py<Smooth>>>,
}

impl Answer {
    pub fn new(inner: rust::Answer) -> Self {
        Self {
            inner,
            path: PyOnceLock::new(),
            path_m: PyOnceLock::new(),
            smooth: PyOnceLock::new(),
        }
    }

    fn found_then(&self, value: f64) -> Option<f64> {
        (self.inner.status == Status::Found).then_some(value)
    }
}

/// A list made once and handed out again.
fn cached<'py>(
    py: Python<'py>,
    cell: &PyOnceLock<Py<PyList>>,
    make: impl FnOnce() -> PyResult<Bound<'py, PyList>>,
) -> PyResult<Py<PyList>> {
    cell.get_or_try_init(py, || make().map(Bound::unbind))
        .map(|list| list.clone_ref(py))
}

#[pymethods]
impl Answer {
    #[getter]
    fn found(&self) -> bool {
        self.inner.status == Status::Found
    }

    /// The map version it was planned on.
    #[getter]
    fn map_version(&self) -> u64 {
        self.inner.map_version
    }

    /// Path cost in cells (its length, unless the server weighs traversal costs); `None`
    /// without a path.
    #[getter]
    fn cost(&self) -> Option<f64> {
        self.found_then(self.inner.cost)
    }

    /// The cost times the resolution: metres without costs.
    #[getter]
    fn cost_m(&self) -> Option<f64> {
        self.found_then(self.inner.cost_m)
    }

    /// The path's length in metres.
    #[getter]
    fn length_m(&self) -> Option<f64> {
        self.found_then(self.inner.length_m)
    }

    /// The cost is provably the optimum on that map version.
    #[getter]
    fn optimal(&self) -> bool {
        self.inner.optimal
    }

    /// The path's cells `(column, row)`, start first; empty without a path.
    #[getter]
    fn path(&self, py: Python<'_>) -> PyResult<Py<PyList>> {
        cached(py, &self.path, || {
            PyList::new(py, self.inner.path.iter().map(|&[x, y]| (x, y)))
        })
    }

    /// The centres of the path's cells in the map frame, metres.
    #[getter]
    fn path_m(&self, py: Python<'_>) -> PyResult<Py<PyList>> {
        cached(py, &self.path_m, || {
            PyList::new(py, self.inner.path_m().into_iter().map(|[x, y]| (x, y)))
        })
    }

    #[getter]
    fn engine(&self) -> &'static str {
        self.inner.engine.name()
    }

    #[getter]
    fn answered_by(&self) -> &'static str {
        self.inner.answered_by.name()
    }

    #[getter]
    fn expansions(&self) -> u64 {
        self.inner.expansions
    }

    /// The server's time, from taking the request to sending the answer.
    #[getter]
    fn server_us(&self) -> f64 {
        self.inner.server_time.as_secs_f64() * 1e6
    }

    /// With smoothing asked for and a path: the smooth path.
    #[getter]
    fn smooth(&self, py: Python<'_>) -> PyResult<Option<Py<Smooth>>> {
        let smooth = self.smooth.get_or_try_init(py, || {
            self.inner
                .smooth
                .clone()
                .map(|inner| Py::new(py, Smooth::new(inner)))
                .transpose()
        })?;
        Ok(smooth.as_ref().map(|s| s.clone_ref(py)))
    }

    fn __repr__(&self) -> String {
        let a = &self.inner;
        format!(
            "Answer(found={}, cost={:?}, map_version={}, path=<{} cells>, engine={:?}, answered_by={:?})",
            if self.found() { "True" } else { "False" },
            self.cost(),
            a.map_version,
            a.path.len(),
            a.engine.name(),
            a.answered_by.name()
        )
    }
}

/// A smooth path in the map frame: metres, radians, 1/m.
#[pyclass(frozen, module = "twinstar_client._native")]
pub struct Smooth {
    inner: rust::Smooth,
    key_points: PyOnceLock<Py<PyList>>,
    samples: PyOnceLock<Py<PyList>>,
}

impl Smooth {
    fn new(inner: rust::Smooth) -> Self {
        Self {
            inner,
            key_points: PyOnceLock::new(),
            samples: PyOnceLock::new(),
        }
    }
}

#[pymethods]
impl Smooth {
    /// Curvature-continuous, within the robot's curvature limit, collision free.
    #[getter]
    fn valid(&self) -> bool {
        self.inner.valid
    }

    #[getter]
    fn key_points(&self, py: Python<'_>) -> PyResult<Py<PyList>> {
        cached(py, &self.key_points, || {
            PyList::new(py, self.inner.key_points.iter().map(|&[x, y]| (x, y)))
        })
    }

    /// `(x, y, heading, curvature)` along the path.
    #[getter]
    fn samples(&self, py: Python<'_>) -> PyResult<Py<PyList>> {
        cached(py, &self.samples, || {
            let samples = self.inner.samples.iter();
            PyList::new(py, samples.map(|s| (s.x, s.y, s.heading, s.curvature)))
        })
    }

    #[getter]
    fn length_m(&self) -> f64 {
        self.inner.length_m
    }

    #[getter]
    fn min_clearance_m(&self) -> f64 {
        self.inner.min_clearance_m
    }

    #[getter]
    fn peak_curvature(&self) -> f64 {
        self.inner.peak_curvature
    }

    /// With tracking: the robot's largest distance from the path, metres.
    #[getter]
    fn tracking_max_m(&self) -> Option<f64> {
        self.inner.tracking.map(|(max, _)| max)
    }

    /// With tracking: its time to the goal (`None` when it did not get there in the time
    /// allowed).
    #[getter]
    fn time_to_goal_s(&self) -> Option<f64> {
        self.inner.tracking.and_then(|(_, time)| time)
    }

    fn __repr__(&self) -> String {
        format!(
            "Smooth(valid={}, length_m={:.3}, samples=<{}>)",
            if self.inner.valid { "True" } else { "False" },
            self.inner.length_m,
            self.inner.samples.len()
        )
    }
}
