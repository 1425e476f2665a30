//! Numerical experiments on the grid: the bevameter plate test, the uniformly loaded track plate
//! (sinkage and Janosi thrust) and the second pass. Each returns data; the tests and the command
//! line judge it.
//!
//! Every experiment builds its own patch with cells aligned to the plate's edges, so the loaded area
//! and the Bekker width equal the plate's exactly and what is measured is the soil law, not the
//! discretisation of the footprint.

use nalgebra::{Point3, Vector3};
use serde::Serialize;

use crate::closed_form;
use crate::grid::{BodyQuery, SoilGrid, SoilGridOptions, SoilPatch};
use crate::shape::{FlatPlate, RigidMotion, XyBounds};
use crate::soil::Soil;

/// Standard gravity, m/s², for plate masses `W/g`.
pub const GRAVITY_M_PER_S2: f64 = 9.806_65;

/// Phase of a plate-test sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Phase {
    /// Pressing in.
    Load,
    /// Lifting out.
    Unload,
}

/// One sample of the plate test.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PlateSample {
    /// Plate sinkage below the undisturbed surface, m.
    pub sinkage_m: f64,
    /// Vertical soil force over the plate area, Pa.
    pub pressure_pa: f64,
    /// Load or unload.
    pub phase: Phase,
}

/// Settings of the plate-sinkage (bevameter) test.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PlateTestConfig {
    /// Plate width `B` (along y; the Bekker width when `B ≤ L`), m.
    pub plate_width_m: f64,
    /// Plate length `L` (along x), m.
    pub plate_length_m: f64,
    /// Sinkage at which loading turns to unloading, m.
    pub max_sinkage_m: f64,
    /// Constant plate speed, m/s (slow: the damping adds `R·v` to the pressure).
    pub speed_m_per_s: f64,
    /// Sinkage change per sample (and per grid step), m.
    pub sinkage_step_m: f64,
    /// Target grid spacing, m (adjusted so cells tile the plate).
    pub node_spacing_m: f64,
}

impl PlateTestConfig {
    /// A test with defaults: 1 mm/s, 400 load steps, ten cells across the plate's smaller side.
    pub fn new(plate_width_m: f64, plate_length_m: f64, max_sinkage_m: f64) -> PlateTestConfig {
        PlateTestConfig {
            plate_width_m,
            plate_length_m,
            max_sinkage_m,
            speed_m_per_s: 1e-3,
            sinkage_step_m: max_sinkage_m / 400.0,
            node_spacing_m: plate_width_m.min(plate_length_m) / 10.0,
        }
    }
}

/// Result of a plate test.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlateTestResult {
    /// Soil name.
    pub soil: String,
    /// m.
    pub plate_width_m: f64,
    /// m.
    pub plate_length_m: f64,
    /// Load samples at increasing sinkage, then unload samples at decreasing sinkage down to the
    /// first at zero pressure.
    pub samples: Vec<PlateSample>,
}

/// A power law `p = k·zⁿ` fitted in log–log.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PowerLawFit {
    /// N/m^(n+2).
    pub k: f64,
    /// Exponent.
    pub n: f64,
    /// Samples used.
    pub samples: usize,
}

/// Bekker parameters recovered from plate tests of different widths.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct BekkerFit {
    /// N/m^(n+1).
    pub k_c: f64,
    /// N/m^(n+2).
    pub k_phi: f64,
    /// Exponent.
    pub n: f64,
}

impl PlateTestResult {
    /// The Bekker width of the plate, m.
    pub fn bekker_width_m(&self) -> f64 {
        self.plate_width_m.min(self.plate_length_m)
    }

    /// Log–log least-squares fit `p = k·zⁿ` to the load samples with `z ≥ min_sinkage_m`.
    pub fn fit_power_law(&self, min_sinkage_m: f64) -> PowerLawFit {
        let pts = self.log_load_points(min_sinkage_m);
        let m = pts.len() as f64;
        let (mx, my) = (
            pts.iter().map(|p| p.0).sum::<f64>() / m,
            pts.iter().map(|p| p.1).sum::<f64>() / m,
        );
        let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
        let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
        let n = sxy / sxx;
        PowerLawFit {
            k: (my - n * mx).exp(),
            n,
            samples: pts.len(),
        }
    }

