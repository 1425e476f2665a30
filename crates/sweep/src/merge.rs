//! The merged table of a results folder: one row per case of the plan (the missing ones too), the
//! CSV, the summary of what failed and why, and the columns of the sensitivity figure.

use std::collections::BTreeMap;
use std::path::Path;

use crate::results::{CaseHeader, Manifest};
use crate::{Param, SweepError};

/// One case's row.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub case: usize,
    /// `ok`, `not_settled`, `failed`, or `missing` (no file yet).
    pub status: String,
    pub error: Option<String>,
    pub parameters: Vec<Param>,
    /// Per station of [`Merged::stations`], N (absent without a result).
    pub loads_n: Vec<Option<f64>>,
    pub pitch_deg: Option<f64>,
    pub roll_deg: Option<f64>,
    pub clearance_m: Option<f64>,
    /// The mean wheel load, N, and the largest |Q_i − mean| / mean.
    pub load_mean_n: Option<f64>,
    pub load_spread_rel: Option<f64>,
    /// Against the sweep's goal, when it has one and the case has a result.
    pub meets_goal: Option<bool>,
}

/// Every case of a results folder.
#[derive(Debug, Clone)]
pub struct Merged {
    pub manifest: Manifest,
    /// Station labels, `L1`…, `R1`… in the results' order.
    pub stations: Vec<String>,
    pub rows: Vec<Row>,
}

/// Read the plan and every case's file of `dir`.
pub fn merge(dir: &Path) -> Result<Merged, SweepError> {
    let manifest = Manifest::read(dir)?.ok_or_else(|| {
        SweepError::invalid(
            dir.display().to_string(),
            "sweep.json",
            "no sweep plan here: not a folder written by `tracksim sweep`",
        )
    })?;
    let mut stations: Vec<String> = Vec::new();
    let mut rows = Vec::with_capacity(manifest.cases.len());
    for (k, values) in manifest.cases.iter().enumerate() {
        let path = manifest.case_path(dir, k);
        let mut row = Row {
            case: k,
            status: "missing".into(),
            error: None,
            parameters: values.clone(),
            loads_n: Vec::new(),
            pitch_deg: None,
            roll_deg: None,
            clearance_m: None,
            load_mean_n: None,
            load_spread_rel: None,
            meets_goal: None,
        };
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                rows.push(row);
                continue;
            }
            Err(e) => return Err(SweepError::io(path, "cannot read a case's result", e)),
        };
        let bad = |m: String| SweepError::invalid(path.display().to_string(), "sweep_case", m);
        let v: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| bad(format!("not JSON: {e}")))?;
        let header: CaseHeader = serde_json::from_value(v["sweep_case"].clone())
            .map_err(|e| bad(format!("not a sweep case's result: {e}")))?;
        // (A JSON object has no order: match the values by key.)
        let same = header.case == k
            && header.parameters.0.len() == values.len()
            && manifest.keys.iter().zip(values).all(|(key, q)| {
                header
                    .parameters
                    .0
                    .iter()
                    .any(|(hk, p)| hk == key && p == q)
            });
        if !same {
            return Err(bad(format!(
                "case {} with other parameters than case {k} of the plan in {}: results of another sweep",
                header.case,
                Manifest::path(dir).display()
            )));
        }
        row.status = header.status;
        row.error = header.error;
        if let Some(list) = v["stations"].as_array() {
            let mut labels = Vec::new();
            let mut loads = Vec::new();
            for s in list {
                let side = s["side"].as_str().unwrap_or("?");
                let label = format!(
                    "{}{}",
                    if side == "right" { 'R' } else { 'L' },
                    s["index"].as_u64().unwrap_or(0)
                );
                labels.push(label);
                loads.push(s["load_n"].as_f64());
            }
            if stations.is_empty() {
                stations = labels.clone();
            }
            // Every case of one scene has the same stations; map by label all the same.
            row.loads_n = stations
                .iter()
                .map(|l| labels.iter().position(|m| m == l).and_then(|i| loads[i]))
                .collect();
            row.pitch_deg = v["hull"]["pitch_deg"].as_f64();
            row.roll_deg = v["hull"]["roll_deg"].as_f64();
            row.clearance_m = v["hull"]["clearance_m"].as_f64();
            let all: Option<Vec<f64>> = row.loads_n.iter().copied().collect();
            if let Some(q) = all.filter(|q| !q.is_empty()) {
                let mean = q.iter().sum::<f64>() / q.len() as f64;
                row.load_mean_n = Some(mean);
                row.load_spread_rel =
                    Some(q.iter().map(|x| (x - mean).abs()).fold(0.0, f64::max) / mean);
            }
            if let (Some(g), Some(spread)) = (&manifest.goal, row.load_spread_rel) {
                let clearance_ok = match (g.clearance_m, row.clearance_m) {
                    (Some(target), Some(c)) => (c - target).abs() <= g.clearance_tolerance_m,
                    (Some(_), None) => false,
                    (None, _) => true,
                };
                row.meets_goal =
                    Some(row.status == "ok" && spread <= g.load_band_rel && clearance_ok);
            }
        }
        rows.push(row);
    }
    Ok(Merged {
        manifest,
        stations,
        rows,
    })
}

