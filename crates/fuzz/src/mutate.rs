//! Mutations of scene text: what a user's scene file can get wrong, and then some.
//!
//! On the parsed tree (the `toml` crate's [`toml::Value`]): numbers scaled by orders of magnitude,
//! signs flipped, NaN, infinities, zeros and extremes, types changed, keys dropped and misspelled,
//! arrays emptied, shortened, lengthened and blown up, tables swapped in from another scene. On
//! the text: lines duplicated (duplicate keys) and deleted, the file cut short, bytes inserted.
//! Every choice comes from the seeded [`fastrand::Rng`]: an input is its seed.

use toml::{Table, Value};

/// What one mutation did, for the findings' record.
pub type Applied = String;

/// One step of a path into the tree.
#[derive(Clone, Debug)]
enum Seg {
    Key(String),
    Index(usize),
}

fn path_text(path: &[Seg]) -> String {
    let mut s = String::new();
    for seg in path {
        match seg {
            Seg::Key(k) if s.is_empty() => s.push_str(k),
            Seg::Key(k) => {
                s.push('.');
                s.push_str(k);
            }
            Seg::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

/// Every path in the tree (tables, arrays and leaves), depth first.
fn paths(v: &Value, here: &mut Vec<Seg>, out: &mut Vec<Vec<Seg>>) {
    match v {
        Value::Table(t) => {
            for (k, c) in t {
                here.push(Seg::Key(k.clone()));
                out.push(here.clone());
                paths(c, here, out);
                here.pop();
            }
        }
        Value::Array(a) => {
            for (i, c) in a.iter().enumerate() {
                here.push(Seg::Index(i));
                out.push(here.clone());
                paths(c, here, out);
                here.pop();
            }
        }
        _ => {}
    }
}

fn get_mut<'a>(root: &'a mut Value, path: &[Seg]) -> Option<&'a mut Value> {
    let mut v = root;
    for seg in path {
        v = match (seg, v) {
            (Seg::Key(k), Value::Table(t)) => t.get_mut(k)?,
            (Seg::Index(i), Value::Array(a)) => a.get_mut(*i)?,
            _ => return None,
        };
    }
    Some(v)
}

fn get<'a>(root: &'a Value, path: &[Seg]) -> Option<&'a Value> {
    let mut v = root;
    for seg in path {
        v = match (seg, v) {
            (Seg::Key(k), Value::Table(t)) => t.get(k)?,
            (Seg::Index(i), Value::Array(a)) => a.get(*i)?,
            _ => return None,
        };
    }
    Some(v)
}

const POWERS: [i32; 12] = [-12, -9, -6, -3, -2, -1, 1, 2, 3, 6, 9, 12];
const SPECIAL_FLOATS: [f64; 9] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    0.0,
    -0.0,
    1e-300,
    1e300,
    f64::MAX,
    f64::MIN_POSITIVE,
];
const SPECIAL_INTS: [i64; 8] = [
    0,
    -1,
    1,
    1_000_000,
    1_000_000_000,
    4_294_967_295,
    4_294_967_296,
    i64::MAX,
];