    /// Slope `−dp/dz` of the unload branch (least squares over the unload samples with `p > 0`),
    /// Pa/m: the elastic unloading stiffness the soil showed.
    pub fn unloading_stiffness_pa_per_m(&self) -> f64 {
        let pts: Vec<(f64, f64)> = self
            .samples
            .iter()
            .filter(|s| s.phase == Phase::Unload && s.pressure_pa > 0.0)
            .map(|s| (s.sinkage_m, s.pressure_pa))
            .collect();
        let m = pts.len() as f64;
        let (mx, my) = (
            pts.iter().map(|p| p.0).sum::<f64>() / m,
            pts.iter().map(|p| p.1).sum::<f64>() / m,
        );
        let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
        let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
        sxy / sxx
    }

    /// Largest relative deviation of the load samples with `z ≥ min_sinkage_m` from
    /// `(k_c/b + k_φ)·zⁿ` of `soil`.
    pub fn max_relative_error_vs_bekker(&self, soil: &Soil, min_sinkage_m: f64) -> f64 {
        let b = self.bekker_width_m();
        self.samples
            .iter()
            .filter(|s| s.phase == Phase::Load && s.sinkage_m >= min_sinkage_m)
            .map(|s| {
                let p = soil.bekker_pressure_pa(b, s.sinkage_m);
                (s.pressure_pa - p).abs() / p
            })
            .fold(0.0, f64::max)
    }

    fn log_load_points(&self, min_sinkage_m: f64) -> Vec<(f64, f64)> {
        self.samples
            .iter()
            .filter(|s| {
                s.phase == Phase::Load && s.sinkage_m >= min_sinkage_m && s.pressure_pa > 0.0
            })
            .map(|s| (s.sinkage_m.ln(), s.pressure_pa.ln()))
            .collect()
    }
}

/// Recover `k_c`, `k_φ`, `n` from plate tests of two or more widths: each width's curve is fitted
/// in log–log (`ln p = ln k_i + n·ln z`, one common `n`, one intercept per width), then
/// `k_i = k_c/b_i + k_φ` is solved by least squares over the widths.
pub fn fit_bekker(tests: &[&PlateTestResult], min_sinkage_m: f64) -> BekkerFit {
    let sets: Vec<(f64, Vec<(f64, f64)>)> = tests
        .iter()
        .map(|t| (t.bekker_width_m(), t.log_load_points(min_sinkage_m)))
        .collect();
    let means: Vec<(f64, f64)> = sets
        .iter()
        .map(|(_, pts)| {
            let m = pts.len() as f64;
            (
                pts.iter().map(|p| p.0).sum::<f64>() / m,
                pts.iter().map(|p| p.1).sum::<f64>() / m,
            )
        })
        .collect();
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for ((_, pts), (mx, my)) in sets.iter().zip(&means) {
        for p in pts {
            sxy += (p.0 - mx) * (p.1 - my);
            sxx += (p.0 - mx).powi(2);
        }
    }
    let n = sxy / sxx;
    // k_i against u_i = 1/b_i: k = k_phi + k_c·u.
    let ku: Vec<(f64, f64)> = sets
        .iter()
        .zip(&means)
        .map(|((b, _), (mx, my))| (1.0 / b, (my - n * mx).exp()))
        .collect();
    let m = ku.len() as f64;
    let (mu, mk) = (
        ku.iter().map(|p| p.0).sum::<f64>() / m,
        ku.iter().map(|p| p.1).sum::<f64>() / m,
    );
    let k_c = ku.iter().map(|p| (p.0 - mu) * (p.1 - mk)).sum::<f64>()
        / ku.iter().map(|p| (p.0 - mu).powi(2)).sum::<f64>();
    BekkerFit {
        k_c,
        k_phi: mk - k_c * mu,
        n,
    }
}

/// A patch with cells aligned to a `length × width` plate whose rear edge starts at x = 0 and which
/// may travel `travel_m` forward; two free cells around.
fn plate_grid(soil: &Soil, width_m: f64, length_m: f64, spacing_m: f64, travel_m: f64) -> SoilGrid {
    const MARGIN: usize = 2;
    let ny_p = ((width_m / spacing_m - 1e-9).ceil() as usize).max(1);
    let nx_p = ((length_m / spacing_m - 1e-9).ceil() as usize).max(1);
    let (dx, dy) = (length_m / nx_p as f64, width_m / ny_p as f64);
    let nx_t = (travel_m / dx).ceil() as usize;
    let (nx, ny) = (nx_p + nx_t + 2 * MARGIN, ny_p + 2 * MARGIN);
    let patch = SoilPatch {
        soil: soil.clone(),
        x_min_m: -(MARGIN as f64) * dx,
        x_max_m: (nx - MARGIN) as f64 * dx,
        y_min_m: -0.5 * width_m - MARGIN as f64 * dy,
        y_max_m: 0.5 * width_m + MARGIN as f64 * dy,
        node_spacing_m: spacing_m,
    };
    SoilGrid::with_cells(&patch, nx, ny, SoilGridOptions::default()).expect("valid plate patch")
}

