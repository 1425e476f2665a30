//! The settled tracked vehicle on soil against the independent 2D reference
//! ([`tracksim_statics::bekker_track`]): the same Bekker width and pad footprint as the grid, the
//! chain's phase taken from the simulated shoes, so that the two differ only in what the
//! comparison is for (the grid's nodes, the shoes' tilt, unloading, shear, the loop's dynamics).

use tracksim_scene::{Scene, Side};
use tracksim_statics::bekker_track::{SoilTrackEquilibrium, SoilTrackOptions, solve_on_soil_with};

use crate::PerSide;

/// What the reference says of the vehicle on the soil (`"soil"."reference"` in `settle --json`).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SoilReference {
    /// The reference model, in words.
    pub model: &'static str,
    /// Mean sinkage of its loaded shoes, area-weighted, m.
    pub mean_sinkage_m: f64,
    /// Its largest shoe pressure (force over the pad area), Pa.
    pub max_pressure_pa: f64,
    /// How much lower its hull origin sits than in the statics with the track on rigid ground, m.
    pub hull_sinkage_m: f64,
    /// Its hull pitch, degrees (positive nose down).
    pub hull_pitch_deg: f64,
    /// The shift of its shoe grid along the ground that lines it up with the simulated shoes, m.
    pub shoe_offset_m: f64,
    /// Its shoes' centres along x (hull frame, front first), m.
    pub shoe_x_m: PerSide<Vec<f64>>,
    /// Each shoe's sinkage, m, in the order of `shoe_x_m`.
    pub shoe_sinkage_m: PerSide<Vec<f64>>,
    /// Each shoe's pressure, Pa.
    pub shoe_pressure_pa: PerSide<Vec<f64>>,
}

/// The simulation against the reference (`"soil"."vs_reference"`).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SoilVsReference {
    /// Over the reference's loaded shoes, each paired with the simulated shoe nearest along x on
    /// its side: the RMS of the sinkage differences over the reference's mean sinkage of them.
    pub shoe_sinkage_rms_rel: f64,
    /// The paired simulated shoes' mean sinkage over the reference's, minus 1.
    pub mean_sinkage_rel: f64,
    /// The largest simulated shoe pressure (soil force over pad area) over the reference's, minus 1.
    pub max_pressure_rel: f64,
    /// The simulated hull's sinkage (against the statics with the track's clearance) minus the
    /// reference's, m.
    pub hull_sinkage_diff_m: f64,
    /// The simulated hull pitch minus the reference's, degrees.
    pub hull_pitch_diff_deg: f64,
    /// How many shoes were paired.
    pub shoes_compared: usize,
}

/// The simulated shoes of one side: centre x in the hull frame, sinkage, pad pressure (loop
/// order; sinkage 0 off the soil).
pub(crate) struct SimShoes {
    pub(crate) x_m: Vec<f64>,
    pub(crate) sinkage_m: Vec<f64>,
    pub(crate) pressure_pa: Vec<f64>,
}

/// The simulated state the comparison reads.
pub(crate) struct SimState {
    pub(crate) shoes: [SimShoes; 2],
    pub(crate) clearance_m: f64,
    pub(crate) pitch_deg: f64,
}

/// For each reference shoe with a sinkage, the index of the loaded simulated shoe nearest along x
/// (within half a pitch).
fn pairs(ref_x: &[f64], ref_z: &[f64], sim: &SimShoes, pitch_m: f64) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    for (k, (&x, &z)) in ref_x.iter().zip(ref_z).enumerate() {
        if z <= 0.0 {
            continue;
        }
        let nearest = sim
            .x_m
            .iter()
            .enumerate()
            .filter(|&(i, _)| sim.sinkage_m[i] > 0.0)
            .min_by(|a, b| (a.1 - x).abs().total_cmp(&(b.1 - x).abs()));
        if let Some((i, &xs)) = nearest
            && (xs - x).abs() <= 0.5 * pitch_m
        {
            out.push((k, i));
        }
    }
    out
}

fn side_index(side: Side) -> usize {
    usize::from(side == Side::Right)
}

