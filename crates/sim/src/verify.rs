//! The verification after a settle: every settle-only setting ended, every contact rebuilt from
//! the geometry, the vehicle held, and what moved measured. The settle reports that state.

use std::time::Instant;

use crate::{SimError, Simulation};

/// How long the verification holds the vehicle at its physical settings, s.
pub const VERIFY_HOLD_S: f64 = 1.0;
/// The verification fails when a wheel load moves more than this, relative.
pub const VERIFY_LOAD_TOL_REL: f64 = 5e-3;
/// The verification fails when the hull's centre of gravity moves more than this, m.
pub const VERIFY_HULL_DRIFT_TOL_M: f64 = 1e-3;

/// What moved between the end of the settle and the verified state ([`Simulation::verify`]).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct VerificationReport {
    /// Simulated time held at the physical settings, s.
    pub hold_s: f64,
    /// Steps taken.
    pub steps: u64,
    /// Wall time, s.
    pub wall_s: f64,
    /// Largest `|Q_verified − Q_settle| / Q_settle` over the wheels.
    pub load_change_rel: f64,
    /// The wheel where it is largest (`L1`).
    pub load_change_station: String,
    /// Largest relative change of a tensioner force or of a top strand's tension at its idler
    /// (`None` without a track).
    pub tension_change_rel: Option<f64>,
    /// Displacement of the hull's centre of gravity, m.
    pub hull_drift_m: f64,
    /// Largest displacement of a shoe, m (`None` without a track).
    pub max_shoe_drift_m: Option<f64>,
    /// Largest pin separation over the hold, m (`None` without a track).
    pub max_pin_gap_m: Option<f64>,
    /// Whether the contacts were rebuilt from the geometry when the hold began (they are when the
    /// ground's friction changes back to the scene's; rapier's recycled contacts are kept
    /// otherwise).
    pub contacts_rebuilt: bool,
    /// Whether the loads and the hull stayed within [`VERIFY_LOAD_TOL_REL`] and
    /// [`VERIFY_HULL_DRIFT_TOL_M`].
    pub passed: bool,
    /// What moved beyond those limits, in words (empty when it passed).
    pub moved: Vec<String>,
}

/// The readings the verification compares.
struct Snapshot {
    loads: Vec<f64>,
    tensions: Vec<f64>,
    hull_cg: [f64; 3],
    shoes: Vec<[f64; 3]>,
}

/// Distance between two points, m.
pub(crate) fn distance(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Largest distance between the pairs of points, m.
pub(crate) fn max_distance(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| distance(p, q))
        .fold(0.0, f64::max)
}

/// Largest `|a − b| / |b|` over the pairs, with its index.
pub(crate) fn max_change_rel(a: &[f64], b: &[f64]) -> (f64, usize) {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs() / y.abs().max(f64::MIN_POSITIVE))
        .enumerate()
        .fold(
            (0.0, 0),
            |(m, i), (k, c)| if c > m { (c, k) } else { (m, i) },
        )
}

impl Simulation {
    fn snapshot(&self) -> Snapshot {
        let tensions = self
            .track_sides()
            .map(|sides| {
                sides
                    .iter()
                    .flat_map(|s| [s.tensioner_force_n, s.idler_top_strand_tension_n])
                    .collect()
            })
            .unwrap_or_default();
        Snapshot {
            loads: self.loads(),
            tensions,
            hull_cg: self.hull_state().cg_m,
            shoes: self.shoe_positions_m(),
        }
    }

    /// Verify a settled vehicle at its physical settings: end every settle-only setting (the
    /// connectors' and the hull's real inertia, the drive's PGS iterations and friction pass, no
    /// settling aid at all: arm and tensioner dampers, hull and track damping), give the ground its
    /// scene friction, and hold the vehicle `hold_s` with its sprockets braked. The state it leaves
    /// is the answer.
    ///
    /// `observer(sim, t, fraction)` sees every step and returns whether to go on.
    pub fn verify(
        &mut self,
        hold_s: f64,
        mut observer: impl FnMut(&Simulation, f64, f64) -> bool,
    ) -> Result<VerificationReport, SimError> {
        let before = self.snapshot();
        self.end_settle_settings();
        self.set_aids_enabled(false);
        // Back to the scene's friction (the bare vehicle settles on frictionless ground): a change
        // of material rebuilds the contacts. Otherwise they stay recycled: a rebuild of every
        // contact kicks the track (docs/track.md, "Verification").
        let friction = self.scene.terrain.friction_coefficient;
        if self.ground_friction() != friction {
            self.set_ground_friction(friction);
        }
        let contacts_rebuilt = self.terrain.ground.refresh_contacts;
        let dt = self.dt_s();
        let n = (hold_s / dt).round().max(1.0) as u64;
        let (t_start, steps_start) = (self.time_s, self.steps);
        let wall = Instant::now();
        let mut max_gap: Option<f64> = self.max_pin_gap_m();
        for _ in 0..n {
            self.step()?;
            max_gap = max_gap.zip(self.max_pin_gap_m()).map(|(a, b)| a.max(b));
            let t = self.time_s - t_start;
            if !observer(self, t, (t / hold_s).min(1.0)) {
                return Err(SimError::Interrupted {
                    time_s: self.time_s,
                });
            }
        }
        let after = self.snapshot();
        let (load_change_rel, worst) = max_change_rel(&after.loads, &before.loads);
        let load_change_station = self
            .stations
            .get(worst)
            .map(|s| s.label.clone())
            .unwrap_or_default();
        let tension_change_rel = self
            .has_track()
            .then(|| max_change_rel(&after.tensions, &before.tensions).0);
        let hull_drift_m = distance(&after.hull_cg, &before.hull_cg);
        let max_shoe_drift_m = self
            .has_track()
            .then(|| max_distance(&after.shoes, &before.shoes));
        let mut moved = Vec::new();
        if load_change_rel > VERIFY_LOAD_TOL_REL {
            moved.push(format!(
                "the load of wheel {load_change_station} moved {:.2} % (limit {:.1} %)",
                load_change_rel * 100.0,
                VERIFY_LOAD_TOL_REL * 100.0
            ));
        }
        if hull_drift_m > VERIFY_HULL_DRIFT_TOL_M {
            moved.push(format!(
                "the hull moved {:.2} mm (limit {:.1} mm)",
                hull_drift_m * 1e3,
                VERIFY_HULL_DRIFT_TOL_M * 1e3
            ));
        }
        Ok(VerificationReport {
            hold_s: self.time_s - t_start,
            steps: self.steps - steps_start,
            wall_s: wall.elapsed().as_secs_f64(),
            load_change_rel,
            load_change_station,
            tension_change_rel,
            hull_drift_m,
            max_shoe_drift_m,
            max_pin_gap_m: max_gap,
            contacts_rebuilt,
            passed: moved.is_empty(),
            moved,
        })
    }
}
