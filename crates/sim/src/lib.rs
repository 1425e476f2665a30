//! The multibody simulation of tracksim, on rapier3d-f64 0.36.
//!
//! This crate owns the rapier world built from a [`tracksim_scene::Scene`], as subsystem
//! templates in the spirit of Chrono::Vehicle's, each owning its parameters, bodies, forces and
//! readings:
//! - the terrain (`terrain/`): the rigid halfspace and the Bekker soil patches in it;
//! - the hull (`hull.rs`): one body with the scene's mass properties, no collider;
//! - the road stations (`station.rs`): arm on a revolute joint (angle = `β`, limits at the stops),
//!   wheel on a free revolute joint; the suspension laws of `tracksim-suspension` applied as
//!   explicit torques each step, never a joint motor;
//! - the double-pin track (`track/`): shoes, end connectors, pins, sprocket, idler on its
//!   tensioner, return rollers, their sensors and the instrumented pad;
//! - the solver plan (`solver.rs`) and the start (`start.rs`);
//!
//! composed by [`Simulation`], which steps them together; then the settle to rest with its
//! criteria and divergence checks, the parked hold ([`Simulation::settle`], [`Simulation::hold`])
//! and the drive-over ([`Simulation::drive`]). `docs/architecture.md` has the module map.
//!
//! ```no_run
//! let scene = tracksim_scene::load("scenes/paper-7wheel-torsion.toml")?;
//! let mut sim = tracksim_sim::Simulation::new(&scene, &tracksim_sim::SimOptions::default())?;
//! let report = sim.settle(|_t, _fraction| {})?;
//! println!("settled {} after {:.2} s", report.settled, report.settle_sim_s);
//! let parked = sim.hold(5.0, |_, _| {})?;
//! println!("hull moved {:.2e} m", parked.hull_displacement_norm_m);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]
#![warn(clippy::too_many_lines)]

mod bodies;
mod cores;
mod drive;
mod error;
mod hull;
mod options;
mod settle;
mod solver;
mod start;
mod station;
mod terrain;
mod track;
mod verify;
mod world;

pub use bodies::{BodyKind, BodyShape, BodyView, PerSide};
pub use cores::core_round_trip_ns;
pub use drive::{DRIVE_MAX_PIN_GAP_M, DRIVE_SLACK_S, DriveReport};
pub use error::SimError;
pub use hull::{HullState, MAX_HULL_EXCURSION_M, MAX_HULL_SPEED_MPS};
pub use options::{SettlingAids, SimOptions};
pub use settle::{
    Diagnostics, HoldReport, HullPoseReport, SPRING_LAW_TOL_REL, SettleReport, StationReport,
    TRACK_PENETRATION_TOL_M, TRACK_PIN_GAP_TOL_M, TRACK_REACTION_TOL_REL, TRACK_SPEED_TOL_MPS,
};
pub use solver::{
    TRACK_CONTACT_DAMPING_RATIO, TRACK_MAX_DT_S, TRACK_MAX_SUBSTEP_S, TRACK_MIN_PGS_ITERATIONS,
};
pub use station::{
    LIFT_OFF_LOAD_REL, LIFT_OFF_PERSIST_S, STOP_MARGIN_RAD, STOP_PERSIST_S, StationState,
};
pub use terrain::{
    PadFootprint, PadGroundSource, PlatformDown, RigidGround, SOIL_MAX_OMEGA_DT,
    SOIL_MAX_SINKAGE_M, SoilBodyState, SoilContact, SoilGround, SoilReference, SoilReport,
    SoilStability, SoilVsReference,
};
pub use track::{PadReading, TrackReport, TrackRun, TrackSideReport, WheelOnShoe};
pub use verify::{VERIFY_HOLD_S, VERIFY_HULL_DRIFT_TOL_M, VERIFY_LOAD_TOL_REL, VerificationReport};
pub use world::{Sensors, Simulation};

/// The rapier crate this simulation is built on (for callers that read [`Simulation::world`]).
pub use rapier3d_f64;
