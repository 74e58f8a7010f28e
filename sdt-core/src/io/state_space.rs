//! A state-space model as JSON, the file `sdt reduce --out` writes: top-level
//! `a`, `b`, `c`, `d` (row-major nested arrays), `inputs`, `outputs`
//! (channel names), optional `states` (state names) and `name`.

use nalgebra::DMatrix;
use serde_json::Value;

use crate::error::{Error, Result};
use crate::linsys::StateSpace;

/// Whether `text` is a state-space JSON document (an object with the
/// top-level keys `a`, `b`, `c`, `d`) rather than a model description.
pub fn is_state_space_json(text: &str) -> bool {
    match serde_json::from_str::<Value>(text) {
        Ok(Value::Object(map)) => ["a", "b", "c", "d"].iter().all(|k| map.contains_key(*k)),
        _ => false,
    }
}

fn error(file: &str, key: &str, reason: impl Into<String>) -> Error {
    Error::spec(file, key, reason)
}

/// A list of strings at `key`.
fn names(map: &serde_json::Map<String, Value>, key: &str, file: &str) -> Result<Vec<String>> {
    let list = map
        .get(key)
        .ok_or_else(|| error(file, key, "missing: a list of names"))?
        .as_array()
        .ok_or_else(|| error(file, key, "expected a list of names"))?;
    list.iter()
        .enumerate()
        .map(|(k, v)| {
            v.as_str()
                .map(str::to_string)
                .ok_or_else(|| error(file, &format!("{key}[{k}]"), "expected a string"))
        })
        .collect()
}

/// The matrix at `key`, `rows x cols` (rows of `cols` finite numbers).
fn matrix(
    map: &serde_json::Map<String, Value>,
    key: &str,
    rows: usize,
    cols: usize,
    file: &str,
) -> Result<DMatrix<f64>> {
    let list = map
        .get(key)
        .and_then(Value::as_array)
        .ok_or_else(|| error(file, key, "expected a matrix (a list of rows)"))?;
    if list.len() != rows {
        return Err(error(
            file,
            key,
            format!("{} rows, expected {rows}", list.len()),
        ));
    }
    let mut m = DMatrix::zeros(rows, cols);
    for (i, row) in list.iter().enumerate() {
        let row = row
            .as_array()
            .ok_or_else(|| error(file, &format!("{key}[{i}]"), "expected a row (a list)"))?;
        if row.len() != cols {
            return Err(error(
                file,
                &format!("{key}[{i}]"),
                format!("{} entries, expected {cols}", row.len()),
            ));
        }
        for (j, x) in row.iter().enumerate() {
            m[(i, j)] = x.as_f64().filter(|x| x.is_finite()).ok_or_else(|| {
                error(
                    file,
                    &format!("{key}[{i}][{j}]"),
                    format!("expected a finite number, got {x}"),
                )
            })?;
        }
    }
    Ok(m)
}

/// Reads a state-space JSON document (module documentation); `file` names
/// it in errors, which give the key (`b[2]`, `d[0][1]`, ...) and the
/// reason. The sizes follow from `a` (states) and the channel lists.
/// Returns the model name (`name`, or `default_name` when absent) and the
/// model.
pub fn read_json(text: &str, file: &str, default_name: &str) -> Result<(String, StateSpace)> {
    let value: Value =
        serde_json::from_str(text).map_err(|e| error(file, "", format!("not valid JSON: {e}")))?;
    let map = value
        .as_object()
        .ok_or_else(|| error(file, "", "expected a JSON object"))?;
    let inputs = names(map, "inputs", file)?;
    let outputs = names(map, "outputs", file)?;
    let n = map
        .get("a")
        .and_then(Value::as_array)
        .ok_or_else(|| error(file, "a", "expected a matrix (a list of rows)"))?
        .len();
    let (nu, ny) = (inputs.len(), outputs.len());
    let a = matrix(map, "a", n, n, file)?;
    let b = matrix(map, "b", n, nu, file)?;
    let c = matrix(map, "c", ny, n, file)?;
    let d = matrix(map, "d", ny, nu, file)?;
    let mut sys = StateSpace::with_names(a, b, c, d, inputs, outputs)
        .map_err(|e| error(file, "", e.to_string()))?;
    if map.contains_key("states") {
        let states = names(map, "states", file)?;
        sys = sys
            .with_state_names(states)
            .map_err(|e| error(file, "states", e.to_string()))?;
    }
    let name = match map.get("name") {
        None => default_name.to_string(),
        Some(Value::String(s)) => s.clone(),
        Some(_) => return Err(error(file, "name", "expected a string")),
    };
    Ok((name, sys))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_a_model_and_names_bad_keys() {
        let text = r#"{"name": "m", "a": [[-1, 2], [0, -3]], "b": [[1], [0.5]],
            "c": [[1, 0]], "d": [[0.25]], "inputs": ["u"], "outputs": ["y"],
            "states": ["p", "q"]}"#;
        assert!(is_state_space_json(text));
        let (name, s) = read_json(text, "f.json", "f").unwrap();
        assert_eq!(name, "m");
        assert_eq!(s.a()[(0, 1)], 2.0);
        assert_eq!(s.d()[(0, 0)], 0.25);
        assert_eq!(s.state_names(), ["p", "q"]);
        assert_eq!(s.inputs(), ["u"]);
        let bad = text.replace("[[1], [0.5]]", "[[1], [null]]");
        let msg = read_json(&bad, "f.json", "f").unwrap_err().to_string();
        assert!(msg.contains("b[1][0]"), "{msg}");
        let bad = text.replace("[[1, 0]]", "[[1]]");
        let msg = read_json(&bad, "f.json", "f").unwrap_err().to_string();
        assert!(msg.contains("c[0]") && msg.contains("expected 2"), "{msg}");
        // No states: a static gain.
        let gain =
            r#"{"a": [], "b": [], "c": [[]], "d": [[2]], "inputs": ["u"], "outputs": ["y"]}"#;
        let (name, s) = read_json(gain, "g.json", "g").unwrap();
        assert_eq!((name.as_str(), s.nx()), ("g", 0));
        assert!(!is_state_space_json(r#"{"name": "x", "bodies": {}}"#));
    }
}
