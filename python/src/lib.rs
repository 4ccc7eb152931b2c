//! `twinstar_client._native`: the Rust client (`twinstar-client`) as a Python extension, so
//! that Python calls the one implementation of the service's wire, with its checks (the
//! private folder, the server's liveness) and its speed. The package's `__init__.py` wraps
//! it in dataclasses and gives each thread its own connection.

mod answer;
mod convert;

use answer::{Answer, Smooth};
use convert::{CellBytes, cell, finite, point, rows, whole};
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use std::time::Duration;
use twinstar_client as rust;
use twinstar_client::{
    ClientError as Error, EngineChoice, HeuristicChoice, MapPatch, PatchKind, Query, RobotLimits,
    ServerStatus,
};

create_exception!(
    twinstar_client,
    ClientError,
    PyException,
    "A call that did not give an answer."
);
create_exception!(
    twinstar_client,
    NoServer,
    ClientError,
    "No server of that name is up (for this user)."
);
create_exception!(
    twinstar_client,
    ServerDied,
    ClientError,
    "The server died while the call waited for it."
);
create_exception!(
    twinstar_client,
    Timeout,
    ClientError,
    "The server is up but did not answer within the timeout (busy with a long query, or stopped)."
);
create_exception!(
    twinstar_client,
    ServerFull,
    ClientError,
    "The server takes as many clients (or map publishers) as are connected already."
);
create_exception!(
    twinstar_client,
    Refused,
    ClientError,
    "The server refused the query; the message says why."
);
create_exception!(
    twinstar_client,
    OutOfTime,
    ClientError,
    "The query ran past its time limit (the server's --max-planning-time, or its own)."
);
create_exception!(
    twinstar_client,
    ServerFailed,
    ClientError,
    "The server could not plan (its process group failed)."
);
create_exception!(
    twinstar_client,
    PatchRefused,
    ClientError,
    "The server refused a map patch; the message says why."
);

/// The longest timeout a call takes, and the longest time limit a query asks for, seconds
/// (a day).
const MAX_SECONDS: f64 = 86_400.0;

/// The Python exception for a client error, with the Rust side's message.
fn raised(error: Error) -> PyErr {
    let text = error.to_string();
    match error {
        Error::NoServer { .. } => NoServer::new_err(text),
        Error::ServerDied { .. } => ServerDied::new_err(text),
        Error::Timeout { .. } => Timeout::new_err(text),
        Error::Full { .. } => ServerFull::new_err(text),
        Error::Refused(_) => Refused::new_err(text),
        Error::Failed(_) => ServerFailed::new_err(text),
        Error::OutOfTime(_) => OutOfTime::new_err(text),
        Error::PatchRefused { .. } | Error::PatchQueueFull => PatchRefused::new_err(text),
        Error::PatchSize { .. } => PyValueError::new_err(text),
        _ => ClientError::new_err(text),
    }
}

/// Runs `call` without the GIL, so that other Python threads run while it waits.
fn waiting<T: Send>(
    py: Python<'_>,
    client: &mut rust::Client,
    call: impl FnOnce(&mut rust::Client) -> T + Send,
) -> T {
    /// The client, carried into the call: `detach` runs the call on this same thread, so the
    /// client's ports never leave the thread that made them, which is all they need; the
    /// `Send` bound is there to keep Python objects out of the call, and there are none.
    struct SameThread<'a>(&'a mut rust::Client);
    // SAFETY: see above; the call runs on the calling thread and returns before `detach`
    // does, so the client is never used from another thread.
    unsafe impl Send for SameThread<'_> {}
    let carried = SameThread(client);
    py.detach(move || {
        let carried = carried;
        call(carried.0)
    })
}

/// One connection to a server, for the thread that made it (iceoryx2's ports stay in their
/// thread; the package gives each thread its own).
#[pyclass(unsendable, module = "twinstar_client._native")]
struct Client {
    inner: rust::Client,
}

#[pymethods]
impl Client {
    #[new]
    fn new(name: &str, timeout: &Bound<'_, PyAny>) -> PyResult<Self> {
        let timeout = seconds(timeout, "timeout")?;
        let inner = rust::Client::new(name)
            .map_err(|e| PyValueError::new_err(e.to_string()))?
            .with_timeout(timeout);
        Ok(Self { inner })
    }

