//! Measured wheel loads to compare with: Table 1 of the paper is built in; a scene may name its own
//! CSV with the same columns (`road_arm,q_left_n,q_right_n,q_average_n,q_calculated_n`).

/// One station's row.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WheelLoadRow {
    /// 1 at the front.
    pub station: usize,
    /// Measured, left, N.
    pub left_n: f64,
    /// Measured, right, N.
    pub right_n: f64,
    /// Average as printed, N.
    pub average_n: f64,
    /// Calculated, as printed, N.
    pub calculated_n: f64,
}

/// A table of measured and calculated wheel loads.
#[derive(Clone, Debug, PartialEq)]
pub struct WheelLoadTable {
    /// Name or path it came from.
    pub source: String,
    /// Rows from the front.
    pub rows: Vec<WheelLoadRow>,
}

/// Table 1 of the paper, as printed (with its print defects: see the file's header).
pub const PAPER_TABLE1_CSV: &str = include_str!("../../../data/paper-table1.csv");

/// Parse a wheel-load CSV; the `total` row is skipped. Errors say which row and column.
pub fn parse_wheel_loads(source: &str, text: &str) -> Result<WheelLoadTable, String> {
    let mut reader = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    let headers = reader.headers().map_err(|e| e.to_string())?.clone();
    let want = [
        "road_arm",
        "q_left_n",
        "q_right_n",
        "q_average_n",
        "q_calculated_n",
    ];
    for (i, w) in want.iter().enumerate() {
        if headers.get(i).map(str::trim) != Some(*w) {
            return Err(format!(
                "column {} must be `{w}` (columns: {})",
                i + 1,
                want.join(",")
            ));
        }
    }
    let mut rows = Vec::new();
    for (line, record) in reader.records().enumerate() {
        let record = record.map_err(|e| e.to_string())?;
        if record[0].trim() == "total" {
            continue;
        }
        let field = |i: usize| -> Result<f64, String> {
            record[i].trim().parse::<f64>().map_err(|_| {
                format!(
                    "data row {}: `{}` is not a number in column `{}`",
                    line + 1,
                    &record[i],
                    want[i]
                )
            })
        };
        rows.push(WheelLoadRow {
            station: field(0)? as usize,
            left_n: field(1)?,
            right_n: field(2)?,
            average_n: field(3)?,
            calculated_n: field(4)?,
        });
    }
    Ok(WheelLoadTable {
        source: source.to_string(),
        rows,
    })
}

/// The built-in table by name.
pub fn builtin(name: &str) -> Option<WheelLoadTable> {
    // Parsed once per process: a sweep loads the scene for every case.
    static TABLE1: std::sync::OnceLock<WheelLoadTable> = std::sync::OnceLock::new();
    (name == "paper-table1").then(|| {
        TABLE1
            .get_or_init(|| {
                parse_wheel_loads("paper-table1", PAPER_TABLE1_CSV).expect("built-in table parses")
            })
            .clone()
    })
}

#[cfg(test)]
mod tests {
    #[test]
    fn table1_is_built_in() {
        let t = super::builtin("paper-table1").unwrap();
        assert_eq!(t.rows.len(), 7);
        assert_eq!(t.rows[0].calculated_n, 24385.0);
        assert_eq!(t.rows[6].left_n, 35686.0);
    }
}
