//! An independent 2D reference for a tracked vehicle at rest on Bekker soil (issue 21, item 2), in
//! the spirit of Wong's NTVPM. It shares no code with the simulation (`tracksim-sim`) or the soil
//! grid: from `tracksim-soil` it takes only the parameters and Bekker's law
//! ([`Soil::bekker_pressure_pa`], [`Soil::bekker_modulus`]).
//!
//! # Model
//!
//! - **The ground run of each side is a chain of rigid shoes** at the track's pitch along world
//!   x, each with the grid's footprint `pad_length_m × width_m` and the grid's Bekker width
//!   `b = width_m`, **loading branch only**: the reference loads the soil monotonically from its
//!   undisturbed surface, so no node unloads and no `K_e` branch is needed. Horizontal positions are
//!   fixed at rest (small slopes). Two shoe models ([`ShoeModel`]):
//!   - **Pitching** (the default): the chain is a string of rigid links pinned at the midpoints
//!     between the shoe centres (±pitch/2; the end pins half a spacing beyond the end shoes). The
//!     double-pin track's connector is taken as a point (the pins of two neighbours coincide) and
//!     its rubber bushings (`bushing_stiffness_nm_per_rad`, unused by the shipped scenes) are left
//!     out. Shoe `k` between pins of depth `yₖ`, `yₖ₊₁` has depth `d(x)` linear along its pad and
//!     carries Bekker's `p = (k_c/b + k_φ)·d₊ⁿ` at each point of it (zero where the pad is above
//!     the surface), integrated over the pad by 16-point Gauss–Legendre, graded (`t = τ²`) towards
//!     a surface crossing. Its balance (force and moment) takes the soil, its weight (at its
//!     centre), the pins (the neighbours and the horizontal tension `H` at both pins: `H·Δy/ℓ` per
//!     link) and a wheel's vertical contact force at the contact point. Reported sinkage: the depth
//!     at the shoe's centre; pressure: its force over the pad area; also its pitch and the peak
//!     (deepest point's) pressure.
//!   - **Level** (the first model, kept for comparison): the shoes translate vertically and stay
//!     level, a uniform pressure each; the tension couples the shoe centres,
//!     `A·p(zₖ) + H·[(zₖ − zₖ₋₁)/Δx₋ + (zₖ − zₖ₊₁)/Δx₊] = wₖ + λₖ`.
//! - **Which shoes**: the grid lies on the statics with the track's ground run, between the
//!   contact points of the side's end road wheels on rigid ground (span `L`): shoes at the pitch,
//!   centred on its midpoint and shifted by [`SoilTrackOptions::shoe_offset_m`] (the chain's
//!   phase: pass the simulation's to compare shoe by shoe), every shoe whose centre lies within one
//!   pitch beyond each end wheel's contact, so that each end wheel has a shoe on either side of its
//!   centre. Together they weigh what the statics with the track put on the ground
//!   (`ground_run_weight_n`), shared equally, so that the loop's weight is counted once.
//! - **Tension**: `H` is the statics with the track's ground-run tension (the mean of its two
//!   ends), from the tensioner's balance **with the chain that the sunk ground run takes up**: a
//!   run that bends from wheel to wheel is longer than the straight one on rigid ground by
//!   `Σ (√(ℓ² + Δy²) − ℓ)` over its links (the pins' depths `y`), the mean of the two sides
//!   ([`SoilTrackEquilibrium::chain_take_up_m`]). The loop is closed on rigid ground with that
//!   much less chain (every connector shorter by its share), which moves the tensioner and raises
//!   the tension, and the take-up is solved for (a secant, to 0.1 mm) since the tighter run bends
//!   less. Against the simulation's idler balance on soil at rest: the paper vehicle 29.3 kN
//!   against 28.4 kN on sandy loam (20.2 kN without the take-up), the M113 16.1 against 15.9 kN
//!   (12.5 kN). Where the loop cannot close with the take-up (the hybrid on dry sand and clay), the
//!   tensioner stands on the end of its travel: the loop is closed there and the strand tension is
//!   the one at which the run takes up just what is left ([`SoilTrackOptions::take_up`]; without
//!   it, the rigid ground's loop). Given by the caller, the statics with
//!   the track is solved with that tension at both strands of both sprockets
//!   ([`solve_with_track_tensions`]), its ground-run tension used, and no take-up.
//! - **End conditions** (the choice): the chain leaves the ground run round the end road wheels
//!   ([`Wrap`]): a shoe beyond an end wheel's centre, within its radius, is wrapped on it, held on
//!   its circle (level: at the circle's height over its span; pitching: its pad tangent to the
//!   circle, free to roll on it), its reaction on the wheel of either sign; the chain's end pin
//!   is free (pitching: with `H` on it), and the rest of the wrap and the strand act on the wheel
//!   only, with the statics with the track's strand force on it (wrap weight, strand pull along the
//!   statics' strand direction at its tension, and the ground run's pull). **The strands' shoes
//!   beyond the grid are not modelled**: where they are (the wrap's arc up to the strand's tangent
//!   point, then the strand's line) and what holds them (the strand's tension, shared with the
//!   idler or sprocket) are the loop's geometry at the sunk pose, which the reference does not
//!   re-solve beyond the ground run's take-up. [`SoilTrackSide::pin_depth_m`]'s ends say whether they would reach the soil: on the
//!   M113 and the paper vehicle the chain's end pins are 26–145 mm deep, so the next shoe on the
//!   wrap would start in the soil; on the hybrid on sandy loam and clay they are above it.
//! - **Road wheels** are rigid circles of radius `R`; the pad bottom directly under a wheel lies
//!   `R + thickness` (steel pad + rubber pad) below its centre, as in the statics with the track.
//!   The wheel's sinkage `s` is the depth of its circle's lowest point (on a level pad: the pad
//!   bottom under its centre). Each shoe checks its nearest wheel (by centre): its pad's top face
//!   cannot be inside the circle. Level: `zₖ ≥ s − (R − √(R² − δ²))`, `δ` the horizontal distance
//!   from the wheel centre to the nearest point of the span. Pitching: the gap is the least depth
//!   difference between the pad and the circle's lower arc over the pad, at the point where the
//!   arc's slope is the pad's (`u = −R·θ/√(1 + θ²)` from the wheel centre) or at the pad's nearer
//!   end; the wheel's vertical force acts there. Complementarity: `λₖ ≥ 0`, `λₖ·gap = 0`. A wheel
//!   over the gap between two pads rests on their ends: the chain's phase moves the peak pressures
//!   (below).
//! - **Suspension**: each wheel's push on the chain is its arm's ground push at the arm angle that
//!   puts its centre where the sinkage `s` says ([`crate::contact_angle_at`] with a support at
//!   world height `−s`), from the arm's virtual work with the strands' force on the wheel (the
//!   statics with the track's `ground_push`); its load is that push plus the strands' vertical.
//! - **Hull**: heave, pitch and roll by the bare statics' Newton, with the weights (hull, arms,
//!   wheels, sprockets, idlers, rollers) and the track's forces on the sprockets (and the brake's
//!   couple), idlers, rollers and on the wheels' strands: **those forces are the statics with the
//!   track's, held fixed in the world frame** (the soil moves the hull by centimetres and the arms
//!   by about a degree; the loop's geometry is not re-solved, but for the chain that the ground
//!   run takes up, above). Both sides are solved; on a
//!   symmetric vehicle the roll comes out 0.
//!
//! Per evaluation of a hull pose, each side is an inner problem: for given wheel sinkages the
//! shoes minimise a convex energy (soil `∫ k·d₊ⁿ⁺¹/(n+1)`, weights, the tension's `H·Δy²/(2ℓ)`)
//! under the wheels' contacts. Level: a projected Newton on the tridiagonal Hessian (the contacts
//! are bounds). Pitching: the contacts' gaps are concave in the pins' depths, so an augmented
//! Lagrangian (multiplier rounds, the penalty raised when a round is slow) with Newton on the
//! pins (tridiagonal; the line's minimum by the root of the directional derivative, which the
//! energy's rounding cannot hide). Each wheel's reaction is the sum of its contacts' forces;
//! Newton on the wheel sinkages (finite-difference Jacobian, line search) then makes every
//! reaction equal the wheel's push from its arm. Non-finite values never count as converged.
//!
//! **Creeping** ([`creep_on_soil`], module `creep`): the same vehicle moved forward a fraction of
//! a pitch at a time at zero slip, each position at rest on the soil the earlier ones left. The
//! shoes stay on the ground, so each keeps a memory of the deepest depth at [`MEMORY_POINTS`]
//! fixed points along its pad ([`SoilMemory`]); there the soil answers on its
//! unloading–reloading line (`K_e`) below the memory, on Bekker's loading branch past it
//! ([`solve_ground_run_remembering`]; the pad by the midpoint rule over those points).
//!
//! Not modelled at rest: unloading (`K_e`; the load is monotonic), shear and the soil's horizontal force
//! (and the contact force's horizontal part on a tilted pad), the strands' shoes beyond the wrapped
//! ones, bulldozing, the loop's geometry at the sunk pose beyond the ground run's take-up (the
//! track's forces are the rigid-ground ones with that take-up). On a very stiff soil the pitching chain is not the statics with the track: pinned links
//! whose pads are shorter than the pitch lever on their pads' ends.
//!
//! Measured (tests `crates/statics/tests/bekker_track.rs`): the plate and the uniformly loaded
//! chain within 1e-9 of `(W/(A·k))^(1/n)` (a centred load: pitch 0); a shoe under an off-centre
//! load on a Winkler soil within 1e-9 of the rigid plate's closed form, in full and in part
//! contact; a wheel on a Winkler belt within 1.3e-5 of its closed form (level, with the pitch's
//! flat) and 2.1e-6 (pitching links, the bare circle); the soil carries
//! the shipped vehicles' weight to 8e-11 (both models). Against level shoes, pitching ones give
//! the same mean sinkage on the M113 and on dry sand, 5–30 % more on the paper vehicle and the
//! hybrid on sandy loam and clay, 4–15 mm more hull sinkage and 3–20 % more peak pad pressure
//! (docs/soil.md). One solve takes about 0.3–2 s (release).

mod creep;

pub use creep::{CreepOptions, SoilCreep, SoilCreepStep, SoilMemory, creep_on_soil};

use nalgebra::{Vector2, Vector3};
use tracksim_scene::{Scene, Side, Station, Vehicle};
use tracksim_soil::Soil;
use tracksim_suspension::STANDARD_GRAVITY_MPS2 as G;

use crate::equilibrium::{PoseResidual, check_station, newton, pose_of};
use crate::pose::HullPose;
use crate::track::{TrackEquilibrium, ground_push};
use crate::{
    PerSideStrandTensions, StaticsError, StrandTensions, solve_with_track,
    solve_with_track_tensions, station_load_at,
};

/// A stalled Newton on the pitching chain, or a stalled multiplier loop, is accepted when its force
/// residual (or the multipliers' change per round) is below this fraction of the load it carries:
/// it moves the sinkage by some 1e-5 of itself, below a micrometre. (At 1e-6 the paper vehicle on
/// clay failed at two of 64 chain phases: a residual of 0.28 N, and rounds changing by 0.5 N.)
const STALL_TOL_REL: f64 = 1e-5;

/// The model's name, as [`SoilTrackEquilibrium::model`] reports it.
pub const MODEL: &str = "bekker-track-2d: per side a tensioned chain of rigid pitching shoes pinned at the midpoints between them, Bekker loading at each point of a pad (b = track width, pad footprint), rigid road wheels on their arms' spring laws, hull heave/pitch/roll; track forces on the running gear from the statics with the track";

