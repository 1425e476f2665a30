//! The cases of a sweep and their numbering.

use std::fmt;

use serde::{Deserialize, Serialize};

use crate::SweepError;
use crate::file::{SweepFile, Vary};

/// One value given to a key.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Param {
    Bool(bool),
    Int(i64),
    Float(f64),
    Str(String),
}

impl Param {
    /// The value as a number, for the sensitivity plots (booleans and strings have none).
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Param::Int(i) => Some(*i as f64),
            Param::Float(f) => Some(*f),
            Param::Bool(_) | Param::Str(_) => None,
        }
    }
}

impl fmt::Display for Param {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Param::Bool(b) => write!(f, "{b}"),
            Param::Int(i) => write!(f, "{i}"),
            Param::Float(x) => write!(f, "{x}"),
            Param::Str(s) => write!(f, "{s}"),
        }
    }
}

/// One case: its number and the value of every varied key (in the sweep file's order of keys).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Case {
    pub index: usize,
    pub values: Vec<Param>,
}

/// How a `[[vary]]` entry gives its values.
enum Axis {
    Grid(Vec<Param>),
    Latin([f64; 2]),
}

/// The cases of a sweep file, numbered from 0: the grid of the list and range keys in the file's
/// order (the last key fastest), each grid point combined with every Latin-hypercube sample (the
/// sample fastest). Errors (an empty list or range, a Latin key without `[latin_hypercube]`, a key
/// given twice) name the entry.
pub fn cases(sweep: &SweepFile, file: &str) -> Result<Vec<Case>, SweepError> {
    if sweep.vary.is_empty() {
        return Err(SweepError::invalid(
            file,
            "vary",
            "no keys to vary: give at least one [[vary]] with `key` and `values`, `range` or `between`",
        ));
    }
    let mut axes = Vec::new();
    for (i, v) in sweep.vary.iter().enumerate() {
        let at = format!("vary[{i}]");
        if let Some(j) = sweep.vary[..i].iter().position(|w| w.key == v.key) {
            return Err(SweepError::invalid(
                file,
                format!("{at}.key"),
                format!("`{}` is varied twice (also by vary[{j}])", v.key),
            ));
        }
        axes.push(axis(v, file, &at)?);
    }
    let latin_keys: Vec<usize> = (0..axes.len())
        .filter(|&i| matches!(axes[i], Axis::Latin(_)))
        .collect();
    let samples = match (&sweep.latin_hypercube, latin_keys.is_empty()) {
        (Some(l), false) => {
            if l.samples == 0 {
                return Err(SweepError::invalid(
                    file,
                    "latin_hypercube.samples",
                    "must be at least 1",
                ));
            }
            let bounds: Vec<[f64; 2]> = latin_keys
                .iter()
                .map(|&i| match axes[i] {
                    Axis::Latin(b) => b,
                    Axis::Grid(_) => unreachable!("only Latin keys are listed"),
                })
                .collect();
            latin_hypercube(&bounds, l.samples, l.seed)
        }
        (None, false) => {
            return Err(SweepError::invalid(
                file,
                format!("vary[{}].between", latin_keys[0]),
                "a `between` key needs a [latin_hypercube] section with `samples` and `seed`",
            ));
        }
        (Some(_), true) => {
            return Err(SweepError::invalid(
                file,
                "latin_hypercube",
                "no key has `between`: the Latin hypercube would sample nothing",
            ));
        }
        (None, true) => vec![Vec::new()],
    };
    let grid: Vec<&Vec<Param>> = axes
        .iter()
        .filter_map(|a| match a {
            Axis::Grid(v) => Some(v),
            Axis::Latin(_) => None,
        })
        .collect();
    let grid_points: usize = grid.iter().map(|v| v.len()).product();
    let total = grid_points * samples.len();
    let mut out = Vec::with_capacity(total);
    for index in 0..total {
        let (mut g, s) = (index / samples.len(), index % samples.len());
        // The grid point's digits, the last grid key fastest.
        let mut digits = vec![0; grid.len()];
        for (d, values) in digits.iter_mut().zip(&grid).rev() {
            *d = g % values.len();
            g /= values.len();
        }
        let (mut gi, mut li) = (0, 0);
        let values = axes
            .iter()
            .map(|a| match a {
                Axis::Grid(v) => {
                    gi += 1;
                    v[digits[gi - 1]].clone()
                }
                Axis::Latin(_) => {
                    li += 1;
                    Param::Float(samples[s][li - 1])
                }
            })
            .collect();
        out.push(Case { index, values });
    }
    Ok(out)
}

