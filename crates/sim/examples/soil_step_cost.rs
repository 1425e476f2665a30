//! The cost of a physics step on soil against rigid ground: the paper vehicle of
//! `benches/soil_step.rs`, bare or tracked, stepped 0.5 s from its analytic start, then `STEPS`
//! steps (default 200), whose wall time per step it prints; run it in turn with the other cases
//! (`rigid` or `soil`, `bare` or `track`) to compare on a shared machine. Instructions per step,
//! noise-free: the difference of callgrind's totals with `STEPS=200` and `STEPS=0`, over 200
//! (rapier steps on its worker threads, so callgrind's `--toggle-collect` on this thread misses
//! most of it): `STEPS=200 valgrind --tool=callgrind target/release/examples/soil_step_cost soil bare`.

use tracksim_scene::InitialPose;
use tracksim_sim::{SimOptions, Simulation};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let ground = args.get(1).map_or("soil", String::as_str);
    let kind = args.get(2).map_or("bare", String::as_str);
    let steps: usize = std::env::var("STEPS").map_or(200, |v| v.parse().expect("STEPS"));
    let mut scene = tracksim_scene::load("scenes/paper-7wheel-torsion.toml").unwrap();
    match kind {
        "bare" => scene.track = None,
        // As the bench: over soil the track keeps [solver]'s prediction distance, so compare at it.
        _ => {
            if let Some(t) = &mut scene.track {
                t.solver.contact_prediction_distance_m = None;
            }
        }
    }
    if ground == "soil" {
        // The shipped sandy-loam variant's patch, as the bench takes it.
        let soil = tracksim_scene::load("scenes/paper-7wheel-torsion-sandy-loam.toml").unwrap();
        scene.terrain.soil_patches = soil.terrain.soil_patches;
    }
    let options = SimOptions {
        initial_pose: Some(InitialPose::Statics),
        threads: Some(1),
        ..SimOptions::default()
    };
    let mut sim = Simulation::new(&scene, &options).unwrap_or_else(|e| panic!("{e}"));
    let warm = (0.5 / sim.dt_s()).round() as usize;
    for _ in 0..warm {
        sim.step().unwrap_or_else(|e| panic!("{e}"));
    }
    let t0 = std::time::Instant::now();
    for _ in 0..steps {
        sim.step().unwrap_or_else(|e| panic!("{e}"));
    }
    let us = 1e6 * t0.elapsed().as_secs_f64() / steps.max(1) as f64;
    let reuses: u64 = sim
        .soil()
        .map_or(0, |s| s.grids().iter().map(|g| g.patch_reuses()).sum());
    println!(
        "{ground} {kind}: {steps} steps after {warm}: {us:.1} µs per step; patches reused in {reuses} steps"
    );
}
