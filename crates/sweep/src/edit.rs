//! A case's scene: the base scene's own text with the varied keys set (`toml_edit`: comments,
//! layout and every other key kept).

use toml_edit::{DocumentMut, Item, Table, Value};

use crate::Param;

/// One step of a key path.
#[derive(Debug, Clone, PartialEq)]
enum Segment {
    Key(String),
    Index(usize),
}

/// A scene key path: dotted names with array indices from 0, `vehicle.left[2].free_angle_deg`,
/// `vehicle.hull.cg_m[0]`, as the scene's own error messages name them.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyPath {
    text: String,
    segments: Vec<Segment>,
}

impl std::fmt::Display for KeyPath {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.text)
    }
}

impl KeyPath {
    /// Parse `a.b[2].c`; the message says what is wrong.
    pub fn parse(text: &str) -> Result<KeyPath, String> {
        let mut segments = Vec::new();
        for part in text.split('.') {
            let (name, mut rest) = match part.find('[') {
                Some(i) => (&part[..i], &part[i..]),
                None => (part, ""),
            };
            if name.is_empty()
                || !name
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
            {
                return Err(format!(
                    "`{text}` is not a key path (names of letters, digits, `_` and `-`, joined by \
                     dots, each maybe followed by [index]: vehicle.left[2].free_angle_deg)"
                ));
            }
            segments.push(Segment::Key(name.to_string()));
            while !rest.is_empty() {
                let close = rest.find(']').filter(|_| rest.starts_with('['));
                let index = close.and_then(|c| rest[1..c].parse::<usize>().ok().map(|i| (i, c)));
                let Some((i, c)) = index else {
                    return Err(format!(
                        "`{text}`: `{rest}` is not an array index like [2] (from 0)"
                    ));
                };
                segments.push(Segment::Index(i));
                rest = &rest[c + 1..];
            }
        }
        Ok(KeyPath {
            text: text.to_string(),
            segments,
        })
    }

    /// The path as written.
    pub fn as_str(&self) -> &str {
        &self.text
    }
}

/// Where a walk down a key path is.
enum Node<'a> {
    Item(&'a mut Item),
    Table(&'a mut Table),
    Value(&'a mut Value),
}

/// Set `key` to `value` in `doc`. Returns true when the key was in the text already; a missing last
/// name (and missing tables on the way) is added, for the scene's own parser to accept as an
/// optional key or to refuse as an unknown one. A missing array element, or a path through a value
/// that is not a table or an array, is an error (the message names the path so far).
pub fn set(doc: &mut DocumentMut, key: &KeyPath, value: &Param) -> Result<bool, String> {
    let (last, path) = key.segments.split_last().expect("a parsed path has a name");
    let mut node = Node::Table(doc.as_table_mut());
    let mut so_far = String::new();
    for seg in path {
        node = step(node, seg, &mut so_far, key)?;
    }
    let place = |so_far: &str| {
        if so_far.is_empty() {
            "the top level".to_string()
        } else {
            format!("`{so_far}`")
        }
    };
    match (node, last) {
        (Node::Item(Item::Table(t)) | Node::Table(t), Segment::Key(name)) => {
            Ok(match t.get_mut(name) {
                Some(Item::Value(old)) => {
                    replace(old, value);
                    true
                }
                Some(Item::None) | None => {
                    t.insert(name, Item::Value(new_value(value, None)));
                    false
                }
                Some(_) => {
                    return Err(format!("`{key}` is a table in the base scene, not a value"));
                }
            })
        }
        (
            Node::Item(Item::Value(Value::InlineTable(t))) | Node::Value(Value::InlineTable(t)),
            Segment::Key(name),
        ) => Ok(match t.get_mut(name) {
            Some(old) => {
                replace(old, value);
                true
            }
            None => {
                t.insert(name, new_value(value, None));
                false
            }
        }),
        (
            Node::Item(Item::Value(Value::Array(a))) | Node::Value(Value::Array(a)),
            Segment::Index(i),
        ) => {
            let n = a.len();
            let old = a.get_mut(*i).ok_or_else(|| {
                format!(
                    "`{key}`: {} has {n} elements (indices from 0)",
                    place(&so_far)
                )
            })?;
            replace(old, value);
            Ok(true)
        }
        (_, seg) => Err(format!(
            "`{key}`: {} has no {}",
            place(&so_far),
            match seg {
                Segment::Key(k) => format!("key `{k}` (it is not a table)"),
                Segment::Index(i) => format!("element [{i}] (it is not an array)"),
            }
        )),
    }
}

fn step<'a>(
    node: Node<'a>,
    seg: &Segment,
    so_far: &mut String,
    key: &KeyPath,
) -> Result<Node<'a>, String> {
    let here = if so_far.is_empty() {
        "the top level".to_string()
    } else {
        format!("`{so_far}`")
    };
    let next = match (node, seg) {
        (Node::Item(Item::Table(t)) | Node::Table(t), Segment::Key(k)) => {
            if !t.contains_key(k) {
                let mut implicit = Table::new();
                implicit.set_implicit(true);
                t.insert(k, Item::Table(implicit));
            }
            Some(Node::Item(t.get_mut(k).expect("just checked or inserted")))
        }
        (
            Node::Item(Item::Value(Value::InlineTable(t))) | Node::Value(Value::InlineTable(t)),
            Segment::Key(k),
        ) => t.get_mut(k).map(Node::Value),
        (Node::Item(Item::ArrayOfTables(a)), Segment::Index(i)) => {
            let n = a.len();
            match a.get_mut(*i) {
                Some(t) => Some(Node::Table(t)),
                None => {
                    return Err(format!(
                        "`{key}`: {here} has {n} entries in the base scene (indices from 0)"
                    ));
                }
            }
        }
        (
            Node::Item(Item::Value(Value::Array(a))) | Node::Value(Value::Array(a)),
            Segment::Index(i),
        ) => {
            let n = a.len();
            match a.get_mut(*i) {
                Some(v) => Some(Node::Value(v)),
                None => {
                    return Err(format!(
                        "`{key}`: {here} has {n} elements in the base scene (indices from 0)"
                    ));
                }
            }
        }
        _ => None,
    };
    let shown = match seg {
        Segment::Key(k) if so_far.is_empty() => k.clone(),
        Segment::Key(k) => format!(".{k}"),
        Segment::Index(i) => format!("[{i}]"),
    };
    let Some(next) = next else {
        return Err(format!(
            "`{key}`: {here} has no {} in the base scene",
            match seg {
                Segment::Key(k) => format!("table `{k}`"),
                Segment::Index(i) => format!("array to take [{i}] of"),
            }
        ));
    };
    so_far.push_str(&shown);
    Ok(next)
}

