//! Arguments from Python: vectors of numbers, `set` overrides as TOML
//! literals; results to Python: NumPy arrays.
//!
//! **Vectors.** Every vector argument is a 1-D array-like of exactly the
//! length the call needs, of finite real numbers. A `float64` NumPy array
//! of that length is read in place, whatever its strides (a slice such as
//! `x[::2]` or a column of a matrix is fine), without a copy or an
//! allocation; anything else (an integer or `float32` array, a list, a
//! tuple) is converted with `numpy.asarray` and then `astype(float64)`.
//! Refused, with a `ValueError` that names the argument and the expected
//! shape: another shape (`(1, 3)` for `(3,)`), a dtype that is not real
//! numbers (bool, complex, object, strings), and NaN or infinite entries.

use numpy::ndarray::Array2;
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArrayDescrMethods, PyArrayMethods, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

use crate::errors::{ScenarioError, arg_error};

/// `(n,)` as Python writes a shape.
fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        dims => format!(
            "({})",
            dims.iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// Copy the `out.len()` entries of `arr` into `out`, refusing a wrong
/// length and non-finite entries. Reads element by element through the
/// array's strides (no borrow of the whole buffer, no allocation).
fn copy_f64(name: &str, arr: &Bound<'_, PyArray1<f64>>, out: &mut [f64]) -> PyResult<()> {
    let len = arr.len();
    if len != out.len() {
        return Err(arg_error(
            name,
            format!(
                "expected shape {}, got shape {}",
                shape_text(&[out.len()]),
                shape_text(&[len])
            ),
        ));
    }
    for (i, o) in out.iter_mut().enumerate() {
        let v = arr
            .get_owned([i])
            .ok_or_else(|| arg_error(name, format!("entry [{i}] cannot be read (shape {len})")))?;
        if !v.is_finite() {
            return Err(arg_error(
                name,
                format!(
                    "entry [{i}] is {v}; expected finite numbers, shape {}",
                    shape_text(&[out.len()])
                ),
            ));
        }
        *o = v;
    }
    Ok(())
}

/// Argument `name` as a `float64` NumPy array of shape `(n,)` (converted if
/// need be; see the module docs).
fn as_f64_array<'py>(
    name: &str,
    obj: &Bound<'py, PyAny>,
    n: usize,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let py = obj.py();
    let expected = shape_text(&[n]);
    let arr = match obj.cast::<PyUntypedArray>() {
        Ok(a) => a.clone(),
        Err(_) => {
            let np = py.import("numpy")?;
            let converted = np.call_method1("asarray", (obj,)).map_err(|e| {
                arg_error(
                    name,
                    format!(
                        "expected an array of shape {expected} of numbers, got {}: {e}",
                        type_name(obj)
                    ),
                )
            })?;
            converted.cast_into::<PyUntypedArray>().map_err(|_| {
                arg_error(
                    name,
                    format!(
                        "expected an array of shape {expected} of numbers, got {}",
                        type_name(obj)
                    ),
                )
            })?
        }
    };
    if arr.shape() != [n] {
        return Err(arg_error(
            name,
            format!(
                "expected shape {expected}, got shape {}",
                shape_text(arr.shape())
            ),
        ));
    }
    let dtype = arr.dtype();
    if !matches!(dtype.kind(), b'f' | b'i' | b'u') {
        return Err(arg_error(
            name,
            format!("expected real numbers (float64, shape {expected}), got dtype {dtype}"),
        ));
    }
    let converted = arr.call_method1("astype", ("float64",))?;
    converted
        .cast_into::<PyArray1<f64>>()
        .map_err(|_| arg_error(name, format!("cannot be converted to float64 {expected}")))
}

/// Read argument `name`, a vector of `out.len()` finite numbers, into `out`
/// (module docs). A `float64` array is read without allocating.
pub(crate) fn read_vec(name: &str, obj: &Bound<'_, PyAny>, out: &mut [f64]) -> PyResult<()> {
    if let Ok(arr) = obj.cast::<PyArray1<f64>>() {
        return copy_f64(name, arr, out);
    }
    let arr = as_f64_array(name, obj, out.len())?;
    copy_f64(name, &arr, out)
}

/// A finite scalar argument.
pub(crate) fn finite(name: &str, v: f64) -> PyResult<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(arg_error(name, format!("is {v}; expected a finite number")))
    }
}

/// The type name of `obj`, for messages.
pub(crate) fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map_or_else(|_| "object".to_string(), |n| n.to_string())
}

