//! Settling to rest, and holding the settled vehicle parked.

use std::collections::VecDeque;
use std::time::Instant;

use tracksim_scene::InitialPose;

use crate::verify::{VERIFY_HOLD_S, distance, max_change_rel, max_distance};
use crate::{SimError, Simulation};

/// The spring-law error (applied elastic torque against the unit's law at the measured angle)
/// must be below this, relative, for a run to count as settled.
pub const SPRING_LAW_TOL_REL: f64 = 1e-5;

/// With a track, settled also needs every pin together within this, m.
pub const TRACK_PIN_GAP_TOL_M: f64 = 5e-4;
/// With a track, settled also needs every contact penetration below this, m.
pub const TRACK_PENETRATION_TOL_M: f64 = 2e-3;
/// With a track, settled also needs the ground reaction within this of the weight, relative.
pub const TRACK_REACTION_TOL_REL: f64 = 2e-3;
/// With a track, settled also needs every shoe and connector slower than this over the window, m/s.
/// The solver leaves the light track bodies a residual jitter of a few mm/s at rest (amplitudes of
/// micrometres); the parked check bounds what matters, their displacement.
pub const TRACK_SPEED_TOL_MPS: f64 = 0.02;

/// Hull pose at the end of a run.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct HullPoseReport {
    /// Degrees, about y, positive nose down.
    pub pitch_deg: f64,
    /// Degrees, about x, positive right side down.
    pub roll_deg: f64,
    /// World z of the hull's centre of gravity, m.
    pub heave_m: f64,
    /// World z of the hull origin (belly centre), m.
    pub clearance_m: f64,
}

/// One station at the end of a run.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct StationReport {
    /// `left` or `right`.
    pub side: &'static str,
    /// 1 at the front.
    pub index: usize,
    /// `L3`.
    pub label: String,
    /// `vehicle.left[2]`.
    pub key: String,
    /// Arm angle, degrees.
    pub beta_deg: f64,
    /// Wheel vertical load, N.
    pub load_n: f64,
    /// Elastic torque applied in the last step, N·m.
    pub spring_torque_nm: f64,
}

/// The solver's own errors at the end of a run.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Diagnostics {
    /// Largest `|T_applied − T(β)|/|T(β)|` over the stations: the elastic torque applied in the last
    /// step against the unit's law at the final measured `β`.
    pub max_spring_law_error_rel: f64,
    /// Largest hull speed over the load window that ends the run, m/s.
    pub max_hull_speed_mps: f64,
    /// Largest `(max − min)/mean` of a wheel load over that window.
    pub load_drift_rel: f64,
    /// Largest track pin separation, m (`None` without a track).
    pub max_pin_gap_m: Option<f64>,
    /// Deepest contact penetration, m (`None` without a track).
    pub max_penetration_m: Option<f64>,
    /// Largest shoe or connector speed over the load window, m/s (`None` without a track).
    pub max_track_speed_mps: Option<f64>,
}

/// Result of [`Simulation::settle`].
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SettleReport {
    /// Whether every settle criterion held before `settle.max_time_s` and the verification
    /// after it passed.
    pub settled: bool,
    /// Why not, in words (the criteria that failed, and where): empty when settled.
    pub not_settled_because: Vec<String>,
    /// `drop` or `statics`.
    pub initial_pose: &'static str,
    /// Simulated time taken to meet the settle criteria, s (the verification's hold comes after).
    pub settle_sim_s: f64,
    /// Steps taken to meet them.
    pub steps: u64,
    /// Wall time of the settle and its verification, s.
    pub wall_s: f64,
    /// Step, s.
    pub dt_s: f64,
    /// Dynamic bodies.
    pub bodies: usize,
    /// Joints.
    pub joints: usize,
    /// Solver threads.
    pub threads: u32,
    /// Weight, N.
    pub weight_n: f64,
    /// Sum of the wheel loads, N.
    pub ground_reaction_n: f64,
    /// Hull pose.
    pub hull: HullPoseReport,
    /// Per station, left from the front, then right.
    pub stations: Vec<StationReport>,
    /// Solver errors.
    pub diagnostics: Diagnostics,
    /// The track's sensors, when the vehicle has a track.
    pub track: Option<crate::TrackReport>,
    /// The soil's results, when the terrain has soil patches.
    pub soil: Option<crate::SoilReport>,
    /// What moved while the settled vehicle was verified at its physical settings (`None` when
    /// it did not settle, or with [`crate::SimOptions::skip_verification`]). Every reading above
    /// is taken after it.
    pub verification: Option<crate::VerificationReport>,
}