/// The level-shoe model's name ([`ShoeModel::Level`]).
pub const MODEL_LEVEL: &str = "bekker-track-2d-level: per side a tensioned chain of rigid level shoes on Bekker loading (b = track width, pad footprint), rigid road wheels on their arms' spring laws, hull heave/pitch/roll; track forces on the running gear from the statics with the track";

/// One side's ground run: the shoes, the soil's footprint and the tension.
#[derive(Clone, Debug, PartialEq)]
pub struct GroundRun {
    /// Shoe centres along the ground, increasing or decreasing but monotonic, m.
    pub shoe_x_m: Vec<f64>,
    /// Each shoe's weight on the soil, N.
    pub shoe_weight_n: Vec<f64>,
    /// Length of a shoe's ground face (and wheel path) along the track, m.
    pub pad_length_m: f64,
    /// Width of a shoe's ground face, the Bekker width `b`, m.
    pub width_m: f64,
    /// Horizontal tension of the chain, N (0: the shoes are independent).
    pub tension_n: f64,
}

/// A rigid road wheel over the ground run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunWheel {
    /// Radius of the wheel's circle (on the shoes' wheel path), m. The wheel's sinkage `s` is the
    /// depth of the pad bottom directly under its centre; where that puts the centre (radius plus
    /// the track's thickness above it) is the wheel's law's business.
    pub radius_m: f64,
    /// Whether the chain wraps this wheel at an end of the run.
    pub wrap: Wrap,
}

/// Where the chain leaves the ground run round an end wheel: the shoes beyond the wheel's centre
/// on that side (within its radius) are wrapped on it, held on its circle by the strand's pull
/// (their reaction on the wheel may have either sign); the others only cannot be above it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Wrap {
    /// An inner wheel.
    #[default]
    None,
    /// The run's end towards +x (the front).
    TowardsPlusX,
    /// The run's end towards −x (the rear).
    TowardsMinusX,
}

/// What a wheel does at a given sinkage: its push on the chain and where it is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WheelState {
    /// Downward push on the shoes, N.
    pub load_n: f64,
    /// Centre's position along the ground, m.
    pub x_m: f64,
}

/// The ground run at equilibrium with its wheels.
#[derive(Clone, Debug, PartialEq)]
pub struct GroundRunSolution {
    /// Per shoe, depth of the ground face below the undisturbed surface, m.
    pub shoe_sinkage_m: Vec<f64>,
    /// Per shoe, the soil's force on it over its pad area (its mean pressure), Pa.
    pub shoe_pressure_pa: Vec<f64>,
    /// Per shoe, the Bekker pressure at its deepest point, Pa (level shoes: the mean).
    pub shoe_peak_pressure_pa: Vec<f64>,
    /// Per shoe, its pitch: `atan` of its depth's slope along +x (positive: deeper towards +x),
    /// rad (level shoes: 0).
    pub shoe_pitch_rad: Vec<f64>,
    /// Pitching shoes: the pins' depths below the undisturbed surface, `shoe_x_m`'s order, one
    /// more than the shoes (the ends: the chain's outer pins), m. Level shoes: per pin the
    /// sinkage of the shoe after it (the last: of the last shoe).
    pub pin_depth_m: Vec<f64>,
    /// Per wheel, depth of the pad bottom under its centre (see [`RunWheel`]), m.
    pub wheel_sinkage_m: Vec<f64>,
    /// Per wheel, its push on the chain (= the shoes' reaction), N.
    pub wheel_load_n: Vec<f64>,
    /// Per wheel, its centre along the ground, m.
    pub wheel_x_m: Vec<f64>,
    /// Newton iterations on the wheel sinkages.
    pub iterations: usize,
}

impl GroundRunSolution {
    /// Sum of the soil's vertical force on the shoes, N.
    pub fn soil_force_n(&self, run: &GroundRun) -> f64 {
        let area = run.pad_length_m * run.width_m;
        self.shoe_pressure_pa.iter().map(|p| p * area).sum()
    }
}

fn invalid(what: impl Into<String>) -> StaticsError {
    StaticsError::NoEquilibrium(format!("bekker_track: {}", what.into()))
}

fn check_soil(soil: &Soil) -> Result<(), StaticsError> {
    soil.check().map_err(|e| invalid(e.to_string()))
}

/// The chain's data for the inner solve.
struct Chain<'a> {
    run: &'a GroundRun,
    area: f64,
    modulus: f64,
    n: f64,
    /// `H/Δx` between shoe `k` and `k + 1`.
    link: Vec<f64>,
    /// Force scale for the tolerances, N.
    scale: f64,
    /// Sinkage scale: the whole load spread uniformly over the shoes, m.
    z_scale: f64,
}

impl<'a> Chain<'a> {
    fn new(run: &'a GroundRun, soil: &Soil, extra_load_n: f64) -> Result<Chain<'a>, StaticsError> {
        check_soil(soil)?;
        let n_shoes = run.shoe_x_m.len();
        if n_shoes == 0 || run.shoe_weight_n.len() != n_shoes {
            return Err(invalid(format!(
                "the ground run needs shoes and one weight per shoe ({} positions, {} weights)",
                n_shoes,
                run.shoe_weight_n.len()
            )));
        }
        let finite = |v: f64| v.is_finite();
        let positive = |v: f64| finite(v) && v > 0.0;
        let valid = positive(run.pad_length_m)
            && positive(run.width_m)
            && finite(run.tension_n)
            && run.tension_n >= 0.0
            && run.shoe_x_m.iter().all(|&x| finite(x))
            && run.shoe_weight_n.iter().all(|&w| finite(w) && w >= 0.0);
        if !valid {
            return Err(invalid(format!(
                "the ground run's pad length ({}) and width ({}) must be positive, its tension ({}) and shoe weights non-negative, all finite",
                run.pad_length_m, run.width_m, run.tension_n
            )));
        }
        let link: Vec<f64> = run
            .shoe_x_m
            .windows(2)
            .map(|w| (w[1] - w[0]).abs())
            .map(|dx| run.tension_n / dx)
            .collect();
        if link.iter().any(|l| !l.is_finite()) {
            return Err(invalid("two shoes of the ground run share a position"));
        }
        let weight: f64 = run.shoe_weight_n.iter().sum();
        let (area, modulus) = (
            run.pad_length_m * run.width_m,
            soil.bekker_modulus(run.width_m),
        );
        let scale = (weight + extra_load_n).max(1.0);
        Ok(Chain {
            run,
            area,
            modulus,
            n: soil.n,
            link,
            scale,
            z_scale: (scale / (n_shoes as f64 * area * modulus))
                .powf(1.0 / soil.n)
                .max(1e-6),
        })
    }

    fn len(&self) -> usize {
        self.run.shoe_x_m.len()
    }

    /// Soil force on a shoe at sinkage `z`, N.
    fn soil_force(&self, z: f64) -> f64 {
        self.area * self.modulus * z.max(0.0).powf(self.n)
    }

    /// Energy of the shoes at sinkages `z`.
    fn energy(&self, z: &[f64]) -> f64 {
        let mut e = 0.0;
        for (k, &zk) in z.iter().enumerate() {
            e += self.area * self.modulus * zk.max(0.0).powf(self.n + 1.0) / (self.n + 1.0)
                - self.run.shoe_weight_n[k] * zk;
        }
        for (k, l) in self.link.iter().enumerate() {
            e += 0.5 * l * (z[k + 1] - z[k]).powi(2);
        }
        e
    }

    /// The energy's gradient: each shoe's upward force less its weight (soil, tension), N.
    fn gradient(&self, z: &[f64]) -> Vec<f64> {
        let mut g: Vec<f64> = z
            .iter()
            .enumerate()
            .map(|(k, &zk)| self.soil_force(zk) - self.run.shoe_weight_n[k])
            .collect();
        for (k, l) in self.link.iter().enumerate() {
            let f = l * (z[k + 1] - z[k]);
            g[k] -= f;
            g[k + 1] += f;
        }
        g
    }

    /// Soil stiffness of a shoe at `z` for Newton's step; at and above the surface (where it is 0,
    /// or infinite just below for `n` < 1) that at the run's uniform sinkage `z_s`, N/m.
    fn soil_stiffness(&self, z: f64) -> f64 {
        let at = if z > 0.0 { z } else { self.z_scale };
        self.area * self.modulus * self.n * at.powf(self.n - 1.0)
    }

    /// The shoes' sinkages under the lower bounds `lb` (`−∞`: free), the `fixed` ones held at
    /// theirs, from `start`: projected Newton. Returns the sinkages and the gradient there (at a
    /// bound, the wheel's push).
    fn shoes(
        &self,
        lb: &[f64],
        fixed: &[bool],
        start: &[f64],
    ) -> Result<(Vec<f64>, Vec<f64>), StaticsError> {
        let m = self.len();
        let tol = 1e-13 * self.scale;
        let mut z: Vec<f64> = (0..m)
            .map(|k| if fixed[k] { lb[k] } else { start[k].max(lb[k]) })
            .collect();
        let at_bound =
            |z: &[f64], k: usize| fixed[k] || z[k] <= lb[k] + 1e-15 * (1.0 + lb[k].abs());
        let mut e0 = self.energy(&z);
        let (mut best, mut stall) = (f64::INFINITY, 0);
        for _ in 0..300 {
            let g = self.gradient(&z);
            let active: Vec<bool> = (0..m)
                .map(|k| fixed[k] || (at_bound(&z, k) && g[k] > 0.0))
                .collect();
            let pg = (0..m)
                .map(|k| if active[k] { 0.0 } else { g[k].abs() })
                .fold(0.0, f64::max);
            if !pg.is_finite() || !e0.is_finite() {
                return Err(invalid("the shoes' balance became non-finite"));
            }
            // Rounding floor: the largest single force in a shoe's balance, to 1e-14.
            let floor = (0..m)
                .map(|k| {
                    let mut f = self.soil_force(z[k]) + self.run.shoe_weight_n[k];
                    if k > 0 {
                        f += (self.link[k - 1] * (z[k] - z[k - 1])).abs();
                    }
                    if k + 1 < m {
                        f += (self.link[k] * (z[k + 1] - z[k])).abs();
                    }
                    f
                })
                .fold(0.0, f64::max);
            let tol = tol.max(1e-14 * floor);
            if pg <= tol {
                return Ok((z, g));
            }
            if pg < best {
                best = pg;
                stall = 0;
            } else {
                stall += 1;
                if stall >= 5 && pg <= 1e3 * tol {
                    return Ok((z, g));
                }
            }
            // Tridiagonal Newton system on the free shoes (active rows: identity, step 0).
            let mut diag = vec![0.0; m];
            let mut off = vec![0.0; m.saturating_sub(1)];
            let mut rhs = vec![0.0; m];
            for k in 0..m {
                if active[k] {
                    diag[k] = 1.0;
                    continue;
                }
                diag[k] = self.soil_stiffness(z[k]);
                if k > 0 {
                    diag[k] += self.link[k - 1];
                }
                if k + 1 < m {
                    diag[k] += self.link[k];
                }
                rhs[k] = -g[k];
            }
            for k in 0..m.saturating_sub(1) {
                if !active[k] && !active[k + 1] {
                    off[k] = -self.link[k];
                }
            }
            let dz = thomas(&diag, &off, &rhs);
            let mut alpha = 1.0;
            loop {
                let trial: Vec<f64> = (0..m).map(|k| (z[k] + alpha * dz[k]).max(lb[k])).collect();
                let e1 = self.energy(&trial);
                let descent: f64 = (0..m).map(|k| g[k] * (trial[k] - z[k])).sum();
                let pg1 = {
                    let g1 = self.gradient(&trial);
                    (0..m)
                        .map(|k| {
                            if fixed[k] || (at_bound(&trial, k) && g1[k] > 0.0) {
                                0.0
                            } else {
                                g1[k].abs()
                            }
                        })
                        .fold(0.0, f64::max)
                };
                // Armijo on the energy, or (near the solution, where the energy's rounding hides
                // the decrease) a smaller projected gradient.
                if e1.is_finite() && (e1 <= e0 + 1e-4 * descent || (pg1 < 0.5 * pg && alpha == 1.0))
                {
                    z = trial;
                    e0 = e1;
                    break;
                }
                alpha *= 0.5;
                if alpha < 1e-14 {
                    if pg <= 1e3 * tol {
                        return Ok((z.clone(), g));
                    }
                    return Err(invalid(format!(
                        "the shoes' balance did not converge (residual {pg:.3e} N)"
                    )));
                }
            }
        }
        Err(invalid(
            "the shoes' balance did not converge in 300 iterations",
        ))
    }
}

/// Solve a tridiagonal system (diagonal `d`, symmetric off-diagonal `o`) by the Thomas algorithm.
fn thomas(d: &[f64], o: &[f64], r: &[f64]) -> Vec<f64> {
    let m = d.len();
    let mut c = vec![0.0; m];
    let mut y = vec![0.0; m];
    let mut piv = d[0];
    y[0] = r[0] / piv;
    for k in 1..m {
        c[k - 1] = o[k - 1] / piv;
        piv = d[k] - o[k - 1] * c[k - 1];
        y[k] = (r[k] - o[k - 1] * y[k - 1]) / piv;
    }
    for k in (0..m - 1).rev() {
        y[k] -= c[k] * y[k + 1];
    }
    y
}

/// The shoes' bounds from the wheels at sinkages `s` and positions `x`: each shoe under its
/// nearest wheel's circle; the wheel each shoe is bounded by; whether it is held on the circle (a
/// shoe beyond a wheel that the chain wraps, [`Wrap`]).
fn bounds(
    run: &GroundRun,
    wheels: &[RunWheel],
    s: &[f64],
    x: &[f64],
) -> (Vec<f64>, Vec<Option<usize>>, Vec<bool>) {
    let half = 0.5 * run.pad_length_m;
    let mut lb = Vec::with_capacity(run.shoe_x_m.len());
    let mut owner = Vec::with_capacity(run.shoe_x_m.len());
    let mut fixed = Vec::with_capacity(run.shoe_x_m.len());
    for &xs in &run.shoe_x_m {
        let near =
            (0..wheels.len()).min_by(|&a, &b| (xs - x[a]).abs().total_cmp(&(xs - x[b]).abs()));
        let (l, o, f) = match near {
            Some(w) => {
                let r = wheels[w].radius_m;
                let delta = ((xs - x[w]).abs() - half).max(0.0);
                let beyond = match wheels[w].wrap {
                    Wrap::None => false,
                    Wrap::TowardsPlusX => xs > x[w],
                    Wrap::TowardsMinusX => xs < x[w],
                };
                if delta < r {
                    (s[w] - (r - (r * r - delta * delta).sqrt()), Some(w), beyond)
                } else {
                    (f64::NEG_INFINITY, None, false)
                }
            }
            None => (f64::NEG_INFINITY, None, false),
        };
        lb.push(l);
        owner.push(o);
        fixed.push(f);
    }
    (lb, owner, fixed)
}

/// Which shoe model the ground run uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ShoeModel {
    /// Each shoe a rigid link of the chain, pinned to its neighbours at the midpoints between the
    /// shoe centres, free to pitch: Bekker at each point of its pad.
    #[default]
    Pitching,
    /// Each shoe level, a uniform pressure; the tension couples the shoe centres (the first model).
    Level,
}

