//! The multibody simulation of tracksim, on rapier3d-f64 0.36.
//!
//! This crate owns the rapier world built from a [`tracksim_scene::Scene`]: the bodies (hull, one
//! road arm and one road wheel per station, and the scene's double-pin track: shoes, end
//! connectors, sprocket, idler on its tensioner, return rollers), their joints, the ground (rigid,
//! or Bekker soil patches), the suspension torques applied every step, the sensors (wheel loads,
//! arm angles, spring torques, hull pose, pin tensions, pad pressures), the settle loop with its
//! criteria and its divergence checks, the parked-vehicle hold after settling, and the drive-over.
//!
//! Modelling, as measured in the rapier prototype (see `README-notes.md`):
//! - hull: one rigid body in the scene's hull coordinates (origin at the belly centre), mass, centre
//!   of gravity and principal inertia from the scene, no collider;
//! - arm: a body on a revolute impulse joint about the hull's `−y` (trailing) or `+y` (leading) axis,
//!   so that the joint angle is the arm angle `β`; joint limits at the bump and rebound stops;
//! - wheel: a body on a free revolute joint at the arm end (`Station::wheel_centre_m`), with a ball
//!   collider of the wheel radius (density 0, explicit mass properties);
//! - ground: a fixed halfspace `z ≥ 0` with the scene's friction; only wheels and ground collide;
//! - suspension: the unit's elastic torque `SpringUnit::torque_nm(β)`, its own damping and the
//!   station's damper, applied explicitly on the arm and opposite on the hull each step (the laws of
//!   `tracksim-suspension`, shared with the statics); never a joint motor;
//! - settling aids ([`SettlingAids`]) that vanish at rest and can be switched off.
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

mod cores;
mod drive;
mod error;
mod options;
mod settle;
mod soil_contact;
mod track;
mod world;

pub use cores::core_round_trip_ns;
pub use drive::{DRIVE_MAX_PIN_GAP_M, DRIVE_SLACK_S, DriveReport};
pub use error::SimError;
pub use options::{SettlingAids, SimOptions};
pub use settle::{
    Diagnostics, HoldReport, HullPoseReport, SPRING_LAW_TOL_REL, SettleReport, StationReport,
    TRACK_PENETRATION_TOL_M, TRACK_PIN_GAP_TOL_M, TRACK_REACTION_TOL_REL, TRACK_SPEED_TOL_MPS,
};
pub use soil_contact::{
    SOIL_MAX_OMEGA_DT, SOIL_MAX_SINKAGE_M, SoilBodyState, SoilContact, SoilReport, SoilStability,
};
pub use track::sensors::PerSide;
pub use track::{
    PadFootprint, PadGroundSource, PadReading, PlatformDown, RigidGround, SoilGround, TrackReport,
    TrackRun, TrackSideReport, WheelOnShoe,
};
pub use world::{
    BodyKind, BodyShape, BodyView, HullState, LIFT_OFF_LOAD_REL, LIFT_OFF_PERSIST_S,
    MAX_HULL_EXCURSION_M, MAX_HULL_SPEED_MPS, STOP_MARGIN_RAD, STOP_PERSIST_S, Sensors, Simulation,
    StationState, TRACK_CONTACT_DAMPING_RATIO,
};

/// The rapier crate this simulation is built on (for callers that read [`Simulation::world`]).
pub use rapier3d_f64;