/// Replace a value, keeping its comments and spacing, and its integer type when the new value is
/// a whole number (an integer key like `track.shoes_per_side` stays an integer).
fn replace(old: &mut Value, value: &Param) {
    let decor = old.decor().clone();
    *old = new_value(value, Some(old));
    *old.decor_mut() = decor;
}

fn new_value(value: &Param, old: Option<&Value>) -> Value {
    let was_integer = matches!(old, Some(Value::Integer(_)));
    match value {
        Param::Float(f) if was_integer && f.fract() == 0.0 && f.abs() < 9.0e15 => {
            Value::from(*f as i64)
        }
        Param::Float(f) => Value::from(*f),
        Param::Int(i) if matches!(old, Some(Value::Float(_))) => Value::from(*i as f64),
        Param::Int(i) => Value::from(*i),
        Param::Bool(b) => Value::from(*b),
        Param::Str(s) => Value::from(s.as_str()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SCENE: &str = r#"
name = "s"
[vehicle.hull]
mass_kg = 100.0 # the hull
cg_m = [0.1, 0.0, 0.7]
[vehicle.springs.bar]
torsion_bar = { diameter_m = 0.058, active_length_m = 2.2 }
[[vehicle.left]]
free_angle_deg = 34.0
[[vehicle.left]]
free_angle_deg = 40.0
[track]
shoes_per_side = 80
"#;

    fn set_text(key: &str, v: Param) -> Result<(bool, String), String> {
        let mut doc: DocumentMut = SCENE.parse().unwrap();
        let existed = set(&mut doc, &KeyPath::parse(key)?, &v)?;
        Ok((existed, doc.to_string()))
    }

    #[test]
    fn sets_values_in_tables_inline_tables_arrays_of_tables_and_arrays() {
        let (e, t) = set_text("vehicle.hull.mass_kg", Param::Float(120.5)).unwrap();
        assert!(e);
        assert!(t.contains("mass_kg = 120.5 # the hull"), "{t}");
        let (_, t) = set_text(
            "vehicle.springs.bar.torsion_bar.diameter_m",
            Param::Float(0.06),
        )
        .unwrap();
        assert!(t.contains("diameter_m = 0.06,"), "{t}");
        let (_, t) = set_text("vehicle.left[1].free_angle_deg", Param::Float(41.5)).unwrap();
        assert!(t.contains("free_angle_deg = 34.0\n"), "{t}");
        assert!(t.contains("free_angle_deg = 41.5\n"), "{t}");
        let (_, t) = set_text("vehicle.hull.cg_m[0]", Param::Float(0.2)).unwrap();
        assert!(t.contains("cg_m = [0.2, 0.0, 0.7]"), "{t}");
        let (_, t) = set_text("track.shoes_per_side", Param::Float(82.0)).unwrap();
        assert!(
            t.contains("shoes_per_side = 82\n"),
            "an integer key stays one: {t}"
        );
        let (e, t) = set_text("settle.max_time_s", Param::Float(3.0)).unwrap();
        assert!(!e && t.contains("[settle]\nmax_time_s = 3.0"), "{t}");
    }

    #[test]
    fn paths_that_cannot_be_walked_are_errors_naming_them() {
        let e = set_text("vehicle.left[7].free_angle_deg", Param::Float(1.0)).unwrap_err();
        assert!(e.contains("`vehicle.left` has 2 entries"), "{e}");
        let e = set_text("vehicle.hull.mass_kg.x", Param::Float(1.0)).unwrap_err();
        assert!(e.contains("vehicle.hull.mass_kg"), "{e}");
        let e = KeyPath::parse("vehicle..hull").unwrap_err();
        assert!(e.contains("not a key path"), "{e}");
        let e = KeyPath::parse("vehicle.left[x]").unwrap_err();
        assert!(e.contains("not an array index"), "{e}");
    }
}