/// A vector as a new 1-D `float64` array.
pub(crate) fn array1<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// `rows x cols` values, row-major, as a new 2-D `float64` array.
pub(crate) fn array2(
    py: Python<'_>,
    rows: usize,
    cols: usize,
    data: Vec<f64>,
) -> PyResult<Bound<'_, PyArray2<f64>>> {
    Array2::from_shape_vec((rows, cols), data)
        .map(|a| a.into_pyarray(py))
        .map_err(|e| PyRuntimeError::new_err(format!("array of {rows} x {cols}: {e}")))
}

/// `x` as a TOML float literal that reads back as the same `f64` (and as a
/// float, not an integer): `nan`, `inf`, `-inf` for the non-finite values,
/// which the scenario's validation then refuses naming the field.
fn float_literal(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf".into() } else { "-inf".into() }
    } else {
        sim::sweep::dist::float_literal(x)
    }
}

/// A quoted TOML string.
fn string_literal(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}

/// The TOML literal of a Python value: `bool` (`true`), `int` (in TOML's
/// 64-bit range), `float` (shortest round-trip form), `str` (quoted), an
/// `os.PathLike` (as its path string), a list or tuple of these (a TOML
/// array), a dict with string keys (an inline table), a NumPy scalar or
/// array (through `tolist()`). `what` names the value for a refusal.
pub(crate) fn toml_literal(what: &str, v: &Bound<'_, PyAny>) -> PyResult<String> {
    let refuse = |reason: String| ScenarioError::new_err(format!("{what}: {reason}"));
    if v.is_instance_of::<PyBool>() {
        return Ok(if v.is_truthy()? { "true" } else { "false" }.into());
    }
    if v.is_instance_of::<PyInt>() {
        let i: i64 = v.extract().map_err(|_| {
            refuse(format!(
                "the integer {v} is outside TOML's range (a signed 64-bit integer)"
            ))
        })?;
        return Ok(i.to_string());
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(float_literal(v.extract::<f64>()?));
    }
    if let Ok(s) = v.cast::<PyString>() {
        return Ok(string_literal(s.to_str()?));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let mut items = Vec::new();
        for (i, item) in v.try_iter()?.enumerate() {
            items.push(toml_literal(&format!("{what}[{i}]"), &item?)?);
        }
        return Ok(format!("[{}]", items.join(", ")));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut items = Vec::new();
        for (k, item) in d.iter() {
            let key: String = k
                .extract()
                .map_err(|_| refuse(format!("a table key must be a str, got {}", type_name(&k))))?;
            let value = toml_literal(&format!("{what}.{key}"), &item)?;
            items.push(format!("{} = {value}", string_literal(&key)));
        }
        return Ok(format!("{{ {} }}", items.join(", ")));
    }
    if v.hasattr("__fspath__")? {
        let os = v.py().import("os")?;
        let path = os.call_method1("fspath", (v,))?;
        return toml_literal(what, &path);
    }
    // NumPy scalars and arrays: their Python values.
    if v.hasattr("tolist")? && v.hasattr("dtype")? {
        let plain = v.call_method0("tolist")?;
        return toml_literal(what, &plain);
    }
    Err(refuse(format!(
        "cannot write a value of type {} in TOML (bool, int, float, str, or a list of them)",
        type_name(v)
    )))
}

/// The `key=value` overrides of a `set` argument (a dict of dotted path to
/// value, applied in its order), as the CLI's `--set` takes them.
pub(crate) fn set_exprs(set: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<String>> {
    let Some(set) = set else {
        return Ok(Vec::new());
    };
    if set.is_none() {
        return Ok(Vec::new());
    }
    let dict = set.cast::<PyDict>().map_err(|_| {
        ScenarioError::new_err(format!(
            "set: expected a dict of dotted path to value (e.g. {{\"sim.ts\": 5e-5}}), got {}",
            type_name(set)
        ))
    })?;
    let mut exprs = Vec::with_capacity(dict.len());
    for (k, v) in dict.iter() {
        let key: String = k.extract().map_err(|_| {
            ScenarioError::new_err(format!(
                "set: a key must be a dotted path (str), got {}",
                type_name(&k)
            ))
        })?;
        if key.contains('=') {
            return Err(ScenarioError::new_err(format!(
                "set: the key `{key}` contains `=`; give the path alone (e.g. \"sim.ts\")"
            )));
        }
        let value = toml_literal(&format!("set[{key:?}]"), &v)?;
        exprs.push(format!("{key}={value}"));
    }
    Ok(exprs)
}
