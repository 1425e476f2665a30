//! The soil part of a recording, when the scene has Bekker soil patches:
//!
//! | topic | encoding / schema | content |
//! |---|---|---|
//! | `/soil/grid` | protobuf `foxglove.Grid` | one message per patch (frame `world`, origin at the patch's minimum corner on the undisturbed surface): `sinkage_m`, `rut_m` and `pressure_pa` as FLOAT32 per node, x fastest |
//! | `/soil/shoes` | protobuf `tracksim.SoilShoes` | per shoe (per bare wheel) and side: mean sinkage, pad pressure, peak pressure |
//!
//! Both are written with the 3D frames, at most [`SOIL_RATE_HZ`] (and at the last frame of a run).

use std::path::Path;
use std::sync::Arc;

use foxglove::messages::{
    Grid, PackedElementField, Pose, Quaternion, Vector2, Vector3, packed_element_field::NumericType,
};
use foxglove::{Channel, Context};
use serde::{Deserialize, Serialize};
use tracksim_sim::Simulation;

use crate::RecordError;
use crate::geometry::{WORLD_FRAME, timestamp};
use crate::messages::Series;
use crate::recorder::ProtoChannel;

/// Topic of the sinkage map.
pub const TOPIC_SOIL_GRID: &str = "/soil/grid";
/// Topic of the per-shoe soil series.
pub const TOPIC_SOIL_SHOES: &str = "/soil/shoes";
/// Largest rate of the soil messages, Hz (a 13 600-node map is about 160 kB before compression).
pub const SOIL_RATE_HZ: f64 = 10.0;

/// Per side, per shoe (per bare wheel) soil values at one time, on [`TOPIC_SOIL_SHOES`].
#[derive(Clone, PartialEq, Serialize, Deserialize, foxglove::Encode, prost::Message)]
pub struct SoilShoesMsg {
    /// Simulated time, s.
    #[prost(double, tag = "1")]
    pub time_s: f64,
    /// `shoe` (a track) or `wheel` (bare road wheels): what one element of the lists is.
    #[prost(string, tag = "2")]
    pub per: String,
    /// The soil's name.
    #[prost(string, tag = "3")]
    pub soil: String,
    /// Deepest sinkage, m.
    #[prost(double, tag = "4")]
    pub max_sinkage_m: f64,
    /// Sum of the soil's normal forces, N.
    #[prost(double, tag = "5")]
    pub normal_force_n: f64,
    /// Left side.
    #[prost(message, required, tag = "6")]
    pub left: SoilSideSample,
    /// Right side.
    #[prost(message, required, tag = "7")]
    pub right: SoilSideSample,
}

/// One side's per-shoe (per-wheel) soil values.
#[derive(Clone, PartialEq, Serialize, Deserialize, foxglove::Encode, prost::Message)]
pub struct SoilSideSample {
    /// Mean sinkage of each shoe, m.
    #[prost(double, repeated, tag = "1")]
    pub sinkage_m: Vec<f64>,
    /// Mean pressure of each shoe on the soil, Pa.
    #[prost(double, repeated, tag = "2")]
    pub pressure_pa: Vec<f64>,
    /// Peak pressure under each shoe, Pa.
    #[prost(double, repeated, tag = "3")]
    pub peak_pressure_pa: Vec<f64>,
}

impl Series for SoilShoesMsg {
    const TOPIC: &'static str = TOPIC_SOIL_SHOES;
    const SCHEMA_NAME: &'static str = "tracksim.SoilShoes";
}

/// The soil channels of one recording.
pub(crate) struct SoilChannels {
    grid: Channel<Grid>,
    shoes: ProtoChannel<SoilShoesMsg>,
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
        let shoes = ProtoChannel::new(ctx, file)?;
        Ok(Some(SoilChannels {
            grid: ctx.channel_builder(TOPIC_SOIL_GRID).build::<Grid>(),
            shoes,
        }))
    }

    /// Log a sample (on the recorder's writer thread).
    pub(crate) fn log(&self, sample: &SoilSample, buf: &mut Vec<u8>) {
        for grid in &sample.grids {
            self.grid.log_with_time(grid, sample.ns);
        }
        self.shoes.log(&sample.shoes, sample.ns, buf);
    }
}

/// The soil state at one time, encoded on the stepping thread for the writer.
pub(crate) struct SoilSample {
    ns: u64,
    grids: Vec<Grid>,
    shoes: SoilShoesMsg,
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
    pub(crate) fn sample(&mut self, sim: &Simulation, ns: u64, force: bool) -> Option<SoilSample> {
        if let Some(last) = self.last_ns
            && !force
            && ns < last + self.period_ns
        {
            return None;
        }
        if self.last_ns == Some(ns) {
            return None;
        }
        self.last_ns = Some(ns);
        let (Some(soil), Some(report)) = (sim.soil(), sim.soil_report()) else {
            return None;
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
        let side = |sinkage: &[f64], pressure: &[f64], peak: &[f64]| SoilSideSample {
            sinkage_m: sinkage.to_vec(),
            pressure_pa: pressure.to_vec(),
            peak_pressure_pa: peak.to_vec(),
        };
        let shoes = SoilShoesMsg {
            time_s: sim.time_s(),
            per: report.per.to_string(),
            soil: report.name.clone(),
            max_sinkage_m: report.max_sinkage_m,
            normal_force_n: report.normal_force_n,
            left: side(
                &report.shoe_sinkage_m.left,
                &report.shoe_pressure_pa.left,
                &report.shoe_peak_pressure_pa.left,
            ),
            right: side(
                &report.shoe_sinkage_m.right,
                &report.shoe_pressure_pa.right,
                &report.shoe_peak_pressure_pa.right,
            ),
        };
        Some(SoilSample { ns, grids, shoes })
    }
}
