//! The plot series: JSON messages (with a JSON schema each) that the Foxglove Plot panel addresses by
//! message path, e.g. `/stations.stations[0].load_n`, `/stations.stations[:]{label=="L3"}.load_n`,
//! `/hull.pitch_deg`, `/ground.ground_reaction_n`.
//!
//! Every field name carries its unit. The structs are `Serialize` for the recorder and
//! `Deserialize` for readers (the report, tests).
//!
//! Adding a topic (track, soil, …): a struct here deriving both, a topic name and a JSON schema
//! ([`Series`]), then one `JsonChannel` in the recorder that logs it.

use serde::{Deserialize, Serialize};
use serde_json::{Value, json};
use tracksim_sim::Simulation;

/// Topic of the per-station series ([`StationsMsg`]).
pub const TOPIC_STATIONS: &str = "/stations";
/// Topic of the hull series ([`HullMsg`]).
pub const TOPIC_HULL: &str = "/hull";
/// Topic of the ground-reaction series ([`GroundMsg`]).
pub const TOPIC_GROUND: &str = "/ground";
/// Topic of the track series ([`TrackMsg`]), when the vehicle runs on its track.
pub const TOPIC_TRACK: &str = "/track";
/// Topic of the run result, one message at the end ([`ResultMsg`]).
pub const TOPIC_RESULT: &str = "/result";
/// Topic of the bodies' geometry (`foxglove.SceneUpdate`), one message at the first record.
pub const TOPIC_SCENE: &str = "/scene";
/// Topic of the bodies' poses (`foxglove.FrameTransforms`), at the 3D rate.
pub const TOPIC_TF: &str = "/tf";

/// A series message type: its topic, schema name and JSON schema.
pub trait Series: Serialize {
    /// MCAP topic.
    const TOPIC: &'static str;
    /// Schema name (`tracksim.Stations`, …).
    const SCHEMA_NAME: &'static str;
    /// The JSON schema of the message.
    fn json_schema() -> Value;
}

/// One station's sensors at one time.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StationSample {
    /// `L3`.
    pub label: String,
    /// `left` or `right`.
    pub side: String,
    /// 1 at the front.
    pub index: u32,
    /// Wheel vertical load (world z), N.
    pub load_n: f64,
    /// Arm angle from the hull's horizontal, degrees.
    pub beta_deg: f64,
    /// Elastic torque of the spring unit, N·m.
    pub spring_torque_nm: f64,
    /// Unit damping plus damper torque (the settling aid not included), N·m.
    pub damping_torque_nm: f64,
    /// `bump`, `rebound` or `` (empty: off its stops).
    pub on_stop: String,
}

/// Every station, on [`TOPIC_STATIONS`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StationsMsg {
    /// Simulated time, s.
    pub time_s: f64,
    /// In the scene's order: left from the front, then right.
    pub stations: Vec<StationSample>,
}

/// The hull, on [`TOPIC_HULL`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HullMsg {
    /// Simulated time, s.
    pub time_s: f64,
    /// World z of the hull origin (the belly centre), m.
    pub clearance_m: f64,
    /// World z of the centre of gravity, m.
    pub height_m: f64,
    /// Pitch, degrees, positive nose down.
    pub pitch_deg: f64,
    /// Roll, degrees, positive right side down.
    pub roll_deg: f64,
    /// Speed of the centre of gravity, m/s.
    pub speed_mps: f64,
    /// Angular speed, rad/s.
    pub angular_speed_rad_s: f64,
    /// World x of the centre of gravity, m.
    pub cg_x_m: f64,
    /// World y of the centre of gravity, m.
    pub cg_y_m: f64,
}

/// Ground reaction against weight, on [`TOPIC_GROUND`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GroundMsg {
    /// Simulated time, s.
    pub time_s: f64,
    /// Sum of the vertical contact forces on the vehicle, N.
    pub ground_reaction_n: f64,
    /// Weight of the vehicle, N.
    pub weight_n: f64,
    /// `ground_reaction_n / weight_n − 1`.
    pub reaction_error_rel: f64,
}

/// One side's track sensors at one time (see `tracksim_sim::TrackSideReport`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrackSideSample {
    /// Tensioner spring force (outwards), N.
    pub tensioner_force_n: f64,
    /// Tensioner extension from the nominal idler position (outwards), m.
    pub tensioner_travel_m: f64,
    /// Top-strand tension from the tensioner's force balance on the idler, N; left out while no
    /// shoe touches the idler.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub idler_balance_tension_n: Option<f64>,
    /// Largest pin separation, m.
    pub max_pin_gap_m: f64,
    /// Sum of the shoes' ground normal forces, N.
    pub ground_force_n: f64,
    /// Tension at each pin along the loop, N (pin `2k`: shoe `k+1` to its connector).
    pub tension_n: Vec<f64>,
    /// Ground normal force on each shoe, N.
    pub shoe_ground_force_n: Vec<f64>,
    /// Mean pressure of each shoe's pad on the ground, Pa.
    pub shoe_pressure_pa: Vec<f64>,
}

