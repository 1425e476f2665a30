//! What the commands print: the JSON contracts (serde) and plain-text tables.

use serde::Serialize;
use tracksim_scene::{Scene, Side, Station};
use tracksim_statics::{Equilibrium, StationLoad};

/// `statics --json`: a contract read by other tools. Keys may be added, never removed.
#[derive(Serialize)]
pub struct StaticsJson {
    pub scene: String,
    pub scene_file: String,
    pub weight_n: f64,
    pub sprung_weight_n: f64,
    pub total_load_n: f64,
    pub hull: HullJson,
    pub iterations: usize,
    pub residual: ResidualJson,
    pub stations: Vec<StationJson>,
    pub reference: Option<ReferenceJson>,
}

#[derive(Serialize)]
pub struct HullJson {
    pub pitch_deg: f64,
    pub roll_deg: f64,
    /// World height of the hull's centre of gravity.
    pub heave_m: f64,
    /// World height of the hull origin (the belly centre).
    pub clearance_m: f64,
}

#[derive(Serialize)]
pub struct ResidualJson {
    pub force_rel: f64,
    pub roll_moment_rel: f64,
    pub pitch_moment_rel: f64,
}

#[derive(Serialize)]
pub struct StationJson {
    pub side: &'static str,
    pub index: usize,
    pub unit: &'static str,
    pub pivot_x_m: f64,
    pub contact_x_m: f64,
    pub contact_y_m: f64,
    pub beta_deg: f64,
    pub beta0_deg: f64,
    pub load_n: f64,
    pub spring_torque_nm: f64,
    /// The paper's c_s (eq 4) for torsion-bar stations, the tangent wheel rate for hybrid ones.
    pub stiffness_n_per_m: f64,
    pub stiffness_kind: &'static str,
    pub wheel_rate_n_per_m: f64,
    pub strut_travel_m: Option<f64>,
}

#[derive(Serialize)]
pub struct ReferenceJson {
    pub source: String,
    pub stations: Vec<ReferenceRowJson>,
}

#[derive(Serialize)]
pub struct ReferenceRowJson {
    pub index: usize,
    pub calculated_n: f64,
    pub measured_left_n: f64,
    pub measured_right_n: f64,
    pub measured_average_n: f64,
}

pub fn station_json(st: &Station, l: &StationLoad, eq: &Equilibrium) -> StationJson {
    let (stiffness, kind) = match l.secant_stiffness_n_per_m {
        Some(c) => (c, "secant_eq4"),
        None => (l.wheel_rate_n_per_m, "tangent"),
    };
    StationJson {
        side: st.side.name(),
        index: st.index,
        unit: st.spring.kind(),
        pivot_x_m: l.pivot_world_m.x - eq.cg_world_m.x,
        contact_x_m: l.contact_m.x - eq.cg_world_m.x,
        contact_y_m: l.contact_m.y - eq.cg_world_m.y,
        beta_deg: l.beta_rad.to_degrees(),
        beta0_deg: st.spring.bar().free_angle_rad.to_degrees(),
        load_n: l.load_n,
        spring_torque_nm: l.spring_torque_nm,
        stiffness_n_per_m: stiffness,
        stiffness_kind: kind,
        wheel_rate_n_per_m: l.wheel_rate_n_per_m,
        strut_travel_m: l.strut_travel_m,
    }
}

pub fn statics_json(scene: &Scene, eq: &Equilibrium) -> StaticsJson {
    StaticsJson {
        scene: scene.name.clone(),
        scene_file: scene.source.path.clone(),
        weight_n: eq.weight_n,
        sprung_weight_n: eq.sprung_weight_n,
        total_load_n: eq.total_load_n(),
        hull: HullJson {
            pitch_deg: eq.pose.pitch_rad.to_degrees(),
            roll_deg: eq.pose.roll_rad.to_degrees(),
            heave_m: eq.hull_cg_height_m,
            clearance_m: eq.pose.clearance_m,
        },
        iterations: eq.iterations,
        residual: ResidualJson {
            force_rel: eq.residual.force_rel,
            roll_moment_rel: eq.residual.roll_moment_rel,
            pitch_moment_rel: eq.residual.pitch_moment_rel,
        },
        stations: scene
            .vehicle
            .stations
            .iter()
            .zip(&eq.stations)
            .map(|(st, l)| station_json(st, l, eq))
            .collect(),
        reference: scene.reference.as_ref().map(|t| ReferenceJson {
            source: t.source.clone(),
            stations: t
                .rows
                .iter()
                .map(|r| ReferenceRowJson {
                    index: r.station,
                    calculated_n: r.calculated_n,
                    measured_left_n: r.left_n,
                    measured_right_n: r.right_n,
                    measured_average_n: r.average_n,
                })
                .collect(),
        }),
    }
}