/// Result of [`Simulation::hold`].
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct HoldReport {
    /// Simulated time held, s.
    pub duration_s: f64,
    /// Steps taken.
    pub steps: u64,
    /// Wall time, s.
    pub wall_s: f64,
    /// Displacement of the hull's centre of gravity (world x, y, z), m.
    pub hull_displacement_m: [f64; 3],
    /// Its length, m.
    pub hull_displacement_norm_m: f64,
    /// Change of pitch, degrees.
    pub pitch_change_deg: f64,
    /// Change of roll, degrees.
    pub roll_change_deg: f64,
    /// Hull speed at the end, m/s.
    pub final_hull_speed_mps: f64,
    /// Largest `|Q_end − Q_start|/Q_start` over the wheels.
    pub max_load_change_rel: f64,
    /// Largest displacement of a track shoe, m (`None` without a track).
    pub max_shoe_displacement_m: Option<f64>,
}

/// `value < limit`, false for a NaN: a criterion that cannot be evaluated does not hold.
fn below(value: f64, limit: f64) -> bool {
    value < limit
}

/// Loads and hull speeds over the last `len` steps.
struct Window {
    len: usize,
    loads: VecDeque<Vec<f64>>,
    speeds: VecDeque<(f64, f64)>,
    track_speeds: VecDeque<f64>,
}

impl Window {
    fn new(len: usize) -> Window {
        Window {
            len,
            loads: VecDeque::with_capacity(len + 1),
            speeds: VecDeque::with_capacity(len + 1),
            track_speeds: VecDeque::with_capacity(len + 1),
        }
    }

    fn push(&mut self, loads: Vec<f64>, speed: f64, angular_speed: f64, track_speed: f64) {
        self.loads.push_back(loads);
        self.speeds.push_back((speed, angular_speed));
        self.track_speeds.push_back(track_speed);
        if self.loads.len() > self.len {
            self.loads.pop_front();
            self.speeds.pop_front();
            self.track_speeds.pop_front();
        }
    }

    fn max_track_speed(&self) -> f64 {
        self.track_speeds.iter().copied().fold(0.0, f64::max)
    }

    fn full(&self) -> bool {
        self.loads.len() == self.len
    }

    /// Largest `(max − min)/mean` of a wheel's load (infinite when a mean is not positive).
    fn drift(&self) -> f64 {
        let Some(first) = self.loads.front() else {
            return f64::INFINITY;
        };
        let n = self.loads.len() as f64;
        (0..first.len())
            .map(|k| {
                let (mut lo, mut hi, mut sum) = (f64::INFINITY, f64::NEG_INFINITY, 0.0);
                for l in &self.loads {
                    lo = lo.min(l[k]);
                    hi = hi.max(l[k]);
                    sum += l[k];
                }
                let mean = sum / n;
                if mean > 0.0 {
                    (hi - lo) / mean
                } else {
                    f64::INFINITY
                }
            })
            .fold(0.0, f64::max)
    }

    /// Largest hull speed and angular speed over the window.
    fn max_speeds(&self) -> (f64, f64) {
        self.speeds.iter().fold((0.0, 0.0), |(v, w), &(a, b)| {
            (f64::max(v, a), f64::max(w, b))
        })
    }
}

impl Simulation {
    /// Step until the vehicle is at rest per `scene.settle`, or `settle.max_time_s` of simulated
    /// time has passed (then `settled` is false; that is not an error).
    ///
    /// Settled means: over the last `load_window_s` (the window), the hull speed stayed below
    /// `hull_speed_tol_mps` and its angular speed below `hull_angular_speed_tol_rad_s`, and every
    /// wheel load stayed within `load_steady_tol_rel` of its mean (max − min over mean, with a
    /// positive mean); and at the last step the spring-law error is below [`SPRING_LAW_TOL_REL`].
    ///
    /// `progress(sim_time_s, fraction)` is called after every step with the simulated time since
    /// the call and its fraction of `max_time_s`.
    ///
    /// With [`crate::SettlingAids::frictionless_settle`] (and the aids enabled) the ground is
    /// frictionless while this runs; the scene's friction is back when it returns.
    pub fn settle(&mut self, mut progress: impl FnMut(f64, f64)) -> Result<SettleReport, SimError> {
        self.settle_observed(|_, t, fraction| {
            progress(t, fraction);
            true
        })
    }

