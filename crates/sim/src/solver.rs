//! The solver plan: rapier's integration parameters and the settle-only settings, derived in one
//! place from `[solver]`, `[track.solver]` and `[track.settle]`, and what ends when the settle does.

use rapier3d_f64::math::Vector;
use rapier3d_f64::prelude::*;
use tracksim_scene::{Scene, SolverSettings, TrackSettle};
use tracksim_suspension::STANDARD_GRAVITY_MPS2 as G;

use crate::{SimError, SimOptions};

/// Damping ratio of the dynamic–dynamic (track) contacts when `[track.solver]` does not give one.
pub const TRACK_CONTACT_DAMPING_RATIO: f64 = 1.0;
/// The longest step of a run with the track when `[track.solver]` gives none, s: at 1/120 s the
/// hybrid's chain on its idler arc blew up whatever the substeps (docs/chain-methods.md).
pub const TRACK_MAX_DT_S: f64 = 1.0 / 240.0;
/// The longest substep of a run with the track when `[track.solver]` gives no substeps, s: what
/// closes the pins is the substep's length, and at 1/3840 s every vehicle tried settled with its
/// pins within 0.22 mm (docs/chain-methods.md, docs/simulation.md, "Defaults with the track").
pub const TRACK_MAX_SUBSTEP_S: f64 = 1.0 / 3840.0;
/// The fewest PGS iterations per substep of a run with the track when `[track.solver]` gives
/// none: at 8 the M113, verified at rest, crept 5.8 mm (a shoe) and its loads 6.8 % in 5 s parked
/// at its physical settings; at 16, 0.002 mm and 3e-5 (docs/simulation.md, "Defaults with the
/// track").
pub const TRACK_MIN_PGS_ITERATIONS: u32 = 16;

/// The settings of a run: those of a drive, and those that only serve the settle.
#[derive(Clone, Debug)]
pub(crate) struct SolverPlan {
    /// `[solver]` with `[track.solver]`'s values where the track is simulated.
    pub(crate) solver: SolverSettings,
    /// Damping ratio of the dynamic–dynamic contacts (with a track).
    pub(crate) track_contact_damping_ratio: Option<f64>,
    /// Worker threads.
    pub(crate) threads: u32,
    /// `[track.settle]` after the rigid-ground rule ([`SolverPlan::new`]).
    pub(crate) track_settle: TrackSettle,
}

impl SolverPlan {
    /// The plan of `scene` under `options`. `[track.settle]`'s solver settings (connector and hull
    /// inertia, iterations, friction pass) were tuned on rigid ground: over soil patches none of
    /// them applies (docs/soil.md).
    pub(crate) fn new(scene: &Scene, options: &SimOptions) -> SolverPlan {
        let mut s = scene.solver;
        let mut track_settle = TrackSettle::default();
        let mut track_contact_damping_ratio = None;
        let rigid = scene.terrain.soil_patches.is_empty();
        if let Some(t) = &scene.track {
            // The chain's defaults: a step and a substep short enough for any chain (the
            // scene's own when shorter), unless `[track.solver]` says otherwise.
            s.dt_s = t.solver.dt_s.unwrap_or(s.dt_s.min(TRACK_MAX_DT_S));
            let substeps_wanted = (s.dt_s / TRACK_MAX_SUBSTEP_S - 1e-9).ceil() as u32;
            s.substeps = t.solver.substeps.unwrap_or(s.substeps.max(substeps_wanted));
            // On rigid ground only: over soil the shoes flick at up to 1 m/s while settling
            // (docs/simulation.md).
            if rigid {
                s.contact_prediction_distance_m = t
                    .solver
                    .contact_prediction_distance_m
                    .unwrap_or(s.contact_prediction_distance_m);
            }
            s.internal_pgs_iterations = t
                .solver
                .internal_pgs_iterations
                .unwrap_or(s.internal_pgs_iterations.max(TRACK_MIN_PGS_ITERATIONS));
            track_contact_damping_ratio = Some(
                t.solver
                    .contact_damping_ratio
                    .unwrap_or(TRACK_CONTACT_DAMPING_RATIO),
            );
            track_settle = t.settle;
            if !rigid {
                track_settle.connector_inertial_mass_kg = None;
                track_settle.hull_inertial_mass_kg = None;
                track_settle.internal_pgs_iterations = None;
                track_settle.friction_in_bias_pass = false;
            }
        }
        SolverPlan {
            solver: s,
            track_contact_damping_ratio,
            threads: options.threads.unwrap_or(scene.solver.threads).max(1),
            track_settle,
        }
    }

    /// PGS iterations per substep of a drive.
    pub(crate) fn drive_pgs_iterations(&self) -> usize {
        self.solver.internal_pgs_iterations as usize
    }

    /// The hull's inertial mass over its real mass while settling (1 without the setting).
    pub(crate) fn hull_inertia_scale(&self, hull_mass_kg: f64) -> f64 {
        self.track_settle
            .hull_inertial_mass_kg
            .map_or(1.0, |m| m / hull_mass_kg)
    }

    /// An empty world with gravity, the settle's integration parameters and the thread pool.
    pub(crate) fn physics_world(&self) -> Result<PhysicsWorld, SimError> {
        let s = &self.solver;
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, 0.0, -G);
        let p = &mut world.integration_parameters;
        p.dt = s.dt_s;
        p.num_solver_iterations = s.substeps as usize;
        p.num_internal_pgs_iterations = self
            .track_settle
            .internal_pgs_iterations
            .unwrap_or(s.internal_pgs_iterations) as usize;
        p.warmstart_joints = s.warmstart_joints;
        // The ground is fixed: the static softness is the one its contacts take.
        p.static_contact_softness =
            SpringCoefficients::new(s.contact_natural_frequency_hz, s.contact_damping_ratio);
        // With a track the wheels press on shoes (dynamic–dynamic contacts, soft in proportion to
        // the lighter body): the same stiffness, but a damping ratio of 1, not the ground's 10, at
        // which the light shoes kept jittering (docs/track.md, "Settling").
        if let Some(ratio) = self.track_contact_damping_ratio {
            p.contact_softness = SpringCoefficients::new(s.contact_natural_frequency_hz, ratio);
        }
        p.friction_model = FrictionModel::Simplified;
        p.friction_in_bias_pass = self.track_settle.friction_in_bias_pass;
        // `length_unit` is 1 (metres), so the normalised distance is in metres.
        p.normalized_prediction_distance = s.contact_prediction_distance_m;
        world
            .configure_thread_pool(self.threads as usize)
            .map_err(|e| SimError::ThreadPool {
                threads: self.threads,
                reason: e.to_string(),
            })?;
        Ok(world)
    }

    /// Back to a drive's iterations and rapier's friction pass.
    pub(crate) fn end_settle(&self, p: &mut IntegrationParameters) {
        p.num_internal_pgs_iterations = self.drive_pgs_iterations();
        p.friction_in_bias_pass = false;
    }
}
