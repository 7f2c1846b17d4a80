//! Reading a scenario: TOML text → table → `--set` overrides → non-finite check → typed
//! [`Scenario`] with the path of any failing field.

use crate::error::ScenarioError;
use crate::types::Scenario;
use toml::{Table, Value};

/// One `--set dotted.key=value` override. Array elements are addressed as `key[i]` or `key.i`;
/// the value is read as a TOML value (number, boolean, array, quoted string) or, if it is not
/// one, as a bare string (so `law=no-orientation` works without quotes).
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// The argument as given.
    pub arg: String,
    /// Path segments.
    pub path: Vec<Segment>,
    /// The value to set.
    pub value: Value,
}

/// One step of an override path.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Segment {
    /// A table key.
    Key(String),
    /// An array index.
    Index(usize),
}

impl Override {
    /// Parses `key=value`.
    ///
    /// # Errors
    /// No `=`, an empty key or segment, or a malformed index.
    pub fn parse(arg: &str, file: &str) -> Result<Self, ScenarioError> {
        let err = |reason: String| ScenarioError::Override {
            file: file.to_owned(),
            arg: arg.to_owned(),
            reason,
        };
        let Some((key, raw)) = arg.split_once('=') else {
            return Err(err("expected `dotted.key=value`".to_owned()));
        };
        let key = key.trim();
        let mut path = Vec::new();
        for part in key.split('.') {
            let (name, mut rest) = match part.find('[') {
                Some(i) => (&part[..i], &part[i..]),
                None => (part, ""),
            };
            if name.is_empty() && rest.is_empty() {
                return Err(err(format!("empty segment in key `{key}`")));
            }
            if !name.is_empty() {
                match (name.parse::<usize>(), path.is_empty()) {
                    (Ok(i), false) => path.push(Segment::Index(i)),
                    _ => path.push(Segment::Key(name.to_owned())),
                }
            }
            while !rest.is_empty() {
                let close = rest
                    .find(']')
                    .ok_or_else(|| err(format!("unclosed `[` in key `{key}`")))?;
                let index = rest[1..close]
                    .parse::<usize>()
                    .map_err(|_| err(format!("`{}` is not an array index", &rest[1..close])))?;
                path.push(Segment::Index(index));
                rest = &rest[close + 1..];
                if !rest.is_empty() && !rest.starts_with('[') {
                    return Err(err(format!(
                        "unexpected `{rest}` after an index in key `{key}`"
                    )));
                }
            }
        }
        let raw = raw.trim();
        if raw.is_empty() {
            return Err(err("empty value".to_owned()));
        }
        let value = match toml::from_str::<Table>(&format!("v = {raw}")) {
            Ok(mut t) => t
                .remove("v")
                .unwrap_or_else(|| Value::String(raw.to_owned())),
            Err(_) => Value::String(raw.to_owned()),
        };
        Ok(Self {
            arg: arg.to_owned(),
            path,
            value,
        })
    }

    /// The path in the form serde reports fields: `a.b[2].c`.
    #[must_use]
    pub fn dotted(&self) -> String {
        dotted(&self.path)
    }

    fn apply(&self, root: &mut Table) -> Result<(), String> {
        let Some((last, parents)) = self.path.split_last() else {
            return Err("empty key".to_owned());
        };
        let mut node = TableOrValue::Table(root);
        for (depth, seg) in parents.iter().enumerate() {
            let here = dotted(&self.path[..=depth]);
            node = match (node, seg) {
                (TableOrValue::Table(t), Segment::Key(k)) => {
                    let v = t
                        .entry(k.clone())
                        .or_insert_with(|| Value::Table(Table::new()));
                    TableOrValue::Value(v)
                }
                (TableOrValue::Value(Value::Table(t)), Segment::Key(k)) => {
                    let v = t
                        .entry(k.clone())
                        .or_insert_with(|| Value::Table(Table::new()));
                    TableOrValue::Value(v)
                }
                (TableOrValue::Value(Value::Array(a)), Segment::Index(i)) => {
                    let len = a.len();
                    TableOrValue::Value(a.get_mut(*i).ok_or_else(|| {
                        format!("`{here}`: index {i} out of range (the array has {len} elements)")
                    })?)
                }
                (_, Segment::Index(_)) => return Err(format!("`{here}`: not an array")),
                (_, Segment::Key(_)) => return Err(format!("`{here}`: not a table")),
            };
        }
        match (node, last) {
            (TableOrValue::Table(t), Segment::Key(k))
            | (TableOrValue::Value(Value::Table(t)), Segment::Key(k)) => {
                t.insert(k.clone(), self.value.clone());
                Ok(())
            }
            (TableOrValue::Value(Value::Array(a)), Segment::Index(i)) => {
                let len = a.len();
                let slot = a.get_mut(*i).ok_or_else(|| {
                    format!("index {i} out of range (the array has {len} elements)")
                })?;
                *slot = self.value.clone();
                Ok(())
            }
            (_, Segment::Index(_)) => Err(format!("`{}` is not an array", dotted(parents))),
            (_, Segment::Key(_)) => Err(format!("`{}` is not a table", dotted(parents))),
        }
    }
}