/// A case's message without its scene's `[case N]` tag, so that the cases failing for one reason
/// are listed together.
fn without_case_number(message: &str) -> String {
    let mut out = String::with_capacity(message.len());
    let mut rest = message;
    while let Some(i) = rest.find(" [case ") {
        out.push_str(&rest[..i]);
        match rest[i..].find(']') {
            Some(j) => rest = &rest[i + j + 1..],
            None => {
                rest = &rest[i..];
                break;
            }
        }
    }
    out.push_str(rest);
    out
}

fn opt(x: Option<f64>) -> String {
    x.map_or(String::new(), |x| x.to_string())
}

impl Merged {
    /// The CSV: `case, status, <keys>, <station>_load_n…, hull_pitch_deg, hull_roll_deg,
    /// hull_clearance_m, load_mean_n, load_spread_rel, [meets_goal,] error`. Numbers in Rust's
    /// shortest round-trip form, so equal results give equal bytes.
    pub fn csv(&self) -> Vec<u8> {
        let mut w = csv::Writer::from_writer(Vec::new());
        let mut head: Vec<String> = vec!["case".into(), "status".into()];
        head.extend(self.manifest.keys.iter().cloned());
        head.extend(self.stations.iter().map(|s| format!("{s}_load_n")));
        head.extend(
            [
                "hull_pitch_deg",
                "hull_roll_deg",
                "hull_clearance_m",
                "load_mean_n",
                "load_spread_rel",
            ]
            .map(String::from),
        );
        let goal = self.manifest.goal.is_some();
        if goal {
            head.push("meets_goal".into());
        }
        head.push("error".into());
        w.write_record(&head).expect("writing to memory");
        for r in &self.rows {
            let mut rec: Vec<String> = vec![r.case.to_string(), r.status.clone()];
            rec.extend(r.parameters.iter().map(Param::to_string));
            rec.extend((0..self.stations.len()).map(|i| opt(r.loads_n.get(i).copied().flatten())));
            rec.extend([
                opt(r.pitch_deg),
                opt(r.roll_deg),
                opt(r.clearance_m),
                opt(r.load_mean_n),
                opt(r.load_spread_rel),
            ]);
            if goal {
                rec.push(r.meets_goal.map_or(String::new(), |b| b.to_string()));
            }
            rec.push(r.error.clone().unwrap_or_default());
            w.write_record(&rec).expect("writing to memory");
        }
        w.into_inner().expect("writing to memory")
    }

    /// How many cases have each status.
    pub fn counts(&self) -> BTreeMap<&str, usize> {
        let mut c = BTreeMap::new();
        for r in &self.rows {
            *c.entry(r.status.as_str()).or_insert(0) += 1;
        }
        c
    }