/// Both tracks, on [`TOPIC_TRACK`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrackMsg {
    /// Simulated time, s.
    pub time_s: f64,
    /// Deepest contact penetration in the world, m.
    pub max_penetration_m: f64,
    /// Left track.
    pub left: TrackSideSample,
    /// Right track.
    pub right: TrackSideSample,
}

/// The end of a run, on [`TOPIC_RESULT`] (also in the `result` metadata record).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ResultMsg {
    /// Simulated time at the end, s.
    pub time_s: f64,
    /// `complete`, `interrupted` or `failed`.
    pub status: String,
    /// Why a run did not complete (empty when complete).
    pub reason: String,
    /// The caller's summary (a `SettleReport`, the `settle --json` object, …): always an object,
    /// `{}` when there is none; any other JSON value is wrapped as `{"value": …}`.
    pub summary: Value,
}

/// The JSON schema of a message object: its title (the schema name), properties and required
/// keys. Studio 1.48 needs `type` and `properties` on every object (docs/recording.md).
pub(crate) fn message_schema(title: &str, properties: Value, required: &[&str]) -> Value {
    json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": title,
        "type": "object",
        "properties": properties,
        "required": required
    })
}

/// A JSON-schema number with its description (unit included).
pub(crate) fn number(description: &str) -> Value {
    json!({"type": "number", "description": description})
}

impl Series for StationsMsg {
    const TOPIC: &'static str = TOPIC_STATIONS;
    const SCHEMA_NAME: &'static str = "tracksim.Stations";
    fn json_schema() -> Value {
        message_schema(
            Self::SCHEMA_NAME,
            json!({
                "time_s": number("simulated time, s"),
                "stations": {
                    "type": "array",
                    "items": {
                        "type": "object",
                        "properties": {
                            "label": {"type": "string", "description": "L1 … Rn"},
                            "side": {"type": "string", "enum": ["left", "right"]},
                            "index": {"type": "integer", "description": "1 at the front"},
                            "load_n": number("wheel vertical load, N"),
                            "beta_deg": number("arm angle below the hull's horizontal, degrees"),
                            "spring_torque_nm": number("elastic torque of the spring unit, N m"),
                            "damping_torque_nm": number("damping torque, N m"),
                            "on_stop": {"type": "string", "enum": ["", "bump", "rebound"]}
                        },
                        "required": ["label", "side", "index", "load_n", "beta_deg",
                                     "spring_torque_nm", "damping_torque_nm", "on_stop"]
                    }
                }
            }),
            &["time_s", "stations"],
        )
    }
}

impl Series for HullMsg {
    const TOPIC: &'static str = TOPIC_HULL;
    const SCHEMA_NAME: &'static str = "tracksim.Hull";
    fn json_schema() -> Value {
        message_schema(
            Self::SCHEMA_NAME,
            json!({
                "time_s": number("simulated time, s"),
                "clearance_m": number("world z of the hull origin (belly centre), m"),
                "height_m": number("world z of the centre of gravity, m"),
                "pitch_deg": number("pitch, degrees, positive nose down"),
                "roll_deg": number("roll, degrees, positive right side down"),
                "speed_mps": number("speed of the centre of gravity, m/s"),
                "angular_speed_rad_s": number("angular speed, rad/s"),
                "cg_x_m": number("world x of the centre of gravity, m"),
                "cg_y_m": number("world y of the centre of gravity, m")
            }),
            &[
                "time_s",
                "clearance_m",
                "height_m",
                "pitch_deg",
                "roll_deg",
                "speed_mps",
                "angular_speed_rad_s",
                "cg_x_m",
                "cg_y_m",
            ],
        )
    }
}

impl Series for GroundMsg {
    const TOPIC: &'static str = TOPIC_GROUND;
    const SCHEMA_NAME: &'static str = "tracksim.Ground";
    fn json_schema() -> Value {
        message_schema(
            Self::SCHEMA_NAME,
            json!({
                "time_s": number("simulated time, s"),
                "ground_reaction_n": number("sum of the vertical contact forces, N"),
                "weight_n": number("weight of the vehicle, N"),
                "reaction_error_rel": number("ground_reaction_n / weight_n - 1")
            }),
            &[
                "time_s",
                "ground_reaction_n",
                "weight_n",
                "reaction_error_rel",
            ],
        )
    }
}

