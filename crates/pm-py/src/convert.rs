//! Conversions between Python objects and the Rust side: values to `toml::Value` (for
//! scenario dicts, overrides and parameter dicts), array arguments with shape checks,
//! and `Vec<f64>` buffers to numpy arrays without copies.

use numpy::ndarray::{Array2, Array3, ArrayD, IxDyn};
use numpy::{Element, PyArray1, PyArray2, PyArray3, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde::de::DeserializeOwned;
use toml::{Table, Value};

use crate::errors::err;

/// A Python value as a TOML value; `path` names it in errors. `None` entries of a dict
/// are left out (TOML has no null: an absent optional).
pub fn to_toml(obj: &Bound<'_, PyAny>, path: &str) -> PyResult<Value> {
    if obj.is_instance_of::<PyBool>() {
        return Ok(Value::Boolean(obj.extract::<bool>()?));
    }
    if obj.is_instance_of::<PyInt>() {
        return obj.extract::<i64>().map(Value::Integer).map_err(|_| err(format!("`{path}`: integer out of range")));
    }
    if obj.is_instance_of::<PyFloat>() {
        return Ok(Value::Float(obj.extract::<f64>()?));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Value::String(s.to_cow()?.into_owned()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut t = Table::new();
        for (k, v) in d.iter() {
            let key: String = k.extract().map_err(|_| err(format!("`{path}`: keys must be strings")))?;
            if v.is_none() {
                continue;
            }
            let sub = if path.is_empty() { key.clone() } else { format!("{path}.{key}") };
            t.insert(key, to_toml(&v, &sub)?);
        }
        return Ok(Value::Table(t));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let mut out = Vec::new();
        for (i, item) in obj.try_iter()?.enumerate() {
            let item = item?;
            if item.is_none() {
                return Err(err(format!("`{path}[{i}]`: None is not a value")));
            }
            out.push(to_toml(&item, &format!("{path}[{i}]"))?);
        }
        return Ok(Value::Array(out));
    }
    // numpy arrays and scalars (and anything else with `tolist`).
    if obj.hasattr("tolist")? {
        let plain = obj.call_method0("tolist")?;
        if !plain.is(obj) {
            return to_toml(&plain, path);
        }
    }
    let ty = obj.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into());
    Err(err(format!("`{path}`: unsupported value of type {ty}")))
}

/// A Rust parameter structure from a TOML value (the structure of the scenario files).
pub fn from_toml<T: DeserializeOwned>(v: Value, what: &str) -> PyResult<T> {
    v.try_into::<T>().map_err(|e| err(format!("bad {what}: {}", e.message().trim())))
}

/// A Python dict as a Rust parameter structure.
pub fn from_dict<T: DeserializeOwned>(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<T> {
    if !obj.is_instance_of::<PyDict>() {
        return Err(err(format!("`{what}` must be a dict")));
    }
    from_toml(to_toml(obj, "")?, what)
}

/// `obj` as a float64 numpy array (lists, scalars and arrays of any dtype).
pub fn as_array<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    if let Ok(a) = obj.cast::<PyArrayDyn<f64>>() {
        return Ok(a.clone());
    }
    if obj.is_instance_of::<PyString>() {
        return Err(err(format!("{name} must be numeric, not a string")));
    }
    let np = obj.py().import("numpy")?;
    let arr = np.call_method1("asarray", (obj, "float64")).map_err(|e| err(format!("{name} must be numeric: {e}")))?;
    arr.cast_into::<PyArrayDyn<f64>>().map_err(|_| err(format!("{name} must be numeric")))
}

fn shape_str(shape: &[usize]) -> String {
    match shape.len() {
        0 => "()".into(),
        1 => format!("({},)", shape[0]),
        _ => format!("({})", shape.iter().map(|s| s.to_string()).collect::<Vec<_>>().join(", ")),
    }
}

/// A vector argument of exactly `N` numbers (a scalar is accepted for `N = 1`).
pub fn fixed<const N: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; N]> {
    if N == 1 {
        if let Ok(x) = obj.cast::<PyFloat>() {
            return Ok([x.value(); N]);
        }
    }
    let a = as_array(obj, name)?;
    let shape = a.shape().to_vec();
    let ok = shape == [N] || (N == 1 && shape.is_empty());
    if !ok {
        return Err(err(format!("{name} must have shape ({N},), got {}", shape_str(&shape))));
    }
    let ro = a.readonly();
    let view = ro.as_array();
    let mut out = [0.0; N];
    for (o, v) in out.iter_mut().zip(view.iter()) {
        *o = *v;
    }
    Ok(out)
}

