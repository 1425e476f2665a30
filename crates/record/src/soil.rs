//! The soil part of a recording, when the scene has Bekker soil patches:
//!
//! | topic | encoding / schema | content |
//! |---|---|---|
//! | `/soil/grid` | protobuf `foxglove.Grid` | one message per patch (frame `world`, origin at the patch's minimum corner on the undisturbed surface): `sinkage_m`, `rut_m` and `pressure_pa` as FLOAT32 per node, x fastest |
//! | `/soil/shoes` | JSON, `tracksim.SoilShoes` | per shoe (per bare wheel) and side: mean sinkage, pad pressure, peak pressure |
//!
//! Both are written with the 3D frames, at most [`SOIL_RATE_HZ`] (and at the last frame of a run).

use std::path::Path;
use std::sync::Arc;

use foxglove::messages::{
    Grid, PackedElementField, Pose, Quaternion, Vector2, Vector3, packed_element_field::NumericType,
};
use foxglove::{Channel, Context, RawChannel};
use serde::Serialize;
use tracksim_sim::Simulation;

use crate::RecordError;
use crate::geometry::{WORLD_FRAME, timestamp};

/// Topic of the sinkage map.
pub const TOPIC_SOIL_GRID: &str = "/soil/grid";
/// Topic of the per-shoe soil series.
pub const TOPIC_SOIL_SHOES: &str = "/soil/shoes";
/// Largest rate of the soil messages, Hz (a 13 600-node map is about 160 kB before compression).
pub const SOIL_RATE_HZ: f64 = 10.0;

/// Per side, per shoe (per bare wheel) soil values at one time.
#[derive(Serialize)]
struct SoilShoesMsg<'a> {
    time_s: f64,
    per: &'static str,
    soil: &'a str,
    max_sinkage_m: f64,
    normal_force_n: f64,
    left: SideMsg<'a>,
    right: SideMsg<'a>,
}

#[derive(Serialize)]
struct SideMsg<'a> {
    sinkage_m: &'a [f64],
    pressure_pa: &'a [f64],
    peak_pressure_pa: &'a [f64],
}

fn shoes_schema() -> serde_json::Value {
    let list = serde_json::json!({"type": "array", "items": {"type": "number"}});
    let side = serde_json::json!({
        "type": "object",
        "properties": {"sinkage_m": list, "pressure_pa": list, "peak_pressure_pa": list}
    });
    serde_json::json!({
        "title": "tracksim.SoilShoes",
        "type": "object",
        "properties": {
            "time_s": {"type": "number"},
            "per": {"type": "string", "description": "shoe (track) or wheel (bare road wheels)"},
            "soil": {"type": "string"},
            "max_sinkage_m": {"type": "number"},
            "normal_force_n": {"type": "number"},
            "left": side,
            "right": side
        }
    })
}

/// The soil channels of one recording.
pub(crate) struct SoilChannels {
    grid: Channel<Grid>,
    shoes: Arc<RawChannel>,
}

impl SoilChannels {
    /// The channels, when `scene` has soil patches.
    pub(crate) fn new(
        ctx: &Arc<Context>,
        scene: &tracksim_scene::Scene,
        file: &Path,
    ) -> Result<Option<SoilChannels>, RecordError> {
        if scene.terrain.soil_patches.is_empty() {
            return Ok(None);
        }
        let schema = serde_json::to_vec(&shoes_schema()).map_err(|source| RecordError::Json {
            file: file.to_path_buf(),
            what: "a JSON schema",
            source,
        })?;
        let shoes = ctx
            .channel_builder(TOPIC_SOIL_SHOES)
            .message_encoding("json")
            .schema(foxglove::Schema::new(
                "tracksim.SoilShoes",
                "jsonschema",
                schema,
            ))
            .build_raw()
            .map_err(|source| RecordError::Mcap {
                file: file.to_path_buf(),
                source,
            })?;
        Ok(Some(SoilChannels {
            grid: ctx.channel_builder(TOPIC_SOIL_GRID).build::<Grid>(),
            shoes,
        }))
    }

    /// Log a sample (on the recorder's writer thread).
    pub(crate) fn log(&self, sample: &SoilSample) {
        for grid in &sample.grids {
            self.grid.log_with_time(grid, sample.ns);
        }
        self.shoes.log_with_meta(
            &sample.shoes_json,
            foxglove::PartialMetadata::with_log_time(sample.ns),
        );
    }
}