impl Series for TrackMsg {
    const TOPIC: &'static str = TOPIC_TRACK;
    const SCHEMA_NAME: &'static str = "tracksim.Track";
    fn json_schema() -> Value {
        let array = |description: &str| json!({"type": "array", "items": {"type": "number"}, "description": description});
        let side = json!({
            "type": "object",
            "properties": {
                "tensioner_force_n": number("tensioner spring force (outwards), N"),
                "tensioner_travel_m": number("tensioner extension from nominal (outwards), m"),
                "idler_balance_tension_n": number("top-strand tension from the idler's balance, N (absent while no shoe touches the idler)"),
                "max_pin_gap_m": number("largest pin separation, m"),
                "ground_force_n": number("sum of the shoes' ground normal forces, N"),
                "tension_n": array("tension at each pin along the loop, N"),
                "shoe_ground_force_n": array("ground normal force on each shoe, N"),
                "shoe_pressure_pa": array("mean pad pressure of each shoe, Pa")
            },
            "required": ["tensioner_force_n", "tensioner_travel_m", "max_pin_gap_m", "ground_force_n", "tension_n", "shoe_ground_force_n",
                         "shoe_pressure_pa"]
        });
        message_schema(
            Self::SCHEMA_NAME,
            json!({
                "time_s": number("simulated time, s"),
                "max_penetration_m": number("deepest contact penetration, m"),
                "left": side,
                "right": side
            }),
            &["time_s", "max_penetration_m", "left", "right"],
        )
    }
}

impl Series for ResultMsg {
    const TOPIC: &'static str = TOPIC_RESULT;
    const SCHEMA_NAME: &'static str = "tracksim.Result";
    fn json_schema() -> Value {
        message_schema(
            Self::SCHEMA_NAME,
            json!({
                "time_s": number("simulated time at the end, s"),
                "status": {"type": "string", "enum": ["complete", "interrupted", "failed"]},
                "reason": {"type": "string"},
                "summary": {
                    "type": "object",
                    "description": "the run's summary (settle report); {} when there is none",
                    // Its keys are the caller's; viewers (Foxglove Studio) need `properties`.
                    "properties": {},
                    "additionalProperties": true
                }
            }),
            &["time_s", "status", "reason", "summary"],
        )
    }
}

impl StationsMsg {
    /// The stations of `sim` now.
    pub fn from_sim(sim: &Simulation) -> StationsMsg {
        StationsMsg {
            time_s: sim.time_s(),
            stations: sim
                .station_states()
                .into_iter()
                .map(|s| StationSample {
                    label: s.label,
                    side: s.side.to_string(),
                    index: s.index as u32,
                    load_n: s.load_n,
                    beta_deg: s.beta_rad.to_degrees(),
                    spring_torque_nm: s.spring_torque_nm,
                    damping_torque_nm: s.damping_torque_nm,
                    on_stop: s.on_stop.unwrap_or("").to_string(),
                })
                .collect(),
        }
    }
}

impl HullMsg {
    /// The hull of `sim` now.
    pub fn from_sim(sim: &Simulation) -> HullMsg {
        let h = sim.hull_state();
        HullMsg {
            time_s: sim.time_s(),
            clearance_m: h.clearance_m,
            height_m: h.heave_m,
            pitch_deg: h.pitch_deg,
            roll_deg: h.roll_deg,
            speed_mps: h.speed_mps,
            angular_speed_rad_s: h.angular_speed_rad_s,
            cg_x_m: h.cg_m[0],
            cg_y_m: h.cg_m[1],
        }
    }
}

impl GroundMsg {
    /// The ground reaction of `sim` now.
    pub fn from_sim(sim: &Simulation) -> GroundMsg {
        let (r, w) = (sim.ground_reaction_n(), sim.weight_n());
        GroundMsg {
            time_s: sim.time_s(),
            ground_reaction_n: r,
            weight_n: w,
            reaction_error_rel: r / w - 1.0,
        }
    }
}

impl TrackSideSample {
    fn from_report(r: tracksim_sim::TrackSideReport) -> TrackSideSample {
        TrackSideSample {
            tensioner_force_n: r.tensioner_force_n,
            tensioner_travel_m: r.tensioner_travel_m,
            idler_balance_tension_n: Some(r.idler_balance_tension_n).filter(|t| t.is_finite()),
            max_pin_gap_m: r.max_pin_gap_m,
            ground_force_n: r.ground_force_n,
            tension_n: r.tension_n,
            shoe_ground_force_n: r.shoe_ground_force_n,
            shoe_pressure_pa: r.shoe_pressure_pa,
        }
    }
}

impl TrackMsg {
    /// The tracks of `sim` now (`None` without a track).
    pub fn from_sim(sim: &Simulation) -> Option<TrackMsg> {
        let [left, right] = sim.track_sides()?;
        Some(TrackMsg {
            time_s: sim.time_s(),
            max_penetration_m: sim.max_penetration_m(),
            left: TrackSideSample::from_report(left),
            right: TrackSideSample::from_report(right),
        })
    }
}