/// Press a rigid `B × L` plate into fresh `soil` at constant speed to the maximum sinkage, then lift
/// it at the same speed until the soil lets go. Displacement-controlled: the plate's position is
/// prescribed, the soil force measured.
pub fn plate_sinkage_test(soil: &Soil, cfg: &PlateTestConfig) -> PlateTestResult {
    let (b, l) = (cfg.plate_width_m, cfg.plate_length_m);
    let mut grid = plate_grid(soil, b, l, cfg.node_spacing_m, 0.0);
    let dt = cfg.sinkage_step_m / cfg.speed_m_per_s;
    let area = b * l;
    let bounds = XyBounds {
        x_min: 0.0,
        x_max: l,
        y_min: -0.5 * b,
        y_max: 0.5 * b,
    };
    let centre = Point3::new(0.5 * l, 0.0, 0.0);
    let mut samples = Vec::new();
    let press = |grid: &mut SoilGrid, z: f64, vz: f64| -> f64 {
        let plate = FlatPlate { bounds, z_m: -z };
        let motion = RigidMotion {
            point: centre,
            linvel: Vector3::new(0.0, 0.0, vz),
            angvel: Vector3::zeros(),
        };
        grid.step(
            dt,
            &[BodyQuery {
                shape: &plate,
                motion,
            }],
        )[0]
        .force
        .z / area
    };
    let steps = (cfg.max_sinkage_m / cfg.sinkage_step_m).round() as usize;
    for k in 1..=steps {
        let z = k as f64 * cfg.sinkage_step_m;
        let p = press(&mut grid, z, -cfg.speed_m_per_s);
        samples.push(PlateSample {
            sinkage_m: z,
            pressure_pa: p,
            phase: Phase::Load,
        });
    }
    for k in (0..steps).rev() {
        let z = k as f64 * cfg.sinkage_step_m;
        let p = press(&mut grid, z, cfg.speed_m_per_s);
        samples.push(PlateSample {
            sinkage_m: z,
            pressure_pa: p,
            phase: Phase::Unload,
        });
        if p <= 0.0 {
            break;
        }
    }
    PlateTestResult {
        soil: soil.name.clone(),
        plate_width_m: b,
        plate_length_m: l,
        samples,
    }
}

/// A rigid track plate `b × l` under a vertical load `W`, free to heave (1 DOF, mass `W/g`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TrackPlateConfig {
    /// Width `b` (along y), m.
    pub width_m: f64,
    /// Length `l` (along x), m.
    pub length_m: f64,
    /// Load `W`, N.
    pub load_n: f64,
    /// Target grid spacing, m.
    pub node_spacing_m: f64,
    /// Step, s.
    pub dt_s: f64,
    /// The load rises as a half cosine over this time (quasi-static loading, no overshoot), s.
    pub ramp_s: f64,
    /// Give up settling after this time, s.
    pub max_settle_s: f64,
}

impl TrackPlateConfig {
    /// Defaults: 2.5 cm spacing, 2 ms steps, 2 s ramp, at most 6 s.
    pub fn new(width_m: f64, length_m: f64, load_n: f64) -> TrackPlateConfig {
        TrackPlateConfig {
            width_m,
            length_m,
            load_n,
            node_spacing_m: 0.025,
            dt_s: 2e-3,
            ramp_s: 2.0,
            max_settle_s: 6.0,
        }
    }
}

/// The plate at rest.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TrackPlateSettle {
    /// Sinkage of the plate at rest, m.
    pub sinkage_m: f64,
    /// `z_0 = (W/(b·l·(k_c/b + k_φ)))^(1/n)`, m.
    pub closed_form_sinkage_m: f64,
    /// Vertical soil force at rest, N.
    pub soil_force_n: f64,
    /// Simulated time to rest, s.
    pub settle_time_s: f64,
    /// Whether the rest criteria were met (speed < 0.1 mm/s, force within 0.1 % of W, 0.2 s long).
    pub settled: bool,
}