/// Mutate one leaf value.
fn mutate_leaf(v: &mut Value, rng: &mut fastrand::Rng) -> &'static str {
    match v {
        Value::Float(f) => match rng.u8(0..5) {
            0 => {
                *f *= 10f64.powi(POWERS[rng.usize(0..POWERS.len())]);
                "float scaled by a power of ten"
            }
            1 => {
                *f = -*f;
                "float sign flipped"
            }
            2 => {
                *f = SPECIAL_FLOATS[rng.usize(0..SPECIAL_FLOATS.len())];
                "float made special (NaN, inf, 0, extreme)"
            }
            3 => {
                *v = Value::String(format!("{f}"));
                "float made a string"
            }
            _ => {
                *f *= 1.0 + 0.5 * (rng.f64() - 0.5);
                "float changed by up to 25 %"
            }
        },
        Value::Integer(i) => match rng.u8(0..4) {
            0 => {
                *i = i.saturating_mul(10i64.pow(rng.u32(1..10)));
                "integer scaled by a power of ten"
            }
            1 => {
                *i = -*i;
                "integer sign flipped"
            }
            2 => {
                *i = SPECIAL_INTS[rng.usize(0..SPECIAL_INTS.len())];
                "integer made special"
            }
            _ => {
                *v = Value::Float(*i as f64 + 0.5);
                "integer made a float"
            }
        },
        Value::String(s) => match rng.u8(0..4) {
            0 => {
                s.clear();
                "string emptied"
            }
            1 => {
                *s = s.repeat(1000);
                "string repeated 1000 times"
            }
            2 => {
                *v = Value::Float(1.0);
                "string made a number"
            }
            _ => {
                if !s.is_empty() {
                    let i = rng.usize(0..s.len());
                    if s.is_char_boundary(i) {
                        s.insert(i, 'x');
                    }
                }
                "string misspelled"
            }
        },
        Value::Boolean(b) => {
            if rng.bool() {
                *b = !*b;
                "boolean flipped"
            } else {
                *v = Value::Integer(1);
                "boolean made an integer"
            }
        }
        _ => "left alone",
    }
}

/// Apply one tree mutation at a random path. `donors` are other scenes' trees.
fn mutate_tree(root: &mut Value, donors: &[Value], rng: &mut fastrand::Rng) -> Applied {
    let mut all = Vec::new();
    paths(root, &mut Vec::new(), &mut all);
    if all.is_empty() {
        return "nothing to mutate".into();
    }
    let path = all[rng.usize(0..all.len())].clone();
    let at = path_text(&path);
    let op = rng.u8(0..10);
    let (parent_path, last) = path.split_at(path.len() - 1);
    match op {
        // Drop the key or element.
        0 => {
            match (get_mut(root, parent_path), &last[0]) {
                (Some(Value::Table(t)), Seg::Key(k)) => {
                    t.remove(k);
                }
                (Some(Value::Array(a)), Seg::Index(i)) if *i < a.len() => {
                    a.remove(*i);
                }
                _ => {}
            }
            format!("{at}: dropped")
        }
        // Misspell the key.
        1 => {
            if let (Some(Value::Table(t)), Seg::Key(k)) = (get_mut(root, parent_path), &last[0])
                && let Some(v) = t.remove(k)
            {
                let mut name: Vec<char> = k.chars().collect();
                if name.len() > 1 {
                    let i = rng.usize(0..name.len() - 1);
                    name.swap(i, i + 1);
                } else {
                    name.push('_');
                }
                t.insert(name.into_iter().collect(), v);
            }
            format!("{at}: key misspelled")
        }
        // Resize an array (the nearest one on the path).
        2 | 3 => {
            let arr_path = (0..=path.len())
                .rev()
                .map(|n| &path[..n])
                .find(|p| matches!(get(root, p), Some(Value::Array(_))));
            let Some(p) = arr_path.map(<[Seg]>::to_vec) else {
                return format!("{at}: no array to resize");
            };
            let Some(Value::Array(a)) = get_mut(root, &p) else {
                unreachable!("found above")
            };
            let what = match rng.u8(0..5) {
                0 => {
                    a.clear();
                    "emptied"
                }
                1 if !a.is_empty() => {
                    a.truncate(a.len() / 2);
                    "halved"
                }
                2 if !a.is_empty() => {
                    let e = a[rng.usize(0..a.len())].clone();
                    a.push(e);
                    "one element more"
                }
                3 if !a.is_empty() => {
                    let e = a[0].clone();
                    for _ in 0..100 {
                        a.push(e.clone());
                    }
                    "100 elements more"
                }
                _ => {
                    a.push(Value::Float(f64::NAN));
                    "a NaN appended"
                }
            };
            format!("{}: array {what}", path_text(&p))
        }
        // Swap in the same table (or any table at the top) from another scene.
        4 if !donors.is_empty() => {
            let donor = &donors[rng.usize(0..donors.len())];
            if let Some(v) = get(donor, &path) {
                let v = v.clone();
                if let Some(slot) = get_mut(root, &path) {
                    *slot = v;
                }
                format!("{at}: swapped from another scene")
            } else if let Value::Table(d) = donor {
                let keys: Vec<_> = d.keys().cloned().collect();
                let k = &keys[rng.usize(0..keys.len())];
                if let Value::Table(t) = root {
                    t.insert(k.clone(), d[k].clone());
                }
                format!("{k}: table taken from another scene")
            } else {
                format!("{at}: no donor")
            }
        }
        // A leaf changed (most mutations).
        _ => match get_mut(root, &path) {
            Some(v) if !matches!(v, Value::Table(_) | Value::Array(_)) => {
                let what = mutate_leaf(v, rng);
                format!("{at}: {what}")
            }
            Some(v) => {
                // A table or array replaced by a number.
                *v = Value::Float(1.0);
                format!("{at}: replaced by a number")
            }
            None => format!("{at}: gone"),
        },
    }
}

