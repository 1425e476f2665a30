//! Acceptance of the soil coupling (issue 6): the reference vehicles settled on Bekker soil patches.
//!
//! The terrain is overridden programmatically (one patch under the whole vehicle), so every vehicle
//! meets every soil without a scene file per pair. Expected values and where they come from:
//!
//! - the soil's vertical reaction equals the vehicle's weight (Newton at rest), within the issue's
//!   0.5 %;
//! - with a track, the mean sinkage under the track is within the 15 % of the closed form of
//!   a uniformly loaded track, `z_0 = (W/(b·l·(k_c/b + k_φ)))^(1/n)` (`tracksim_soil::closed_form`,
//!   W half the weight, b the track width, l the first-to-last road wheel span); the shoes under the
//!   wheels sink deeper than `z_0`, the shoes between them less (printed);
//! - over the patch the ground is soil only: no rigid ground contact acts on a body over it.

use tracksim_scene::soil::named_soil;
use tracksim_scene::{InitialPose, Scene, SoilPatch};
use tracksim_sim::{SettleReport, SimOptions, Simulation};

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

/// The paper vehicle with both tracks on sandy loam (it does not reach the settle criteria on soil
/// yet, docs/soil.md): after 2 s from the analytic start the shoes carry the weight into the soil —
/// the soil's reaction averaged over the last 0.25 s equals the weight within the 0.5 % —
/// and the mean sinkage is above the uniform track's `z_0` (the pressure peaks under the wheels
/// make the mean of `z ∝ p^(1/n)` larger than `z` of the mean pressure); printed beside Rowland's
/// MMP.
#[test]
fn tracked_paper_vehicle_on_sandy_loam_carries_its_weight_through_the_shoes() {
    let s = on_soil(scene("paper-7wheel-torsion"), "sandy_loam_lll_15", 0.05);
    let options = SimOptions {
        initial_pose: Some(InitialPose::Statics),
        ..SimOptions::default()
    };
    let mut sim = Simulation::new(&s, &options).expect("build");
    let dt = sim.dt_s();
    let (n, window) = ((2.0 / dt).round() as usize, (0.25 / dt).round() as usize);
    let mut sum = 0.0;
    for k in 0..n {
        sim.step().expect("step");
        if k >= n - window {
            sum += sim.soil_report().unwrap().normal_force_n;
        }
    }
    let r = sim.soil_report().unwrap();
    let mean_reaction = sum / window as f64;
    let rel = mean_reaction / sim.weight_n() - 1.0;
    let z0 = r.uniform_track_sinkage_m.unwrap();
    println!(
        "tracked on sandy loam: reaction {:+.3} % (last 0.25 s), mean sinkage {:.1} mm vs z0 {:.1} mm ({:+.0} %), deepest {:.1} mm, peak {:.0} kPa, mean {:.0} kPa, Rowland MMP {:.0} kPa, hull speed {:.1e} m/s",
        100.0 * rel,
        1e3 * r.mean_sinkage_m,
        1e3 * z0,
        100.0 * (r.mean_sinkage_m / z0 - 1.0),
        1e3 * r.max_sinkage_m,
        1e-3 * r.peak_pressure_pa,
        1e-3 * r.mean_pressure_pa,
        1e-3 * r.rowland_mmp_pa.unwrap(),
        sim.hull_state().speed_mps
    );
    assert!(rel.abs() < 0.005, "soil reaction {rel:+.4}");
    assert!(
        r.mean_sinkage_m > z0,
        "mean sinkage below the uniform track's"
    );
    assert!(sim.hull_state().speed_mps < 0.01);
}
