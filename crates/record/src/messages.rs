//! The plot series: protobuf messages, each with its descriptor in the file (the foxglove SDK's
//! derived encoding), that the Foxglove Plot panel addresses by message path, e.g.
//! `/stations.stations[0].load_n`, `/stations.stations[:]{label=="L3"}.load_n`, `/hull.pitch_deg`,
//! `/ground.ground_reaction_n`, and that Rerun's MCAP importer turns into columns.
//!
//! Every field name carries its unit. Each struct derives `foxglove::Encode` (the writing, with a
//! descriptor generated from the struct: field `k` of the struct is protobuf field `k`) and
//! `prost::Message` with the same field numbers (the reading back: the report, tests; a test
//! checks that the two agree). The run's end (`/result`, [`ResultMsg`]) stays JSON: its summary is
//! a free-form object.
//!
//! Adding a topic (track, soil, …): a struct here deriving both, with its `#[prost(…)]` tags in
//! field order, a topic and schema name ([`Series`]), then one `ProtoChannel` in the recorder that
//! logs it.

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

/// A series message type: its topic and schema name. The encoding and the descriptor come from
/// `foxglove::Encode`, the decoding from `prost::Message` (the same field numbers).
pub trait Series: foxglove::Encode + prost::Message + Default {
    /// MCAP topic.
    const TOPIC: &'static str;
    /// Schema name, the fully qualified protobuf message name (`tracksim.Stations`, …).
    const SCHEMA_NAME: &'static str;
}

/// The protobuf schema of a series type: the descriptor `foxglove::Encode` derives from the
/// struct, with the package and message renamed to [`Series::SCHEMA_NAME`] (the derive names
/// them after the Rust type: `stationsmsg.StationsMsg`). Nested messages are declared inside the
/// top one and referred to by relative names, so renaming the top one keeps them valid.
pub fn protobuf_schema<T: Series>() -> foxglove::Schema {
    use prost::Message as _;
    let derived = <T as foxglove::Encode>::get_schema().expect("derived messages have a schema");
    let mut set = foxglove::prost_types::FileDescriptorSet::decode(derived.data.as_ref())
        .expect("the derived descriptor decodes");
    let (package, name) = T::SCHEMA_NAME
        .rsplit_once('.')
        .expect("schema names are package.Message");
    let file = set
        .file
        .last_mut()
        .expect("the derived set has the message's file");
    file.package = Some(package.to_string());
    file.name = Some(format!("{package}/{name}.proto"));
    file.message_type[0].name = Some(name.to_string());
    foxglove::Schema::new(T::SCHEMA_NAME, "protobuf", set.encode_to_vec())
}

/// One station's sensors at one time.
#[derive(Clone, PartialEq, Serialize, Deserialize, foxglove::Encode, prost::Message)]
pub struct StationSample {
    /// `L3`.
    #[prost(string, tag = "1")]
    pub label: String,
    /// `left` or `right`.
    #[prost(string, tag = "2")]
    pub side: String,
    /// 1 at the front.
    #[prost(uint32, tag = "3")]
    pub index: u32,
    /// Wheel vertical load (world z), N.
    #[prost(double, tag = "4")]
    pub load_n: f64,
    /// Arm angle from the hull's horizontal, degrees.
    #[prost(double, tag = "5")]
    pub beta_deg: f64,
    /// Elastic torque of the spring unit, N·m.
    #[prost(double, tag = "6")]
    pub spring_torque_nm: f64,
    /// Unit damping plus damper torque (the settling aid not included), N·m.
    #[prost(double, tag = "7")]
    pub damping_torque_nm: f64,
    /// `bump`, `rebound` or `` (empty: off its stops).
    #[prost(string, tag = "8")]
    pub on_stop: String,
    /// The analytic statics' load on this wheel, N, the same in every message, so that a plot
    /// draws it beside `load_n`: what the settle JSON's `analytic_load_n` compares with (the
    /// statics with the track on a run on its track, else the bare statics). Absent when the
    /// statics have no answer for the scene (a proto3 `optional` field).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[prost(double, optional, tag = "9")]
    pub statics_load_n: Option<f64>,
}

