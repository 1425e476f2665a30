//! Where a run starts: the hull pose and arm angles of the analytic equilibrium, or a level hull
//! dropped from above the design clearance with every wheel reaching down; with a track, solved for
//! the vehicle standing on it. On soil a track starts at the soil's undisturbed surface, bare road
//! wheels part-way into it.

use rapier3d_f64::math::{Pose, Rotation, Vector};
use tracksim_scene::{InitialPose, Scene, SettleSettings, Vehicle};
use tracksim_statics::{Equilibrium, HullPose, StaticsError};

use crate::SimOptions;
use crate::error::SimError;
use crate::track::start::{augmented_vehicle, offground_masses};

/// Start arms at least this far inside their stops, rad (1°).
const START_STOP_CLEARANCE_RAD: f64 = std::f64::consts::PI / 180.0;

/// The start of a run.
pub(crate) struct Start {
    /// Which start.
    pub(crate) initial_pose: InitialPose,
    /// The bare vehicle's analytic equilibrium.
    pub(crate) statics: Result<Equilibrium, StaticsError>,
    /// The equilibrium the start was solved from: with a track, of the vehicle on its track
    /// ([`crate::Simulation::track_statics`]); the bare one otherwise.
    pub(crate) start_statics: Result<Equilibrium, StaticsError>,
    /// Hull pose (clearance lowered into the soil on soil patches).
    pub(crate) pose: HullPose,
    /// Arm angles, scene order, rad.
    pub(crate) betas: Vec<f64>,
}

impl Start {
    /// The start of `scene` under `options`. With a track, `[track.settle]` may start it otherwise
    /// than `[settle]` (docs/simulation.md, "Speed"), and the statics are solved twice: the second
    /// time with the off-ground shoes of the loop wrapped at the first pass's pose.
    pub(crate) fn solve(scene: &Scene, options: &SimOptions) -> Result<Start, SimError> {
        let v = &scene.vehicle;
        let statics = tracksim_statics::solve(v);
        let scene_pose = match &scene.track {
            Some(t) => t.settle.initial_pose.unwrap_or(scene.settle.initial_pose),
            None => scene.settle.initial_pose,
        };
        let initial_pose = options.initial_pose.unwrap_or(scene_pose);
        let (start_statics, mut pose, betas) = match &scene.track {
            None => {
                let (pose, betas) = start_pose(v, &scene.settle, initial_pose, &statics)?;
                (statics.clone(), pose, betas)
            }
            Some(t) => {
                let mut settle = scene.settle;
                settle.drop_height_m = t.settle.drop_height_m.unwrap_or(settle.drop_height_m);
                let aug0 = augmented_vehicle(v, t, &[]);
                let eq0 = tracksim_statics::solve(&aug0);
                let (pose0, betas0) = start_pose(&aug0, &settle, initial_pose, &eq0)?;
                let off = offground_masses(t, v, &pose0, &betas0)?;
                let aug = augmented_vehicle(v, t, &off);
                let eq = tracksim_statics::solve(&aug);
                let (pose, betas) = start_pose(&aug, &settle, initial_pose, &eq)?;
                (eq, pose, betas)
            }
        };
        pose.clearance_m -= crate::terrain::soil::start_sinkage_m(scene, &start_statics);
        Ok(Start {
            initial_pose,
            statics,
            start_statics,
            pose,
            betas,
        })
    }

    /// The hull's world pose.
    pub(crate) fn hull_pose(&self) -> Pose {
        let rot = Rotation::from_axis_angle(Vector::Y, self.pose.pitch_rad)
            * Rotation::from_axis_angle(Vector::X, self.pose.roll_rad);
        Pose::from_parts(Vector::new(0.0, 0.0, self.pose.clearance_m), rot)
    }

    /// Station `i`'s arm angle in the start equilibrium (its start angle without one), rad: what
    /// the settling aid's arm damper is sized at.
    pub(crate) fn reference_beta_rad(&self, i: usize) -> f64 {
        self.start_statics
            .as_ref()
            .map(|eq| eq.stations[i].beta_rad)
            .unwrap_or(self.betas[i])
    }
}

/// Hull pose and arm angles of `kind` for vehicle `v`.
fn start_pose(
    v: &Vehicle,
    settle: &SettleSettings,
    kind: InitialPose,
    statics: &Result<Equilibrium, StaticsError>,
) -> Result<(HullPose, Vec<f64>), SimError> {
    match kind {
        InitialPose::Statics => {
            let eq = statics.as_ref().map_err(|e| SimError::Statics(e.clone()))?;
            Ok((eq.pose, eq.stations.iter().map(|s| s.beta_rad).collect()))
        }
        InitialPose::Drop => {
            let base = match (v.hull.design_clearance_m, statics) {
                (Some(c), _) => c,
                (None, Ok(eq)) => eq.pose.clearance_m,
                (None, Err(e)) => return Err(SimError::Statics(e.clone())),
            };
            let pose = HullPose::level(base + settle.drop_height_m);
            let betas = v
                .stations
                .iter()
                .map(|st| {
                    let lo = st.arm.bump_stop_rad + START_STOP_CLEARANCE_RAD;
                    let hi = st.arm.rebound_stop_rad - START_STOP_CLEARANCE_RAD;
                    match tracksim_statics::contact_angle(st, &pose) {
                        Some(b) => b.clamp(lo, hi),
                        None => {
                            // Out of reach: hang just off the rebound stop when the wheel is above
                            // the ground there, else (buried) sit just off the bump stop.
                            let z = pose.to_world(&st.wheel_centre_m(hi)).z;
                            if z > st.wheel.radius_m { hi } else { lo }
                        }
                    }
                })
                .collect();
            Ok((pose, betas))
        }
    }
}