/// Gauss–Legendre nodes and weights on [0, 1].
fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let (mut x, mut w) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for i in 0..n {
        let mut t = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, t);
            for j in 2..=n {
                let p2 = ((2 * j - 1) as f64 * t * p1 - (j - 1) as f64 * p0) / j as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (t * p1 - p0) / (t * t - 1.0);
            let dt = p1 / dp;
            t -= dt;
            if dt.abs() < 1e-16 {
                break;
            }
        }
        x.push(0.5 * (1.0 - t));
        w.push(1.0 / ((1.0 - t * t) * dp * dp));
    }
    (x, w)
}

/// A wheel's contact with one pitching shoe.
#[derive(Clone, Copy, Debug)]
struct Contact {
    shoe: usize,
    wheel: usize,
    /// Wheel centre along the ground, m.
    x_m: f64,
    /// The wheel's sinkage `s` (the depth of its circle's lowest point), m.
    sinkage_m: f64,
    radius_m: f64,
    /// Held on the circle (a wrapped shoe: reaction of either sign).
    held: bool,
}

/// The soil on one pitching shoe.
struct ShoeSoil {
    energy: f64,
    /// Upward force lumped on the shoe's two pins, N.
    pin_force: [f64; 2],
    hessian: [[f64; 2]; 2],
    /// Total upward force, N.
    force: f64,
    /// Submerged share of the pad.
    wet: f64,
}

/// The soil at a point that remembers the depth `z_m` (0: undisturbed), at depth `d`, per unit
/// length along x: force, energy (the force's integral over depth) and stiffness. At or below the
/// memory, Bekker's loading branch `kb·dⁿ`; above it, the unloading–reloading line of slope
/// `ke_b = K_e·b` from the remembered force `kb·z_mⁿ`, down to zero at the rebound depth
/// `z_m − kb·z_mⁿ/ke_b`. Continuous and non-decreasing in `d`, so the energy stays convex.
fn remembered_soil(kb: f64, n: f64, ke_b: f64, z_m: f64, d: f64) -> (f64, f64, f64) {
    let z_m = z_m.max(0.0);
    let f_m = kb * z_m.powf(n);
    if d >= z_m {
        if d <= 0.0 {
            return (0.0, 0.0, 0.0);
        }
        let f = kb * d.powf(n);
        let e = 0.5 * f_m * f_m / ke_b + (d * f - z_m * f_m) / (n + 1.0);
        (f, e, n * f / d)
    } else {
        let u = d - (z_m - f_m / ke_b);
        if u <= 0.0 {
            (0.0, 0.0, 0.0)
        } else {
            (ke_b * u, 0.5 * ke_b * u * u, ke_b)
        }
    }
}

/// Points along each pad at which [`SoilMemory`] keeps the soil's deepest depth (the midpoints of
/// equal parts of the pad).
pub const MEMORY_POINTS: usize = 32;

/// Where memory point `p` of `points` stands along +x from the centre of a pad `pad_length_m`
/// long (the midpoint of the pad's `p`-th equal part), m.
pub fn memory_point_offset_m(pad_length_m: f64, points: usize, p: usize) -> f64 {
    ((p as f64 + 0.5) / points as f64 - 0.5) * pad_length_m
}

/// The ground run as a chain of rigid pitching links: shoe `k` runs between pins `k` and `k + 1`
/// (depths `y`), the pins at the midpoints between the shoe centres (the end pins half a spacing
/// beyond the end shoes; a lone shoe's at its pad's ends).
struct Links<'a> {
    run: &'a GroundRun,
    /// `k_c + b·k_φ`: the force per unit length along x at unit depth.
    kb: f64,
    n: f64,
    pins: Vec<f64>,
    /// `H/|ℓ|` per link.
    link: Vec<f64>,
    scale: f64,
    /// A shoe's soil stiffness at the run's uniform sinkage, N/m.
    stiffness: f64,
    gx: Vec<f64>,
    gw: Vec<f64>,
    /// The soil's memory under each shoe ([`MEMORY_POINTS`] depths along its pad, +x first:
    /// [`SoilMemory`]); `None`: the undisturbed soil, Bekker's loading branch everywhere.
    memory: Option<&'a [Vec<f64>]>,
    /// `K_e·b`: the unloading–reloading force per unit length along x per unit depth, N/m².
    unloading_kb: f64,
}