/// Every station, on [`TOPIC_STATIONS`].
#[derive(Clone, PartialEq, Serialize, Deserialize, foxglove::Encode, prost::Message)]
pub struct StationsMsg {
    /// Simulated time, s.
    #[prost(double, tag = "1")]
    pub time_s: f64,
    /// In the scene's order: left from the front, then right.
    #[prost(message, repeated, tag = "2")]
    pub stations: Vec<StationSample>,
}

/// The hull, on [`TOPIC_HULL`].
#[derive(Clone, PartialEq, Serialize, Deserialize, foxglove::Encode, prost::Message)]
pub struct HullMsg {
    /// Simulated time, s.
    #[prost(double, tag = "1")]
    pub time_s: f64,
    /// World z of the hull origin (the belly centre), m.
    #[prost(double, tag = "2")]
    pub clearance_m: f64,
    /// World z of the centre of gravity, m.
    #[prost(double, tag = "3")]
    pub height_m: f64,
    /// Pitch, degrees, positive nose down.
    #[prost(double, tag = "4")]
    pub pitch_deg: f64,
    /// Roll, degrees, positive right side down.
    #[prost(double, tag = "5")]
    pub roll_deg: f64,
    /// Speed of the centre of gravity, m/s.
    #[prost(double, tag = "6")]
    pub speed_mps: f64,
    /// Angular speed, rad/s.
    #[prost(double, tag = "7")]
    pub angular_speed_rad_s: f64,
    /// World x of the centre of gravity, m.
    #[prost(double, tag = "8")]
    pub cg_x_m: f64,
    /// World y of the centre of gravity, m.
    #[prost(double, tag = "9")]
    pub cg_y_m: f64,
}

/// Ground reaction against weight, on [`TOPIC_GROUND`].
#[derive(Clone, PartialEq, Serialize, Deserialize, foxglove::Encode, prost::Message)]
pub struct GroundMsg {
    /// Simulated time, s.
    #[prost(double, tag = "1")]
    pub time_s: f64,
    /// Sum of the vertical contact forces on the vehicle, N.
    #[prost(double, tag = "2")]
    pub ground_reaction_n: f64,
    /// Weight of the vehicle, N.
    #[prost(double, tag = "3")]
    pub weight_n: f64,
    /// `ground_reaction_n / weight_n − 1`.
    #[prost(double, tag = "4")]
    pub reaction_error_rel: f64,
}

/// One side's track sensors at one time (see `tracksim_sim::TrackSideReport`).
#[derive(Clone, PartialEq, Serialize, Deserialize, foxglove::Encode, prost::Message)]
pub struct TrackSideSample {
    /// Tensioner spring force (outwards), N.
    #[prost(double, tag = "1")]
    pub tensioner_force_n: f64,
    /// Tensioner extension from the nominal idler position (outwards), m.
    #[prost(double, tag = "2")]
    pub tensioner_travel_m: f64,
    /// Top-strand tension from the tensioner's force balance on the idler, N; absent while no
    /// shoe touches the idler (a proto3 `optional` field).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[prost(double, optional, tag = "3")]
    pub idler_balance_tension_n: Option<f64>,
    /// Largest pin separation, m.
    #[prost(double, tag = "4")]
    pub max_pin_gap_m: f64,
    /// Sum of the shoes' ground normal forces, N.
    #[prost(double, tag = "5")]
    pub ground_force_n: f64,
    /// Tension at each pin along the loop, N (pin `2k`: shoe `k+1` to its connector).
    #[prost(double, repeated, tag = "6")]
    pub tension_n: Vec<f64>,
    /// Ground normal force on each shoe, N.
    #[prost(double, repeated, tag = "7")]
    pub shoe_ground_force_n: Vec<f64>,
    /// Mean pressure of each shoe's pad on the ground, Pa.
    #[prost(double, repeated, tag = "8")]
    pub shoe_pressure_pa: Vec<f64>,
}

