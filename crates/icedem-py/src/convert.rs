//! Values between Python and JSON (summaries, standard breakdowns, check figures) and between
//! Python and TOML (scenario keys).

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

/// A JSON value as the Python object `json.loads` would give.
pub fn json_to_py(py: Python<'_>, v: &serde_json::Value) -> PyResult<Py<PyAny>> {
    use serde_json::Value;
    Ok(match v {
        Value::Null => py.None(),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any().unbind(),
        Value::Number(n) => match (n.as_i64(), n.as_u64()) {
            (Some(i), _) => i.into_pyobject(py)?.into_any().unbind(),
            (None, Some(u)) => u.into_pyobject(py)?.into_any().unbind(),
            _ => PyFloat::new(py, n.as_f64().unwrap_or(f64::NAN))
                .into_any()
                .unbind(),
        },
        Value::String(s) => PyString::new(py, s).into_any().unbind(),
        Value::Array(a) => {
            let list = PyList::empty(py);
            for x in a {
                list.append(json_to_py(py, x)?)?;
            }
            list.into_any().unbind()
        }
        Value::Object(o) => {
            let dict = PyDict::new(py);
            for (k, x) in o {
                dict.set_item(k, json_to_py(py, x)?)?;
            }
            dict.into_any().unbind()
        }
    })
}

/// A TOML value as a Python object (numbers, strings, booleans, lists, dicts; a date as its
/// text).
pub fn toml_to_py(py: Python<'_>, v: &toml_edit::Value) -> PyResult<Py<PyAny>> {
    use toml_edit::Value;
    Ok(match v {
        Value::String(s) => PyString::new(py, s.value()).into_any().unbind(),
        Value::Integer(i) => i.value().into_pyobject(py)?.into_any().unbind(),
        Value::Float(f) => PyFloat::new(py, *f.value()).into_any().unbind(),
        Value::Boolean(b) => PyBool::new(py, *b.value()).to_owned().into_any().unbind(),
        Value::Datetime(d) => PyString::new(py, &d.value().to_string())
            .into_any()
            .unbind(),
        Value::Array(a) => {
            let list = PyList::empty(py);
            for x in a.iter() {
                list.append(toml_to_py(py, x)?)?;
            }
            list.into_any().unbind()
        }
        Value::InlineTable(t) => {
            let dict = PyDict::new(py);
            for (k, x) in t.iter() {
                dict.set_item(k, toml_to_py(py, x)?)?;
            }
            dict.into_any().unbind()
        }
    })
}

/// A TOML item (a value, a table or an array of tables) as a Python object.
pub fn item_to_py(py: Python<'_>, item: &toml_edit::Item) -> PyResult<Py<PyAny>> {
    use toml_edit::Item;
    Ok(match item {
        Item::None => py.None(),
        Item::Value(v) => toml_to_py(py, v)?,
        Item::Table(t) => {
            let dict = PyDict::new(py);
            for (k, x) in t.iter() {
                dict.set_item(k, item_to_py(py, x)?)?;
            }
            dict.into_any().unbind()
        }
        Item::ArrayOfTables(a) => {
            let list = PyList::empty(py);
            for t in a.iter() {
                let dict = PyDict::new(py);
                for (k, x) in t.iter() {
                    dict.set_item(k, item_to_py(py, x)?)?;
                }
                list.append(dict)?;
            }
            list.into_any().unbind()
        }
    })
}

/// A Python value as a TOML value; `float` asks for a whole number to be written as a real
/// (`1` → `1.0`, for a key that takes a number: the file then reads as the key's type).
/// NumPy scalars and arrays are taken through their `tolist()`.
pub fn py_to_toml(v: &Bound<'_, PyAny>, float: bool) -> PyResult<toml_edit::Value> {
    let v = if !v.is_instance_of::<PyList>() && v.hasattr("tolist")? {
        v.call_method0("tolist")?
    } else {
        v.clone()
    };
    if v.is_instance_of::<PyBool>() {
        return Ok(toml_edit::Value::from(v.extract::<bool>()?));
    }
    if v.is_instance_of::<PyInt>() {
        let i: i64 = v.extract()?;
        return Ok(if float {
            toml_edit::Value::from(i as f64)
        } else {
            toml_edit::Value::from(i)
        });
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml_edit::Value::from(v.extract::<f64>()?));
    }
    if let Ok(s) = v.cast::<PyString>() {
        return Ok(toml_edit::Value::from(s.to_cow()?.as_ref()));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml_edit::InlineTable::new();
        for (k, x) in d.iter() {
            t.insert(&k.extract::<String>()?, py_to_toml(&x, false)?);
        }
        return Ok(toml_edit::Value::InlineTable(t));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let mut a = toml_edit::Array::new();
        for x in v.try_iter()? {
            // The elements of a vector key are numbers: written as reals.
            a.push(py_to_toml(&x?, float)?);
        }
        return Ok(toml_edit::Value::Array(a));
    }
    Err(PyTypeError::new_err(format!(
        "a scenario value is a number, a string, a bool, a list or a dict, not {}",
        v.get_type().name()?
    )))
}