/// Apply one text mutation.
fn mutate_text(text: &mut String, rng: &mut fastrand::Rng) -> Applied {
    let lines: Vec<&str> = text.lines().collect();
    if lines.is_empty() {
        return "empty text".into();
    }
    match rng.u8(0..4) {
        0 => {
            let i = rng.usize(0..lines.len());
            let mut out: Vec<&str> = lines.clone();
            out.insert(i, lines[i]);
            *text = out.join("\n");
            format!("line {} duplicated", i + 1)
        }
        1 => {
            let i = rng.usize(0..lines.len());
            let mut out = lines.clone();
            out.remove(i);
            *text = out.join("\n");
            format!("line {} deleted", i + 1)
        }
        2 => {
            let mut cut = rng.usize(0..text.len().max(1));
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            text.truncate(cut);
            format!("cut at byte {cut}")
        }
        _ => {
            let mut at = rng.usize(0..text.len().max(1));
            while !text.is_char_boundary(at) {
                at -= 1;
            }
            let junk: String = (0..rng.usize(1..8))
                .map(|_| ['=', '[', ']', '"', '\n', '#', '9', '.', 'e', '\u{0}'][rng.usize(0..10)])
                .collect();
            text.insert_str(at, &junk);
            format!("{} bytes inserted at {at}", junk.len())
        }
    }
}

/// A mutated scene: `seed_text` with one to three mutations, chosen by `rng`. Returns the text
/// and what was done.
pub fn mutate(
    seed_text: &str,
    donors: &[Value],
    rng: &mut fastrand::Rng,
) -> (String, Vec<Applied>) {
    let mut applied = Vec::new();
    let mut tree = match seed_text.parse::<Table>() {
        Ok(t) => Value::Table(t),
        Err(_) => {
            let mut t = seed_text.to_string();
            applied.push(mutate_text(&mut t, rng));
            return (t, applied);
        }
    };
    let n = rng.usize(1..=3);
    let mut text_ops = 0;
    for _ in 0..n {
        if rng.u8(0..10) == 0 {
            text_ops += 1;
        } else {
            applied.push(mutate_tree(&mut tree, donors, rng));
        }
    }
    let mut text = match &tree {
        Value::Table(t) => toml::to_string(t).unwrap_or_else(|_| seed_text.to_string()),
        _ => seed_text.to_string(),
    };
    for _ in 0..text_ops {
        applied.push(mutate_text(&mut text, rng));
    }
    (text, applied)
}

#[cfg(test)]
mod tests {
    use super::*;

    const SCENE: &str = "[a]\nx = 1.5\nn = 3\nname = \"road\"\n[[a.list]]\ny = 2.0\n";

    #[test]
    fn the_same_seed_gives_the_same_input_and_mutations_change_it() {
        let mut changed = 0;
        for seed in 0..200 {
            let (a, _) = mutate(SCENE, &[], &mut fastrand::Rng::with_seed(seed));
            let (b, _) = mutate(SCENE, &[], &mut fastrand::Rng::with_seed(seed));
            assert_eq!(a, b, "seed {seed}");
            let same = a.parse::<Table>().ok() == SCENE.parse::<Table>().ok();
            changed += usize::from(!same);
        }
        // A mutation can be a no-op (0 × 10^k, -0.0); nearly all are not.
        assert!(changed > 180, "{changed} of 200 inputs changed");
    }
}
