//! What the commands print: the JSON contracts (serde) and plain-text tables.

use serde::Serialize;
use tracksim_scene::{Scene, Side, Station};
use tracksim_statics::track::{
    TensionSource, TrackEquilibrium, TrackSideStatics, TrackStationLoad,
};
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
    /// The statics with the track (`docs/track-statics.md`); absent when the scene has no track
    /// (and in `design --json`, which does not solve it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub track: Option<TrackJson>,
    /// Why the statics with the track failed (the bare statics above still hold); absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub track_error: Option<String>,
}

/// The statics with the track: how the strand tensions were obtained, the pose on the tracks, per
/// station the wheel's load with the track, per side the tensions and the track's forces on each
/// road wheel, roller, sprocket and idler (N, hull x and z).
#[derive(Serialize)]
pub struct TrackJson {
    /// `"idler_balance"`: each side's one tension from its idler's balance on the tensioner;
    /// `"given"`: the tensions at the sprockets were inputs (`strand_tensions_file`).
    pub tension_source: TensionSource,
    /// The file the given tensions were read from (`--strand-tensions`), else absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub strand_tensions_file: Option<String>,
    /// The whole weight, both loops and their running gear included, N.
    pub weight_n: f64,
    /// Weight of the two loops, N.
    pub track_weight_n: f64,
    /// Sum of `load_with_track_n` over the stations, N. Not `weight_n`: the ground runs' weight
    /// goes to the ground directly, and the strands pull the sprockets and idlers down.
    pub total_load_with_track_n: f64,
    /// The hull's pose on its tracks.
    pub hull: HullJson,
    /// Newton iterations over all closures, and the loops' closures.
    pub iterations: usize,
    pub closure_iterations: usize,
    pub residual: ResidualJson,
    /// In the vehicle's order.
    pub stations: Vec<TrackStationJson>,
    pub left: TrackSideStatics,
    pub right: TrackSideStatics,
}

#[derive(Serialize)]
pub struct TrackStationJson {
    #[serde(flatten)]
    pub load: TrackStationLoad,
    /// Arm angle on the track.
    pub beta_deg: f64,
}

/// The statics with the track as the `statics` command got them.
pub enum TrackStatics {
    /// Solved; `given_from` names the strand-tension file when the tensions were given.
    Solved {
        eq: TrackEquilibrium,
        given_from: Option<String>,
    },
    /// The scene has a track but its statics failed (the message).
    Failed(String),
}

fn hull_json(eq: &Equilibrium) -> HullJson {
    HullJson {
        pitch_deg: eq.pose.pitch_rad.to_degrees(),
        roll_deg: eq.pose.roll_rad.to_degrees(),
        heave_m: eq.hull_cg_height_m,
        clearance_m: eq.pose.clearance_m,
    }
}

fn residual_json(eq: &Equilibrium) -> ResidualJson {
    ResidualJson {
        force_rel: eq.residual.force_rel,
        roll_moment_rel: eq.residual.roll_moment_rel,
        pitch_moment_rel: eq.residual.pitch_moment_rel,
    }
}

/// The `"track"` object of `statics --json`.
pub fn track_json(t: &TrackEquilibrium, given_from: Option<&str>) -> TrackJson {
    let e = &t.equilibrium;
    TrackJson {
        tension_source: t.sides[0].tension_source,
        strand_tensions_file: given_from.map(str::to_string),
        weight_n: e.weight_n,
        track_weight_n: t.track_weight_n,
        total_load_with_track_n: t.stations.iter().map(|s| s.load_with_track_n).sum(),
        hull: hull_json(e),
        iterations: e.iterations,
        closure_iterations: t.closure_iterations,
        residual: residual_json(e),
        stations: t
            .stations
            .iter()
            .zip(&e.stations)
            .map(|(load, l)| TrackStationJson {
                load: load.clone(),
                beta_deg: l.beta_rad.to_degrees(),
            })
            .collect(),
        left: t.sides[0].clone(),
        right: t.sides[1].clone(),
    }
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
    /// The wheel's load on its track with the track's weight and tension (`track.stations`);
    /// absent without the statics with the track. `load_n` stays the bare statics'.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub load_with_track_n: Option<f64>,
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
        load_with_track_n: None,
    }
}

/// `statics --json` without the track (as `design --json` embeds it).
pub fn statics_json(scene: &Scene, eq: &Equilibrium) -> StaticsJson {
    statics_json_with_track(scene, eq, None)
}

