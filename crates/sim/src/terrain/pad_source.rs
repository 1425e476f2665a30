//! Where the instrumented pad's platform-down reading comes from: the pad's footprint, the
//! reading, and the interface a ground model implements to give it.

/// The pad's footprint and the rigid ground's contact force on it, for a [`PadGroundSource`].
#[derive(Clone, Debug)]
pub struct PadFootprint {
    /// World position of the pad's ground face centre, m.
    pub centre_m: [f64; 3],
    /// World direction of the pad's outward normal (from the wheel path towards the ground face).
    pub outward: [f64; 3],
    /// World direction along the track (rear pin to front pin).
    pub along: [f64; 3],
    /// Pad length along the track, m.
    pub length_m: f64,
    /// Pad width across the track, m.
    pub width_m: f64,
    /// Normal force of the rigid ground on the ground face from the solver's contacts, N (world z,
    /// positive upwards).
    pub rigid_contact_n: f64,
    /// Vertical force of the soil on the shoe in the last step, N: the sum of the node pressures
    /// under its ground face times the nodes' areas (0 off the soil patches).
    pub soil_contact_n: f64,
}

/// What the platform reads when it faces the ground.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct PlatformDown {
    /// Normal force of the ground on the pad, N.
    pub force_n: f64,
    /// Mean pressure over the footprint, Pa.
    pub pressure_pa: f64,
}

impl PlatformDown {
    /// A normal force and its mean pressure over the pad's footprint.
    pub fn over_footprint(force_n: f64, pad: &PadFootprint) -> PlatformDown {
        PlatformDown {
            force_n,
            pressure_pa: force_n / (pad.length_m * pad.width_m),
        }
    }
}

/// Where the platform-down reading comes from: the rigid ground's contacts ([`super::RigidGround`]), or
/// a soil model that sums its node pressures under the footprint ([`super::SoilGround`]).
pub trait PadGroundSource: Send {
    /// Name written in the trace (`rigid`, `soil`, …).
    fn name(&self) -> &'static str;
    /// The ground's force and mean pressure on the pad now.
    fn platform_down(&self, pad: &PadFootprint) -> PlatformDown;
}
