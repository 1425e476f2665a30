//! The instrumented pad's series (`/pad`, JSON `tracksim.Pad`): one message per step with the
//! pad's platform-up and platform-down forces, its mean pressure, its link tension, the distance
//! driven and the part of the loop it is in. Written only when the simulation has an instrumented
//! pad (`[track.instrumented_pad]` with the track simulated). The pad's shoe is also drawn in a
//! colour of its own in `/scene` ([`crate::geometry`]).

use serde::{Deserialize, Serialize};
use serde_json::{Value, json};
use tracksim_sim::Simulation;

use crate::messages::{Series, message_schema, number};

/// Topic of the instrumented pad's series ([`PadMsg`]).
pub const TOPIC_PAD: &str = "/pad";

/// Colour of the instrumented pad's shoe in the 3D scene (RGBA): signal orange.
pub const PAD_COLOR_RGBA: [f64; 4] = [1.0, 0.45, 0.0, 1.0];

/// The instrumented pad at one time, on [`TOPIC_PAD`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PadMsg {
    /// Simulated time, s.
    pub time_s: f64,
    /// Distance driven since the drive-over started (0 while settling), m.
    pub distance_m: f64,
    /// `left` or `right`.
    pub side: String,
    /// Shoe number along the loop, 1-based.
    pub shoe: u32,
    /// Wheel-on-pad force along the pad's normal (weighing platform up), N.
    pub platform_up_n: f64,
    /// Ground-on-pad force (platform down), N.
    pub platform_down_n: f64,
    /// Mean pad pressure on the ground (platform down over the pad area), Pa.
    pub pressure_pa: f64,
    /// Axial force in the link between the shoe's two pins, N.
    pub link_tension_n: f64,
    /// Part of the loop: `bottom`, `top`, `sprocket`, `idler`, `front`, `rear`.
    pub run: String,
    /// Bodies on the platform (`wheel_L3`, `roller_L1`, `idler_L`), comma separated.
    pub on_pad: String,
    /// Source of the platform-down reading (`rigid`).
    pub ground_source: String,
    /// Pad centre in hull coordinates, x, m.
    pub hull_x_m: f64,
}

impl Series for PadMsg {
    const TOPIC: &'static str = TOPIC_PAD;
    const SCHEMA_NAME: &'static str = "tracksim.Pad";
    fn json_schema() -> Value {
        message_schema(
            Self::SCHEMA_NAME,
            json!({
                "time_s": number("simulated time, s"),
                "distance_m": number("distance driven since the drive-over started, m"),
                "side": {"type": "string", "enum": ["left", "right"]},
                "shoe": {"type": "integer", "description": "shoe number along the loop, 1-based"},
                "platform_up_n": number("wheel-on-pad force along the pad normal, N"),
                "platform_down_n": number("ground-on-pad force, N"),
                "pressure_pa": number("mean pad pressure on the ground, Pa"),
                "link_tension_n": number("axial force of the link between the pad's pins, N"),
                "run": {"type": "string", "enum": ["bottom", "top", "sprocket", "idler", "front", "rear"]},
                "on_pad": {"type": "string", "description": "bodies on the platform, comma separated"},
                "ground_source": {"type": "string"},
                "hull_x_m": number("pad centre, hull x, m")
            }),
            &[
                "time_s",
                "distance_m",
                "side",
                "shoe",
                "platform_up_n",
                "platform_down_n",
                "pressure_pa",
                "link_tension_n",
                "run",
                "on_pad",
                "ground_source",
                "hull_x_m",
            ],
        )
    }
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
