//! From Python values to what the client sends, checked: a value that cannot be sent
//! exactly (a number out of the field's range, a float where a whole number goes, NaN, a
//! point that is not two numbers) is refused with its name and value, never wrapped or
//! rounded.

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyFloat, PyInt, PyString};

/// An unsigned field of the wire, and its largest value.
pub trait Whole: TryFrom<i128> {
    const MAX: i128;
}

impl Whole for u8 {
    const MAX: i128 = u8::MAX as i128;
}

impl Whole for u32 {
    const MAX: i128 = u32::MAX as i128;
}

impl Whole for u64 {
    const MAX: i128 = u64::MAX as i128;
}

/// A whole number of the range of `T`, from a Python int (or anything with `__index__`, as
/// numpy's integers; not a bool, not a float).
pub fn whole<T: Whole>(value: &Bound<'_, PyAny>, what: &str) -> PyResult<T> {
    if value.is_instance_of::<PyBool>() || value.is_instance_of::<PyFloat>() {
        return Err(PyTypeError::new_err(format!(
            "{what} must be a whole number, not {}",
            value.repr()?
        )));
    }
    let number: i128 = value.extract().map_err(|_| {
        let shown = value.repr().map_or_else(|_| "?".into(), |r| r.to_string());
        if value.is_instance_of::<PyInt>() {
            PyValueError::new_err(format!(
                "{what} = {shown} is out of range (0 to {})",
                T::MAX
            ))
        } else {
            PyTypeError::new_err(format!("{what} must be a whole number, not {shown}"))
        }
    })?;
    T::try_from(number).map_err(|_| {
        PyValueError::new_err(format!(
            "{what} = {number} is out of range (0 to {})",
            T::MAX
        ))
    })
}

/// A finite number, from a Python int or float.
pub fn finite(value: &Bound<'_, PyAny>, what: &str) -> PyResult<f64> {
    if value.is_instance_of::<PyBool>() || value.is_instance_of::<PyString>() {
        return Err(PyTypeError::new_err(format!(
            "{what} must be a number, not {}",
            value.repr()?
        )));
    }
    if value.is_instance_of::<PyInt>() {
        // An int too large for a float's 53 bits would be rounded on the way.
        let exact = value
            .extract::<i128>()
            .is_ok_and(|n| (n as f64) as i128 == n && (n as f64).is_finite());
        if !exact {
            return Err(PyValueError::new_err(format!(
                "{what} = {} has no exact float",
                value.repr()?
            )));
        }
    }
    let number: f64 = value.extract().map_err(|_| {
        let shown = value.repr().map_or_else(|_| "?".into(), |r| r.to_string());
        PyTypeError::new_err(format!("{what} must be a number, not {shown}"))
    })?;
    if number.is_finite() {
        Ok(number)
    } else {
        Err(PyValueError::new_err(format!(
            "{what} = {number} is not a finite number"
        )))
    }
}

/// The two items of a point: a sequence of exactly two (not a string).
fn pair<'py>(value: &Bound<'py, PyAny>, what: &str) -> PyResult<[Bound<'py, PyAny>; 2]> {
    let refuse = || {
        let shown = value.repr().map_or_else(|_| "?".into(), |r| r.to_string());
        PyValueError::new_err(format!("{what} must be two numbers (x, y), not {shown}"))
    };
    if value.is_instance_of::<PyString>() || value.is_instance_of::<PyInt>() {
        return Err(refuse());
    }
    let items: Vec<Bound<'py, PyAny>> = value
        .try_iter()
        .map_err(|_| refuse())?
        .collect::<PyResult<_>>()?;
    let [x, y]: [Bound<'py, PyAny>; 2] = items.try_into().map_err(|_| refuse())?;
    Ok([x, y])
}

/// A cell (column, row): two whole numbers of 0 to 2^32 - 1.
pub fn cell(value: &Bound<'_, PyAny>, what: &str) -> PyResult<[u32; 2]> {
    let [x, y] = pair(value, what)?;
    Ok([
        whole(&x, &format!("{what}'s column"))?,
        whole(&y, &format!("{what}'s row"))?,
    ])
}

/// A point in metres: two finite numbers.
pub fn point(value: &Bound<'_, PyAny>, what: &str) -> PyResult<[f64; 2]> {
    let [x, y] = pair(value, what)?;
    Ok([
        finite(&x, &format!("{what}'s x"))?,
        finite(&y, &format!("{what}'s y"))?,
    ])
}

/// What a patch's cells may be.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CellBytes {
    /// 0 (free) or 1 (blocked).
    States,
    /// A nav2 costmap value, 0 to 255.
    Costs,
}

/// A patch's rows of cells: a rectangle of at least one cell, each one of `bytes`, row by
/// row; its width, height and the cells.
pub fn rows(value: &Bound<'_, PyAny>, bytes: CellBytes) -> PyResult<(u32, u32, Vec<u8>)> {
    let rows: Vec<Bound<'_, PyAny>> = value
        .try_iter()
        .map_err(|_| PyTypeError::new_err("rows must be a sequence of rows of cells"))?
        .collect::<PyResult<_>>()?;
    let mut cells = Vec::new();
    let mut width = None;
    for (y, row) in rows.iter().enumerate() {
        let before = cells.len();
        for (x, state) in row
            .try_iter()
            .map_err(|_| PyTypeError::new_err(format!("row {y} must be a sequence of cells")))?
            .enumerate()
        {
            let code: u8 = whole(&state?, &format!("cell ({x}, {y}) of the patch"))?;
            if bytes == CellBytes::States && code > 1 {
                return Err(PyValueError::new_err(format!(
                    "cell ({x}, {y}) of the patch is {code}: 0 (free) or 1 (blocked)"
                )));
            }
            cells.push(code);
        }
        let length = cells.len() - before;
        if *width.get_or_insert(length) != length {
            return Err(PyValueError::new_err(format!(
                "row {y} of the patch has {length} cells and row 0 {}: every row has the same length",
                width.unwrap_or(0)
            )));
        }
    }
    let width = width.unwrap_or(0);
    if width == 0 {
        return Err(PyValueError::new_err("a patch has at least one cell"));
    }
    let too_big = |n: usize, what: &str| {
        u32::try_from(n).map_err(|_| PyValueError::new_err(format!("a patch {n} cells {what}")))
    };
    Ok((too_big(width, "wide")?, too_big(rows.len(), "high")?, cells))
}
