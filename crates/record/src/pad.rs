//! The instrumented pad's series (`/pad`, protobuf `tracksim.Pad`): one message per step with the
//! pad's platform-up and platform-down forces, its mean pressure, its link tension, the distance
//! driven and the part of the loop it is in. Written only when the simulation has an instrumented
//! pad (`[track.instrumented_pad]` with the track simulated). The pad's shoe is also drawn in a
//! colour of its own in `/scene` ([`crate::geometry`]).

use serde::{Deserialize, Serialize};
use tracksim_sim::Simulation;

use crate::messages::Series;

/// Topic of the instrumented pad's series ([`PadMsg`]).
pub const TOPIC_PAD: &str = "/pad";

/// Colour of the instrumented pad's shoe in the 3D scene (RGBA): signal orange.
pub const PAD_COLOR_RGBA: [f64; 4] = [1.0, 0.45, 0.0, 1.0];

/// The instrumented pad at one time, on [`TOPIC_PAD`].
#[derive(Clone, PartialEq, Serialize, Deserialize, foxglove::Encode, prost::Message)]
pub struct PadMsg {
    /// Simulated time, s.
    #[prost(double, tag = "1")]
    pub time_s: f64,
    /// Distance driven since the drive-over started (0 while settling), m.
    #[prost(double, tag = "2")]
    pub distance_m: f64,
    /// `left` or `right`.
    #[prost(string, tag = "3")]
    pub side: String,
    /// Shoe number along the loop, 1-based.
    #[prost(uint32, tag = "4")]
    pub shoe: u32,
    /// Wheel-on-pad force along the pad's normal (weighing platform up), N.
    #[prost(double, tag = "5")]
    pub platform_up_n: f64,
    /// Ground-on-pad force (platform down), N.
    #[prost(double, tag = "6")]
    pub platform_down_n: f64,
    /// Mean pad pressure on the ground (platform down over the pad area), Pa.
    #[prost(double, tag = "7")]
    pub pressure_pa: f64,
    /// Axial force in the link between the shoe's two pins, N.
    #[prost(double, tag = "8")]
    pub link_tension_n: f64,
    /// Part of the loop: `bottom`, `top`, `sprocket`, `idler`, `front`, `rear`.
    #[prost(string, tag = "9")]
    pub run: String,
    /// Bodies on the platform (`wheel_L3`, `roller_L1`, `idler_L`), comma separated.
    #[prost(string, tag = "10")]
    pub on_pad: String,
    /// Source of the platform-down reading (`rigid`).
    #[prost(string, tag = "11")]
    pub ground_source: String,
    /// Pad centre in hull coordinates, x, m.
    #[prost(double, tag = "12")]
    pub hull_x_m: f64,
}

impl Series for PadMsg {
    const TOPIC: &'static str = TOPIC_PAD;
    const SCHEMA_NAME: &'static str = "tracksim.Pad";
}

impl PadMsg {
    /// The pad of `sim` now (`None` without an instrumented pad).
    pub fn from_sim(sim: &Simulation) -> Option<PadMsg> {
        let p = sim.instrumented_pad()?;
        Some(PadMsg {
            time_s: p.time_s,
            distance_m: p.distance_m,
            side: p.side.to_string(),
            shoe: p.shoe,
            platform_up_n: p.platform_up_n,
            platform_down_n: p.platform_down_n,
            pressure_pa: p.pressure_pa,
            link_tension_n: p.link_tension_n,
            run: p.run.name().to_string(),
            on_pad: p.on_pad,
            ground_source: p.ground_source.to_string(),
            hull_x_m: p.hull_x_m,
        })
    }
}

/// Whether a recording of `scene` has the `/pad` channel: the scene has an instrumented pad and
/// a track to carry it.
pub(crate) fn has_pad(scene: &tracksim_scene::Scene) -> bool {
    scene
        .track
        .as_ref()
        .and_then(|t| t.instrumented_pad)
        .is_some()
}
