//! Analytic statics of a tracked vehicle on flat rigid ground, after the paper in
//! `shared/seeds/000_46040527db25ecbc.txt`, generalised:
//!
//! - [`stiffness`]: the road-arm stiffness `c(β)` of eq (2) (with rolling resistance `f`) and eq (3)
//!   (without), the ratio `c/c_s` of eq (5) (Figure 4), and the tangent wheel rate `dQ/dw` of any unit,
//!   hybrid ones included.
//! - [`solve`]: the hull's static equilibrium (system 6 generalised to heave, pitch and roll, with the
//!   unsprung weights), by Newton's method with a line search; wheel loads by eq (7) plus the unsprung
//!   share.
//! - [`design`]: the paper's design iteration in closed form: the free angles `β₀ᵢ` that hold the hull
//!   level at a target clearance, for given loads or with the smallest change from the scene's angles.
//! - [`bekker_track`]: an independent 2D reference for the vehicle at rest on its tracks on Bekker
//!   soil (issue 21): each side's ground run a tensioned chain of rigid shoes on Bekker loading
//!   under rigid road wheels, each wheel on its arm's spring law, the hull in heave, pitch and roll;
//!   and the same vehicle creeping forward quasi-statically on a soil that remembers (`K_e`
//!   unloading), [`bekker_track::creep_on_soil`].
//!
//! Kinematics: hull coordinates as in [`tracksim_scene::Hull`]; the hull pose is the world height of
//! the hull origin (the belly centre, so it is the clearance), the pitch (about y, ISO 8855: positive
//! nose down) and the roll (about x, positive right side down). Each wheel is rigid and touches the
//! ground directly below its centre; a free-spinning wheel at rest takes no horizontal force.

pub mod bekker_track;
mod design;
mod equilibrium;
mod error;
mod pose;
pub mod stiffness;
pub mod track;

pub use design::{DesignResult, DesignTarget, design};
pub use equilibrium::{Equilibrium, Residual, StationLoad, solve, station_load, station_load_at};
pub use error::StaticsError;
pub use pose::{HullPose, contact_angle, contact_angle_at};
pub use track::{
    PerSideStrandTensions, StrandTensions, TrackEquilibrium, solve_model, solve_with_track,
    solve_with_track_tensions,
};
