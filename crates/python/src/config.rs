//! Experiment configs from Python: a named experiment, a TOML file or TOML text, with keyword
//! overrides merged into the TOML table and checked by `ExperimentConfig::from_toml`, so a bad
//! value raises `ValueError` with the same field, value and allowed range as `deictic run`.

use deictic_experiments::config::{named, named_experiments, ConfigError, ExperimentConfig};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

/// A Python value as a TOML value; `path` names it in the error.
fn to_toml(value: &Bound<'_, PyAny>, path: &str) -> PyResult<toml::Value> {
    if value.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(value.extract()?));
    }
    if value.is_instance_of::<PyInt>() {
        return value
            .extract::<i64>()
            .map(toml::Value::Integer)
            .map_err(|_| {
                PyValueError::new_err(format!(
                    "{path} = {value}: must fit in a signed 64-bit integer"
                ))
            });
    }
    if value.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(value.extract()?));
    }
    if value.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(value.extract()?));
    }
    if let Ok(dict) = value.downcast::<PyDict>() {
        let mut table = toml::Table::new();
        for (k, v) in dict.iter() {
            let key: String = k.extract().map_err(|_| {
                PyValueError::new_err(format!("{path}: keys must be strings, found {k}"))
            })?;
            let sub = format!("{path}.{key}");
            table.insert(key, to_toml(&v, &sub)?);
        }
        return Ok(toml::Value::Table(table));
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let items: Vec<Bound<'_, PyAny>> = value.extract()?;
        return items
            .iter()
            .enumerate()
            .map(|(i, v)| to_toml(v, &format!("{path}[{i}]")))
            .collect::<PyResult<Vec<_>>>()
            .map(toml::Value::Array);
    }
    Err(PyValueError::new_err(format!(
        "{path} = {value}: must be a bool, int, float, str or dict, found {}",
        value.get_type().name()?
    )))
}

/// The names of the named experiments, comma-separated.
fn known_names() -> String {
    named_experiments()
        .iter()
        .map(|c| c.name.clone())
        .collect::<Vec<_>>()
        .join(", ")
}

/// A config error as Python's `ValueError`, with the message `deictic run` prints (the field's
/// TOML path, e.g. `task.generator.n_blocks`, its value and what is allowed).
pub fn value_error(e: ConfigError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// The base config named by `source`: a named experiment, a TOML file's path, or TOML text (any
/// text with a newline or an `=`).
pub fn base_config(source: &str) -> PyResult<ExperimentConfig> {
    if let Ok(c) = named(source) {
        return Ok(c);
    }
    let path = std::path::Path::new(source);
    if !source.contains('\n') && path.is_file() {
        let text = std::fs::read_to_string(path)
            .map_err(|e| PyValueError::new_err(format!("config {source}: {e}")))?;
        return ExperimentConfig::from_toml(&text)
            .map_err(|e| PyValueError::new_err(format!("config {source}: {e}")));
    }
    if source.contains('\n') || source.contains('=') {
        return ExperimentConfig::from_toml(source).map_err(value_error);
    }
    // Meant as a file (a .toml name or a path), but there is none.
    if source.ends_with(".toml") || source.contains(std::path::MAIN_SEPARATOR) {
        let why = if path.is_dir() {
            "is a folder".to_string()
        } else {
            match std::fs::metadata(path) {
                Err(e) => e.to_string(),
                Ok(_) => "is not a file".to_string(),
            }
        };
        return Err(PyValueError::new_err(format!(
            "config = {source:?}: cannot read the config file ({why}); give a TOML file's \
             path, TOML text or a named experiment (deictic.experiments())"
        )));
    }
    Err(PyValueError::new_err(format!(
        "config = {source:?}: must be a named experiment ({}), a TOML file's path or TOML text",
        known_names()
    )))
}

/// `base` with the entries of `overrides` merged in: each key is a dotted TOML path
/// (`task.generator`, `learner.alpha`, `n_quit`, ...). A table value that names its `kind`
/// replaces the table at that path (a generator or learner of that kind, its other fields at
/// their defaults); one without a `kind` changes the named fields of the table there. A `kind`
/// set by its own path (`learner.kind`) to another kind than the table's starts that table
/// afresh, so that the fields of the old kind are not carried over. Entries that set a kind are
/// applied first, outer tables before inner ones, so the order of the dict does not matter. The
/// result is checked.
pub fn with_overrides(
    base: &ExperimentConfig,
    overrides: &Bound<'_, PyDict>,
) -> PyResult<ExperimentConfig> {
    let mut doc: toml::Table =
        toml::from_str(&base.to_toml().map_err(value_error)?).expect("a checked config reparses");
    let mut entries = Vec::new();
    for (k, v) in overrides.iter() {
        if v.is_none() {
            continue;
        }
        let key: String = k.extract()?;
        let value = to_toml(&v, &key)?;
        entries.push((key, value));
    }
    // The depth of the table whose kind an entry sets (`learner.kind` and a `learner` table with
    // a kind: 1; `learner.suppression.kind`: 2), or `None` if it sets no kind.
    let kind_depth = |(key, value): &(String, toml::Value)| {
        let depth = key.split('.').count();
        if key == "kind" || key.ends_with(".kind") {
            Some(depth - 1)
        } else if value.as_table().is_some_and(|t| t.contains_key("kind")) {
            Some(depth)
        } else {
            None
        }
    };
    // A stable sort: the kinds first, outer tables before the tables inside them (a learner's new
    // kind would clear a suppression set before it), then the rest, each in the caller's order.
    entries.sort_by_key(|e| match kind_depth(e) {
        Some(depth) => (0, depth),
        None => (1, 0),
    });
    for (key, value) in entries {
        let mut parts: Vec<&str> = key.split('.').collect();
        let last = parts.pop().expect("split gives one part at least");
        let mut table = &mut doc;
        for p in parts {
            table = table
                .entry(p)
                .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                .as_table_mut()
                .ok_or_else(|| PyValueError::new_err(format!("{key}: {p} is not a table")))?;
        }
        if last == "kind" && table.get("kind").is_some_and(|old| *old != value) {
            table.clear();
        }
        match (table.get_mut(last), value) {
            (Some(toml::Value::Table(old)), toml::Value::Table(new))
                if !new.contains_key("kind") =>
            {
                old.extend(new);
            }
            (_, value) => {
                table.insert(last.to_string(), value);
            }
        }
    }
    let text = toml::to_string(&doc).map_err(|e| PyValueError::new_err(e.to_string()))?;
    // The message's first line names the field; the rest would quote the generated TOML text,
    // which the caller never wrote.
    ExperimentConfig::from_toml(&text).map_err(|e| {
        let message = e.to_string();
        let first = message
            .split("\nTOML parse error")
            .next()
            .and_then(|m| m.split("\nat line ").next())
            .unwrap_or(&message);
        PyValueError::new_err(first.to_string())
    })
}