/// As [`fixed`], refusing NaN and infinities (model calls).
pub fn fixed_finite<const N: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; N]> {
    let v = fixed::<N>(obj, name)?;
    check_finite(&v, name)?;
    Ok(v)
}

/// A scalar-or-pair parameter: a number for both joints, or two numbers.
pub fn pair(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; 2]> {
    if let Ok(x) = obj.extract::<f64>() {
        if !obj.is_instance_of::<PyBool>() {
            return Ok([x, x]);
        }
    }
    fixed::<2>(obj, name)
}

/// Refuses non-finite entries, naming the argument.
pub fn check_finite(v: &[f64], name: &str) -> PyResult<()> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(err(format!("{name} must be finite (got NaN or infinity)")))
    }
}

/// Arguments broadcast against each other (numpy rules) for elementwise model calls.
pub struct Broadcast {
    /// The common shape (empty for scalars).
    pub shape: Vec<usize>,
    /// Each argument, broadcast and flattened in C order.
    pub args: Vec<Vec<f64>>,
}

/// Converts and broadcasts `args` (each with its name), refusing non-finite values.
pub fn broadcast(args: &[(&Bound<'_, PyAny>, &str)]) -> PyResult<Broadcast> {
    let mut arrays: Vec<ArrayD<f64>> = Vec::with_capacity(args.len());
    for (obj, name) in args {
        let a = as_array(obj, name)?;
        let owned = a.readonly().as_array().to_owned();
        if !owned.iter().all(|x| x.is_finite()) {
            return Err(err(format!("{name} must be finite (got NaN or infinity)")));
        }
        arrays.push(owned);
    }
    let ndim = arrays.iter().map(|a| a.ndim()).max().unwrap_or(0);
    let mut shape = vec![1usize; ndim];
    for a in &arrays {
        let off = ndim - a.ndim();
        for (i, &d) in a.shape().iter().enumerate() {
            let s = &mut shape[off + i];
            if *s == 1 {
                *s = d;
            } else if d != 1 && d != *s {
                let shapes: Vec<String> = arrays.iter().map(|a| shape_str(a.shape())).collect();
                let names: Vec<&str> = args.iter().map(|a| a.1).collect();
                return Err(err(format!(
                    "{} cannot be broadcast together: shapes {}",
                    names.join(", "),
                    shapes.join(", ")
                )));
            }
        }
    }
    let mut out = Vec::with_capacity(arrays.len());
    for a in &arrays {
        let view = a.broadcast(IxDyn(&shape)).ok_or_else(|| err("cannot broadcast arguments"))?;
        out.push(view.iter().copied().collect());
    }
    Ok(Broadcast { shape, args: out })
}

/// A broadcast result: a float for scalar inputs, else an array of the common shape.
pub fn shaped(py: Python<'_>, shape: &[usize], v: Vec<f64>) -> PyResult<Py<PyAny>> {
    if shape.is_empty() {
        let x = v.first().copied().unwrap_or(f64::NAN);
        return Ok(PyFloat::new(py, x).into_any().unbind());
    }
    let a = ArrayD::from_shape_vec(IxDyn(shape), v).map_err(|e| err(e.to_string()))?;
    Ok(PyArrayDyn::from_owned_array(py, a).into_any().unbind())
}

/// A vector and a matrix (`(a, G)`, `(λ, μ)`).
pub type VecMat<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>);

/// A matrix and a vector (`(A, B)`).
pub type MatVec<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<f64>>);

/// A 1-D array from a vector (no copy).
pub fn arr1<'py, T: Element>(py: Python<'py>, v: Vec<T>) -> Bound<'py, PyArray1<T>> {
    PyArray1::from_vec(py, v)
}

/// A C-order `(rows, cols)` array from a flat vector (no copy).
pub fn arr2<'py, T: Element>(py: Python<'py>, v: Vec<T>, cols: usize) -> PyResult<Bound<'py, PyArray2<T>>> {
    let rows = v.len().checked_div(cols).unwrap_or(0);
    let a = Array2::from_shape_vec((rows, cols), v).map_err(|e| err(e.to_string()))?;
    Ok(PyArray2::from_owned_array(py, a))
}

/// A C-order `(n, a, b)` array from a flat vector (no copy).
pub fn arr3<'py, T: Element>(py: Python<'py>, v: Vec<T>, a: usize, b: usize) -> PyResult<Bound<'py, PyArray3<T>>> {
    let rows = v.len().checked_div(a * b).unwrap_or(0);
    let arr = Array3::from_shape_vec((rows, a, b), v).map_err(|e| err(e.to_string()))?;
    Ok(PyArray3::from_owned_array(py, arr))
}
