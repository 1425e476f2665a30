//! The vehicle creeping forward on a soil that remembers (issue 21, item 5): the reference's
//! ground run, moved along the ground a little at a time at zero slip, each position solved at
//! rest on the soil that the earlier positions left.
//!
//! The track's shoes on the ground do not move while the vehicle creeps: the wheels roll over
//! them, a new shoe is laid down ahead of the front wheel and one is picked up behind the rear
//! wheel. So the soil under each point of a shoe keeps the deepest depth it has seen
//! ([`SoilMemory`]), and answers on the unloading–reloading line (`K_e`) wherever the pad now
//! stands less deep: every shoe passes under every road wheel, and between and over them it is
//! pressed at its ends. Quasi-static (no inertia, no damping), zero slip (no shear, no thrust), and
//! the loop's forces those of the statics with the track at the given tension, as at rest.

use std::collections::BTreeMap;

use super::{
    MEMORY_POINTS, Remembering, ShoeModel, SoilTrackEquilibrium, SoilTrackOptions, check_soil,
    invalid, loop_at_tensions, memory_point_offset_m, solve_on_loop_remembering,
};
use crate::{PerSideStrandTensions, StaticsError, solve_with_track};
use tracksim_scene::Scene;
use tracksim_soil::Soil;

/// The soil's plastic memory under the ground runs: per side (left, right) and per shoe of the
/// ground's grid ([`super::SoilTrackSide::shoe_grid_index`]), the deepest depth below the
/// undisturbed surface that each of [`MEMORY_POINTS`] points along its pad has seen (the
/// midpoints of equal parts of the pad, +x first), m. A shoe not in it stands on undisturbed soil.
#[derive(Clone, Debug, PartialEq)]
pub struct SoilMemory {
    /// The pad's length along the track, m.
    pub pad_length_m: f64,
    /// Left, then right: grid index → depths.
    pub sides: [BTreeMap<i64, Vec<f64>>; 2],
}

impl SoilMemory {
    /// Undisturbed soil under pads `pad_length_m` long.
    pub fn new(pad_length_m: f64) -> SoilMemory {
        SoilMemory {
            pad_length_m,
            sides: [BTreeMap::new(), BTreeMap::new()],
        }
    }

    /// Each point under `eq`'s shoes keeps the deeper of what it remembers and where its pad
    /// stands now (the pad's depth is linear along it: its centre's sinkage and its pitch).
    pub fn record(&mut self, eq: &SoilTrackEquilibrium) {
        for (memory, side) in self.sides.iter_mut().zip(&eq.sides) {
            for (i, &j) in side.shoe_grid_index.iter().enumerate() {
                let slope = side.shoe_pitch_rad[i].tan();
                let centre = side.shoe_sinkage_m[i];
                let points = memory.entry(j).or_insert_with(|| vec![0.0; MEMORY_POINTS]);
                let n = points.len();
                for (p, z) in points.iter_mut().enumerate() {
                    let xi = memory_point_offset_m(self.pad_length_m, n, p);
                    *z = z.max(centre + slope * xi);
                }
            }
        }
    }

    /// The rut under grid shoe `j` of side `side` (0 left, 1 right) once its pad has lifted: the
    /// mean over its points of the remembered depth less the soil's elastic rebound from the
    /// remembered pressure (`p/K_e`), m; `None` if the soil there is undisturbed.
    pub fn rut_depth_m(&self, side: usize, j: i64, soil: &Soil, width_m: f64) -> Option<f64> {
        self.sides.get(side)?.get(&j).map(|points| {
            let k_e = soil.unloading_stiffness_pa_per_m;
            points
                .iter()
                .map(|&z| (z - soil.bekker_pressure_pa(width_m, z) / k_e).max(0.0))
                .sum::<f64>()
                / points.len() as f64
        })
    }
}

/// One position of the creep.
#[derive(Clone, Debug, PartialEq)]
pub struct SoilCreepStep {
    /// How far the vehicle has crept from where it first met the soil, m.
    pub distance_m: f64,
    /// The vehicle at rest there, on the soil the creep so far has left.
    pub equilibrium: SoilTrackEquilibrium,
    /// Per side (left, right), the rut behind the rear wheel: [`SoilMemory::rut_depth_m`] of the
    /// shoe that last left the ground run (`None` until one has), m.
    pub rut_depth_m: [Option<f64>; 2],
}