    fn status<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let status = waiting(py, &mut self.inner, |c| c.status()).map_err(raised)?;
        status_dict(py, &status)
    }

    /// Plans from `start` to `goal`: cells, or metres in the map frame with `metres`.
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (start, goal, metres, engine, heuristic, smooth, limits, max_planning_time))]
    fn plan<'py>(
        &mut self,
        py: Python<'py>,
        start: &Bound<'py, PyAny>,
        goal: &Bound<'py, PyAny>,
        metres: bool,
        engine: &str,
        heuristic: &str,
        smooth: &str,
        limits: &Bound<'py, PyDict>,
        max_planning_time: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Answer> {
        let query = if metres {
            Query::metres(point(start, "start")?, point(goal, "goal")?)
        } else {
            Query::cells(cell(start, "start")?, cell(goal, "goal")?)
        };
        let query = query
            .engine(choice(
                EngineChoice::ALL,
                engine,
                "engine",
                EngineChoice::name,
            )?)
            .heuristic(choice(
                HeuristicChoice::ALL,
                heuristic,
                "heuristic",
                HeuristicChoice::name,
            )?)
            .limits(robot_limits(limits)?);
        let query = match smooth {
            "none" => query,
            "smooth" => query.smooth(false),
            "track" => query.smooth(true),
            other => {
                return Err(PyValueError::new_err(format!(
                    "smooth = {other:?}: one of \"none\", \"smooth\", \"track\""
                )));
            }
        };
        let query = match max_planning_time {
            Some(limit) => query.max_planning_time(seconds(limit, "max_planning_time")?),
            None => query,
        };
        let answer = waiting(py, &mut self.inner, |c| c.plan(query)).map_err(raised)?;
        Ok(Answer::new(answer))
    }

    /// Sets the rectangle at cell (`x`, `y`) to `rows` as map version `version`: cell states
    /// for `kind` "cells", nav2 costmap values for "costs".
    fn patch<'py>(
        &mut self,
        py: Python<'py>,
        version: &Bound<'py, PyAny>,
        x: &Bound<'py, PyAny>,
        y: &Bound<'py, PyAny>,
        cells: &Bound<'py, PyAny>,
        kind: &str,
    ) -> PyResult<Bound<'py, PyDict>> {
        let kind = choice(PatchKind::ALL, kind, "kind", PatchKind::name)?;
        let bytes = match kind {
            PatchKind::Cells => CellBytes::States,
            PatchKind::Costs => CellBytes::Costs,
        };
        let (width, height, cells) = rows(cells, bytes)?;
        let patch = MapPatch {
            version: whole(version, "version")?,
            publisher: 0, // the client's own id
            x: whole(x, "x")?,
            y: whole(y, "y")?,
            width,
            height,
            kind: kind.code(),
        };
        let status =
            waiting(py, &mut self.inner, |c| c.patch_map(patch, &cells)).map_err(raised)?;
        status_dict(py, &status)
    }
}

/// nav2's rectangle `(x, y, width, height)` of `data` (cells from the map's bottom left, rows
/// from the bottom up, a map of `map_height` rows) as twinstar's: `(x, y, rows)`, `y` from
/// the top and the rows top down.
#[pyfunction]
fn nav2_rect<'py>(
    py: Python<'py>,
    map_height: &Bound<'py, PyAny>,
    rect: (
        Bound<'py, PyAny>,
        Bound<'py, PyAny>,
        Bound<'py, PyAny>,
        Bound<'py, PyAny>,
    ),
    data: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyTuple>> {
    let map_height: u32 = whole(map_height, "map_height")?;
    let (x, y, width, height): (u32, u32, u32, u32) = (
        whole(&rect.0, "x")?,
        whole(&rect.1, "y")?,
        whole(&rect.2, "width")?,
        whole(&rect.3, "height")?,
    );
    let values: Vec<u8> = (data.try_iter())
        .map_err(|_| PyTypeError::new_err("data must be a sequence of costmap values"))?
        .enumerate()
        .map(|(i, value)| whole(&value?, &format!("data[{i}]")))
        .collect::<PyResult<_>>()?;
    let (top, rows) = rust::nav2_rows(map_height, y, height, &values, width).ok_or_else(|| {
        PyValueError::new_err(format!(
            "rows {y} to {} of a {map_height}-row map with {} values for {width} x {height} cells: \
             the rectangle leaves the map or the data does not fill it",
            u64::from(y) + u64::from(height),
            values.len()
        ))
    })?;
    // Lists of ints, as `patch_costs` takes them (a `Vec<u8>` would become `bytes`).
    let rows: Vec<Vec<u16>> = (rows.chunks(width as usize))
        .map(|row| row.iter().map(|&value| u16::from(value)).collect())
        .collect();
    (x, top, rows).into_pyobject(py)
}