impl<'a> Links<'a> {
    fn new(chain: &Chain<'a>, memory: Option<&'a [Vec<f64>]>, unloading_kb: f64) -> Links<'a> {
        let run = chain.run;
        let x = &run.shoe_x_m;
        let m = x.len();
        let mut pins = Vec::with_capacity(m + 1);
        if m == 1 {
            pins.push(x[0] - 0.5 * run.pad_length_m);
            pins.push(x[0] + 0.5 * run.pad_length_m);
        } else {
            pins.push(x[0] - 0.5 * (x[1] - x[0]));
            for k in 1..m {
                pins.push(0.5 * (x[k - 1] + x[k]));
            }
            pins.push(x[m - 1] + 0.5 * (x[m - 1] - x[m - 2]));
        }
        let link = pins
            .windows(2)
            .map(|p| run.tension_n / (p[1] - p[0]).abs())
            .collect();
        let (gx, gw) = gauss_legendre(16);
        Links {
            run,
            kb: chain.modulus * run.width_m,
            n: chain.n,
            pins,
            link,
            scale: chain.scale,
            stiffness: chain.soil_stiffness(chain.z_scale),
            gx,
            gw,
            memory,
            unloading_kb,
        }
    }

    fn len(&self) -> usize {
        self.run.shoe_x_m.len()
    }

    /// Shoe `k`'s pin weights at `ξ` along x from its centre.
    fn shape(&self, k: usize, xi: f64) -> [f64; 2] {
        let n1 = (self.run.shoe_x_m[k] + xi - self.pins[k]) / (self.pins[k + 1] - self.pins[k]);
        [1.0 - n1, n1]
    }

    fn depth(&self, k: usize, xi: f64, y: &[f64]) -> f64 {
        let s = self.shape(k, xi);
        s[0] * y[k] + s[1] * y[k + 1]
    }

    /// Depth slope along +x of shoe `k`.
    fn slope(&self, k: usize, y: &[f64]) -> f64 {
        (y[k + 1] - y[k]) / (self.pins[k + 1] - self.pins[k])
    }

    /// The soil on shoe `k`: Bekker at each point of the pad, `b·∫ k·d₊ⁿ dx` by 16-point
    /// Gauss–Legendre over its submerged part (graded `t = τ²` towards a surface crossing, so the
    /// `dⁿ` edge is resolved; exact for `n` = 1).
    fn soil(&self, k: usize, y: &[f64]) -> ShoeSoil {
        if let Some(memory) = self.memory {
            return self.soil_remembering(k, y, &memory[k]);
        }
        let l = self.run.pad_length_m;
        let (da, db) = (self.depth(k, -0.5 * l, y), self.depth(k, 0.5 * l, y));
        let mut out = ShoeSoil {
            energy: 0.0,
            pin_force: [0.0; 2],
            hessian: [[0.0; 2]; 2],
            force: 0.0,
            wet: 0.0,
        };
        let (t0, t1, graded_up) = if da > 0.0 && db > 0.0 {
            (0.0, 1.0, None)
        } else if da <= 0.0 && db <= 0.0 {
            return out;
        } else {
            let tc = da / (da - db);
            if db > 0.0 {
                (tc, 1.0, Some(true))
            } else {
                (0.0, tc, Some(false))
            }
        };
        out.wet = t1 - t0;
        let n = self.n;
        for (&g, &w) in self.gx.iter().zip(&self.gw) {
            let (t, dt) = match graded_up {
                None => (g, w),
                Some(true) => (t0 + (t1 - t0) * g * g, 2.0 * (t1 - t0) * g * w),
                Some(false) => (t1 - (t1 - t0) * g * g, 2.0 * (t1 - t0) * g * w),
            };
            let xi = (t - 0.5) * l;
            let s = self.shape(k, xi);
            let d = (s[0] * y[k] + s[1] * y[k + 1]).max(0.0);
            if d <= 0.0 {
                continue;
            }
            let wx = dt * l * self.kb;
            let p = d.powf(n);
            out.energy += wx * p * d / (n + 1.0);
            out.force += wx * p;
            let dp = n * p / d;
            for i in 0..2 {
                out.pin_force[i] += wx * p * s[i];
                for j in 0..2 {
                    out.hessian[i][j] += wx * dp * s[i] * s[j];
                }
            }
        }
        out
    }

    /// The soil on shoe `k` where it remembers the depths `memory_m` (at the midpoints of equal
    /// parts of the pad, +x first): each point on [`remembered_soil`]'s law, by the midpoint rule
    /// (the points stay where they are on the ground, so each keeps its own memory).
    fn soil_remembering(&self, k: usize, y: &[f64], memory_m: &[f64]) -> ShoeSoil {
        let l = self.run.pad_length_m;
        let h = l / memory_m.len() as f64;
        let mut out = ShoeSoil {
            energy: 0.0,
            pin_force: [0.0; 2],
            hessian: [[0.0; 2]; 2],
            force: 0.0,
            wet: 0.0,
        };
        for (i, &z_m) in memory_m.iter().enumerate() {
            let s = self.shape(k, memory_point_offset_m(l, memory_m.len(), i));
            let d = s[0] * y[k] + s[1] * y[k + 1];
            let (f, e, df) = remembered_soil(self.kb, self.n, self.unloading_kb, z_m, d);
            if f <= 0.0 {
                continue;
            }
            out.wet += 1.0 / memory_m.len() as f64;
            out.energy += h * e;
            out.force += h * f;
            for i in 0..2 {
                out.pin_force[i] += h * f * s[i];
                for j in 0..2 {
                    out.hessian[i][j] += h * df * s[i] * s[j];
                }
            }
        }
        out
    }

    /// The soil's pressure at shoe `k`'s deeper pad end, Pa. On a remembering soil the end takes the
    /// memory of the point nearest it, half a point's spacing inside.
    fn peak_pressure(&self, k: usize, y: &[f64]) -> f64 {
        let half = 0.5 * self.run.pad_length_m;
        let (da, db) = (self.depth(k, -half, y), self.depth(k, half, y));
        let (d, end) = if db > da { (db, 1) } else { (da, 0) };
        let z_m = self.memory.map_or(0.0, |m| {
            let m = &m[k];
            if end == 1 { m[m.len() - 1] } else { m[0] }
        });
        remembered_soil(self.kb, self.n, self.unloading_kb, z_m, d).0 / self.run.width_m
    }

    /// The gap of contact `c` at pins `y` (the pad's top face against the wheel's circle: the
    /// smallest depth difference between the pad and the circle's lower arc over the pad), its
    /// gradient, its rolling curvature (`−∂²gap/∂θ²`, 0 at a pad's end) and the contact point.
    fn gap(&self, c: &Contact, y: &[f64]) -> (f64, [f64; 2], f64, f64) {
        let k = c.shoe;
        let (xk, half, r) = (
            self.run.shoe_x_m[k],
            0.5 * self.run.pad_length_m,
            c.radius_m,
        );
        let theta = self.slope(k, y);
        let root = (1.0 + theta * theta).sqrt();
        let free = c.x_m - r * theta / root - xk;
        let xi = free.clamp(-half, half);
        let u = ((xk - c.x_m) + xi).clamp(-r, r);
        // `s − (R − √(R² − u²))`, without the cancellation of `R`.
        let arc = c.sinkage_m - u * u / (r + (r * r - u * u).max(0.0).sqrt());
        let s = self.shape(k, xi);
        let gap = s[0] * y[k] + s[1] * y[k + 1] - arc;
        let roll = if free.abs() < half {
            r / root.powi(3) / (self.pins[k + 1] - self.pins[k]).powi(2)
        } else {
            0.0
        };
        (gap, s, roll, xi)
    }

    /// The augmented Lagrangian with multipliers `lam` and penalty `rho`: its value, gradient,
    /// tridiagonal Hessian (diagonal, off-diagonal), the multipliers' update and a force floor.
    #[allow(clippy::type_complexity)]
    fn lagrangian(
        &self,
        y: &[f64],
        cons: &[Contact],
        lam: &[f64],
        rho: f64,
        hessian: bool,
    ) -> (f64, Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, f64) {
        let m = self.len();
        let mut e = 0.0;
        let mut g = vec![0.0; m + 1];
        let (mut dg, mut off) = (vec![0.0; m + 1], vec![0.0; m]);
        let mut floor: f64 = 0.0;
        for k in 0..m {
            let soil = self.soil(k, y);
            let w = self.run.shoe_weight_n[k];
            let s0 = self.shape(k, 0.0);
            e += soil.energy - w * (s0[0] * y[k] + s0[1] * y[k + 1]);
            let dy = y[k + 1] - y[k];
            e += 0.5 * self.link[k] * dy * dy;
            for i in 0..2 {
                g[k + i] += soil.pin_force[i] - w * s0[i];
            }
            g[k] -= self.link[k] * dy;
            g[k + 1] += self.link[k] * dy;
            floor = floor.max(soil.force + w + (self.link[k] * dy).abs());
            if hessian {
                // Where the pad is out of the soil, the stiffness at the run's uniform sinkage
                // (Newton's step only; the energy is the soil's).
                let extra = if soil.wet > 0.0 {
                    0.0
                } else {
                    1e-6 * self.stiffness
                };
                dg[k] += soil.hessian[0][0] + self.link[k] + extra;
                dg[k + 1] += soil.hessian[1][1] + self.link[k] + extra;
                off[k] += soil.hessian[0][1] - self.link[k];
            }
        }
        let mut mu = vec![0.0; cons.len()];
        for (j, c) in cons.iter().enumerate() {
            let (gap, a, roll, _) = self.gap(c, y);
            let k = c.shoe;
            let v = lam[j] - rho * gap;
            let (active, mj) = if c.held {
                e += -lam[j] * gap + 0.5 * rho * gap * gap;
                (true, v)
            } else {
                let vp = v.max(0.0);
                e += (vp * vp - lam[j] * lam[j]) / (2.0 * rho);
                (v > 0.0, vp)
            };
            mu[j] = mj;
            floor = floor.max(mj.abs());
            g[k] -= mj * a[0];
            g[k + 1] -= mj * a[1];
            if hessian && active {
                let rl = mj.max(0.0) * roll;
                dg[k] += rho * a[0] * a[0] + rl;
                dg[k + 1] += rho * a[1] * a[1] + rl;
                off[k] += rho * a[0] * a[1] - rl;
            }
        }
        (e, g, dg, off, mu, floor)
    }

    /// Newton on the augmented Lagrangian at fixed multipliers, from `y`.
    fn inner(
        &self,
        y: &mut Vec<f64>,
        cons: &[Contact],
        lam: &[f64],
        rho: f64,
    ) -> Result<Vec<f64>, StaticsError> {
        let tol0 = 1e-13 * self.scale;
        let norm = |g: &[f64]| g.iter().map(|v| v.abs()).fold(0.0, f64::max);
        let (mut e0, mut g, mut dg, mut off, mut mu, mut floor) =
            self.lagrangian(y, cons, lam, rho, true);
        let (mut best, mut stall) = (f64::INFINITY, 0);
        let depth = cons.iter().map(|c| c.sinkage_m.abs()).fold(0.0, f64::max);
        for iteration in 0..300 {
            let pg = norm(&g);
            let depth = y.iter().map(|v| v.abs()).fold(depth, f64::max);
            if !pg.is_finite() || !e0.is_finite() {
                return Err(invalid("the pitching shoes' balance became non-finite"));
            }
            let tol = tol0
                .max(1e-14 * floor)
                .max(8.0 * rho * f64::EPSILON * depth);
            if pg <= tol {
                return Ok(mu);
            }
            if pg < best {
                best = pg;
                stall = 0;
            } else {
                stall += 1;
            }
            // Stalled, or creeping at a kink (a contact or a pad's edge at the surface), within
            // the rounding's reach or within `STALL_TOL_REL` of the load (a residual that moves
            // no sinkage by a measurable amount: the hybrid on clay stalled at 3.4e-2 N of 2.6e5).
            if (stall >= 5 || iteration >= 50) && pg <= (1e3 * tol).max(STALL_TOL_REL * self.scale)
            {
                return Ok(mu);
            }
            let rhs: Vec<f64> = g.iter().map(|v| -v).collect();
            let dy = thomas(&dg, &off, &rhs);
            let dot = |g: &[f64]| -> f64 { g.iter().zip(&dy).map(|(a, b)| a * b).sum() };
            let at = |alpha: f64| {
                let trial: Vec<f64> = y.iter().zip(&dy).map(|(a, b)| a + alpha * b).collect();
                let l = self.lagrangian(&trial, cons, lam, rho, true);
                (trial, l)
            };
            // The full step if it shrinks the gradient or still descends; else the line's minimum
            // (the root of the directional derivative, monotone on the convex Lagrangian; the
            // energy's rounding would hide the decrease near the solution).
            let (mut trial, mut l) = at(1.0);
            let d1 = dot(&l.1);
            if !(l.0.is_finite() && (norm(&l.1) < 0.9 * pg || d1 <= 0.0)) {
                let (mut a, mut da) = (0.0, dot(&g));
                let (mut b, mut db) = (1.0, if d1.is_finite() { d1 } else { f64::INFINITY });
                if da.is_nan() || da >= 0.0 {
                    if pg <= (1e3 * tol).max(STALL_TOL_REL * self.scale) {
                        return Ok(mu);
                    }
                    return Err(invalid(format!(
                        "the pitching shoes' balance found no descent (residual {pg:.3e} N)"
                    )));
                }
                for _ in 0..60 {
                    let c = if db.is_finite() {
                        (a - da * (b - a) / (db - da)).clamp(a + 0.01 * (b - a), b - 0.01 * (b - a))
                    } else {
                        0.5 * (a + b)
                    };
                    (trial, l) = at(c);
                    let dc = dot(&l.1);
                    if !(l.0.is_finite() && dc.is_finite()) {
                        (b, db) = (c, f64::INFINITY);
                        continue;
                    }
                    if dc.abs() <= 1e-3 * da.abs() || (b - a) <= 1e-12 {
                        break;
                    }
                    if dc < 0.0 {
                        (a, da) = (c, dc);
                    } else {
                        (b, db) = (c, dc);
                    }
                }
            }
            *y = trial;
            (e0, g, dg, off, mu, floor) = l;
        }
        Err(invalid(format!(
            "the pitching shoes' balance did not converge in 300 iterations (residual {:.3e} N, best {best:.3e} N, tolerance {:.3e} N)",
            norm(&g),
            tol0.max(1e-14 * floor)
        )))
    }

    /// The pins' depths and the contacts' reactions: the augmented Lagrangian's multiplier loop.
    fn solve(
        &self,
        cons: &[Contact],
        y: &mut Vec<f64>,
        lam: &mut Vec<f64>,
    ) -> Result<(), StaticsError> {
        let base = self.stiffness + self.link.iter().cloned().fold(0.0, f64::max);
        let mut rho = 1e2 * base;
        let tol = 1e-13 * self.scale;
        let mut last = f64::INFINITY;
        for round in 0..100 {
            let mu = self.inner(y, cons, lam, rho)?;
            let change = mu
                .iter()
                .zip(lam.iter())
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            *lam = mu;
            // The rounding of a gap, times the penalty.
            let depth = y
                .iter()
                .chain(cons.iter().map(|c| &c.sinkage_m))
                .map(|v| v.abs())
                .fold(0.0, f64::max);
            let floor = 8.0 * rho * f64::EPSILON * depth;
            let tol = tol
                .max(1e-14 * lam.iter().map(|v| v.abs()).fold(0.0, f64::max))
                .max(floor);
            // Or stalled within the rounding's reach, or within `STALL_TOL_REL` of the load (the
            // paper vehicle on clay at one chain phase: 0.5 N of 4e5 N per round at the largest
            // penalty, the gaps at their rounding).
            let stalled = (1e3 * tol).max(STALL_TOL_REL * self.scale);
            if change <= tol || (round > 20 && change >= last && change <= stalled) {
                return Ok(());
            }
            // Slow rounds (a stiffer contact than the shoe's own soil, or a contact switching):
            // a stiffer penalty.
            if change > 0.25 * last && rho < 1e6 * base {
                rho *= 10.0;
            }
            last = change;
        }
        Err(invalid(
            "the pitching shoes' contact forces did not converge in 100 rounds",
        ))
    }
}