/// Settings of the drag at a set slip.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct DragConfig {
    /// The plate and its load.
    pub plate: TrackPlateConfig,
    /// Slip `i`: the plate's bottom slides rearward over the ground at `i` times the speed at which
    /// its footprint advances, so a ground node `x` behind the front edge has `j = i·x` (Wong's
    /// assumption for a track).
    pub slip: f64,
    /// Footprint speed, m/s.
    pub speed_m_per_s: f64,
    /// Distance the footprint advances, m (at least 1.5·l: thrust is averaged once the whole
    /// footprint stands on ground it entered at its front edge).
    pub distance_m: f64,
}

impl DragConfig {
    /// Defaults: 0.2 m/s over 1.6·l.
    pub fn new(plate: TrackPlateConfig, slip: f64) -> DragConfig {
        DragConfig {
            plate,
            slip,
            speed_m_per_s: 0.2,
            distance_m: 1.6 * plate.length_m,
        }
    }
}

/// Result of the drag.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct DragResult {
    /// Slip.
    pub slip: f64,
    /// Mean tractive force (soil on plate, forward), N.
    pub thrust_n: f64,
    /// `(A·c + W·tan φ)·[1 − K/(i·l)·(1 − e^(−i·l/K))]`, N.
    pub closed_form_thrust_n: f64,
    /// Mean sinkage while dragging, m.
    pub sinkage_m: f64,
    /// The settle before the drag.
    pub settle: TrackPlateSettle,
}

/// The heaving plate over a grid.
struct Rig {
    grid: SoilGrid,
    cfg: TrackPlateConfig,
    mass: f64,
    x_rear: f64,
    z: f64,
    vz: f64,
    time: f64,
}

impl Rig {
    fn new(soil: &Soil, cfg: &TrackPlateConfig, travel_m: f64) -> Rig {
        Rig {
            grid: plate_grid(
                soil,
                cfg.width_m,
                cfg.length_m,
                cfg.node_spacing_m,
                travel_m,
            ),
            cfg: *cfg,
            mass: cfg.load_n / GRAVITY_M_PER_S2,
            x_rear: 0.0,
            z: 0.0,
            vz: 0.0,
            time: 0.0,
        }
    }

    fn footprint(&self) -> XyBounds {
        XyBounds {
            x_min: self.x_rear,
            x_max: self.x_rear + self.cfg.length_m,
            y_min: -0.5 * self.cfg.width_m,
            y_max: 0.5 * self.cfg.width_m,
        }
    }

    /// Put the plate, unloaded, on the surface it finds at the start (the rut of earlier passes).
    fn place(&mut self) {
        let fp = self.footprint();
        let rut = self
            .grid
            .nodes_in(&fp)
            .into_iter()
            .map(|i| self.grid.nodes()[i].plastic_sinkage_m)
            .fold(0.0, f64::max);
        self.z = -rut;
        self.vz = 0.0;
        self.time = 0.0;
    }

    /// One step: soil force from the current state, then semi-implicit Euler on the heave. The
    /// footprint advances at `advance` and the bottom slides over the ground at `slide_x`.
    fn step(&mut self, load: f64, advance: f64, slide_x: f64) -> Vector3<f64> {
        let dt = self.cfg.dt_s;
        let plate = FlatPlate {
            bounds: self.footprint(),
            z_m: self.z,
        };
        let motion = RigidMotion {
            point: Point3::new(self.x_rear + 0.5 * self.cfg.length_m, 0.0, self.z),
            linvel: Vector3::new(slide_x, 0.0, self.vz),
            angvel: Vector3::zeros(),
        };
        let f = self.grid.step(
            dt,
            &[BodyQuery {
                shape: &plate,
                motion,
            }],
        )[0]
        .force;
        self.vz += (f.z - load) / self.mass * dt;
        self.z += self.vz * dt;
        self.x_rear += advance * dt;
        self.time += dt;
        f
    }

    /// Ramp the load on and wait for rest.
    fn settle(&mut self) -> TrackPlateSettle {
        let w = self.cfg.load_n;
        let (ramp, dt) = (self.cfg.ramp_s, self.cfg.dt_s);
        let hold_steps = (0.2 / dt).ceil() as usize;
        let mut calm = 0;
        let mut f = Vector3::zeros();
        let mut settled = false;
        while self.time < ramp + self.cfg.max_settle_s {
            let load = if self.time < ramp {
                0.5 * w * (1.0 - (std::f64::consts::PI * self.time / ramp).cos())
            } else {
                w
            };
            f = self.step(load, 0.0, 0.0);
            if self.time >= ramp && self.vz.abs() < 1e-4 && (f.z - w).abs() < 1e-3 * w {
                calm += 1;
                if calm >= hold_steps {
                    settled = true;
                    break;
                }
            } else {
                calm = 0;
            }
        }
        TrackPlateSettle {
            sinkage_m: -self.z,
            closed_form_sinkage_m: closed_form::uniform_track_sinkage_m(
                self.grid.soil(),
                self.cfg.width_m.min(self.cfg.length_m),
                self.cfg.width_m.max(self.cfg.length_m),
                w,
            ),
            soil_force_n: f.z,
            settle_time_s: self.time,
            settled,
        }
    }
}