/// Both tracks, on [`TOPIC_TRACK`].
#[derive(Clone, PartialEq, Serialize, Deserialize, foxglove::Encode, prost::Message)]
pub struct TrackMsg {
    /// Simulated time, s.
    #[prost(double, tag = "1")]
    pub time_s: f64,
    /// Deepest contact penetration in the world, m.
    #[prost(double, tag = "2")]
    pub max_penetration_m: f64,
    /// Left track.
    #[prost(message, required, tag = "3")]
    pub left: TrackSideSample,
    /// Right track.
    #[prost(message, required, tag = "4")]
    pub right: TrackSideSample,
}

/// The end of a run, on [`TOPIC_RESULT`] (also in the `result` metadata record). JSON, with the
/// JSON schema [`ResultMsg::json_schema`]: the summary is a free-form object.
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

/// Schema name of [`ResultMsg`].
pub const RESULT_SCHEMA_NAME: &str = "tracksim.Result";

impl Series for StationsMsg {
    const TOPIC: &'static str = TOPIC_STATIONS;
    const SCHEMA_NAME: &'static str = "tracksim.Stations";
}

impl Series for HullMsg {
    const TOPIC: &'static str = TOPIC_HULL;
    const SCHEMA_NAME: &'static str = "tracksim.Hull";
}

impl Series for GroundMsg {
    const TOPIC: &'static str = TOPIC_GROUND;
    const SCHEMA_NAME: &'static str = "tracksim.Ground";
}

impl Series for TrackMsg {
    const TOPIC: &'static str = TOPIC_TRACK;
    const SCHEMA_NAME: &'static str = "tracksim.Track";
}

impl ResultMsg {
    /// The JSON schema of the message. Studio 1.48 needs `type` and `properties` on every
    /// object (docs/recording.md).
    pub fn json_schema() -> Value {
        json!({
            "$schema": "https://json-schema.org/draft/2020-12/schema",
            "title": RESULT_SCHEMA_NAME,
            "type": "object",
            "properties": {
                "time_s": {"type": "number", "description": "simulated time at the end, s"},
                "status": {"type": "string", "enum": ["complete", "interrupted", "failed"]},
                "reason": {"type": "string"},
                "summary": {
                    "type": "object",
                    "description": "the run's summary (settle report); {} when there is none",
                    // Its keys are the caller's; viewers (Foxglove Studio) need `properties`.
                    "properties": {},
                    "additionalProperties": true
                }
            },
            "required": ["time_s", "status", "reason", "summary"]
        })
    }
}