/// The soil state at one time, encoded on the stepping thread for the writer.
pub(crate) struct SoilSample {
    ns: u64,
    grids: Vec<Grid>,
    shoes_json: Vec<u8>,
}

/// Samples the soil at most at [`SOIL_RATE_HZ`] (on the stepping thread).
pub(crate) struct SoilSampler {
    period_ns: u64,
    last_ns: Option<u64>,
}

impl SoilSampler {
    /// A sampler, when `scene` has soil patches.
    pub(crate) fn new(scene: &tracksim_scene::Scene) -> Option<SoilSampler> {
        (!scene.terrain.soil_patches.is_empty()).then(|| SoilSampler {
            period_ns: (1e9 / SOIL_RATE_HZ) as u64,
            last_ns: None,
        })
    }

    /// The soil state at `ns` if [`SOIL_RATE_HZ`] allows (always when `force`, once per time).
    pub(crate) fn sample(
        &mut self,
        sim: &Simulation,
        ns: u64,
        force: bool,
        file: &Path,
    ) -> Result<Option<SoilSample>, RecordError> {
        if let Some(last) = self.last_ns
            && !force
            && ns < last + self.period_ns
        {
            return Ok(None);
        }
        if self.last_ns == Some(ns) {
            return Ok(None);
        }
        self.last_ns = Some(ns);
        let (Some(soil), Some(report)) = (sim.soil(), sim.soil_report()) else {
            return Ok(None);
        };
        let mut grids = Vec::new();
        for g in soil.grids() {
            let b = g.bounds();
            let (nx, ny) = (g.nx(), g.ny());
            let (sink, rut, p) = (g.sinkage_map(), g.rut_map(), g.pressure_map());
            let mut data = Vec::with_capacity(12 * nx * ny);
            for i in 0..nx * ny {
                data.extend_from_slice(&(sink[i] as f32).to_le_bytes());
                data.extend_from_slice(&(rut[i] as f32).to_le_bytes());
                data.extend_from_slice(&(p[i] as f32).to_le_bytes());
            }
            let field = |name: &str, offset: u32| PackedElementField {
                name: name.into(),
                offset,
                r#type: NumericType::Float32 as i32,
            };
            let msg = Grid {
                timestamp: Some(timestamp(ns)),
                frame_id: WORLD_FRAME.into(),
                pose: Some(Pose {
                    position: Some(Vector3 {
                        x: b.x_min,
                        y: b.y_min,
                        z: g.options().surface_z_m,
                    }),
                    orientation: Some(Quaternion {
                        x: 0.0,
                        y: 0.0,
                        z: 0.0,
                        w: 1.0,
                    }),
                }),
                column_count: nx as u32,
                cell_size: Some(Vector2 {
                    x: g.dx(),
                    y: g.dy(),
                }),
                row_stride: (12 * nx) as u32,
                cell_stride: 12,
                fields: vec![
                    field("sinkage_m", 0),
                    field("rut_m", 4),
                    field("pressure_pa", 8),
                ],
                data: data.into(),
            };
            grids.push(msg);
        }
        let msg = SoilShoesMsg {
            time_s: sim.time_s(),
            per: report.per,
            soil: &report.name,
            max_sinkage_m: report.max_sinkage_m,
            normal_force_n: report.normal_force_n,
            left: SideMsg {
                sinkage_m: &report.shoe_sinkage_m.left,
                pressure_pa: &report.shoe_pressure_pa.left,
                peak_pressure_pa: &report.shoe_peak_pressure_pa.left,
            },
            right: SideMsg {
                sinkage_m: &report.shoe_sinkage_m.right,
                pressure_pa: &report.shoe_pressure_pa.right,
                peak_pressure_pa: &report.shoe_peak_pressure_pa.right,
            },
        };
        let shoes_json = serde_json::to_vec(&msg).map_err(|source| RecordError::Json {
            file: file.to_path_buf(),
            what: "tracksim.SoilShoes",
            source,
        })?;
        Ok(Some(SoilSample {
            ns,
            grids,
            shoes_json,
        }))
    }
}
