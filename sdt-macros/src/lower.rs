//! The tree to JSON text (keys in order), with a map from every key path
//! (`bodies.sa1.modes[2].omega`, as in `Error::Spec`) to its tokens; then
//! deserialization section by section, so that independent mistakes are all
//! reported.

use std::collections::HashMap;

use proc_macro2::Span;
use sdt_core::spec::{
    BaseSpec, BodySpec, ClosureSpec, InputSpec, JointSpec, ModelSpec, OutputSpec, ParamSpec,
    ValueSpec,
};
use serde::de::DeserializeOwned;

use crate::tree::{Entry, Kind, Node, SpanError};

/// Where a key path is written.
#[derive(Debug, Clone, Copy)]
pub struct Place {
    /// The key (a table entry) or the first token of an array element.
    pub key: Span,
    /// The value's first and last tokens.
    pub first: Span,
    pub last: Span,
    /// The value is a table.
    pub table: bool,
}

/// Key paths to places; the root is `.`.
#[derive(Debug, Default)]
pub struct Places {
    map: HashMap<String, Place>,
    /// The bare names written in the value at a key path, with their spans.
    names: HashMap<String, Vec<(String, Span)>>,
}

impl Places {
    /// The place of `key`, or of its longest recorded prefix.
    pub fn find(&self, key: &str) -> Option<(&str, Place)> {
        let mut k = key;
        loop {
            if let Some((full, p)) = self.map.get_key_value(k) {
                return Some((full.as_str(), *p));
            }
            let cut = k.rfind(['.', '['])?;
            k = &k[..cut];
        }
    }

    /// An error of sdt-core at the tokens it is about: a
    /// [`sdt_core::Error::Spec`] at its key path, field and name, any other
    /// error at the whole model.
    pub fn of(&self, e: &sdt_core::Error) -> SpanError {
        match e {
            sdt_core::Error::Spec {
                key,
                field,
                name,
                reason,
                ..
            } => self.error(key, field.as_deref(), name.as_deref(), reason),
            e => self.error(".", None, None, &e.to_string()),
        }
    }

    /// An error at `key` (a key path of `Error::Spec`), pointing at the
    /// most precise tokens known: the entry `field` of the table at `key`
    /// (its key to its value), the bare name `name` written in the value,
    /// else the value (or a table's key).
    pub fn error(
        &self,
        key: &str,
        field: Option<&str>,
        name: Option<&str>,
        reason: &str,
    ) -> SpanError {
        let shown = if key.is_empty() || key == "." {
            reason.to_string()
        } else {
            format!("{key}: {reason}")
        };
        let Some((found, place)) = self.find(key) else {
            let s = Span::call_site();
            return SpanError::at(s, s, shown);
        };
        if place.table {
            if let Some(p) = field.and_then(|f| self.map.get(&join(found, f))) {
                return SpanError::at(p.key, p.last, shown);
            }
            if found == "." {
                let s = Span::call_site();
                return SpanError::at(s, s, shown);
            }
            return SpanError::at(place.key, place.key, shown);
        }
        // The name the error is about (the unknown `thetta` of
        // `angle = -thetta`), written as a bare token of the value: its own
        // span.
        if let (Some(name), Some(names)) = (name, self.names.get(found)) {
            if let Some((_, span)) = names.iter().find(|(n, _)| n == name) {
                return SpanError::at(*span, *span, shown);
            }
        }
        SpanError::at(place.first, place.last, shown)
    }
}

fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() || prefix == "." {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    }
}

/// JSON text of a value; records the places of it and everything inside.
pub fn json(node: &Node, path: &str, key: Span, places: &mut Places, out: &mut String) {
    places.map.insert(
        path.to_string(),
        Place {
            key,
            first: node.first,
            last: node.last,
            table: matches!(node.kind, Kind::Table(_)),
        },
    );
    if !node.names.is_empty() {
        places.names.insert(path.to_string(), node.names.clone());
    }
    match &node.kind {
        Kind::Table(entries) => {
            out.push('{');
            for (i, e) in entries.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                out.push_str(&serde_json::to_string(&e.key).expect("a string"));
                out.push(':');
                json(&e.value, &join(path, &e.key), e.key_span, places, out);
            }
            out.push('}');
        }
        Kind::Array(items) => {
            out.push('[');
            for (i, v) in items.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                json(v, &format!("{path}[{i}]"), v.first, places, out);
            }
            out.push(']');
        }
        Kind::Int(d) => out.push_str(d),
        Kind::Float(x) => out.push_str(&format!("{x:?}")),
        Kind::Str(s) => out.push_str(&serde_json::to_string(s).expect("a string")),
        Kind::Bool(b) => out.push_str(if *b { "true" } else { "false" }),
    }
}

/// serde_json appends " at line 1 column N" of the JSON text: not the user's.
fn strip_position(reason: &str) -> String {
    match reason.rfind(" at line ") {
        Some(k) => reason[..k].to_string(),
        None => reason.to_string(),
    }
}