fn axis(v: &Vary, file: &str, at: &str) -> Result<Axis, SweepError> {
    let err = |key: &str, msg: String| SweepError::invalid(file, format!("{at}.{key}"), msg);
    let given = [v.values.is_some(), v.range.is_some(), v.between.is_some()];
    if given.iter().filter(|g| **g).count() != 1 {
        return Err(err(
            "key",
            format!(
                "`{}`: give exactly one of `values`, `range` and `between`",
                v.key
            ),
        ));
    }
    if let Some(values) = &v.values {
        if values.is_empty() {
            return Err(err("values", format!("`{}`: the list is empty", v.key)));
        }
        let params = values
            .iter()
            .enumerate()
            .map(|(j, x)| match x {
                toml::Value::Integer(i) => Ok(Param::Int(*i)),
                toml::Value::Float(f) if f.is_finite() => Ok(Param::Float(*f)),
                toml::Value::Boolean(b) => Ok(Param::Bool(*b)),
                toml::Value::String(s) => Ok(Param::Str(s.clone())),
                other => Err(err(
                    &format!("values[{j}]"),
                    format!(
                        "`{}`: a value must be a finite number, a string or a boolean, got {other}",
                        v.key
                    ),
                )),
            })
            .collect::<Result<Vec<_>, _>>()?;
        return Ok(Axis::Grid(params));
    }
    if let Some(r) = v.range {
        if !(r.from.is_finite() && r.to.is_finite() && r.step.is_finite()) {
            return Err(err(
                "range",
                format!("`{}`: from, to and step must be finite", v.key),
            ));
        }
        if r.step <= 0.0 {
            return Err(err(
                "range.step",
                format!("`{}`: the step must be positive, got {}", v.key, r.step),
            ));
        }
        if r.to < r.from {
            return Err(err(
                "range",
                format!(
                    "`{}`: the range is empty (to = {} is below from = {})",
                    v.key, r.to, r.from
                ),
            ));
        }
        let n = ((r.to - r.from) / r.step + 1e-9).floor() as usize + 1;
        if n > 1_000_000 {
            return Err(err(
                "range",
                format!("`{}`: {n} values: is the step right?", v.key),
            ));
        }
        return Ok(Axis::Grid(
            (0..n)
                .map(|i| Param::Float(round12(r.from + i as f64 * r.step)))
                .collect(),
        ));
    }
    let [lo, hi] = v.between.expect("one of the three is given");
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(err(
            "between",
            format!(
                "`{}`: must be [low, high] with low below high, got [{lo}, {hi}]",
                v.key
            ),
        ));
    }
    Ok(Axis::Latin([lo, hi]))
}

/// `x` to 12 significant digits: a range's `from + i·step` without the last bit's noise
/// (0.30000000000000004 → 0.3), so the scene text and the table show the value meant.
fn round12(x: f64) -> f64 {
    format!("{x:.11e}").parse().unwrap_or(x)
}

/// A Latin hypercube of `samples` points in the box `bounds` (one `[low, high]` per key): each
/// key's range cut into `samples` equal strata, one point in each, the strata of the keys paired
/// by seeded random permutations. Returns `samples` rows of one value per key.
///
/// The random numbers are splitmix64 (Steele, Lea and Flood, 2014; the seeding generator of
/// `java.util.SplittableRandom` and of the xoshiro family): six lines whose output for a seed is
/// fixed by its definition, so a study's cases stay the same on every machine and in every
/// version, which the workspace's absence of `rand` and `rand`'s own value-stability rules would
/// not make simpler. Statistical quality far beyond what placing points in strata needs.
pub fn latin_hypercube(bounds: &[[f64; 2]], samples: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = SplitMix64(seed);
    let mut out = vec![Vec::with_capacity(bounds.len()); samples];
    for &[lo, hi] in bounds {
        // Fisher–Yates shuffle of the strata.
        let mut strata: Vec<usize> = (0..samples).collect();
        for i in (1..samples).rev() {
            let j = (rng.next_f64() * (i + 1) as f64) as usize;
            strata.swap(i, j.min(i));
        }
        for (row, &s) in out.iter_mut().zip(&strata) {
            let u = (s as f64 + rng.next_f64()) / samples as f64;
            row.push(round12(lo + u * (hi - lo)));
        }
    }
    out
}

struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1): the top 53 bits.
    fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_gives_the_published_sequence() {
        // The first outputs of the reference C code (Vigna, prng.di.unimi.it/splitmix64.c) from
        // the state 0, as listed by the test vectors of its ports.
        let mut r = SplitMix64(0);
        let first: Vec<u64> = (0..3).map(|_| r.next_u64()).collect();
        assert_eq!(
            first,
            [
                0xE220_A839_7B1D_CDAF,
                0x6E78_9E6A_A1B9_65F4,
                0x06C4_5D18_8009_454F
            ]
        );
    }

    #[test]
    fn every_stratum_of_every_key_holds_one_sample() {
        let bounds = [[0.0, 1.0], [10.0, 20.0], [-5.0, 5.0]];
        let n = 50;
        let pts = latin_hypercube(&bounds, n, 7);
        assert_eq!(pts.len(), n);
        for (k, &[lo, hi]) in bounds.iter().enumerate() {
            let mut seen = vec![0; n];
            for p in &pts {
                let s = ((p[k] - lo) / (hi - lo) * n as f64).floor() as usize;
                seen[s.min(n - 1)] += 1;
            }
            assert!(seen.iter().all(|&c| c == 1), "key {k}: {seen:?}");
        }
        assert_eq!(
            pts,
            latin_hypercube(&bounds, n, 7),
            "the seed fixes the samples"
        );
        assert_ne!(pts, latin_hypercube(&bounds, n, 8));
    }

    #[test]
    fn a_range_includes_its_end_on_a_step_and_has_no_rounding_noise() {
        let v = Vary {
            key: "k".into(),
            values: None,
            range: Some(crate::file::Range {
                from: 0.1,
                to: 0.5,
                step: 0.1,
            }),
            between: None,
        };
        let Axis::Grid(p) = axis(&v, "f", "vary[0]").unwrap() else {
            panic!("a range is a grid axis")
        };
        let expected = [0.1, 0.2, 0.3, 0.4, 0.5].map(Param::Float);
        assert_eq!(p, expected);
    }
}