impl StationsMsg {
    /// The stations of `sim` now, without their statics loads (the writer thread adds them:
    /// [`StationsMsg::set_statics_loads`]).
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
                    statics_load_n: None,
                })
                .collect(),
        }
    }

    /// Give station `i` the statics load `loads_n[i]` (none past the end of `loads_n`).
    pub fn set_statics_loads(&mut self, loads_n: &[f64]) {
        for (i, s) in self.stations.iter_mut().enumerate() {
            s.statics_load_n = loads_n.get(i).copied();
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pad::PadMsg;
    use crate::soil::{SoilShoesMsg, SoilSideSample};
    use foxglove::prost_types::FileDescriptorSet;
    use foxglove::prost_types::field_descriptor_proto::Type;

    /// Written by `foxglove::Encode`, read by `prost::Message`: the same message, so the field
    /// numbers agree (every field has a value of its own, none the default).
    fn round_trip<T: Series + Clone + PartialEq + std::fmt::Debug>(msg: T) -> FileDescriptorSet {
        let mut buf = Vec::new();
        foxglove::Encode::encode(&msg, &mut buf).unwrap();
        assert_eq!(<T as prost::Message>::decode(&buf[..]).unwrap(), msg);
        let schema = protobuf_schema::<T>();
        assert_eq!(schema.name, T::SCHEMA_NAME);
        assert_eq!(schema.encoding, "protobuf");
        let set = <FileDescriptorSet as prost::Message>::decode(schema.data.as_ref()).unwrap();
        let file = set.file.last().unwrap();
        let (package, name) = T::SCHEMA_NAME.split_once('.').unwrap();
        assert_eq!(file.package.as_deref(), Some(package));
        assert_eq!(file.message_type[0].name.as_deref(), Some(name));
        set
    }

    fn side(k: f64, idler: Option<f64>) -> TrackSideSample {
        TrackSideSample {
            tensioner_force_n: k + 1.0,
            tensioner_travel_m: k + 2.0,
            idler_balance_tension_n: idler,
            max_pin_gap_m: k + 4.0,
            ground_force_n: k + 5.0,
            tension_n: vec![k + 6.0, k + 6.5],
            shoe_ground_force_n: vec![k + 7.0],
            shoe_pressure_pa: vec![k + 8.0, k + 8.5, k + 8.75],
        }
    }

    #[test]
    fn every_series_decodes_with_its_prost_mirror() {
        let set = round_trip(StationsMsg {
            time_s: 1.5,
            // The statics load present on one station, absent on the other.
            stations: vec![
                StationSample {
                    label: "L3".into(),
                    side: "left".into(),
                    index: 3,
                    load_n: 4.0,
                    beta_deg: 5.0,
                    spring_torque_nm: 6.0,
                    damping_torque_nm: 7.0,
                    on_stop: "bump".into(),
                    statics_load_n: Some(9.0),
                },
                StationSample {
                    label: "R3".into(),
                    side: "right".into(),
                    index: 3,
                    load_n: 14.0,
                    beta_deg: 15.0,
                    spring_torque_nm: 16.0,
                    damping_torque_nm: 17.0,
                    on_stop: "".into(),
                    statics_load_n: None,
                },
            ],
        });
        // The stations are a nested message, referred to by its relative name.
        let top = &set.file.last().unwrap().message_type[0];
        let stations = top.field.iter().find(|f| f.name() == "stations").unwrap();
        assert_eq!(stations.r#type(), Type::Message);
        assert_eq!(top.nested_type[0].name(), stations.type_name());
        let load = top.nested_type[0]
            .field
            .iter()
            .find(|f| f.name() == "load_n");
        assert_eq!(load.unwrap().r#type(), Type::Double);
        // The statics load is a proto3 `optional` double: present or absent per message.
        let statics = top.nested_type[0]
            .field
            .iter()
            .find(|f| f.name() == "statics_load_n")
            .unwrap();
        assert_eq!(statics.r#type(), Type::Double);
        assert_eq!(statics.number(), 9);
        assert_eq!(statics.proto3_optional, Some(true));

        round_trip(HullMsg {
            time_s: 1.0,
            clearance_m: 2.0,
            height_m: 3.0,
            pitch_deg: 4.0,
            roll_deg: 5.0,
            speed_mps: 6.0,
            angular_speed_rad_s: 7.0,
            cg_x_m: 8.0,
            cg_y_m: 9.0,
        });
        round_trip(GroundMsg {
            time_s: 1.0,
            ground_reaction_n: 2.0,
            weight_n: 3.0,
            reaction_error_rel: 4.0,
        });
        // The idler's tension present on one side, absent on the other.
        round_trip(TrackMsg {
            time_s: 1.0,
            max_penetration_m: 2.0,
            left: side(10.0, Some(13.0)),
            right: side(20.0, None),
        });
        round_trip(PadMsg {
            time_s: 1.0,
            distance_m: 2.0,
            side: "left".into(),
            shoe: 4,
            platform_up_n: 5.0,
            platform_down_n: 6.0,
            pressure_pa: 7.0,
            link_tension_n: 8.0,
            run: "bottom".into(),
            on_pad: "wheel_L3".into(),
            ground_source: "rigid".into(),
            hull_x_m: 12.0,
        });
        round_trip(SoilShoesMsg {
            time_s: 1.0,
            per: "shoe".into(),
            soil: "sandy_loam".into(),
            max_sinkage_m: 4.0,
            normal_force_n: 5.0,
            left: SoilSideSample {
                sinkage_m: vec![6.0],
                pressure_pa: vec![7.0, 7.5],
                peak_pressure_pa: vec![8.0],
            },
            right: SoilSideSample {
                sinkage_m: vec![9.0, 9.5],
                pressure_pa: vec![10.0],
                peak_pressure_pa: vec![11.0, 11.5],
            },
        });
    }
}
