//! NumPy arrays in and out: the checks every input array passes (a float64 array of the
//! expected shape, C-contiguous, finite), with messages that name the argument, the shape
//! wanted and the first bad element.

use numpy::ndarray::{ArrayD, IxDyn};
use numpy::{
    IntoPyArray, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn,
    PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;

use crate::error;

/// A checked input: `rows` rows of `inner` values (one row when the array had no row axis).
pub struct Rows<'py> {
    array: PyReadonlyArrayDyn<'py, f64>,
    pub rows: usize,
    /// The array had no leading row axis (one state).
    pub single: bool,
    /// The array's shape.
    pub shape: Vec<usize>,
}

impl Rows<'_> {
    /// The values, row after row.
    pub fn values(&self) -> &[f64] {
        // Checked C-contiguous on creation, so this cannot fail.
        self.array.as_slice().unwrap_or(&[])
    }
}

fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// The bound on an input's magnitudes, and how messages state it.
pub struct Limit(pub f64, pub &'static str);

/// No bound but finiteness.
pub const FINITE: Option<Limit> = Some(Limit(f64::INFINITY, ""));

/// Checks that `value` (the argument `name`) is a float64 array of shape `(N, *inner)` or
/// `inner`, C-contiguous and, unless `limit` is `None` (an array to write into, or one whose
/// values [`scan`] checks later), finite and within the limit; `labels` names the entries of
/// the last axis in the message about a bad value.
pub fn rows<'py>(
    name: &str,
    value: &Bound<'py, PyAny>,
    inner: &[usize],
    labels: &[String],
    limit: Option<Limit>,
) -> PyResult<Rows<'py>> {
    let wanted = {
        let mut with_rows = vec!["N".to_string()];
        with_rows.extend(inner.iter().map(|n| n.to_string()));
        format!("({}) or {}", with_rows.join(", "), shape_text(inner))
    };
    let Ok(untyped) = value.cast::<PyUntypedArray>() else {
        let kind = value
            .get_type()
            .name()
            .map_or_else(|_| "?".to_string(), |n| n.to_string());
        return Err(PyTypeError::new_err(format!(
            "`{name}` must be a NumPy float64 array of shape {wanted}, not {kind} \
             (numpy.asarray({name}, dtype=float) makes one)"
        )));
    };
    let py = value.py();
    if !untyped.dtype().is_equiv_to(&numpy::dtype::<f64>(py)) {
        return Err(PyTypeError::new_err(format!(
            "`{name}` has dtype {}; give float64 ({name}.astype(float))",
            untyped.dtype()
        )));
    }
    let shape = untyped.shape().to_vec();
    let single = shape.len() == inner.len();
    let fits = if single {
        shape == inner
    } else {
        shape.len() == inner.len() + 1 && shape[1..] == *inner
    };
    if !fits {
        return Err(error(format!(
            "`{name}` has shape {}; the model needs {wanted}",
            shape_text(&shape)
        )));
    }
    if !untyped.is_c_contiguous() {
        return Err(error(format!(
            "`{name}` is not C-contiguous (a transpose or a strided slice?): \
             numpy.ascontiguousarray({name}) gives a copy that is"
        )));
    }
    let array: PyReadonlyArrayDyn<'py, f64> = untyped
        .cast::<PyArrayDyn<f64>>()
        .map_err(|e| PyTypeError::new_err(e.to_string()))?
        .readonly();
    let rows = if single { 1 } else { shape[0] };
    let checked = Rows {
        array,
        rows,
        single,
        shape,
    };
    match limit.and_then(|limit| scan(name, &checked.shape, labels, &limit, checked.values())) {
        Some(message) => Err(error(message)),
        None => Ok(checked),
    }
}

/// The message about the first of `values` (the argument `name`, of `shape`, row-major) that
/// is not finite or not within `limit` (`labels` names the entries of the last axis), if one
/// is not. Needs no Python: it runs with the GIL released too.
pub fn scan(
    name: &str,
    shape: &[usize],
    labels: &[String],
    limit: &Limit,
    values: &[f64],
) -> Option<String> {
    // Branch-free over blocks (the scan is a part of every call's overhead), then the place
    // of the first bad value where a block has one.
    let bound = limit.0.min(f64::MAX);
    let fine = |c: &[f64]| within(c, bound);
    let block = values.chunks(256).position(|c| !fine(c))?;
    let from = block * 256;
    let k = from
        + values[from..]
            .iter()
            .position(|x| !fine(std::slice::from_ref(x)))?;
    // The element's index along every axis of the array (no axis is empty, as it holds the
    // element).
    let mut index = vec![0; shape.len()];
    let mut rest = k;
    for (slot, n) in index.iter_mut().zip(shape).rev() {
        *slot = rest % n;
        rest /= n;
    }
    let label = index
        .last()
        .and_then(|&i| labels.get(i))
        .map_or(String::new(), |l| format!(" ({l})"));
    let at: Vec<String> = index.iter().map(|i| i.to_string()).collect();
    let x = values[k];
    let rule = if x.is_finite() {
        format!("give {}", limit.1)
    } else {
        "every input must be finite".to_string()
    };
    Some(format!("`{name}[{}]`{label} is {x}; {rule}", at.join(", ")))
}

/// Whether every value of `values` is at most `bound` (finite, not negative) in magnitude: a
/// NaN or an infinity is not. Branch-free, on the bits: the magnitudes of doubles order as
/// their bit patterns with the sign cleared (NaNs above infinity above every finite value),
/// so `bound`'s bits less a value's go negative exactly where the value is out, and one OR
/// over integers gathers the signs (a reduction the compiler vectorises and unrolls; on
/// floats it may not reorder one).
pub fn within(values: &[f64], bound: f64) -> bool {
    const MAGNITUDE: u64 = !(1 << 63);
    let top = bound.to_bits();
    let out = values.iter().fold(0u64, |acc, x| {
        acc | top.wrapping_sub(x.to_bits() & MAGNITUDE)
    });
    out >> 63 == 0
}

/// A number for every row: a float (the same for all), or a float64 array of shape (rows,)
/// (or () for one state).
pub fn per_row(
    name: &str,
    value: &Bound<'_, PyAny>,
    rows: usize,
    single: bool,
) -> PyResult<Vec<f64>> {
    if let Ok(x) = value.extract::<f64>() {
        if !x.is_finite() {
            return Err(error(format!("`{name}` is {x}; it must be finite")));
        }
        return Ok(vec![x; rows]);
    }
    let checked = self::rows(name, value, &[], &[], FINITE)?;
    let values = checked.values();
    if checked.single {
        return Ok(vec![values[0]; rows]);
    }
    if single || values.len() != rows {
        return Err(error(format!(
            "`{name}` has {} values for {rows} {}: give one number or one per row",
            values.len(),
            if single { "state" } else { "rows" }
        )));
    }
    Ok(values.to_vec())
}

/// A new array of `shape` holding `data` (row-major).
pub fn array<'py>(
    py: Python<'py>,
    shape: Vec<usize>,
    data: Vec<f64>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let a = ArrayD::from_shape_vec(IxDyn(&shape), data).map_err(|e| error(e.to_string()))?;
    Ok(a.into_pyarray(py))
}

/// The leading shape of an output: `[rows]`, or nothing for one state.
pub fn lead(rows: usize, single: bool) -> Vec<usize> {
    if single { Vec::new() } else { vec![rows] }
}