    /// [`Simulation::settle`] with an observer that sees the simulation after every step (to record
    /// it) and returns whether to go on: `false` stops the run with [`SimError::Interrupted`].
    pub fn settle_observed(
        &mut self,
        mut observer: impl FnMut(&Simulation, f64, f64) -> bool,
    ) -> Result<SettleReport, SimError> {
        // With a track the shoes stand on the ground: they keep the ground's friction (without it the
        // loop slides about on the ground and never comes to rest).
        let release = self.aids().enabled && self.aids().frictionless_settle && !self.has_track();
        let friction = self.ground_friction();
        if release {
            self.set_ground_friction(0.0);
        }
        let (t_start, steps_start) = (self.time_s, self.steps);
        let wall = Instant::now();
        let result = self.settle_inner(&mut observer);
        if release {
            self.set_ground_friction(friction);
        }
        let (settled_aided, window) = result?;
        let (settle_sim_s, settle_steps) = (self.time_s - t_start, self.steps - steps_start);
        let mut because = if settled_aided {
            Vec::new()
        } else {
            self.unsettled_criteria(&window)
        };
        // Not over soil patches yet: there the settled state is not a rest of the model without
        // the aids (the hull moved 23–173 mm in the hold and the soil's readings were lost;
        // issue 21, docs/soil.md), so the settle's own state is reported, as before.
        let verify = !self.skip_verification && self.terrain.soil.is_none();
        let verification = if settled_aided && verify {
            let t0 = self.time_s - t_start;
            let max_time_s = self.scene.settle.max_time_s;
            let v = self.verify(VERIFY_HOLD_S, |sim, t, _| {
                observer(sim, t0 + t, ((t0 + t) / max_time_s).min(1.0))
            })?;
            because.extend(v.moved.iter().map(|m| format!("verification: {m}")));
            Some(v)
        } else {
            None
        };
        Ok(self.settle_report(
            because,
            &window,
            settle_sim_s,
            settle_steps,
            wall.elapsed().as_secs_f64(),
            verification,
        ))
    }

    /// Step until every settle criterion holds or `max_time_s` has passed: whether they held,
    /// and the window of the last steps.
    fn settle_inner(
        &mut self,
        observer: &mut impl FnMut(&Simulation, f64, f64) -> bool,
    ) -> Result<(bool, Window), SimError> {
        let cfg = self.scene.settle;
        let dt = self.dt_s();
        let window_steps = ((cfg.load_window_s / dt).ceil() as usize).max(2);
        let max_steps = (cfg.max_time_s / dt).ceil() as u64;
        let t_start = self.time_s;
        let mut window = Window::new(window_steps);
        for _ in 0..max_steps {
            self.step()?;
            let hull = self.hull_state();
            window.push(
                self.loads(),
                hull.speed_mps,
                hull.angular_speed_rad_s,
                self.max_track_speed_mps(),
            );
            let t = self.time_s - t_start;
            if !observer(self, t, (t / cfg.max_time_s).min(1.0)) {
                return Err(SimError::Interrupted {
                    time_s: self.time_s,
                });
            }
            if window.full() && self.unsettled_criteria(&window).is_empty() {
                return Ok((true, window));
            }
        }
        Ok((false, window))
    }

    /// The settle criteria that do not hold now, in words (empty when settled): the hull's speeds
    /// and the loads over the window, the spring law, and with a track the pins, the contacts,
    /// the ground reaction and the track bodies' speed.
    fn unsettled_criteria(&self, window: &Window) -> Vec<String> {
        let cfg = self.scene.settle;
        let mut out = Vec::new();
        if !window.full() {
            out.push("the run ended before one load window".to_string());
            return out;
        }
        let (v, w) = window.max_speeds();
        if !below(v, cfg.hull_speed_tol_mps) {
            out.push(format!(
                "hull speed {v:.2e} m/s (settle.hull_speed_tol_mps = {:.1e})",
                cfg.hull_speed_tol_mps
            ));
        }
        if !below(w, cfg.hull_angular_speed_tol_rad_s) {
            out.push(format!(
                "hull angular speed {w:.2e} rad/s (settle.hull_angular_speed_tol_rad_s = {:.1e})",
                cfg.hull_angular_speed_tol_rad_s
            ));
        }
        let drift = window.drift();
        if !below(drift, cfg.load_steady_tol_rel) {
            out.push(format!(
                "wheel loads vary {drift:.2e} over the window (settle.load_steady_tol_rel = {:.1e})",
                cfg.load_steady_tol_rel
            ));
        }
        let law = self.spring_law_error_rel();
        if !below(law, SPRING_LAW_TOL_REL) {
            out.push(format!(
                "spring-law error {law:.2e} (limit {SPRING_LAW_TOL_REL:.0e})"
            ));
        }
        if self.has_track() {
            out.extend(self.track_unsettled(window));
        }
        out
    }