/// The pitching shoes' contacts with the wheels at sinkages `s` and positions `x`: each shoe with
/// its nearest wheel (by centre), if the pad comes within the wheel's radius; held on the circle
/// beyond a wheel that the chain wraps ([`Wrap`]).
fn contacts(run: &GroundRun, wheels: &[RunWheel], s: &[f64], x: &[f64]) -> Vec<Contact> {
    let half = 0.5 * run.pad_length_m;
    let mut out = Vec::new();
    for (k, &xs) in run.shoe_x_m.iter().enumerate() {
        let near =
            (0..wheels.len()).min_by(|&a, &b| (xs - x[a]).abs().total_cmp(&(xs - x[b]).abs()));
        if let Some(w) = near {
            let r = wheels[w].radius_m;
            let delta = ((xs - x[w]).abs() - half).max(0.0);
            if delta < r {
                out.push(Contact {
                    shoe: k,
                    wheel: w,
                    x_m: x[w],
                    sinkage_m: s[w],
                    radius_m: r,
                    held: match wheels[w].wrap {
                        Wrap::None => false,
                        Wrap::TowardsPlusX => xs > x[w],
                        Wrap::TowardsMinusX => xs < x[w],
                    },
                });
            }
        }
    }
    out
}

/// The wheels' relative reaction residuals, the shoes' sinkages and the wheels' states.
type RunEvaluation = (Vec<f64>, Vec<f64>, Vec<WheelState>);

/// Solve one ground run with its wheels: the shoes' sinkages, each wheel's sinkage such that the
/// chain's reaction equals `law(w, s).load_n`, the wheel's push at sinkage `s` (which may also move
/// the wheel along the ground, `law(w, s).x_m`). With no wheels the shoes carry their own weights.
pub fn solve_ground_run(
    run: &GroundRun,
    soil: &Soil,
    wheels: &[RunWheel],
    law: impl Fn(usize, f64) -> Result<WheelState, StaticsError>,
) -> Result<GroundRunSolution, StaticsError> {
    solve_ground_run_with(run, soil, wheels, ShoeModel::Pitching, law)
}

/// [`solve_ground_run`] with the given shoe model.
pub fn solve_ground_run_with(
    run: &GroundRun,
    soil: &Soil,
    wheels: &[RunWheel],
    model: ShoeModel,
    law: impl Fn(usize, f64) -> Result<WheelState, StaticsError>,
) -> Result<GroundRunSolution, StaticsError> {
    solve_ground_run_inner(run, soil, wheels, model, None, law)
}

/// [`solve_ground_run`] (pitching shoes) on a soil that remembers: `memory_m[k]` holds the deepest
/// depth so far at each of the points along shoe `k`'s pad (equal parts, +x first; all zero: the
/// undisturbed soil). Where a pad is less deep, the soil answers on its unloading–reloading line
/// (`K_e`, [`Soil::unloading_stiffness_pa_per_m`]) from the pressure it remembers.
pub fn solve_ground_run_remembering(
    run: &GroundRun,
    soil: &Soil,
    wheels: &[RunWheel],
    memory_m: &[Vec<f64>],
    law: impl Fn(usize, f64) -> Result<WheelState, StaticsError>,
) -> Result<GroundRunSolution, StaticsError> {
    solve_ground_run_inner(run, soil, wheels, ShoeModel::Pitching, Some(memory_m), law)
}

fn solve_ground_run_inner(
    run: &GroundRun,
    soil: &Soil,
    wheels: &[RunWheel],
    model: ShoeModel,
    memory: Option<&[Vec<f64>]>,
    law: impl Fn(usize, f64) -> Result<WheelState, StaticsError>,
) -> Result<GroundRunSolution, StaticsError> {
    if let Some(memory) = memory {
        let k_e = soil.unloading_stiffness_pa_per_m;
        if model != ShoeModel::Pitching {
            return Err(invalid("the soil's memory needs pitching shoes"));
        }
        if memory.len() != run.shoe_x_m.len()
            || memory
                .iter()
                .any(|m| m.is_empty() || m.iter().any(|z| !z.is_finite()))
        {
            return Err(invalid(format!(
                "the soil's memory needs finite depths at one or more points of each of the {} shoes",
                run.shoe_x_m.len()
            )));
        }
        if !(k_e.is_finite() && k_e > 0.0) {
            return Err(invalid(format!(
                "the soil's unloading stiffness must be positive and finite, got {k_e}"
            )));
        }
    }
    for w in wheels {
        if !(w.radius_m.is_finite() && w.radius_m > 0.0) {
            return Err(invalid(format!(
                "a wheel's radius must be positive and finite, got {}",
                w.radius_m
            )));
        }
    }
    let nw = wheels.len();
    let state = |w: usize, s: f64| -> Result<WheelState, StaticsError> {
        let st = law(w, s)?;
        if !(st.load_n.is_finite() && st.x_m.is_finite()) {
            return Err(invalid(format!(
                "wheel {} has a non-finite load or position at sinkage {s}",
                w + 1
            )));
        }
        Ok(st)
    };
    let states0: Vec<WheelState> = (0..nw).map(|w| state(w, 0.0)).collect::<Result<_, _>>()?;
    let chain = Chain::new(run, soil, states0.iter().map(|s| s.load_n.abs()).sum())?;
    let m = chain.len();
    // The shoes start each on its own weight.
    let start_z: Vec<f64> = run
        .shoe_weight_n
        .iter()
        .map(|w| (w / (chain.area * chain.modulus)).powf(1.0 / chain.n))
        .collect();
    let links = Links::new(
        &chain,
        memory,
        soil.unloading_stiffness_pa_per_m * run.width_m,
    );
    // The inner state: the level shoes' sinkages, or the pins' depths and each shoe's contact
    // reaction.
    let start: Vec<f64> = match model {
        ShoeModel::Level => start_z.clone(),
        ShoeModel::Pitching => {
            let mut y: Vec<f64> = (0..=m)
                .map(|j| {
                    let (a, b) = (j.saturating_sub(1), j.min(m - 1));
                    0.5 * (start_z[a] + start_z[b])
                })
                .collect();
            y.extend(std::iter::repeat_n(0.0, m));
            y
        }
    };
    // The shoes for wheel sinkages `s` at `x`, from `warm`: each wheel's reaction and the state.
    let shoes =
        |s: &[f64], x: &[f64], warm: &[f64]| -> Result<(Vec<f64>, Vec<f64>), StaticsError> {
            let mut reaction = vec![0.0; nw];
            match model {
                ShoeModel::Level => {
                    let (lb, owner, fixed) = bounds(run, wheels, s, x);
                    let (z, g) = chain.shoes(&lb, &fixed, warm)?;
                    for k in 0..m {
                        if let Some(w) = owner[k] {
                            reaction[w] += g[k];
                        }
                    }
                    Ok((reaction, z))
                }
                ShoeModel::Pitching => {
                    let cons = contacts(run, wheels, s, x);
                    let mut y = warm[..=m].to_vec();
                    let mut lam: Vec<f64> = cons.iter().map(|c| warm[m + 1 + c.shoe]).collect();
                    links.solve(&cons, &mut y, &mut lam)?;
                    y.extend(std::iter::repeat_n(0.0, m));
                    for (c, l) in cons.iter().zip(&lam) {
                        reaction[c.wheel] += l;
                        y[m + 1 + c.shoe] = *l;
                    }
                    Ok((reaction, y))
                }
            }
        };
    let finish_run = |z: Vec<f64>, s: Vec<f64>, states: Vec<WheelState>, iterations: usize| {
        finish_any(&chain, &links, model, z, s, states, iterations)
    };
    if nw == 0 {
        let (_, z) = shoes(&[], &[], &start)?;
        return Ok(finish_run(z, vec![], vec![], 0));
    }
    // The reaction residual of every wheel at sinkages `s`, with the shoes.
    let evaluate = |s: &[f64], start: &[f64]| -> Result<RunEvaluation, StaticsError> {
        let states: Vec<WheelState> = (0..nw).map(|w| state(w, s[w])).collect::<Result<_, _>>()?;
        let x: Vec<f64> = states.iter().map(|s| s.x_m).collect();
        let (reaction, z) = shoes(s, &x, start)?;
        let r: Vec<f64> = (0..nw)
            .map(|w| (reaction[w] - states[w].load_n) / chain.scale)
            .collect();
        Ok((r, z, states))
    };
    // Start: every wheel at the one sinkage at which the whole run, sunk uniformly, carries its
    // weight and the wheels' pushes there (bisection; a sinkage the wheels cannot reach counts as
    // too deep).
    let weight: f64 = run.shoe_weight_n.iter().sum();
    let excess = |u: f64| -> Option<f64> {
        let pushes: Result<Vec<WheelState>, _> = (0..nw).map(|w| state(w, u)).collect();
        pushes.ok().map(|p| {
            m as f64 * chain.soil_force(u) - weight - p.iter().map(|s| s.load_n).sum::<f64>()
        })
    };
    let total0 = states0.iter().map(|st| st.load_n.max(0.0)).sum::<f64>() + weight;
    let (mut lo, mut hi) = (
        0.0,
        (total0 / (m as f64 * chain.area * chain.modulus)).powf(1.0 / chain.n),
    );
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        match excess(mid) {
            Some(e) if e < 0.0 => lo = mid,
            _ => hi = mid,
        }
        if hi - lo <= 1e-12 * hi {
            break;
        }
    }
    let mut s: Vec<f64> = vec![lo; nw];
    let (mut r, mut z, mut states) = evaluate(&s, &start)?;
    let tol = 1e-11;
    let mut iterations = 0;
    let norm = |r: &[f64]| r.iter().map(|v| v * v).sum::<f64>().sqrt();
    while r.iter().map(|v| v.abs()).fold(0.0, f64::max) > tol {
        if iterations == 100 {
            return Err(invalid(format!(
                "the wheels on the ground run did not converge (residual {:.3e})",
                norm(&r)
            )));
        }
        iterations += 1;
        let mut jac = nalgebra::DMatrix::zeros(nw, nw);
        for j in 0..nw {
            let h = 1e-7 * s[j].abs().max(1e-4);
            let mut sp = s.clone();
            sp[j] += h;
            let (rp, _, _) = evaluate(&sp, &z)?;
            for i in 0..nw {
                jac[(i, j)] = (rp[i] - r[i]) / h;
            }
        }
        let rv = nalgebra::DVector::from_column_slice(&r);
        let ds = match jac.clone().lu().solve(&(-&rv)) {
            Some(ds) if ds.iter().all(|v| v.is_finite()) => ds,
            _ => {
                // A wheel clear of the chain (no reaction, a dead load) makes the Jacobian
                // singular: press the wheels that push more than the chain holds deeper.
                let trial: Vec<f64> = (0..nw)
                    .map(|w| {
                        if r[w] < 0.0 {
                            s[w] + s[w].abs().max(1e-3)
                        } else {
                            s[w]
                        }
                    })
                    .collect();
                let (rt, zt, st) = evaluate(&trial, &z)?;
                (s, r, z, states) = (trial, rt, zt, st);
                continue;
            }
        };
        let n0 = norm(&r);
        let mut alpha = 1.0;
        loop {
            let trial: Vec<f64> = (0..nw).map(|w| s[w] + alpha * ds[w]).collect();
            if let Ok((rt, zt, st)) = evaluate(&trial, &z)
                && norm(&rt) < (1.0 - 1e-4 * alpha) * n0
            {
                s = trial;
                r = rt;
                z = zt;
                states = st;
                break;
            }
            alpha *= 0.5;
            if alpha < 1e-10 {
                if n0 < 1e3 * tol {
                    return Ok(finish_run(z, s, states, iterations));
                }
                // No descent (a kink of the contact set inside a difference step): one sweep of
                // nonlinear Gauss–Seidel, each wheel's residual monotone in its own sinkage.
                for w in 0..nw {
                    let base = s.clone();
                    let one = |sw: f64, z: &[f64]| {
                        let mut t = base.clone();
                        t[w] = sw;
                        evaluate(&t, z).map(|(r, zz, st)| (r[w], r, zz, st))
                    };
                    let (mut a, mut ra) = (s[w], r[w]);
                    if ra.abs() <= tol {
                        continue;
                    }
                    let dir = -ra.signum();
                    let mut step = 0.1 * s[w].abs().max(1e-3);
                    let (mut b, mut rb);
                    loop {
                        b = a + dir * step;
                        match one(b, &z) {
                            Ok((rw, ..)) if rw.signum() != ra.signum() => {
                                rb = rw;
                                break;
                            }
                            Ok((rw, ..)) => {
                                (a, ra) = (b, rw);
                                step *= 2.0;
                            }
                            Err(_) => step *= 0.5,
                        }
                        if !(1e-15..=10.0).contains(&step) {
                            return Err(invalid(format!(
                                "wheel {} on the ground run: no sinkage balances its load",
                                w + 1
                            )));
                        }
                    }
                    // Illinois on the bracket [a, b].
                    let mut side = 0;
                    for _ in 0..200 {
                        let c = b - rb * (b - a) / (rb - ra);
                        let (rc, rr, zz, st) = one(c, &z)?;
                        if rc.abs() <= 0.1 * tol || (b - a).abs() <= 1e-15 {
                            s[w] = c;
                            (r, z, states) = (rr, zz, st);
                            break;
                        }
                        if rc.signum() == rb.signum() {
                            (b, rb) = (c, rc);
                            if side == 1 {
                                ra *= 0.5;
                            }
                            side = 1;
                        } else {
                            (a, ra) = (c, rc);
                            if side == -1 {
                                rb *= 0.5;
                            }
                            side = -1;
                        }
                        s[w] = c;
                        (r, z, states) = (rr, zz, st);
                    }
                }
                break;
            }
        }
    }
    Ok(finish_run(z, s, states, iterations))
}

