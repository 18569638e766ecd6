//! Conversions between Python arguments and the slices of `pgcad-core`, and of its errors
//! to Python exceptions: the one place where the bindings check what Python hands them.
//!
//! * Arrays are taken as numpy arrays of any dimension and must be one-dimensional
//!   (`ValueError` naming the argument otherwise); a wrong dtype is pyo3's `TypeError`
//!   naming the argument. Non-contiguous arrays are copied.
//! * Offsets (int64) must be non-negative; sizes (Python ints) must be non-negative and
//!   fit 64 bits (`ValueError` otherwise, never `OverflowError`).
//! * [`CoreError`] becomes `ValueError` (`OSError` for files); a panic inside a kernel,
//!   which the checks of `pgcad-core` are there to prevent, becomes `RuntimeError`,
//!   never pyo3's `PanicException` (a `BaseException`).

use std::borrow::Cow;
use std::panic::{catch_unwind, AssertUnwindSafe};

use numpy::{
    dtype_bound, Element, IntoPyArray, PyArray1, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn,
    PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyOSError, PyOverflowError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;

use pgcad_core::CoreError;

/// A numpy array argument of any dimension and the element type `T`, checked to be 1-D
/// by [`slice`]. Anything else is a `TypeError` saying what was expected and given
/// (pyo3 adds the argument's name).
pub struct Arr<'py, T: Element>(PyReadonlyArrayDyn<'py, T>);

impl<'py, T: Element> FromPyObject<'py> for Arr<'py, T> {
    fn extract_bound(ob: &Bound<'py, PyAny>) -> PyResult<Self> {
        if let Ok(a) = ob.downcast::<PyArrayDyn<T>>() {
            return Ok(Arr(a.try_readonly()?));
        }
        let want = dtype_bound::<T>(ob.py());
        Err(match ob.downcast::<PyUntypedArray>() {
            Ok(a) => PyTypeError::new_err(format!(
                "expected a numpy array of {want}, got one of {}",
                a.dtype()
            )),
            Err(_) => PyTypeError::new_err(format!(
                "expected a numpy array of {want}, got {}",
                ob.get_type().name()?
            )),
        })
    }
}

/// The values of a 1-D array argument (borrowed when contiguous, else copied).
pub fn slice<'a, T: Element + Copy>(a: &'a Arr<'_, T>, name: &str) -> PyResult<Cow<'a, [T]>> {
    let a = &a.0;
    if a.ndim() != 1 {
        let dims: Vec<String> = a.shape().iter().map(|d| d.to_string()).collect();
        return Err(PyValueError::new_err(format!(
            "{name}: expected a 1-D array, got shape ({})",
            dims.join(", ")
        )));
    }
    Ok(match a.as_slice() {
        Ok(s) => Cow::Borrowed(s),
        Err(_) => Cow::Owned(a.as_array().iter().copied().collect()),
    })
}

/// CSR offsets (int64, 1-D) as `usize`, refusing negative entries.
pub fn offsets(a: &Arr<'_, i64>, name: &str) -> PyResult<Vec<usize>> {
    let s = slice(a, name)?;
    match s.iter().position(|&v| v < 0) {
        Some(i) => Err(PyValueError::new_err(format!(
            "{name}[{i}] = {} is negative (CSR offsets start at 0 and never decrease)",
            s[i]
        ))),
        None => Ok(s.iter().map(|&v| v as usize).collect()),
    }
}

/// A size or count argument: a Python int, `0 <= value < 2^63`.
pub fn size(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<usize> {
    match obj.extract::<i64>() {
        Ok(v) if v >= 0 => Ok(v as usize),
        Ok(v) => Err(PyValueError::new_err(format!("{name}: {v} is negative"))),
        Err(e) if e.is_instance_of::<PyOverflowError>(obj.py()) => {
            Err(PyValueError::new_err(format!("{name}: {obj} is too large")))
        }
        Err(e) => Err(e),
    }
}

/// `usize` values (offsets, ids) as an int64 numpy array.
pub fn usize_array(py: Python<'_>, v: Vec<usize>) -> Bound<'_, PyArray1<i64>> {
    v.into_iter()
        .map(|x| x as i64)
        .collect::<Vec<i64>>()
        .into_pyarray_bound(py)
}

/// The Python exception of a [`CoreError`].
pub fn error(e: CoreError) -> PyErr {
    match e {
        CoreError::Io { .. } => PyOSError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// Run a kernel without the GIL; its error becomes a Python exception ([`error`]) and a
/// panic a `RuntimeError` naming the function.
pub fn run<T: Send>(
    py: Python<'_>,
    name: &str,
    f: impl FnOnce() -> Result<T, CoreError> + Send,
) -> PyResult<T> {
    py.allow_threads(|| catch_unwind(AssertUnwindSafe(f)))
        .map_err(|p| {
            let what = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            PyRuntimeError::new_err(format!(
                "pgcad._core.{name}: internal error ({what}); please report it"
            ))
        })?
        .map_err(error)
}
