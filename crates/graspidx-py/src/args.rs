//! Python integers into Rust integers: the one conversion of every integer argument.
//!
//! A Python `int` can be any size and `bool` is an `int`; PyO3's own extraction raises
//! `OverflowError` or `TypeError` for what does not fit. [`int_arg`] instead raises
//! `InvalidArgumentError` naming the argument and its range, refuses bools and floats, and
//! accepts anything with `__index__` (numpy integers). The range is the type's: the values
//! themselves are checked by the core.

use crate::error::to_py;
use graspcore::GraspError;
use pyo3::prelude::*;
use pyo3::types::PyBool;

/// `value` as a `T`, which must lie in `[min, max]`; otherwise `InvalidArgumentError`
/// naming `name` and the range.
pub fn int_arg<T: TryFrom<i128>>(
    py: Python<'_>,
    value: &Bound<'_, PyAny>,
    name: &str,
    min: i128,
    max: i128,
) -> PyResult<T> {
    let bad = |why: String| to_py(py, GraspError::InvalidArgument(why));
    if value.is_instance_of::<PyBool>() {
        return Err(bad(format!(
            "{name} must be an integer, got the bool {value}"
        )));
    }
    let Ok(index) = value.call_method0("__index__") else {
        let kind = value
            .get_type()
            .name()
            .map_or_else(|_| "?".to_owned(), |n| n.to_string());
        return Err(bad(format!(
            "{name} must be an integer, got {kind} {}",
            short(value)
        )));
    };
    let out_of_range = || {
        bad(format!(
            "{name} must be an integer between {min} and {max}, got {}",
            short(&index)
        ))
    };
    let v: i128 = index.extract().map_err(|_| out_of_range())?;
    if v < min || v > max {
        return Err(out_of_range());
    }
    T::try_from(v).map_err(|_| out_of_range())
}

/// An optional integer argument (`None` stays `None`).
pub fn opt_int_arg<T: TryFrom<i128>>(
    py: Python<'_>,
    value: Option<&Bound<'_, PyAny>>,
    name: &str,
    min: i128,
    max: i128,
) -> PyResult<Option<T>> {
    match value {
        None => Ok(None),
        Some(v) if v.is_none() => Ok(None),
        Some(v) => int_arg(py, v, name, min, max).map(Some),
    }
}

/// A count (`usize`, `>= 0`).
pub fn count_arg(py: Python<'_>, value: &Bound<'_, PyAny>, name: &str) -> PyResult<usize> {
    int_arg(py, value, name, 0, usize::MAX as i128)
}

/// An optional thread count: `1..=graspcore::search::MAX_THREADS` (the core checks the
/// range too; this gives the same message for a Python int of any size).
pub fn threads_arg(py: Python<'_>, value: Option<&Bound<'_, PyAny>>) -> PyResult<Option<usize>> {
    opt_int_arg(
        py,
        value,
        "threads",
        1,
        graspcore::search::MAX_THREADS as i128,
    )
}

/// A value's repr, cut to 60 characters (a 10^6-digit int must not fill the message).
fn short(value: &Bound<'_, PyAny>) -> String {
    let s = value
        .repr()
        .map_or_else(|_| "?".to_owned(), |r| r.to_string());
    if s.chars().count() > 60 {
        let head: String = s.chars().take(40).collect();
        format!("{head}... ({} digits)", s.len())
    } else {
        s
    }
}

/// An integer argument as received: the Python object, or the signature's default. Taken
/// instead of a Rust integer so that [`int_arg`] converts it (PyO3's extraction would raise
/// `OverflowError` / `TypeError` before the function runs).
pub enum IntArg<'py> {
    /// What the caller passed.
    Given(Bound<'py, PyAny>),
    /// The default of the signature.
    Default(i128),
}

impl<'py> FromPyObject<'_, 'py> for IntArg<'py> {
    type Error = PyErr;

    fn extract(obj: Borrowed<'_, 'py, PyAny>) -> PyResult<Self> {
        Ok(IntArg::Given(obj.to_owned()))
    }
}

impl IntArg<'_> {
    /// The value as a `usize` count, `InvalidArgumentError` naming `name` otherwise.
    pub fn count(&self, py: Python<'_>, name: &str) -> PyResult<usize> {
        match self {
            IntArg::Given(v) => count_arg(py, v, name),
            IntArg::Default(d) => usize::try_from(*d).map_err(|_| {
                to_py(
                    py,
                    GraspError::InvalidArgument(format!("{name}: bad default {d}")),
                )
            }),
        }
    }
}