fn finish_any(
    chain: &Chain,
    links: &Links,
    model: ShoeModel,
    state: Vec<f64>,
    s: Vec<f64>,
    states: Vec<WheelState>,
    iterations: usize,
) -> GroundRunSolution {
    let m = chain.len();
    let (z, pressure, pitch, peak, pins) = match model {
        ShoeModel::Level => {
            let p: Vec<f64> = state
                .iter()
                .map(|&zk| chain.soil_force(zk) / chain.area)
                .collect();
            let pins: Vec<f64> = (0..=m).map(|j| state[j.min(m - 1)]).collect();
            (state.clone(), p.clone(), vec![0.0; m], p, pins)
        }
        ShoeModel::Pitching => {
            let y = &state[..=m];
            let z: Vec<f64> = (0..m).map(|k| links.depth(k, 0.0, y)).collect();
            let p = (0..m)
                .map(|k| links.soil(k, y).force / chain.area)
                .collect();
            let pitch = (0..m).map(|k| links.slope(k, y).atan()).collect();
            let peak = (0..m).map(|k| links.peak_pressure(k, y)).collect();
            (z, p, pitch, peak, y.to_vec())
        }
    };
    GroundRunSolution {
        shoe_pressure_pa: pressure,
        shoe_peak_pressure_pa: peak,
        shoe_pitch_rad: pitch,
        pin_depth_m: pins,
        shoe_sinkage_m: z,
        wheel_sinkage_m: s,
        wheel_load_n: states.iter().map(|s| s.load_n).collect(),
        wheel_x_m: states.iter().map(|s| s.x_m).collect(),
        iterations,
    }
}

/// Options of [`solve_on_soil_with`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SoilTrackOptions {
    /// The strand tension at both sprockets, N (`None`: the statics with the track's, from the
    /// tensioner's balance).
    pub tension_n: Option<f64>,
    /// Shift of the shoe grid along the ground from its default (centred on the ground run), m.
    pub shoe_offset_m: f64,
    /// With the tensioner's tension (`tension_n: None`): close the loop with the chain that the
    /// sunk ground run takes up (the reference the settle report compares with). `false`: the
    /// rigid ground's loop, a quarter of the cost.
    pub take_up: bool,
}

/// One side of the vehicle on the soil.
#[derive(Clone, Debug, PartialEq)]
pub struct SoilTrackSide {
    /// Side.
    pub side: Side,
    /// Shoe centres along world x, front first, m.
    pub shoe_x_m: Vec<f64>,
    /// Each shoe's index `j` on the ground's grid: its centre stands at `j` pitches from the
    /// ground run's midpoint shifted by [`SoilTrackOptions::shoe_offset_m`]. A vehicle that creeps
    /// forward by `D` with its offset less by `D` finds the same ground under the same index
    /// ([`SoilMemory`], [`creep_on_soil`]).
    pub shoe_grid_index: Vec<i64>,
    /// Depth of each shoe's ground face below the undisturbed surface, m.
    pub shoe_sinkage_m: Vec<f64>,
    /// The soil's force on each shoe over its pad area (its mean pressure), Pa.
    pub shoe_pressure_pa: Vec<f64>,
    /// Bekker pressure at each shoe's deepest point, Pa.
    pub shoe_peak_pressure_pa: Vec<f64>,
    /// Each shoe's pitch, positive deeper towards +x (the front), rad.
    pub shoe_pitch_rad: Vec<f64>,
    /// The pins' depths, front first ([`GroundRunSolution::pin_depth_m`]), m.
    pub pin_depth_m: Vec<f64>,
    /// Each shoe's weight on the soil, N.
    pub shoe_weight_n: Vec<f64>,
    /// Horizontal tension of the ground run used, N.
    pub ground_run_tension_n: f64,
    /// Soil force on the side's shoes, N.
    pub soil_force_n: f64,
}

/// One station on the soil.
#[derive(Clone, Debug, PartialEq)]
pub struct SoilStation {
    /// Side.
    pub side: Side,
    /// 1 at the front.
    pub index: usize,
    /// The wheel's vertical load on the track (push on the shoes plus the strands' vertical, as
    /// the statics with the track's `load_with_track_n`), N.
    pub load_n: f64,
    /// Of it, the push on the shoes under the wheel, N.
    pub ground_push_n: f64,
    /// Arm angle, degrees.
    pub beta_deg: f64,
    /// Depth below the undisturbed surface of the pad bottom under the wheel's centre, m.
    pub wheel_sinkage_m: f64,
    /// Wheel centre along world x, m.
    pub wheel_x_m: f64,
}

/// The vehicle at rest on its tracks on Bekker soil (plain data).
#[derive(Clone, Debug, PartialEq)]
pub struct SoilTrackEquilibrium {
    /// The model ([`MODEL`] or [`MODEL_LEVEL`]).
    pub model: &'static str,
    /// The shoe model.
    pub shoe_model: ShoeModel,
    /// The soil's name.
    pub soil: String,
    /// Left, then right.
    pub sides: Vec<SoilTrackSide>,
    /// Per station, in the vehicle's order.
    pub stations: Vec<SoilStation>,
    /// Hull pose on the soil (clearance against the undisturbed surface).
    pub hull: HullPose,
    /// How much lower the hull origin sits than with the track on rigid ground
    /// (`solve_with_track`'s clearance minus this one), m.
    pub hull_sinkage_m: f64,
    /// The rigid-ground statics with the track's clearance, m.
    pub rigid_clearance_m: f64,
    /// The rigid-ground statics with the track's pitch, rad.
    pub rigid_pitch_rad: f64,
    /// The chain that the sunk ground run takes up beyond a straight run, the mean of the sides,
    /// m: with the tensioner's tension the loop was closed with that much less (0 with a given
    /// tension).
    pub chain_take_up_m: f64,
    /// Mean sinkage over the loaded shoes (sinkage > 0), area-weighted, m.
    pub mean_sinkage_m: f64,
    /// Largest sinkage of a shoe, m.
    pub max_sinkage_m: f64,
    /// Largest shoe pressure (a pad's mean: force / pad area), Pa.
    pub max_pressure_pa: f64,
    /// Largest Bekker pressure at a point of a pad, Pa.
    pub max_peak_pressure_pa: f64,
    /// Strand tensions used for the statics with the track (`None`: its tensioner's balance), N.
    pub given_tension_n: Option<f64>,
    /// Ground-run tension used, left and right, N.
    pub ground_run_tension_n: [f64; 2],
    /// Soil force on all shoes, N.
    pub soil_force_n: f64,
    /// The whole vehicle's weight with its tracks, N.
    pub weight_n: f64,
    /// Relative residuals of the hull's balance (force, roll, pitch moment).
    pub residual: [f64; 3],
    /// Newton iterations on the hull pose.
    pub iterations: usize,
}

/// [`solve_on_soil_with`] with the default shoe grid and the given strand tension (`None`: the
/// statics with the track's, its loop closed with the chain the sunk run takes up).
pub fn solve_on_soil(
    scene: &Scene,
    soil: &Soil,
    tension_n: Option<f64>,
) -> Result<SoilTrackEquilibrium, StaticsError> {
    solve_on_soil_with(
        scene,
        soil,
        &SoilTrackOptions {
            tension_n,
            take_up: true,
            ..Default::default()
        },
    )
}

/// One side's fixed data.
struct SideData {
    side: Side,
    /// Indices of the side's stations in the vehicle, front first.
    index: Vec<usize>,
    run: GroundRun,
    /// Each shoe's index on the ground's grid ([`SoilTrackSide::shoe_grid_index`]).
    grid_index: Vec<i64>,
    /// The soil's memory under each shoe (`None`: undisturbed).
    memory: Option<Vec<Vec<f64>>>,
    wheels: Vec<RunWheel>,
    /// World forces of the track on each of the side's wheels (strands, wraps), N.
    strand_world: Vec<Vector3<f64>>,
    /// Track forces (world) on the sprocket, idler, rollers with their hull points.
    gear: Vec<(Vector3<f64>, Vector3<f64>)>,
    /// Brake couple (world), N·m.
    couple: Vector3<f64>,
}

struct Problem<'a> {
    shoe_model: ShoeModel,
    vehicle: &'a Vehicle,
    on_track: Vec<Station>,
    soil: &'a Soil,
    sides: Vec<SideData>,
    /// Running gear weights: (mass, hull point).
    gear_masses: Vec<(f64, Vector3<f64>)>,
}

struct SideSolution {
    run: GroundRunSolution,
    /// (beta, ground push) per wheel.
    wheels: Vec<(f64, f64)>,
}

struct Evaluation {
    residual: Vector3<f64>,
    sides: Vec<SideSolution>,
    weight: f64,
}

impl PoseResidual for Evaluation {
    fn residual(&self) -> Vector3<f64> {
        self.residual
    }
}