/// A span of time given in seconds: above 0, at most a day.
fn seconds(value: &Bound<'_, PyAny>, what: &str) -> PyResult<Duration> {
    let seconds = finite(value, what)?;
    if !(seconds > 0.0 && seconds <= MAX_SECONDS) {
        return Err(PyValueError::new_err(format!(
            "{what} = {seconds} s is out of range (above 0, at most {MAX_SECONDS} s)"
        )));
    }
    Ok(Duration::from_secs_f64(seconds))
}

/// The choice named `name` among `all`.
fn choice<T: Copy>(
    all: &[T],
    name: &str,
    kind: &str,
    name_of: fn(T) -> &'static str,
) -> PyResult<T> {
    all.iter()
        .copied()
        .find(|&c| name_of(c) == name)
        .ok_or_else(|| {
            let names: Vec<&str> = all.iter().map(|&c| name_of(c)).collect();
            PyValueError::new_err(format!("{kind} = {name:?}: one of {names:?}"))
        })
}

/// The robot's limits for one query from keyword arguments, each a finite number of 0 (the
/// server's) or more; an unknown name is refused.
fn robot_limits(given: &Bound<'_, PyDict>) -> PyResult<RobotLimits> {
    let mut limits = RobotLimits::default();
    for (key, value) in given.iter() {
        let key: String = key.extract()?;
        let field = match key.as_str() {
            "max_curvature" => &mut limits.max_curvature,
            "speed" => &mut limits.speed,
            "max_angular_speed" => &mut limits.max_angular_speed,
            "max_angular_accel" => &mut limits.max_angular_accel,
            "control_period" => &mut limits.control_period,
            other => {
                return Err(PyValueError::new_err(format!(
                    "no robot limit {other:?}: max_curvature, speed, max_angular_speed, \
                     max_angular_accel, control_period"
                )));
            }
        };
        let number = finite(&value, &key)?;
        if number < 0.0 {
            return Err(PyValueError::new_err(format!(
                "{key} = {number} is negative (0 takes the server's)"
            )));
        }
        *field = number;
    }
    Ok(limits)
}

fn status_dict<'py>(py: Python<'py>, s: &ServerStatus) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("map_version", s.map_version)?;
    d.set_item("patches_applied", s.patches_applied)?;
    d.set_item("width", s.width)?;
    d.set_item("height", s.height)?;
    d.set_item("resolution", s.resolution)?;
    d.set_item("origin", (s.origin[0], s.origin[1], s.origin[2]))?;
    d.set_item("robot_radius", s.robot_radius)?;
    d.set_item("cost_weight", s.cost_weight)?;
    d.set_item("max_planning_time", s.max_planning_time)?;
    d.set_item("pairs", s.pairs)?;
    d.set_item("pid", s.pid)?;
    Ok(d)
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // iceoryx2 logs only its errors unless IOX2_LOG_LEVEL says otherwise, as `twinstar`
    // does (its warnings, that no config file exists, say nothing to a Python program).
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
    let py = m.py();
    m.add_class::<Client>()?;
    m.add_function(wrap_pyfunction!(nav2_rect, m)?)?;
    m.add_class::<Answer>()?;
    m.add_class::<Smooth>()?;
    m.add("ClientError", py.get_type::<ClientError>())?;
    m.add("NoServer", py.get_type::<NoServer>())?;
    m.add("ServerDied", py.get_type::<ServerDied>())?;
    m.add("Timeout", py.get_type::<Timeout>())?;
    m.add("ServerFull", py.get_type::<ServerFull>())?;
    m.add("Refused", py.get_type::<Refused>())?;
    m.add("ServerFailed", py.get_type::<ServerFailed>())?;
    m.add("OutOfTime", py.get_type::<OutOfTime>())?;
    m.add("PatchRefused", py.get_type::<PatchRefused>())?;
    Ok(())
}
