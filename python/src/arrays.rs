//! numpy arrays in and out: any array-like becomes a float64 or int64 array of a checked shape,
//! and results become numpy arrays.

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArrayDyn};
use pyo3::prelude::*;

use crate::error::invalid;

/// A C-order copy of an array and its shape.
#[derive(Debug, Clone)]
pub(crate) struct Array<T> {
    pub(crate) shape: Vec<usize>,
    pub(crate) data: Vec<T>,
}

impl<T: Copy> Array<T> {
    /// The array, or an error naming `what` and the shapes allowed, unless it has `dims` axes.
    pub(crate) fn dims(self, dims: usize, what: &str, expected: &str) -> PyResult<Self> {
        if self.shape.len() == dims {
            Ok(self)
        } else {
            Err(invalid(format!("{what}: an array of shape {:?}, expected {expected}", self.shape)))
        }
    }
}

/// The most numbers an array given to the package may hold, 2^28 (2 GiB of float64): larger
/// is refused from its shape, before it is converted or copied (a broadcast view of a huge
/// shape costs numpy nothing, but a copy would).
pub(crate) const MAX_ARRAY_ELEMENTS: usize = 1 << 28;

/// Refuses an array-like whose shape holds more than [`MAX_ARRAY_ELEMENTS`] numbers.
fn check_size(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<()> {
    let shape = shape(obj, what)?;
    let count = shape.iter().try_fold(1_usize, |n, &d| n.checked_mul(d));
    match count {
        Some(n) if n <= MAX_ARRAY_ELEMENTS => Ok(()),
        _ => Err(crate::error::limit(format!(
            "{what}: an array of shape {shape:?} holds {} numbers, more than the {MAX_ARRAY_ELEMENTS} (2^28) an array \
             may have; give transitions as scipy.sparse matrices or (rows, cols, probs) triples per action, and \
             rewards through features and weights",
            shape.iter().map(|&d| d as u128).product::<u128>()
        ))),
    }
}

/// `numpy.asarray(obj, dtype=float64)`, after checking its size.
pub(crate) fn floats(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Array<f64>> {
    check_size(obj, what)?;
    let np = obj.py().import("numpy")?;
    // numpy would drop the imaginary part with a warning.
    if np.call_method1("iscomplexobj", (obj,))?.extract::<bool>()? {
        return Err(invalid(format!("{what}: complex numbers; expected real ones")));
    }
    let array = np
        .call_method1("asarray", (obj, "float64"))
        .map_err(|e| invalid(format!("{what}: expected an array of numbers ({e})")))?;
    let array: PyReadonlyArrayDyn<'_, f64> =
        array.extract().map_err(|e| invalid(format!("{what}: expected an array of numbers ({e})")))?;
    let view = array.as_array();
    Ok(Array { shape: view.shape().to_vec(), data: view.iter().copied().collect() })
}

/// `numpy.shape(obj)`: an array's shape without copying it.
pub(crate) fn shape(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<usize>> {
    let np = obj.py().import("numpy")?;
    np.call_method1("shape", (obj,))
        .and_then(|s| s.extract())
        .map_err(|e| invalid(format!("{what}: expected an array of numbers ({e})")))
}

/// An array of integers (any integer dtype; an empty list too). Floats are refused rather than
/// truncated.
pub(crate) fn ints(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Array<i64>> {
    check_size(obj, what)?;
    let np = obj.py().import("numpy")?;
    let array = np
        .call_method1("asarray", (obj,))
        .map_err(|e| invalid(format!("{what}: expected an array of integers ({e})")))?;
    let size: usize = array.getattr("size")?.extract()?;
    let kind: String = array.getattr("dtype")?.getattr("kind")?.extract()?;
    if size > 0 && kind != "i" && kind != "u" {
        let dtype = array.getattr("dtype")?.str()?.to_string();
        return Err(invalid(format!("{what}: expected integers, got an array of dtype {dtype}")));
    }
    if size > 0 && kind == "u" && array.call_method0("max")?.extract::<u64>()? > i64::MAX as u64 {
        return Err(invalid(format!("{what}: a value above {} (2^63 - 1)", i64::MAX)));
    }
    let array = array.call_method1("astype", ("int64",))?;
    let array: PyReadonlyArrayDyn<'_, i64> = array.extract()?;
    let view = array.as_array();
    Ok(Array { shape: view.shape().to_vec(), data: view.iter().copied().collect() })
}

/// An integer as an index below `bound`.
pub(crate) fn index(value: i64, bound: usize, what: &str) -> PyResult<usize> {
    match usize::try_from(value) {
        Ok(i) if i < bound => Ok(i),
        _ => Err(invalid(format!("{what}: {value} is out of range (expected 0 to {})", bound as i64 - 1))),
    }
}

/// A 1-D float64 array.
pub(crate) fn vector<'py>(py: Python<'py>, values: Vec<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, values)
}

/// A 2-D array of `rows` rows from row-major values.
pub(crate) fn matrix<'py, T: numpy::Element>(
    py: Python<'py>,
    rows: usize,
    cols: usize,
    values: Vec<T>,
) -> PyResult<Bound<'py, PyAny>> {
    debug_assert_eq!(values.len(), rows * cols);
    Ok(PyArray1::from_vec(py, values).reshape([rows, cols])?.into_any())
}