impl Problem<'_> {
    /// Wheel `j` of side `d` at sinkage `s`: arm angle and push on the shoes, and x.
    fn wheel(
        &self,
        d: &SideData,
        j: usize,
        s: f64,
        pose: &HullPose,
    ) -> Result<(f64, f64, f64), StaticsError> {
        let i = d.index[j];
        let st = &self.vehicle.stations[i];
        let beta = station_load_at(&self.on_track[i], pose, -s)?.beta_rad;
        let fs = pose.rotation().transpose() * d.strand_world[j];
        let push = ground_push(st, beta, Vector2::new(fs.x, fs.z), pose);
        let x = pose.to_world(&st.wheel_centre_m(beta)).x;
        Ok((beta, push, x))
    }

    fn side(&self, d: &SideData, pose: &HullPose) -> Result<SideSolution, StaticsError> {
        let run = solve_ground_run_inner(
            &d.run,
            self.soil,
            &d.wheels,
            self.shoe_model,
            d.memory.as_deref(),
            |j, s| {
                let (_, push, x) = self.wheel(d, j, s, pose)?;
                Ok(WheelState {
                    load_n: push,
                    x_m: x,
                })
            },
        )?;
        let wheels = (0..d.index.len())
            .map(|j| {
                self.wheel(d, j, run.wheel_sinkage_m[j], pose)
                    .map(|(b, p, _)| (b, p))
            })
            .collect::<Result<_, _>>()?;
        Ok(SideSolution { run, wheels })
    }

    fn evaluate(&self, pose: &HullPose) -> Result<Evaluation, StaticsError> {
        let v = self.vehicle;
        let mut sides = Vec::new();
        for d in &self.sides {
            sides.push(self.side(d, pose)?);
        }
        let mut betas = vec![0.0; v.stations.len()];
        let mut forces: Vec<(Vector3<f64>, Vector3<f64>)> = Vec::new();
        let mut couples = Vector3::zeros();
        for (d, sol) in self.sides.iter().zip(&sides) {
            for (j, &i) in d.index.iter().enumerate() {
                let (beta, push) = sol.wheels[j];
                betas[i] = beta;
                let centre = pose.to_world(&v.stations[i].wheel_centre_m(beta));
                forces.push((d.strand_world[j] + Vector3::new(0.0, 0.0, push), centre));
            }
            for (f, p) in &d.gear {
                forces.push((*f, pose.to_world(p)));
            }
            couples += d.couple;
        }
        let weigh = |m: f64, p: Vector3<f64>| (Vector3::new(0.0, 0.0, -m * G), p);
        let mut masses: Vec<(Vector3<f64>, Vector3<f64>)> =
            vec![weigh(v.hull.mass_kg, pose.to_world(&v.hull.cg_m))];
        for (st, &b) in v.stations.iter().zip(&betas) {
            masses.push(weigh(st.arm.mass_kg, pose.to_world(&st.arm_cg_m(b))));
            masses.push(weigh(
                st.wheel.mass_kg,
                pose.to_world(&st.wheel_centre_m(b)),
            ));
        }
        for (m, p) in &self.gear_masses {
            masses.push(weigh(*m, pose.to_world(p)));
        }
        let weight: f64 = masses.iter().map(|(f, _)| -f.z).sum();
        let cg = masses
            .iter()
            .fold(Vector3::zeros(), |a, (f, p)| a - p * f.z)
            / weight;
        let (mut fz, mut m) = (0.0, couples);
        for (f, p) in forces.iter().chain(&masses) {
            fz += f.z;
            m += (p - cg).cross(f);
        }
        let residual = Vector3::new(
            fz / weight,
            m.x / (weight * v.track_width_m()),
            m.y / (weight * v.wheelbase_m()),
        );
        if !residual.iter().all(|r| r.is_finite()) {
            return Err(invalid("the hull's balance became non-finite"));
        }
        Ok(Evaluation {
            residual,
            sides,
            weight,
        })
    }
}

/// The vehicle of `scene` at rest on its tracks on `soil` (the scene's terrain is not read: the
/// soil is the argument), pitching shoes. Needs a scene with a track.
pub fn solve_on_soil_with(
    scene: &Scene,
    soil: &Soil,
    options: &SoilTrackOptions,
) -> Result<SoilTrackEquilibrium, StaticsError> {
    solve_on_soil_shoes(scene, soil, options, ShoeModel::Pitching)
}

/// [`solve_on_soil_with`] with the given shoe model ([`ShoeModel::Level`]: the first model, for
/// comparison).
pub fn solve_on_soil_shoes(
    scene: &Scene,
    soil: &Soil,
    options: &SoilTrackOptions,
    shoe_model: ShoeModel,
) -> Result<SoilTrackEquilibrium, StaticsError> {
    check_soil(soil)?;
    let track = scene
        .track
        .as_ref()
        .ok_or_else(|| invalid(format!("scene {} has no track", scene.name)))?;
    if !options.shoe_offset_m.is_finite() {
        return Err(invalid("the shoe offset must be finite"));
    }
    let vehicle = &scene.vehicle;
    match options.tension_n {
        None => {
            let nominal = solve_with_track(vehicle, track)?;
            if options.take_up {
                solve_with_take_up(scene, soil, options, shoe_model, &nominal)
            } else {
                solve_on_loop(scene, soil, options, shoe_model, &nominal, &nominal, 0.0)
            }
        }
        Some(t) => {
            let s = StrandTensions {
                top_n: t,
                bottom_n: t,
            };
            let rigid = loop_at_tensions(scene, PerSideStrandTensions { left: s, right: s })?;
            solve_on_loop(scene, soil, options, shoe_model, &rigid, &rigid, 0.0)
        }
    }
}

/// The statics with the track of `scene` on rigid ground at the given strand tensions, each
/// checked positive and finite.
fn loop_at_tensions(
    scene: &Scene,
    tensions: PerSideStrandTensions,
) -> Result<TrackEquilibrium, StaticsError> {
    let t = tensions;
    let all = [
        t.left.top_n,
        t.left.bottom_n,
        t.right.top_n,
        t.right.bottom_n,
    ];
    if !all.iter().all(|v| v.is_finite() && *v > 0.0) {
        return Err(invalid(format!(
            "the strand tensions must be positive and finite, got {all:?}"
        )));
    }
    let track = scene.track.as_ref().expect("a tracked scene");
    solve_with_track_tensions(&scene.vehicle, track, tensions)
}

/// The chain that a side's ground run takes up beyond a straight run, m: its links' length along
/// the pins' depths less their horizontal pitch (`pin_depth_m`, one pitch apart).
fn ground_run_take_up_m(side: &SoilTrackSide, pitch_m: f64) -> f64 {
    side.pin_depth_m
        .windows(2)
        .map(|w| (pitch_m.powi(2) + (w[1] - w[0]).powi(2)).sqrt() - pitch_m)
        .sum()
}

/// The mean over the sides of [`ground_run_take_up_m`], m.
fn mean_take_up_m(eq: &SoilTrackEquilibrium, pitch_m: f64) -> f64 {
    eq.sides
        .iter()
        .map(|s| ground_run_take_up_m(s, pitch_m))
        .sum::<f64>()
        / eq.sides.len() as f64
}

/// The secant's next point on `g = 0` through `(x0, g0)` and `(x1, g1)`, or `fallback` where the
/// two are level.
fn secant_step(x0: f64, g0: f64, x1: f64, g1: f64, fallback: f64) -> f64 {
    if g1 != g0 {
        x1 - g1 * (x1 - x0) / (g1 - g0)
    } else {
        fallback
    }
}

/// The loop's take-up converged when it moves by less than this, m (on a 1 MN/m tensioner,
/// about 50 N of tension).
const TAKE_UP_TOL_M: f64 = 1e-4;

/// The track's forces from the tensioner's balance with the chain that the sunk ground run takes
/// up: the loop closed on the rigid ground with that much less chain (the mean of the sides,
/// shared by every link), solved for the take-up that the soil's equilibrium gives back (a
/// secant on `take_up(x) − x`, from `x = 0`: the rigid ground's tension). Where the loop cannot
/// close with that take-up, the tensioner is on the end of its travel: the loop is closed at
/// the largest take-up it allows, and the tension is what makes the ground run take up just that
/// ([`solve_at_travel_end`]).
fn solve_with_take_up(
    scene: &Scene,
    soil: &Soil,
    options: &SoilTrackOptions,
    shoe_model: ShoeModel,
    nominal: &TrackEquilibrium,
) -> Result<SoilTrackEquilibrium, StaticsError> {
    let pitch = scene.track.as_ref().expect("a tracked scene").pitch_m;
    let at =
        |x: f64, rigid: &TrackEquilibrium| -> Result<(SoilTrackEquilibrium, f64), StaticsError> {
            let eq = solve_on_loop(scene, soil, options, shoe_model, rigid, nominal, x)?;
            let g = mean_take_up_m(&eq, pitch) - x;
            Ok((eq, g))
        };
    let (mut x0, (mut eq, mut g0)) = (0.0, at(0.0, nominal)?);
    // Three quarters of the rigid tension's take-up first: the tighter loop takes up less (at
    // the fixed point 0.72–0.84 of it on the reference vehicles).
    let mut x1 = 0.75 * g0.max(0.0);
    for _ in 0..12 {
        if g0.abs() <= TAKE_UP_TOL_M {
            return Ok(eq);
        }
        let (x, eq1, g1) = match loop_with_take_up(scene, x1) {
            Ok(rigid) => {
                let (eq1, g1) = at(x1, &rigid)?;
                (x1, eq1, g1)
            }
            // Past the tensioner's travel: if the take-up there still asks for more, the loop
            // ends on the travel's end.
            Err(_) => {
                let (x_end, rigid_end) = travel_end_take_up_m(scene, x0, x1)?;
                let (eq_end, g_end) = at(x_end, &rigid_end)?;
                if g_end > 0.0 {
                    return solve_at_travel_end(
                        scene, soil, options, shoe_model, nominal, x_end, &rigid_end,
                    );
                }
                (x_end, eq_end, g_end)
            }
        };
        eq = eq1;
        if g1.abs() <= TAKE_UP_TOL_M {
            return Ok(eq);
        }
        let x2 = secant_step(x0, g0, x, g1, x + g1);
        (x0, g0, x1) = (x, g1, x2.max(0.0));
    }
    Err(invalid(
        "the chain taken up by the sunk ground run did not converge in 12 rounds",
    ))
}

/// The statics with the track on rigid ground, the loop closed with `take_up_m` less chain.
fn loop_with_take_up(scene: &Scene, take_up_m: f64) -> Result<TrackEquilibrium, StaticsError> {
    solve_with_track(&scene.vehicle, &shorter_chain(scene, take_up_m))
}

/// The scene's track with `take_up_m` less chain, every connector shorter by its share.
fn shorter_chain(scene: &Scene, take_up_m: f64) -> tracksim_scene::Track {
    let mut shorter = scene.track.clone().expect("a tracked scene");
    shorter.connector_pin_spacing_m -= take_up_m / shorter.shoes_per_side as f64;
    shorter
}

/// The largest take-up in `[closes, fails]` with which the loop still closes (the tensioner's
/// travel), to [`TAKE_UP_TOL_M`], by bisection, and the loop closed with it.
fn travel_end_take_up_m(
    scene: &Scene,
    mut closes: f64,
    mut fails: f64,
) -> Result<(f64, TrackEquilibrium), StaticsError> {
    let mut closed = loop_with_take_up(scene, closes)?;
    while fails - closes > TAKE_UP_TOL_M {
        let mid = 0.5 * (closes + fails);
        match loop_with_take_up(scene, mid) {
            Ok(rigid) => (closes, closed) = (mid, rigid),
            Err(_) => fails = mid,
        }
    }
    Ok((closes, closed))
}

