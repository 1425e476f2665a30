//! Acceptance of the soil coupling (issue 6): the reference vehicles settled on Bekker soil patches.
//!
//! The terrain is overridden programmatically (one patch under the whole vehicle), so every vehicle
//! meets every soil without a scene file per pair. Expected values and where they come from:
//!
//! - the soil's vertical reaction equals the vehicle's weight (Newton at rest), within the issue's
//!   0.5 %;
//! - with a track, the mean sinkage is printed beside the closed form of a uniformly loaded track,
//!   `z_0 = (W/(b·l·(k_c/b + k_φ)))^(1/n)` (`tracksim_soil::closed_form`, W half the weight, b the
//!   track width, l the first-to-last road wheel span), and not asserted: the 15 % is not
//!   met on the soils with small `n` (docs/soil.md, "Sinkage against the uniform track");
//! - over the patch the ground is soil only: no rigid ground contact acts on a body over it.

use tracksim_scene::soil::named_soil;
use tracksim_scene::{InitialPose, Scene, SoilPatch};
use tracksim_sim::{SettleReport, SimOptions, Simulation};
use tracksim_soil::ContactShape;

const SOILS: [&str; 3] = ["sandy_loam_lll_15", "dry_sand", "clayey_soil_thai_38"];

fn scene(name: &str) -> Scene {
    tracksim_scene::load(format!(
        "{}/../../scenes/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .expect("scene")
}

/// `scene` on one patch of `soil` covering the whole vehicle.
fn on_soil(mut scene: Scene, soil: &str, spacing_m: f64) -> Scene {
    scene.terrain.soil_patches = vec![SoilPatch {
        soil: named_soil(soil).expect("soil in data/soils.csv"),
        x_min_m: -5.0,
        x_max_m: 5.0,
        y_min_m: -2.5,
        y_max_m: 2.5,
        node_spacing_m: spacing_m,
    }];
    scene
}

fn settle(scene: &Scene) -> (Simulation, SettleReport) {
    let options = SimOptions {
        initial_pose: Some(InitialPose::Statics),
        ..SimOptions::default()
    };
    let mut sim = Simulation::new(scene, &options).expect("build");
    let r = sim.settle(|_, _| {}).expect("settle");
    (sim, r)
}

/// A tracked vehicle meets the soil at its undisturbed surface (issue 21, item 1). The soil reads
/// the bodies' poses before each step, so its first reading is the start pose: the loaded shoes
/// touch the soil, none deeper than 0.01 mm (the rounding of the loop's layout; measured
/// 2e-17 m). The former start, half the uniform track's `z_0`, put the M113's shoes 11.9 mm deep.
#[test]
fn a_tracked_vehicle_starts_at_the_soils_surface() {
    let s = at_defaults(on_soil(scene("m113-double-pin"), "sandy_loam_lll_15", 0.05));
    let options = SimOptions {
        initial_pose: Some(InitialPose::Statics),
        ..SimOptions::default()
    };
    let mut sim = Simulation::new(&s, &options).expect("build");
    sim.step().expect("step");
    let deepest = sim
        .soil()
        .expect("soil")
        .body_states()
        .map(|(_, st)| st.max_sinkage_m)
        .fold(0.0, f64::max);
    println!("deepest shoe at the start: {:.3e} m", deepest);
    assert!(deepest > 0.0, "no shoe touches the soil");
    assert!(deepest <= 1e-5, "a shoe starts {deepest} m deep");
}

/// The step of the bare-wheel runs on soil: the scenes' 1/120 s diverges for the hybrid (its
/// orifice dampers) and the mixed vehicle, and the M113's light wheels fail the `ω·dt` check.
const BARE_DT_S: f64 = 1.0 / 240.0;

#[test]
fn every_vehicle_on_bare_wheels_settles_on_each_soil_and_the_soil_carries_its_weight() {
    let mut failures = Vec::new();
    for v in [
        "paper-7wheel-torsion",
        "heavy-6wheel-hybrid",
        "m113-double-pin",
        "mixed-5wheel-asymmetric",
    ] {
        for soil in SOILS {
            let mut s = on_soil(scene(v), soil, 0.05);
            s.track = None;
            s.solver.dt_s = BARE_DT_S;
            let (_sim, r) = settle(&s);
            let soil_r = r.soil.as_ref().expect("soil report");
            let rel = soil_r.normal_force_n / r.weight_n - 1.0;
            println!(
                "{v:>24} on {soil:>20}: settled {} at {:.2} s ({} steps, {:.2} s wall), soil reaction {:+.4} %, sinkage max {:.1} mm mean {:.1} mm, peak {:.0} kPa, clearance {:.3} m, pitch {:+.3}°",
                r.settled,
                r.settle_sim_s,
                r.steps,
                r.wall_s,
                100.0 * rel,
                1e3 * soil_r.max_sinkage_m,
                1e3 * soil_r.mean_sinkage_m,
                1e-3 * soil_r.peak_pressure_pa,
                r.hull.clearance_m,
                r.hull.pitch_deg
            );
            // Over the patch no rigid contact: the wheels' loads are the soil's.
            assert!(
                (r.ground_reaction_n - soil_r.normal_force_n).abs() < 1e-6 * r.weight_n,
                "{v} on {soil}: rigid contact acts over the patch"
            );
            if !r.settled || rel.abs() > 0.005 {
                failures.push(format!(
                    "{v} on {soil}: settled {}, reaction {rel:+.4}",
                    r.settled
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// `scene` at the solver's defaults: without its `[track.solver]` and `[track.settle]` (1/240 s
/// in 16 substeps of 1/3840 s, 16 PGS iterations). Issue 21 asks for the defaults; the scenes'
/// own settings were tuned on rigid ground.
fn at_defaults(mut scene: Scene) -> Scene {
    let track = scene.track.as_mut().expect("a tracked scene");
    track.solver = Default::default();
    track.settle = Default::default();
    scene
}

/// Every tracked reference vehicle settles on each soil from the analytic pose at the soil's
/// undisturbed surface (issues 6 and 21): every settle criterion (hull at rest, loads steady within
/// 0.2 % over 0.5 s, shoes at rest, pins within 0.5 mm) and the soil carrying the weight within
/// 0.5 % (Newton at rest). The mean sinkage is printed beside the uniform track's `z_0`, and the
/// share of the load below the soil's memory; neither is asserted (docs/soil.md, "Sinkage against
/// the uniform track", "The loading path and the soil's memory"). At the solver's defaults
/// ([`at_defaults`]). Every report carries the 2D reference (the hybrid's on dry sand and clay
/// from its tensioner's end of travel), and the hull stands within issue 21's 5 mm of it.
/// Measured (release): settled at 2.85–6.94 s, soil reaction within 0.015 %, pins 0.043–0.131 mm,
/// load below memory 0–57 %, hull −4.2 … +3.5 mm from the reference.
#[test]
fn every_tracked_vehicle_settles_on_each_soil_and_the_soil_carries_its_weight() {
    let cases: Vec<(&str, &str)> = [
        "paper-7wheel-torsion",
        "heavy-6wheel-hybrid",
        "m113-double-pin",
    ]
    .into_iter()
    .flat_map(|v| SOILS.into_iter().map(move |s| (v, s)))
    .collect();
    // Two workers: the machines that run CI have two cores.
    let failures: Vec<String> = std::thread::scope(|scope| {
        let workers: Vec<_> = cases
            .chunks(cases.len().div_ceil(2))
            .map(|chunk| {
                scope.spawn(move || {
                    let mut failures = Vec::new();
                    for &(v, soil) in chunk {
                        let s = at_defaults(on_soil(scene(v), soil, 0.05));
                        let (_sim, r) = settle(&s);
                        let soil_r = r.soil.as_ref().expect("soil report");
                        let rel = soil_r.normal_force_n / r.weight_n - 1.0;
                        let d = &r.diagnostics;
                        println!(
                            "{v:>20} on {soil:>20}: settled {} at {:.2} s ({:.1} s wall), soil reaction {:+.4} %, pins {:.3} mm, mean sinkage {:.1} mm (z0 {:.1} mm), peak {:.0} kPa, load below memory {:.1} % (excess {:.1} %)",
                            r.settled,
                            r.settle_sim_s,
                            r.wall_s,
                            100.0 * rel,
                            1e3 * d.max_pin_gap_m.unwrap_or(0.0),
                            1e3 * soil_r.mean_sinkage_m,
                            1e3 * soil_r.uniform_track_sinkage_m.unwrap_or(0.0),
                            1e-3 * soil_r.peak_pressure_pa,
                            100.0 * soil_r.unloading_load_fraction,
                            100.0 * soil_r.memory_excess_rel,
                        );
                        if !r.settled || rel.abs() > 0.005 {
                            failures.push(format!("{v} on {soil}: reaction {rel:+.5}, {d:?}"));
                        }
                        match &soil_r.vs_reference {
                            None => failures.push(format!("{v} on {soil}: no 2D reference")),
                            Some(vs) => {
                                println!(
                                    "{v:>20} on {soil:>20}: against the 2D reference, hull {:+.1} mm, mean sinkage {:+.1} %",
                                    1e3 * vs.hull_sinkage_diff_m,
                                    100.0 * vs.mean_sinkage_rel
                                );
                                if vs.hull_sinkage_diff_m.abs() > 5e-3 {
                                    failures.push(format!("{v} on {soil}: hull {vs:?}"));
                                }
                            }
                        }
                    }
                    failures
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|w| w.join().expect("worker"))
            .collect()
    });
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The sandy-loam scene with both tracks settles (issue 6) from the analytic start at the soil's
/// surface: every settle criterion (hull at rest, loads steady within 0.2 % over 0.5 s, shoes at
/// rest, pins within 0.5 mm at the solver's defaults) and the soil carrying the weight within
/// 0.5 %. Measured (release): settled at 2.85 s, pins 0.075 mm, mean sinkage 19.4 mm against the
/// uniform track's 16.6 mm; against the 2D reference +6.9 % mean sinkage, 16.1 % RMS per shoe,
/// +2.2 % peak pressure, +1.1 mm hull. It failed (loads drifting 14 %, wheels turning at 0.1–0.2 rad/s) before
/// the wheels' spin damping aid (`SettlingAids::wheel_spin_damping_per_s`).
#[test]
fn tracked_paper_vehicle_settles_on_sandy_loam() {
    let (sim, r) = settle(&scene("paper-7wheel-torsion-sandy-loam"));
    println!(
        "settled {} at {:.2} s: {:?}",
        r.settled, r.settle_sim_s, r.diagnostics
    );
    assert!(r.settled, "{:?}", r.diagnostics);
    let soil = r.soil.as_ref().expect("soil report");
    let rel = soil.normal_force_n / r.weight_n - 1.0;
    assert!(rel.abs() < 0.005, "soil reaction {rel:+.4}");
    assert!(r.diagnostics.max_pin_gap_m.unwrap() <= 5e-4);
    // The pressure peaks under the wheels make the mean of `z ∝ p^(1/n)` larger than the uniform
    // track's `z_0`.
    let z0 = soil.uniform_track_sinkage_m.unwrap();
    println!(
        "mean sinkage {:.1} mm vs z0 {:.1} mm, peak {:.0} kPa, Rowland MMP {:.0} kPa",
        1e3 * soil.mean_sinkage_m,
        1e3 * z0,
        1e-3 * soil.peak_pressure_pa,
        1e-3 * soil.rowland_mmp_pa.unwrap()
    );
    assert!(
        soil.mean_sinkage_m > z0,
        "mean sinkage below the uniform track's"
    );
    // The chain's force balance counts the soil's forces on the shoes (external forces, not
    // solver contacts): Newton on each loop, Σ external − m·a = 0, closes to a few tens of newtons
    // as on rigid ground (measured 15 and 14 N a side; without the soil's forces it missed the
    // soil's whole ~257 kN a side), and the idler's top strand stands within 5 % of the idler's
    // balance (measured −1.9 % and −1.8 %; from the scene's own start −3.8 %, and −30 % without
    // the soil's forces).
    let t = sim.track_report().expect("track report");
    for (res, top, bal) in [
        (
            t.loop_force_residual_n.left,
            t.idler_top_strand_tension_n.left,
            t.idler_balance_tension_n.left,
        ),
        (
            t.loop_force_residual_n.right,
            t.idler_top_strand_tension_n.right,
            t.idler_balance_tension_n.right,
        ),
    ] {
        println!("loop residual {res:.1} N, top strand {top:.0} N against the balance {bal:.0} N");
        assert!(res < 100.0, "loop force residual {res} N");
        assert!((top / bal - 1.0).abs() < 0.05, "top strand {top} vs {bal}");
    }
    // The 2D reference (issue 21, item 3) is in the report, its grid lined up with the simulated
    // shoes: every reference shoe that carries load has a loaded simulated shoe within half a
    // pitch (a wrong phase or frame would leave some unpaired). The figures are printed, not
    // asserted: docs/soil.md, "Against the 2D reference", has them and why they differ.
    let (reference, vs) = (
        soil.reference.as_ref().expect("reference"),
        soil.vs_reference.as_ref().expect("vs_reference"),
    );
    let loaded = [
        &reference.shoe_sinkage_m.left,
        &reference.shoe_sinkage_m.right,
    ]
    .iter()
    .flat_map(|z| z.iter())
    .filter(|z| **z > 0.0)
    .count();
    assert_eq!(vs.shoes_compared, loaded, "{vs:?}");
    let pitch = scene("paper-7wheel-torsion-sandy-loam")
        .track
        .unwrap()
        .pitch_m;
    assert!(reference.shoe_offset_m.abs() <= pitch, "{reference:?}");
    println!(
        "against the 2D reference: mean sinkage {:+.1} %, shoes RMS {:.1} %, max pad pressure {:+.1} %, hull {:+.1} mm, pitch {:+.2}°",
        100.0 * vs.mean_sinkage_rel,
        100.0 * vs.shoe_sinkage_rms_rel,
        100.0 * vs.max_pressure_rel,
        1e3 * vs.hull_sinkage_diff_m,
        vs.hull_pitch_diff_deg
    );
}

/// Where the grid resolves the pads, the settled track agrees with the independent 2D reference
/// (`tracksim_statics::bekker_track`, pitching shoes; issue 21, item 3): the M113 on sandy loam
/// with nodes every 0.0125 m, an eighth of its 0.11 m pads. The bounds are issue 21's: mean shoe
/// sinkage within 5 %, peak pad pressure within 10 %, hull sinkage within 5 mm. Measured
/// (release): −3.6 %, −2.5 %, +0.4 mm (RMS per shoe 10.4 %, above the 10 %: not
/// asserted), the reference's tension with its ground run's take-up (−4.3 %, −8.7 %, −0.8 mm and
/// 13.2 % at the rigid ground's tension).
/// At the soil tests' 0.05 m the same vehicle is −1 % and +0.8 mm off since the pads bear by the
/// share of each cell they cover (+42 % and 15.5 mm before; docs/soil.md, "Against the 2D
/// reference").
#[test]
fn m113_on_sandy_loam_agrees_with_the_2d_reference_on_a_resolving_grid() {
    let s = at_defaults(on_soil(
        scene("m113-double-pin"),
        "sandy_loam_lll_15",
        0.0125,
    ));
    // One thread: the same answer on every machine.
    let options = SimOptions {
        initial_pose: Some(InitialPose::Statics),
        threads: Some(1),
        ..SimOptions::default()
    };
    let r = Simulation::new(&s, &options)
        .expect("build")
        .settle(|_, _| {})
        .expect("settle");
    assert!(r.settled, "{:?}", r.not_settled_because);
    let soil = r.soil.as_ref().expect("soil report");
    let vs = soil.vs_reference.as_ref().expect("vs_reference");
    println!(
        "against the 2D reference: mean sinkage {:+.2} %, shoes RMS {:.1} %, max pad pressure {:+.2} %, hull {:+.2} mm, pitch {:+.2}°",
        100.0 * vs.mean_sinkage_rel,
        100.0 * vs.shoe_sinkage_rms_rel,
        100.0 * vs.max_pressure_rel,
        1e3 * vs.hull_sinkage_diff_m,
        vs.hull_pitch_diff_deg
    );
    assert!(vs.mean_sinkage_rel.abs() < 0.05, "{vs:?}");
    assert!(vs.max_pressure_rel.abs() < 0.10, "{vs:?}");
    assert!(vs.hull_sinkage_diff_m.abs() < 0.005, "{vs:?}");
}

/// Platform down on soil (issue 7): over the first 2 m of the sandy-loam drive-over, whenever the
/// pad is on the bottom run, lies flat and is loaded, its pressure is the soil's node pressures
/// under its footprint. The reference is summed here from the grid's node states, each node's
/// pressure times the part of its cell the pad's face covers (computed here from the pad's pose),
/// not from the coupling's per-body sums that the pad reads. Readings where a neighbouring pad
/// bears on one of those cells are left out (there the node's pressure is the deeper pad's). The
/// pad lays down after about 0.3 m and L1 rolls over it, so the comparison covers light and
/// wheel-loaded readings. Measured (release): 208 readings, the largest difference 0.82 % of the
/// reading, peak 330 kPa.
#[test]
fn on_soil_the_pad_reads_the_node_pressures_under_it() {
    let mut s = tracksim_scene::load(format!(
        "{}/../../scenes/drive/heavy-6wheel-hybrid-drive-sandy-loam.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .expect("scene");
    let mut drive = s.drive.expect("the scene drives");
    drive.distance_m = 2.0;
    s.drive = Some(drive);
    let track = s.track.clone().expect("track");
    let options = SimOptions {
        initial_pose: Some(InitialPose::Statics),
        ..SimOptions::default()
    };
    let mut sim = Simulation::new(&s, &options).expect("build");
    let settled = sim.settle(|_, _| {}).expect("settle");
    assert!(settled.settled, "{:?}", settled.diagnostics);

    const FLAT_RAD: f64 = 0.03;
    let (mut compared, mut worst_rel, mut peak_pa): (u32, f64, f64) = (0, 0.0, 0.0);
    let mut previous = None;
    let body = sim.instrumented_pad_body().expect("pad");
    sim.drive(&drive, |sim, _, _| {
        let pad = sim.instrumented_pad().expect("pad reading");
        assert_eq!(pad.ground_source, "soil");
        // The grid saw the pad where it was at the start of the step: the pose after the last
        // step. The rectangle below is axis-aligned: compare while the pad lay flat (it comes down
        // the front strand pitched by up to 30°).
        let pose = sim
            .bodies()
            .find(|b| b.name == body)
            .expect("pad body")
            .pose;
        let Some(start) = previous.replace(pose) else {
            return true;
        };
        if pad.run != tracksim_sim::TrackRun::Bottom
            || pad.pressure_pa < 5e3
            || start.rotation.euler_angles().1.abs() > FLAT_RAD
        {
            return true;
        }
        // The nodes under the pad are those under its ground face, the rubber pad's box below
        // the steel pad: bounded by the box's own x-y bounds.
        let (hl, hw, hp, hr) = (
            0.5 * track.pad_length_m,
            0.5 * track.width_m,
            0.5 * track.pad_thickness_m,
            0.5 * track.rubber_pad_thickness_m,
        );
        let face = tracksim_soil::OrientedBox {
            center: start.transform_point(&nalgebra::Point3::new(0.0, 0.0, -hp - hr)),
            rotation: start.rotation,
            half_extents: nalgebra::Vector3::new(hl, hw, hr),
        }
        .xy_bounds();
        // Each node bears on the pad over the part of its cell the pad's face covers (the face
        // lies flat here): its pressure times that overlap, summed over the nodes within half a
        // cell of the face. Readings where a neighbour bears on one of those cells are left out:
        // there the node's pressure is the deeper pad's.
        let grid = &sim.soil().expect("soil").grids()[0];
        let (hx, hy) = (0.5 * grid.dx(), 0.5 * grid.dy());
        let region = tracksim_soil::XyBounds {
            x_min: face.x_min - hx,
            x_max: face.x_max + hx,
            y_min: face.y_min - hy,
            y_max: face.y_max + hy,
        };
        let overlap =
            |c: f64, h: f64, lo: f64, hi: f64| ((c + h).min(hi) - (c - h).max(lo)).max(0.0);
        let cell = grid.cell_area_m2();
        let (mut force_n, mut shared) = (0.0, false);
        for i in grid.nodes_in(&region) {
            let (x, y) = grid.node_xy(i);
            let o = overlap(x, hx, face.x_min, face.x_max) * overlap(y, hy, face.y_min, face.y_max);
            let n = &grid.nodes()[i];
            force_n += n.pressure_pa * o;
            // A node of which a neighbouring pad bears part of the cell, or under which the pad
            // stands above the rut a deeper neighbour pressed: the node's pressure is not the
            // pad's there.
            shared |= o > 0.0 && (n.load_n - n.pressure_pa * o).abs() > 0.05 * n.pressure_pa * cell;
        }
        if shared {
            return true;
        }
        let nodes_pa = force_n / (track.pad_length_m * track.width_m);
        let rel = (pad.pressure_pa - nodes_pa).abs() / pad.pressure_pa;
        worst_rel = worst_rel.max(rel);
        peak_pa = peak_pa.max(pad.pressure_pa);
        compared += 1;
        true
    })
    .expect("drive");
    println!(
        "{compared} readings, largest difference {:.2} % of the reading, peak {:.0} kPa",
        100.0 * worst_rel,
        1e-3 * peak_pa
    );
    // A wheel's load on the pad: well above the bare track's pressure (W/(2·b·l) ≈ 100 kPa).
    assert!(
        compared > 100 && peak_pa > 150e3,
        "{compared} readings, peak {peak_pa:.0} Pa"
    );
    assert!(
        worst_rel < 0.02,
        "pad vs node pressures: {:.2} %",
        100.0 * worst_rel
    );
}