/// Load a rigid track plate on fresh `soil` (the load ramped on smoothly) and let it come to rest.
pub fn settle_track_plate(soil: &Soil, cfg: &TrackPlateConfig) -> TrackPlateSettle {
    let mut rig = Rig::new(soil, cfg, 0.0);
    rig.place();
    rig.settle()
}

/// Settle the plate, then drag it at a set slip and measure the thrust.
pub fn drag_track_plate(soil: &Soil, cfg: &DragConfig) -> DragResult {
    let p = &cfg.plate;
    let mut rig = Rig::new(soil, p, cfg.distance_m);
    rig.place();
    let settle = rig.settle();
    let v = cfg.speed_m_per_s;
    let steps = (cfg.distance_m / (v * p.dt_s)).round() as usize;
    let start = 1.1 * p.length_m;
    let (mut fx, mut z, mut count) = (0.0, 0.0, 0usize);
    for _ in 0..steps {
        let advanced = rig.x_rear;
        let f = rig.step(p.load_n, v, -cfg.slip * v);
        if advanced >= start {
            fx += f.x;
            z += -rig.z;
            count += 1;
        }
    }
    let count = count.max(1) as f64;
    DragResult {
        slip: cfg.slip,
        thrust_n: fx / count,
        closed_form_thrust_n: closed_form::janosi_thrust_n(
            soil, p.width_m, p.length_m, p.load_n, cfg.slip,
        ),
        sinkage_m: z / count,
        settle,
    }
}

/// One pass of a loaded plate over a strip.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PassResult {
    /// Mean rut depth of the strip before the pass, m.
    pub rut_depth_before_m: f64,
    /// Mean plate sinkage below the undisturbed surface while crossing the strip, m.
    pub sinkage_m: f64,
    /// Sinkage below the surface the pass found (`sinkage − rut before`), m.
    pub sinkage_increment_m: f64,
    /// Mean rut depth of the strip after the pass, m.
    pub rut_depth_after_m: f64,
}

/// Run a loaded plate (towed, no slip thrust) over the same strip `passes` times: each pass ramps
/// the load on at the start, crosses `travel_m` at `speed_m_per_s`, and lifts the plate off.
/// The strip measured is the ground from `l` to `travel_m` ahead of the start.
pub fn repeated_passes(
    soil: &Soil,
    plate: &TrackPlateConfig,
    travel_m: f64,
    speed_m_per_s: f64,
    passes: usize,
) -> Vec<PassResult> {
    let mut rig = Rig::new(soil, plate, travel_m);
    let strip = XyBounds {
        x_min: plate.length_m,
        x_max: travel_m,
        y_min: -0.5 * plate.width_m,
        y_max: 0.5 * plate.width_m,
    };
    let strip_nodes = rig.grid.nodes_in(&strip);
    let mean_rut = |g: &SoilGrid| {
        strip_nodes
            .iter()
            .map(|&i| g.nodes()[i].plastic_sinkage_m)
            .sum::<f64>()
            / strip_nodes.len().max(1) as f64
    };
    let steps = (travel_m / (speed_m_per_s * plate.dt_s)).round() as usize;
    let mut out = Vec::with_capacity(passes);
    for _ in 0..passes {
        rig.x_rear = 0.0;
        let before = mean_rut(&rig.grid);
        rig.place();
        rig.settle();
        let (mut z, mut count) = (0.0, 0usize);
        for _ in 0..steps {
            let advanced = rig.x_rear;
            rig.step(plate.load_n, speed_m_per_s, speed_m_per_s);
            if advanced >= plate.length_m && advanced + plate.length_m <= travel_m {
                z += -rig.z;
                count += 1;
            }
        }
        // Lift off: a step with no body releases every node to its rut.
        rig.grid.step(plate.dt_s, &[]);
        let sinkage = z / count.max(1) as f64;
        out.push(PassResult {
            rut_depth_before_m: before,
            sinkage_m: sinkage,
            sinkage_increment_m: sinkage - before,
            rut_depth_after_m: mean_rut(&rig.grid),
        });
    }
    out
}