/// JSON of a node alone.
fn text(node: &Node) -> String {
    let mut out = String::new();
    json(node, ".", node.first, &mut Places::default(), &mut out);
    out
}

/// `bodies.sa1.modes[2].omega` from serde's path, under `prefix`.
fn key_path(prefix: &str, path: &serde_path_to_error::Path) -> String {
    let mut out = prefix.to_string();
    for seg in path.iter() {
        match seg {
            serde_path_to_error::Segment::Seq { index } => out.push_str(&format!("[{index}]")),
            serde_path_to_error::Segment::Map { key }
            | serde_path_to_error::Segment::Enum { variant: key } => {
                out = join(&out, key);
            }
            serde_path_to_error::Segment::Unknown => {}
        }
    }
    out
}

fn check<T: DeserializeOwned>(
    node: &Node,
    key: &str,
    places: &Places,
    errors: &mut Vec<SpanError>,
) {
    let t = text(node);
    let mut de = serde_json::Deserializer::from_str(&t);
    if let Err(e) = serde_path_to_error::deserialize::<_, T>(&mut de) {
        let path = key_path(key, e.path());
        let reason = strip_position(&e.into_inner().to_string());
        errors.push(places.of(&sdt_core::spec::serde_error("sdt_model!", path, reason)));
    }
}

fn each_entry<T: DeserializeOwned>(
    e: &Entry,
    places: &Places,
    errors: &mut Vec<SpanError>,
    what: &str,
) {
    match &e.value.kind {
        Kind::Table(items) => {
            for item in items {
                check::<T>(
                    &item.value,
                    &format!("{}.{}", e.key, item.key),
                    places,
                    errors,
                );
            }
        }
        _ => errors.push(SpanError::at(
            e.value.first,
            e.value.last,
            format!(
                "`{}` is a table of {what}: `{} = {{ NAME: {{ ... }}, ... }}`",
                e.key, e.key
            ),
        )),
    }
}

fn each_item<T: DeserializeOwned>(
    e: &Entry,
    places: &Places,
    errors: &mut Vec<SpanError>,
    what: &str,
) {
    match &e.value.kind {
        Kind::Array(items) => {
            for (i, item) in items.iter().enumerate() {
                check::<T>(item, &format!("{}[{i}]", e.key), places, errors);
            }
        }
        _ => errors.push(SpanError::at(
            e.value.first,
            e.value.last,
            format!(
                "`{}` is a list of {what}: `{} = [{{ ... }}, ...]`",
                e.key, e.key
            ),
        )),
    }
}

/// The description as JSON text and its places; every structural error
/// (unknown or missing keys, wrong types) of every section.
pub fn lower(entries: &[Entry]) -> Result<(ModelSpec, String, Places), Vec<SpanError>> {
    let root = Node {
        kind: Kind::Table(entries.to_vec()),
        first: Span::call_site(),
        last: Span::call_site(),
        names: Vec::new(),
    };
    let mut places = Places::default();
    let mut out = String::new();
    json(&root, ".", Span::call_site(), &mut places, &mut out);
    let mut errors = Vec::new();
    for e in entries {
        match e.key.as_str() {
            "name" => check::<String>(&e.value, "name", &places, &mut errors),
            "constants" => each_entry::<ValueSpec>(e, &places, &mut errors, "constants"),
            "params" => each_entry::<ParamSpec>(e, &places, &mut errors, "parameters"),
            "bodies" => each_entry::<BodySpec>(e, &places, &mut errors, "bodies"),
            "joints" => each_entry::<JointSpec>(e, &places, &mut errors, "joints"),
            "closures" => each_item::<ClosureSpec>(e, &places, &mut errors, "closures"),
            "base" => check::<BaseSpec>(&e.value, "base", &places, &mut errors),
            "inputs" => each_item::<InputSpec>(e, &places, &mut errors, "inputs"),
            "outputs" => each_item::<OutputSpec>(e, &places, &mut errors, "outputs"),
            other => errors.push(SpanError::at(
                e.key_span,
                e.key_span,
                format!("unknown key `{other}` (expected name, constants, params, bodies, joints, closures, base, inputs, outputs)"),
            )),
        }
    }
    for required in ["name", "bodies", "base"] {
        if !entries.iter().any(|e| e.key == required) {
            let s = Span::call_site();
            let example = match required {
                "name" => "name = \"my_model\"",
                "bodies" => "bodies: { hub: { kind = \"rigid\", ... } }",
                _ => "base: { body = \"hub\", point = \"B\", free = true }",
            };
            errors.push(SpanError::at(
                s,
                s,
                format!("the model has no `{required}` (e.g. `{example}`)"),
            ));
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    match ModelSpec::from_json(&out, "sdt_model!") {
        Ok(spec) => Ok((spec, out, places)),
        Err(sdt_core::Error::Spec {
            key,
            field,
            name,
            reason,
            ..
        }) => Err(vec![places.error(
            &key,
            field.as_deref(),
            name.as_deref(),
            &strip_position(&reason),
        )]),
        Err(e) => Err(vec![places.of(&e)]),
    }
}