enum TableOrValue<'a> {
    Table(&'a mut Table),
    Value(&'a mut Value),
}

fn dotted(path: &[Segment]) -> String {
    let mut s = String::new();
    for seg in path {
        match seg {
            Segment::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Segment::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

/// Reads a scenario file and applies overrides.
///
/// # Errors
/// Any [`ScenarioError`]: unreadable, not TOML, bad override, unknown/missing/mistyped field,
/// non-finite number. Domain checks come after, in [`Scenario::build`].
pub fn load_file(path: &std::path::Path, overrides: &[String]) -> Result<Scenario, ScenarioError> {
    let text = read_file(path)?;
    load_str(&path.display().to_string(), &text, overrides)
}

/// The text of a scenario file, unparsed.
///
/// # Errors
/// [`ScenarioError::Read`], naming the file, if it cannot be read.
pub fn read_file(path: &std::path::Path) -> Result<String, ScenarioError> {
    std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
        file: path.display().to_string(),
        source,
    })
}

/// As [`load_file`] for text already in memory; `file` names it in messages.
///
/// # Errors
/// As [`load_file`].
pub fn load_str(file: &str, text: &str, overrides: &[String]) -> Result<Scenario, ScenarioError> {
    let mut table: Table = text
        .parse()
        .map_err(|e: toml::de::Error| ScenarioError::Syntax {
            file: file.to_owned(),
            message: e.to_string().trim_end().to_owned(),
        })?;
    let parsed: Vec<Override> = overrides
        .iter()
        .map(|o| Override::parse(o, file))
        .collect::<Result<_, _>>()?;
    for o in &parsed {
        o.apply(&mut table)
            .map_err(|reason| ScenarioError::Override {
                file: file.to_owned(),
                arg: o.arg.clone(),
                reason,
            })?;
    }
    let blame = |field: &str| parsed.iter().rev().find(|o| related(&o.dotted(), field));
    if let Some((field, v)) = first_non_finite(&Value::Table(table.clone()), "") {
        let reason = "must be a finite number".to_owned();
        return Err(match blame(&field) {
            Some(o) => ScenarioError::Override {
                file: file.to_owned(),
                arg: o.arg.clone(),
                reason: format!("`{field}` = {v}: {reason}"),
            },
            None => ScenarioError::Invalid {
                file: file.to_owned(),
                field,
                value: v.to_string(),
                reason,
            },
        });
    }
    serde_path_to_error::deserialize(Value::Table(table)).map_err(|e| {
        let field = e.path().to_string();
        let message = e.into_inner().to_string().trim_end().to_owned();
        match blame(&field) {
            Some(o) => ScenarioError::Override {
                file: file.to_owned(),
                arg: o.arg.clone(),
                reason: format!("field `{field}`: {message}"),
            },
            None => ScenarioError::Field {
                file: file.to_owned(),
                field,
                message,
            },
        }
    })
}

/// Whether two dotted paths lie on one branch (one is a prefix of the other).
fn related(a: &str, b: &str) -> bool {
    let on = |long: &str, short: &str| {
        long.starts_with(short)
            && matches!(long.as_bytes().get(short.len()), None | Some(b'.' | b'['))
    };
    on(a, b) || on(b, a)
}

fn first_non_finite(v: &Value, path: &str) -> Option<(String, f64)> {
    match v {
        Value::Float(f) if !f.is_finite() => Some((path.to_owned(), *f)),
        Value::Table(t) => t.iter().find_map(|(k, v)| {
            let p = if path.is_empty() {
                k.clone()
            } else {
                format!("{path}.{k}")
            };
            first_non_finite(v, &p)
        }),
        Value::Array(a) => a
            .iter()
            .enumerate()
            .find_map(|(i, v)| first_non_finite(v, &format!("{path}[{i}]"))),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_paths_and_values() {
        let o = Override::parse("arm.link_lengths_m[1]=0.5", "f").unwrap();
        assert_eq!(o.dotted(), "arm.link_lengths_m[1]");
        assert_eq!(o.value, Value::Float(0.5));
        let o = Override::parse("arm.link_lengths_m.2=1", "f").unwrap();
        assert_eq!(o.path[2], Segment::Index(2));
        let o = Override::parse("arm.controller.law=no-orientation", "f").unwrap();
        assert_eq!(o.value, Value::String("no-orientation".into()));
        let o = Override::parse("x=[1.0, 2.0]", "f").unwrap();
        assert!(matches!(o.value, Value::Array(_)));
        assert!(Override::parse("novalue", "f").is_err());
        assert!(Override::parse("a..b=1", "f").is_err());
        assert!(Override::parse("a[x]=1", "f").is_err());
        assert!(Override::parse("a=", "f").is_err());
    }

    #[test]
    fn related_paths() {
        assert!(related("arm.path", "arm.path.radius_m"));
        assert!(related("arm.l[1]", "arm.l"));
        assert!(!related("arm.path", "arm.pathx"));
    }
}