/// Solve the reference for `scene` on its first patch's soil, with its shoe grid lined up with the
/// simulated shoes, and compare. `Err` names why there is no reference (a scene without a track,
/// patches of different soils, a failed solve).
pub(crate) fn compare(
    scene: &Scene,
    sim: &SimState,
) -> Result<(SoilReference, SoilVsReference), String> {
    let track = scene
        .track
        .as_ref()
        .ok_or("the reference is for tracked vehicles")?;
    let patches = &scene.terrain.soil_patches;
    let soil = &patches.first().ok_or("no soil patch")?.soil;
    if patches.iter().any(|p| p.soil.name != soil.name) {
        return Err("the patches hold different soils; the reference takes one".into());
    }
    let pitch = track.pitch_m;
    let solve = |offset: f64, take_up: bool| {
        solve_on_soil_with(
            scene,
            soil,
            &SoilTrackOptions {
                tension_n: None,
                shoe_offset_m: offset,
                take_up,
            },
        )
        .map_err(|e| format!("the 2D reference did not solve: {e}"))
    };
    // The chain's phase: the median of the paired shoes' offsets from the default grid (its
    // positions do not depend on the tension: the rigid ground's loop is enough).
    let first = solve(0.0, false)?;
    let mut dx: Vec<f64> = Vec::new();
    for s in &first.sides {
        let shoes = &sim.shoes[side_index(s.side)];
        for (k, i) in pairs(&s.shoe_x_m, &s.shoe_sinkage_m, shoes, pitch) {
            dx.push(shoes.x_m[i] - s.shoe_x_m[k]);
        }
    }
    if dx.is_empty() {
        return Err("no simulated shoe on the soil lies under the reference's".into());
    }
    dx.sort_by(f64::total_cmp);
    let offset = dx[dx.len() / 2];
    let eq = solve(offset, true)?;
    Ok((reference(&eq, offset), against(&eq, sim, pitch)))
}

fn reference(eq: &SoilTrackEquilibrium, offset: f64) -> SoilReference {
    let per = |f: fn(&tracksim_statics::bekker_track::SoilTrackSide) -> &Vec<f64>| {
        let of = |side| {
            eq.sides
                .iter()
                .find(|s| s.side == side)
                .map(|s| f(s).clone())
                .unwrap_or_default()
        };
        PerSide {
            left: of(Side::Left),
            right: of(Side::Right),
        }
    };
    SoilReference {
        model: eq.model,
        mean_sinkage_m: eq.mean_sinkage_m,
        max_pressure_pa: eq.max_pressure_pa,
        hull_sinkage_m: eq.hull_sinkage_m,
        hull_pitch_deg: eq.hull.pitch_rad.to_degrees(),
        shoe_offset_m: offset,
        shoe_x_m: per(|s| &s.shoe_x_m),
        shoe_sinkage_m: per(|s| &s.shoe_sinkage_m),
        shoe_pressure_pa: per(|s| &s.shoe_pressure_pa),
    }
}

fn against(eq: &SoilTrackEquilibrium, sim: &SimState, pitch_m: f64) -> SoilVsReference {
    let (mut sq, mut zs, mut zr, mut n) = (0.0, 0.0, 0.0, 0usize);
    for s in &eq.sides {
        let shoes = &sim.shoes[side_index(s.side)];
        for (k, i) in pairs(&s.shoe_x_m, &s.shoe_sinkage_m, shoes, pitch_m) {
            let (a, b) = (shoes.sinkage_m[i], s.shoe_sinkage_m[k]);
            sq += (a - b).powi(2);
            zs += a;
            zr += b;
            n += 1;
        }
    }
    let nf = n.max(1) as f64;
    let mean_ref = zr / nf;
    let max_sim = sim
        .shoes
        .iter()
        .flat_map(|s| s.pressure_pa.iter().copied())
        .fold(0.0, f64::max);
    SoilVsReference {
        shoe_sinkage_rms_rel: (sq / nf).sqrt() / mean_ref,
        mean_sinkage_rel: zs / zr - 1.0,
        max_pressure_rel: max_sim / eq.max_pressure_pa - 1.0,
        hull_sinkage_diff_m: eq.hull.clearance_m - sim.clearance_m,
        hull_pitch_diff_deg: sim.pitch_deg - eq.hull.pitch_rad.to_degrees(),
        shoes_compared: n,
    }
}