    /// The track's own settle criteria that do not hold: pins together, no deep contact, ground
    /// reaction equal to the weight, shoes at rest over the window.
    fn track_unsettled(&self, window: &Window) -> Vec<String> {
        let mut out = Vec::new();
        let speed = window.max_track_speed();
        if !below(speed, TRACK_SPEED_TOL_MPS) {
            out.push(format!(
                "a track body moves at {speed:.3} m/s (limit {TRACK_SPEED_TOL_MPS} m/s)"
            ));
        }
        let gap = self.max_pin_gap_m().unwrap_or(0.0);
        if !below(gap, TRACK_PIN_GAP_TOL_M) {
            out.push(format!(
                "pins {:.2} mm apart at {} (limit {:.1} mm)",
                gap * 1e3,
                self.widest_pin().unwrap_or_default(),
                TRACK_PIN_GAP_TOL_M * 1e3
            ));
        }
        let reaction = self.ground_reaction_n() / self.weight_n() - 1.0;
        if !below(reaction.abs(), TRACK_REACTION_TOL_REL) {
            out.push(format!(
                "ground reaction {:+.2} % off the weight (limit {:.1} %)",
                reaction * 100.0,
                TRACK_REACTION_TOL_REL * 100.0
            ));
        }
        let pen = self.max_penetration_m();
        if !below(pen, TRACK_PENETRATION_TOL_M) {
            out.push(format!(
                "a contact {:.2} mm deep (limit {:.1} mm)",
                pen * 1e3,
                TRACK_PENETRATION_TOL_M * 1e3
            ));
        }
        out
    }

    /// The settle report of the present state.
    fn settle_report(
        &self,
        not_settled_because: Vec<String>,
        window: &Window,
        settle_sim_s: f64,
        steps: u64,
        wall_s: f64,
        verification: Option<crate::VerificationReport>,
    ) -> SettleReport {
        let hull = self.hull_state();
        SettleReport {
            settled: not_settled_because.is_empty(),
            not_settled_because,
            initial_pose: match self.initial_pose() {
                InitialPose::Drop => "drop",
                InitialPose::Statics => "statics",
            },
            settle_sim_s,
            steps,
            wall_s,
            dt_s: self.dt_s(),
            bodies: self.body_count(),
            joints: self.joint_count(),
            threads: self.threads(),
            weight_n: self.weight_n(),
            ground_reaction_n: self.ground_reaction_n(),
            hull: HullPoseReport {
                pitch_deg: hull.pitch_deg,
                roll_deg: hull.roll_deg,
                heave_m: hull.heave_m,
                clearance_m: hull.clearance_m,
            },
            stations: self
                .station_states()
                .into_iter()
                .map(|s| StationReport {
                    side: s.side,
                    index: s.index,
                    label: s.label,
                    key: s.key,
                    beta_deg: s.beta_rad.to_degrees(),
                    load_n: s.load_n,
                    spring_torque_nm: s.spring_torque_nm,
                })
                .collect(),
            diagnostics: Diagnostics {
                max_spring_law_error_rel: self.spring_law_error_rel(),
                max_hull_speed_mps: window.max_speeds().0,
                load_drift_rel: window.drift(),
                max_pin_gap_m: self.max_pin_gap_m(),
                max_penetration_m: self.has_track().then(|| self.max_penetration_m()),
                max_track_speed_mps: self.has_track().then(|| window.max_track_speed()),
            },
            track: self.track_report(),
            soil: self.soil_report_with_reference(),
            verification,
        }
    }

    /// Keep simulating `duration_s` more seconds as things stand (the parked-vehicle check: nothing
    /// drives the vehicle; the settings stay as they are: after a verified settle that is the
    /// physical settings, every aid off). Reports how far the hull moved.
    pub fn hold(
        &mut self,
        duration_s: f64,
        mut progress: impl FnMut(f64, f64),
    ) -> Result<HoldReport, SimError> {
        let dt = self.dt_s();
        let n = (duration_s / dt).round().max(0.0) as u64;
        let start = self.hull_state();
        let loads0 = self.loads();
        let shoes0 = self.shoe_positions_m();
        let (t_start, steps_start) = (self.time_s, self.steps);
        let wall = Instant::now();
        for _ in 0..n {
            self.step()?;
            let t = self.time_s - t_start;
            progress(
                t,
                if duration_s > 0.0 {
                    (t / duration_s).min(1.0)
                } else {
                    1.0
                },
            );
        }
        let end = self.hull_state();
        let d = [
            end.cg_m[0] - start.cg_m[0],
            end.cg_m[1] - start.cg_m[1],
            end.cg_m[2] - start.cg_m[2],
        ];
        let max_load_change_rel = max_change_rel(&self.loads(), &loads0).0;
        let max_shoe = max_distance(&self.shoe_positions_m(), &shoes0);
        Ok(HoldReport {
            max_shoe_displacement_m: self.has_track().then_some(max_shoe),
            duration_s: self.time_s - t_start,
            steps: self.steps - steps_start,
            wall_s: wall.elapsed().as_secs_f64(),
            hull_displacement_m: d,
            hull_displacement_norm_m: distance(&end.cg_m, &start.cg_m),
            pitch_change_deg: end.pitch_deg - start.pitch_deg,
            roll_change_deg: end.roll_deg - start.roll_deg,
            final_hull_speed_mps: end.speed_mps,
            max_load_change_rel,
        })
    }
}