/// A plain-text table with right-aligned columns.
pub struct Table {
    headers: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    pub fn new(headers: &[&str]) -> Table {
        Table {
            headers: headers.iter().map(|h| h.to_string()).collect(),
            rows: Vec::new(),
        }
    }

    pub fn row(&mut self, cells: Vec<String>) {
        self.rows.push(cells);
    }

    pub fn render(&self) -> String {
        let n = self.headers.len();
        let width: Vec<usize> = (0..n)
            .map(|i| {
                self.rows
                    .iter()
                    .filter_map(|r| r.get(i))
                    .chain(std::iter::once(&self.headers[i]))
                    .map(|c| c.chars().count())
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        let line = |cells: &[String]| -> String {
            cells
                .iter()
                .enumerate()
                .map(|(i, c)| format!("{c:>w$}", w = width[i]))
                .collect::<Vec<_>>()
                .join("  ")
        };
        let mut out = line(&self.headers);
        out.push('\n');
        out.push_str(&"-".repeat(out.trim_end().chars().count()));
        out.push('\n');
        for r in &self.rows {
            out.push_str(&line(r));
            out.push('\n');
        }
        out
    }
}

/// `+1.23` style percentage difference of `a` from `b`.
pub fn pct(a: f64, b: f64) -> String {
    format!("{:+.2}", 100.0 * (a - b) / b)
}

/// The statics table, with Table 1's columns beside ours when the scene refers to it.
pub fn statics_table(scene: &Scene, eq: &Equilibrium) -> String {
    let mut out = String::new();
    out.push_str(&format!(
        "scene {} ({})\nweight {:.0} N (hull {:.0} N), clearance {:.4} m, hull CG height {:.4} m, pitch {:+.4}°, roll {:+.4}°\n",
        scene.name,
        scene.source.path,
        eq.weight_n,
        eq.sprung_weight_n,
        eq.pose.clearance_m,
        eq.hull_cg_height_m,
        eq.pose.pitch_rad.to_degrees(),
        eq.pose.roll_rad.to_degrees()
    ));
    out.push_str(&format!(
        "solved in {} Newton iterations, residuals: force {:.1e}, roll {:.1e}, pitch {:.1e} (relative)\n\n",
        eq.iterations, eq.residual.force_rel, eq.residual.roll_moment_rel, eq.residual.pitch_moment_rel
    ));
    let reference = scene.reference.as_ref();
    let mut headers = vec![
        "station",
        "unit",
        "contact_x_m",
        "beta_deg",
        "beta0_deg",
        "load_N",
        "torque_Nm",
        "c_N/m",
    ];
    if reference.is_some() {
        headers.extend(["T1_calc_N", "d_calc_%", "T1_meas_N", "d_meas_%"]);
    }
    let mut t = Table::new(&headers);
    for (st, l) in scene.vehicle.stations.iter().zip(&eq.stations) {
        let j = station_json(st, l, eq);
        let mut row = vec![
            st.label(),
            st.spring.kind().to_string(),
            format!("{:+.3}", j.contact_x_m),
            format!("{:.3}", j.beta_deg),
            format!("{:.3}", j.beta0_deg),
            format!("{:.0}", j.load_n),
            format!("{:.0}", j.spring_torque_nm),
            format!("{:.0}", j.stiffness_n_per_m),
        ];
        if let Some(r) = reference.and_then(|t| t.rows.iter().find(|r| r.station == st.index)) {
            let meas = match st.side {
                Side::Left => r.left_n,
                Side::Right => r.right_n,
            };
            row.extend([
                format!("{:.0}", r.calculated_n),
                pct(l.load_n, r.calculated_n),
                format!("{meas:.0}"),
                pct(l.load_n, meas),
            ]);
        }
        t.row(row);
    }
    out.push_str(&t.render());
    out.push_str(&format!("total load {:.0} N\n", eq.total_load_n()));
    if let Some(r) = reference {
        out.push_str(&format!(
            "T1: {} (calculated and measured per side; c: the paper's c_s, eq 4, for torsion bars, the tangent rate for hybrid units)\n",
            r.source
        ));
    }
    out
}