    /// The summary (Markdown): the counts, what failed and why (cases grouped by message), and
    /// against the goal the cases that meet it, best first.
    pub fn summary(&self) -> String {
        let m = &self.manifest;
        let mut out = format!(
            "# Sweep {}\n\n{} cases of `{}` ({}), keys: {}\n\n",
            m.sweep,
            m.cases.len(),
            m.scene_file,
            m.run.name(),
            m.keys
                .iter()
                .map(|k| format!("`{k}`"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        let counts = self.counts();
        out.push_str(
            &counts
                .iter()
                .map(|(s, n)| format!("- {s}: {n}"))
                .collect::<Vec<_>>()
                .join("\n"),
        );
        out.push('\n');
        let mut why: BTreeMap<String, Vec<usize>> = BTreeMap::new();
        for r in self.rows.iter().filter(|r| r.status != "ok") {
            let reason = match (&r.error, r.status.as_str()) {
                (Some(e), s) => format!("{s}: {}", without_case_number(e)),
                (None, "missing") => "missing: no result yet (a shard not run, or killed)".into(),
                (None, s) => s.to_string(),
            };
            why.entry(reason).or_default().push(r.case);
        }
        if !why.is_empty() {
            out.push_str("\n## What failed and why\n\n");
            for (reason, cases) in &why {
                let shown: Vec<String> = cases.iter().take(12).map(|c| c.to_string()).collect();
                out.push_str(&format!(
                    "- {} case{} ({}{}): {reason}\n",
                    cases.len(),
                    if cases.len() == 1 { "" } else { "s" },
                    shown.join(", "),
                    if cases.len() > 12 { ", …" } else { "" }
                ));
            }
        }
        if let Some(g) = &m.goal {
            let mut good: Vec<&Row> = self
                .rows
                .iter()
                .filter(|r| r.meets_goal == Some(true))
                .collect();
            good.sort_by(|a, b| a.load_spread_rel.partial_cmp(&b.load_spread_rel).unwrap());
            out.push_str(&format!(
                "\n## Against the goal\n\nevery wheel within {:.1} % of the mean load{}: {} of {} cases\n",
                100.0 * g.load_band_rel,
                g.clearance_m.map_or(String::new(), |c| format!(
                    ", clearance {c} m ± {} mm",
                    1e3 * g.clearance_tolerance_m
                )),
                good.len(),
                m.cases.len()
            ));
            if !good.is_empty() {
                out.push_str(&format!(
                    "\n| case | {} | spread % | clearance m | pitch ° |\n|{}\n",
                    m.keys.join(" | "),
                    "---|".repeat(m.keys.len() + 4)
                ));
                for r in good.iter().take(10) {
                    out.push_str(&format!(
                        "| {} | {} | {:.2} | {:.4} | {:+.3} |\n",
                        r.case,
                        r.parameters
                            .iter()
                            .map(|p| match p {
                                Param::Float(x) => format!("{x:.4}"),
                                p => p.to_string(),
                            })
                            .collect::<Vec<_>>()
                            .join(" | "),
                        100.0 * r.load_spread_rel.unwrap_or(f64::NAN),
                        r.clearance_m.unwrap_or(f64::NAN),
                        r.pitch_deg.unwrap_or(f64::NAN)
                    ));
                }
            }
        }
        out
    }

    /// For the sensitivity figure: each numeric key's values over the cases with a result, and
    /// the outputs over the same cases (each station's load in N, then the hull's pitch in °).
    pub fn sensitivity(&self) -> Sensitivity {
        let rows: Vec<&Row> = self
            .rows
            .iter()
            .filter(|r| r.status == "ok" && r.pitch_deg.is_some())
            .collect();
        let keys = self
            .manifest
            .keys
            .iter()
            .enumerate()
            .filter_map(|(i, k)| {
                let x: Option<Vec<f64>> = rows.iter().map(|r| r.parameters[i].as_f64()).collect();
                x.map(|x| (k.clone(), x))
            })
            .collect();
        Sensitivity {
            keys,
            loads_n: self
                .stations
                .iter()
                .enumerate()
                .map(|(s, label)| {
                    (
                        label.clone(),
                        rows.iter()
                            .map(|r| r.loads_n.get(s).copied().flatten().unwrap_or(f64::NAN))
                            .collect(),
                    )
                })
                .collect(),
            pitch_deg: rows
                .iter()
                .map(|r| r.pitch_deg.unwrap_or(f64::NAN))
                .collect(),
        }
    }
}

/// The columns of the sensitivity figure, over the cases with a result.
#[derive(Debug, Clone)]
pub struct Sensitivity {
    /// Each numeric varied key and its value per case.
    pub keys: Vec<(String, Vec<f64>)>,
    /// Each station's label and its load per case, N.
    pub loads_n: Vec<(String, Vec<f64>)>,
    /// The hull's pitch per case, °.
    pub pitch_deg: Vec<f64>,
}

#[cfg(test)]
mod tests {
    #[test]
    fn messages_are_grouped_without_their_case_number() {
        assert_eq!(
            super::without_case_number(
                "a.toml [case 12]: no static equilibrium; b.toml [case 3]: x"
            ),
            "a.toml: no static equilibrium; b.toml: x"
        );
        assert_eq!(super::without_case_number("plain"), "plain");
    }
}