/// `statics --json`, with the `"track"` object and each station's `load_with_track_n` when the
/// statics with the track were solved.
pub fn statics_json_with_track(
    scene: &Scene,
    eq: &Equilibrium,
    track: Option<&TrackStatics>,
) -> StaticsJson {
    let (solved, track_error) = match track {
        Some(TrackStatics::Solved { eq, given_from }) => (Some((eq, given_from.as_deref())), None),
        Some(TrackStatics::Failed(e)) => (None, Some(e.clone())),
        None => (None, None),
    };
    let mut stations: Vec<StationJson> = scene
        .vehicle
        .stations
        .iter()
        .zip(&eq.stations)
        .map(|(st, l)| station_json(st, l, eq))
        .collect();
    if let Some((t, _)) = solved {
        for (s, l) in stations.iter_mut().zip(&t.stations) {
            s.load_with_track_n = Some(l.load_with_track_n);
        }
    }
    StaticsJson {
        scene: scene.name.clone(),
        scene_file: scene.source.path.clone(),
        weight_n: eq.weight_n,
        sprung_weight_n: eq.sprung_weight_n,
        total_load_n: eq.total_load_n(),
        hull: hull_json(eq),
        iterations: eq.iterations,
        residual: residual_json(eq),
        stations,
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
        track: solved.map(|(t, given_from)| track_json(t, given_from)),
        track_error,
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

/// The statics table, with Table 1's columns beside ours when the scene refers to it, and the load
/// with the track and the strand tensions when the statics with the track were solved.
pub fn statics_table(scene: &Scene, eq: &Equilibrium, track: Option<&TrackStatics>) -> String {
    let with_track = match track {
        Some(TrackStatics::Solved { eq, .. }) => Some(eq),
        _ => None,
    };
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
    if with_track.is_some() {
        headers.push("load_track_N");
    }
    if reference.is_some() {
        headers.extend(["T1_calc_N", "d_calc_%", "T1_meas_N", "d_meas_%"]);
    }
    let mut t = Table::new(&headers);
    for (i, (st, l)) in scene.vehicle.stations.iter().zip(&eq.stations).enumerate() {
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
        if let Some(te) = with_track {
            row.push(format!("{:.0}", te.stations[i].load_with_track_n));
        }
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
    match track {
        Some(TrackStatics::Solved { eq: te, given_from }) => {
            out.push_str(&track_lines(te, given_from.as_deref()))
        }
        Some(TrackStatics::Failed(e)) => out.push_str(&format!(
            "\nno statics with the track (the loads above are without it): {e}\n"
        )),
        None => {}
    }
    out
}

/// The statics with the track under the table: the pose, and each side's strand tensions.
fn track_lines(te: &TrackEquilibrium, given_from: Option<&str>) -> String {
    let e = &te.equilibrium;
    let source = match given_from {
        Some(f) => format!("strand tensions at the sprockets given in {f}"),
        None => "each side's tension from its idler's balance on the tensioner".to_string(),
    };
    let total: f64 = te.stations.iter().map(|s| s.load_with_track_n).sum();
    let runs: f64 = te.sides.iter().map(|s| s.ground_run_weight_n).sum();
    let mut out = format!(
        "\nwith the track ({source}; docs/track-statics.md): weight {:.0} N with {:.0} N of track, clearance {:.4} m, pitch {:+.4}°, roll {:+.4}°\n\
         total load with the track {total:.0} N (the ground runs' {runs:.0} N rest on the ground directly; the strands pull the sprockets and idlers down)\n",
        e.weight_n,
        te.track_weight_n,
        e.pose.clearance_m,
        e.pose.pitch_rad.to_degrees(),
        e.pose.roll_rad.to_degrees(),
    );
    for s in &te.sides {
        let tensioner = match s.tensioner_force_n {
            Some(f) => format!("tensioner {f:.0} N"),
            None => "fixed tensioner".to_string(),
        };
        out.push_str(&format!(
            "{} track: strands at the sprocket {:.0} N top, {:.0} N bottom; top run {:.0} N horizontal; at the idler {:.0} / {:.0} N; idler balance {:.0} N against {tensioner} at {:+.1} mm; sprocket couple {:.0} N·m\n",
            s.side.name(),
            s.top_strand_tension_n,
            s.bottom_strand_tension_n,
            s.top_run_horizontal_tension_n,
            s.idler_strand_tension_n[0],
            s.idler_strand_tension_n[1],
            s.idler_balance_force_n,
            1e3 * s.tensioner_extension_m,
            s.sprocket_torque_nm,
        ));
    }
    out
}