/// The tensioner on the end of its travel with the loop closed at take-up `x_end` (`rigid`): the
/// strand tension (both strands, a secant from the tensioner's at the travel's end) at which the
/// sunk ground run takes up `x_end`.
fn solve_at_travel_end(
    scene: &Scene,
    soil: &Soil,
    options: &SoilTrackOptions,
    shoe_model: ShoeModel,
    nominal: &TrackEquilibrium,
    x_end: f64,
    rigid: &TrackEquilibrium,
) -> Result<SoilTrackEquilibrium, StaticsError> {
    let pitch = scene.track.as_ref().expect("a tracked scene").pitch_m;
    let shorter = shorter_chain(scene, x_end);
    let at = |t: f64| -> Result<(SoilTrackEquilibrium, f64), StaticsError> {
        let s = StrandTensions {
            top_n: t,
            bottom_n: t,
        };
        let rigid = solve_with_track_tensions(
            &scene.vehicle,
            &shorter,
            PerSideStrandTensions { left: s, right: s },
        )?;
        let eq = solve_on_loop(scene, soil, options, shoe_model, &rigid, nominal, x_end)?;
        let g = mean_take_up_m(&eq, pitch) - x_end;
        Ok((eq, g))
    };
    let mut t0 = rigid
        .sides
        .iter()
        .map(|s| s.bottom_strand_tension_n)
        .sum::<f64>()
        / rigid.sides.len() as f64;
    let (mut eq, mut g0) = at(t0)?;
    let mut t1 = 1.2 * t0;
    for _ in 0..12 {
        if g0.abs() <= TAKE_UP_TOL_M {
            return Ok(eq);
        }
        let (eq1, g1) = at(t1)?;
        let t2 = secant_step(t0, g0, t1, g1, 1.2 * t1);
        (eq, t0, g0, t1) = (eq1, t1, g1, t2.max(0.5 * t1));
    }
    Err(invalid(
        "the tension with the tensioner on the end of its travel did not converge in 12 rounds",
    ))
}

/// The vehicle on the soil with the track's forces of `rigid` (the loop closed with `take_up_m`
/// less chain); the hull's sinkage against `nominal`, the statics with the track on rigid ground.
fn solve_on_loop(
    scene: &Scene,
    soil: &Soil,
    options: &SoilTrackOptions,
    shoe_model: ShoeModel,
    rigid: &TrackEquilibrium,
    nominal: &TrackEquilibrium,
    take_up_m: f64,
) -> Result<SoilTrackEquilibrium, StaticsError> {
    solve_on_loop_remembering(
        scene, soil, options, shoe_model, rigid, nominal, take_up_m, None,
    )
}

/// A soil that remembers, and where the hull's Newton starts (`None`: the rigid ground's pose).
struct Remembering<'a> {
    memory: &'a SoilMemory,
    start: Option<HullPose>,
}

/// [`solve_on_loop`] on a soil that remembers ([`Remembering`]; `None`: undisturbed).
#[allow(clippy::too_many_arguments)]
fn solve_on_loop_remembering(
    scene: &Scene,
    soil: &Soil,
    options: &SoilTrackOptions,
    shoe_model: ShoeModel,
    rigid: &TrackEquilibrium,
    nominal: &TrackEquilibrium,
    take_up_m: f64,
    remembering: Option<&Remembering>,
) -> Result<SoilTrackEquilibrium, StaticsError> {
    let memory = remembering.map(|r| r.memory);
    let track = scene.track.as_ref().expect("a tracked scene");
    let vehicle = &scene.vehicle;
    let rpose = rigid.equilibrium.pose;
    let rrot = rpose.rotation();
    let world = |f: [f64; 2]| rrot * Vector3::new(f[0], 0.0, f[1]);
    let thickness = track.thickness_m();
    let mut on_track = vehicle.stations.clone();
    for st in &mut on_track {
        st.wheel.radius_m += thickness;
    }
    let mut sides = Vec::new();
    let mut gear_masses = Vec::new();
    for (k, (side, y)) in [
        (Side::Left, track.centre_y_m),
        (Side::Right, -track.centre_y_m),
    ]
    .into_iter()
    .enumerate()
    {
        let mut index: Vec<usize> = (0..vehicle.stations.len())
            .filter(|&i| vehicle.stations[i].side == side)
            .collect();
        index.sort_by_key(|&i| vehicle.stations[i].index);
        if index.is_empty() {
            return Err(invalid("the vehicle needs road wheels on both sides"));
        }
        let report = &rigid.sides[k];
        let xs: Vec<f64> = index
            .iter()
            .map(|&i| rigid.equilibrium.stations[i].contact_m.x)
            .collect();
        let (x_hi, x_lo) = (
            xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
            xs.iter().cloned().fold(f64::INFINITY, f64::min),
        );
        // The grid: centred on the ground run (shifted by the offset), every shoe whose centre is
        // within a pitch of the end wheels' span, so that each end wheel has a shoe on either side
        // of its centre (the one beyond on its wrap).
        let p = track.pitch_m;
        let mid = 0.5 * (x_hi + x_lo) + options.shoe_offset_m;
        let j_hi = ((x_hi + p - mid) / p).floor() as i64;
        let j_lo = ((x_lo - p - mid) / p).ceil() as i64;
        let grid_index: Vec<i64> = (j_lo..=j_hi).rev().collect();
        let shoe_x_m: Vec<f64> = grid_index.iter().map(|&j| mid + j as f64 * p).collect();
        let n_shoes = shoe_x_m.len();
        let memory = memory.map(|m| {
            grid_index
                .iter()
                .map(|j| {
                    m.sides[k]
                        .get(j)
                        .cloned()
                        .unwrap_or_else(|| vec![0.0; MEMORY_POINTS])
                })
                .collect()
        });
        let tension = 0.5 * (report.ground_run_tension_n[0] + report.ground_run_tension_n[1]);
        let run = GroundRun {
            shoe_weight_n: vec![report.ground_run_weight_n / n_shoes as f64; n_shoes],
            shoe_x_m,
            pad_length_m: track.pad_length_m,
            width_m: track.width_m,
            tension_n: tension.max(0.0),
        };
        let nw = index.len();
        let wheels = index
            .iter()
            .enumerate()
            .map(|(j, &i)| RunWheel {
                radius_m: vehicle.stations[i].wheel.radius_m,
                wrap: if j == 0 {
                    Wrap::TowardsPlusX
                } else if j + 1 == nw {
                    Wrap::TowardsMinusX
                } else {
                    Wrap::None
                },
            })
            .collect();
        let strand_world = index
            .iter()
            .map(|&i| world(rigid.stations[i].strand_force_n))
            .collect();
        let idler = Vector2::new(track.idler.x_m, track.idler.z_m)
            + Vector2::new(report.tensioner_dir[0], report.tensioner_dir[1])
                * report.tensioner_extension_m;
        let at = |x: f64, z: f64| Vector3::new(x, y, z);
        let mut gear = vec![
            (
                world(report.sprocket.force_n),
                at(track.sprocket.x_m, track.sprocket.z_m),
            ),
            (world(report.idler.force_n), at(idler.x, idler.y)),
        ];
        gear_masses.push((
            track.sprocket.mass_kg,
            at(track.sprocket.x_m, track.sprocket.z_m),
        ));
        gear_masses.push((track.idler.mass_kg, at(idler.x, idler.y)));
        for (r, f) in track.return_rollers.iter().zip(&report.rollers) {
            gear.push((world(f.force_n), at(r.x_m, r.z_m)));
            gear_masses.push((r.mass_kg, at(r.x_m, r.z_m)));
        }
        sides.push(SideData {
            side,
            index,
            run,
            grid_index,
            memory,
            wheels,
            strand_world,
            gear,
            couple: rrot * Vector3::new(0.0, report.sprocket_torque_nm, 0.0),
        });
    }
    let problem = Problem {
        shoe_model,
        vehicle,
        on_track,
        soil,
        sides,
        gear_masses,
    };
    let start = remembering.and_then(|r| r.start).unwrap_or(rpose);
    let x0 = Vector3::new(start.clearance_m, start.pitch_rad, start.roll_rad);
    let (x, eval, iterations) = newton(
        x0,
        1e-10,
        "the equilibrium equations on soil are singular",
        |pose| problem.evaluate(pose),
    )?;
    if !eval.residual.iter().all(|r| r.is_finite()) {
        return Err(invalid("the hull's balance is not finite"));
    }
    let pose = pose_of(&x);
    let mut stations = Vec::new();
    let mut out_sides = Vec::new();
    let mut soil_force = 0.0;
    for (d, sol) in problem.sides.iter().zip(&eval.sides) {
        for (j, &i) in d.index.iter().enumerate() {
            let st = &vehicle.stations[i];
            let (beta, push) = sol.wheels[j];
            let s = sol.run.wheel_sinkage_m[j];
            let mut load = station_load_at(&problem.on_track[i], &pose, -s)?;
            load.load_n = push;
            check_station(st, &load)?;
            stations.push(SoilStation {
                side: st.side,
                index: st.index,
                load_n: push + d.strand_world[j].z,
                ground_push_n: push,
                beta_deg: beta.to_degrees(),
                wheel_sinkage_m: s,
                wheel_x_m: sol.run.wheel_x_m[j],
            });
        }
        let f = sol.run.soil_force_n(&d.run);
        soil_force += f;
        out_sides.push(SoilTrackSide {
            side: d.side,
            shoe_x_m: d.run.shoe_x_m.clone(),
            shoe_grid_index: d.grid_index.clone(),
            shoe_sinkage_m: sol.run.shoe_sinkage_m.clone(),
            shoe_pressure_pa: sol.run.shoe_pressure_pa.clone(),
            shoe_peak_pressure_pa: sol.run.shoe_peak_pressure_pa.clone(),
            shoe_pitch_rad: sol.run.shoe_pitch_rad.clone(),
            pin_depth_m: sol.run.pin_depth_m.clone(),
            shoe_weight_n: d.run.shoe_weight_n.clone(),
            ground_run_tension_n: d.run.tension_n,
            soil_force_n: f,
        });
    }
    stations.sort_by_key(|s| {
        vehicle
            .stations
            .iter()
            .position(|v| v.side == s.side && v.index == s.index)
    });
    let all_z = || {
        out_sides
            .iter()
            .flat_map(|s| s.shoe_sinkage_m.iter().cloned())
    };
    let loaded: Vec<f64> = all_z().filter(|&z| z > 0.0).collect();
    let mean_sinkage_m = if loaded.is_empty() {
        0.0
    } else {
        loaded.iter().sum::<f64>() / loaded.len() as f64
    };
    let max_sinkage_m = all_z().fold(f64::NEG_INFINITY, f64::max);
    let max_pressure_pa = out_sides
        .iter()
        .flat_map(|s| s.shoe_pressure_pa.iter().cloned())
        .fold(0.0, f64::max);
    let max_peak_pressure_pa = out_sides
        .iter()
        .flat_map(|s| s.shoe_peak_pressure_pa.iter().cloned())
        .fold(0.0, f64::max);
    let track_weight = 2.0 * track.loop_mass_kg() * G;
    Ok(SoilTrackEquilibrium {
        model: match shoe_model {
            ShoeModel::Pitching => MODEL,
            ShoeModel::Level => MODEL_LEVEL,
        },
        shoe_model,
        max_peak_pressure_pa,
        soil: soil.name.clone(),
        ground_run_tension_n: [
            out_sides[0].ground_run_tension_n,
            out_sides[1].ground_run_tension_n,
        ],
        sides: out_sides,
        stations,
        hull: pose,
        hull_sinkage_m: nominal.equilibrium.pose.clearance_m - pose.clearance_m,
        rigid_clearance_m: nominal.equilibrium.pose.clearance_m,
        rigid_pitch_rad: nominal.equilibrium.pose.pitch_rad,
        chain_take_up_m: take_up_m,
        mean_sinkage_m,
        max_sinkage_m,
        max_pressure_pa,
        given_tension_n: options.tension_n,
        soil_force_n: soil_force,
        weight_n: eval.weight + track_weight,
        residual: [eval.residual[0], eval.residual[1], eval.residual[2]],
        iterations,
    })
}
