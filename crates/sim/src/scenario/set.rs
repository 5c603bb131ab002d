//! `--set key=value`: edit a scenario document by dotted path.
//!
//! Grammar: `key = segment ("." segment)*`, `segment = name ("[" index "]")*`,
//! names are TOML bare keys (`A-Za-z0-9_-`). Missing tables along the path
//! are created; array indices must exist (or equal the length, to append).
//! The value is parsed as a TOML literal; if that fails it is a string.

use super::ScenarioError;
use toml::{Table, Value};

enum Step {
    Key(String),
    Index(usize),
}

fn bad(expr: &str, reason: impl Into<String>) -> ScenarioError {
    ScenarioError::BadSet {
        expr: expr.to_string(),
        reason: reason.into(),
    }
}

fn parse_path(expr: &str, key: &str) -> Result<Vec<Step>, ScenarioError> {
    let mut steps = Vec::new();
    if key.is_empty() {
        return Err(bad(expr, "empty key"));
    }
    for segment in key.split('.') {
        let (name, mut rest) = match segment.find('[') {
            Some(i) => (&segment[..i], &segment[i..]),
            None => (segment, ""),
        };
        if name.is_empty()
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        {
            return Err(bad(
                expr,
                format!("`{segment}` is not a key (use letters, digits, `_`, `-`)"),
            ));
        }
        steps.push(Step::Key(name.to_string()));
        while !rest.is_empty() {
            let close = rest
                .find(']')
                .filter(|_| rest.starts_with('['))
                .ok_or_else(|| bad(expr, format!("malformed index in `{segment}`")))?;
            let index: usize = rest[1..close]
                .parse()
                .map_err(|_| bad(expr, format!("`{}` is not an array index", &rest[1..close])))?;
            steps.push(Step::Index(index));
            rest = &rest[close + 1..];
        }
    }
    Ok(steps)
}

/// The value of `--set key=value`: a TOML literal, else a string.
fn parse_value(text: &str) -> Value {
    let text = text.trim();
    match toml::from_str::<Table>(&format!("v = {text}")) {
        Ok(mut t) => t
            .remove("v")
            .unwrap_or_else(|| Value::String(text.to_string())),
        Err(_) => Value::String(text.to_string()),
    }
}

fn slot<'a>(
    expr: &str,
    current: &'a mut Value,
    step: &Step,
) -> Result<&'a mut Value, ScenarioError> {
    match (current, step) {
        (Value::Table(t), Step::Key(k)) => Ok(t
            .entry(k.clone())
            .or_insert_with(|| Value::Table(Table::new()))),
        (Value::Array(a), Step::Index(i)) => {
            let len = a.len();
            if *i == len {
                a.push(Value::Table(Table::new()));
            }
            a.get_mut(*i).ok_or_else(|| {
                bad(
                    expr,
                    format!("index {i} is out of range (the array has {len} entries)"),
                )
            })
        }
        (other, Step::Key(k)) => Err(bad(
            expr,
            format!("cannot take key `{k}` of a {} value", other.type_str()),
        )),
        (other, Step::Index(i)) => Err(bad(
            expr,
            format!("cannot take index [{i}] of a {} value", other.type_str()),
        )),
    }
}

/// Apply one `key=value` to the document.
pub(super) fn apply(doc: &mut Table, expr: &str) -> Result<(), ScenarioError> {
    let (key, value) = expr
        .split_once('=')
        .ok_or_else(|| bad(expr, "expected `key=value`"))?;
    let steps = parse_path(expr, key.trim())?;
    let value = parse_value(value);
    let mut root = Value::Table(std::mem::take(doc));
    let result = (|| {
        let mut current = &mut root;
        for step in &steps {
            current = slot(expr, current, step)?;
        }
        *current = value;
        Ok(())
    })();
    if let Value::Table(t) = root {
        *doc = t;
    }
    result
}

#[cfg(test)]
mod tests {
    // Law: a --set writes exactly the addressed slot, creating tables on the
    // way, and refuses malformed paths and out-of-range indices.
    use super::*;

    fn doc() -> Table {
        toml::from_str("a = 1\n[b]\nc = [1.0, 2.0]\n").unwrap()
    }

    #[test]
    fn sets_nested_and_indexed_values() {
        let mut d = doc();
        apply(&mut d, "b.c[1]=5.5").unwrap();
        apply(&mut d, "x.y.z=true").unwrap();
        apply(&mut d, "a=hello").unwrap();
        apply(&mut d, "b.c[2]=7").unwrap();
        assert_eq!(d["b"]["c"].as_array().unwrap()[1].as_float(), Some(5.5));
        assert_eq!(d["b"]["c"].as_array().unwrap()[2].as_integer(), Some(7));
        assert_eq!(d["x"]["y"]["z"].as_bool(), Some(true));
        assert_eq!(d["a"].as_str(), Some("hello"));
    }

    #[test]
    fn refuses_bad_paths() {
        for e in [
            "noequals", "=3", "a.b=1", "b.c[9]=1", "b.c[x]=1", "b..c=1", "b.c[1=1", "b c=1",
        ] {
            let mut d = doc();
            assert!(
                matches!(apply(&mut d, e), Err(ScenarioError::BadSet { .. })),
                "{e} should be refused"
            );
        }
    }
}
