//! Spring and damper laws of a road-arm station, shared by the analytic statics and the simulation
//! so that both use one implementation of every characteristic.
//!
//! Conventions: the arm angle `β` (radians) is measured from the hull's horizontal, positive with the
//! wheel below the pivot. A positive torque pushes the arm towards larger `β` (the wheel down, towards
//! the ground). Forces in newtons, torques in newton-metres, lengths in metres.
//!
//! - [`TorsionBar`]: `k_t = G·π·d⁴/(32·L_a)`, torque `k_t·(β₀ − β)`.
//! - [`HydrogasStrut`]: a polytropic gas spring acting on the arm through a crank ([`StrutLever`]).
//! - [`SpringUnit`]: what a station carries: a torsion bar alone, or a hybrid unit (bar + strut).
//! - [`Damper`]: rotary (about the pivot) or linear (a strut between hull and arm).

mod damper;
mod hydrogas;
mod lever;
mod torsion_bar;
mod unit;

pub use damper::{Damper, DamperLaw};
pub use hydrogas::HydrogasStrut;
pub use lever::StrutLever;
pub use torsion_bar::TorsionBar;
pub use unit::SpringUnit;

/// Standard gravity, m/s².
pub const STANDARD_GRAVITY_MPS2: f64 = 9.80665;