/// The whole creep: each position, and the soil it left.
#[derive(Clone, Debug, PartialEq)]
pub struct SoilCreep {
    /// Each position, from the start.
    pub steps: Vec<SoilCreepStep>,
    /// The soil's memory at the end.
    pub memory: SoilMemory,
    /// The ground's x of grid shoe 0's centre (a shoe `j` stands `j` pitches ahead of it), m:
    /// the vehicle's frame at the start.
    pub grid_origin_m: f64,
    /// The track's pitch, m.
    pub pitch_m: f64,
}

/// How [`creep_on_soil`] creeps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CreepOptions {
    /// How far, m.
    pub distance_m: f64,
    /// In steps of, m (a fraction of the pitch: the wheels' passes over the pads' ends).
    pub step_m: f64,
    /// The strands' tensions where they leave the sprockets (a driven loop: the bottom strand
    /// tighter), N; `None`: the tensioner's balance on the rigid ground's loop.
    pub strand_tensions: Option<PerSideStrandTensions>,
    /// The shoe grid's offset at the start ([`SoilTrackOptions::shoe_offset_m`]), m.
    pub shoe_offset_m: f64,
}

/// The vehicle of `scene` creeping forward on `soil` by `options.distance_m` in steps of
/// `options.step_m`, from its rest on the undisturbed soil (the first step, at distance 0): at
/// each step the ground run moves back along the hull by the step (the shoes stay on the ground)
/// and the vehicle is solved at rest on the soil's memory ([`SoilMemory`]) with the pitching
/// shoes. The loop's forces are the statics with the track's at the given strand tensions (the
/// take-up of a creeping run is not modelled). `progress` sees each step as it is solved.
pub fn creep_on_soil(
    scene: &Scene,
    soil: &Soil,
    options: &CreepOptions,
    mut progress: impl FnMut(&SoilCreepStep),
) -> Result<SoilCreep, StaticsError> {
    check_soil(soil)?;
    let (distance_m, step_m) = (options.distance_m, options.step_m);
    if !(distance_m.is_finite() && distance_m >= 0.0 && step_m.is_finite() && step_m > 0.0) {
        return Err(invalid(format!(
            "the creep's distance ({distance_m}) must be non-negative and its step ({step_m}) positive, both finite"
        )));
    }
    if !options.shoe_offset_m.is_finite() {
        return Err(invalid("the shoe offset must be finite"));
    }
    let track = scene
        .track
        .as_ref()
        .ok_or_else(|| invalid(format!("scene {} has no track", scene.name)))?;
    let rigid = match options.strand_tensions {
        None => solve_with_track(&scene.vehicle, track)?,
        Some(t) => loop_at_tensions(scene, t)?,
    };
    let steps = (distance_m / step_m).ceil() as usize;
    let mut memory = SoilMemory::new(track.pad_length_m);
    let mut out = Vec::with_capacity(steps + 1);
    for i in 0..=steps {
        let distance = (i as f64 * step_m).min(distance_m);
        let at = SoilTrackOptions {
            shoe_offset_m: options.shoe_offset_m - distance,
            ..Default::default()
        };
        let equilibrium = solve_on_loop_remembering(
            scene,
            soil,
            &at,
            ShoeModel::Pitching,
            &rigid,
            &rigid,
            0.0,
            Some(&Remembering {
                memory: &memory,
                start: out.last().map(|s: &SoilCreepStep| s.equilibrium.hull),
            }),
        )?;
        memory.record(&equilibrium);
        let rut = |k: usize| {
            let rear = equilibrium.sides[k].shoe_grid_index.iter().min()?;
            memory.rut_depth_m(k, rear - 1, soil, track.width_m)
        };
        let step = SoilCreepStep {
            distance_m: distance,
            rut_depth_m: [rut(0), rut(1)],
            equilibrium,
        };
        progress(&step);
        out.push(step);
    }
    let first = &out[0].equilibrium.sides[0];
    Ok(SoilCreep {
        grid_origin_m: first.shoe_x_m[0] - first.shoe_grid_index[0] as f64 * track.pitch_m,
        pitch_m: track.pitch_m,
        steps: out,
        memory,
    })
}
