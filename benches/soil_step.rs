//! The cost of a physics step on soil against the same step on rigid ground: the paper vehicle
//! with both tracks (160 shoes, two 80-shoe loops over a 10 × 5 m patch at 5 cm: 20 000 nodes),
//! and on its bare road wheels (14 wheels). Each world is stepped to 0.5 s of simulated time first
//! (the tracked one from its analytic start, the bare one from its settled state), so that the
//! measured steps are those of a vehicle standing in its ruts. `cargo bench --bench soil_step`.

use criterion::{Criterion, criterion_group, criterion_main};
use tracksim_scene::{InitialPose, Scene};
use tracksim_sim::{SimOptions, Simulation};

fn paper() -> Scene {
    let path = format!(
        "{}/scenes/paper-7wheel-torsion.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    tracksim_scene::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// The scene with the shipped sandy-loam variant's soil patch in its terrain, nothing else changed.
fn on_soil(mut scene: Scene) -> Scene {
    let path = format!(
        "{}/scenes/paper-7wheel-torsion-sandy-loam.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let soil = tracksim_scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    scene.terrain.soil_patches = soil.terrain.soil_patches;
    scene
}

fn warm(scene: &Scene) -> Simulation {
    let options = SimOptions {
        initial_pose: Some(InitialPose::Statics),
        ..SimOptions::default()
    };
    let mut sim = Simulation::new(scene, &options).unwrap_or_else(|e| panic!("{e}"));
    let n = (0.5 / sim.dt_s()).round() as usize;
    for _ in 0..n {
        sim.step().unwrap_or_else(|e| panic!("{e}"));
    }
    sim
}

fn step_cost(c: &mut Criterion) {
    let mut group = c.benchmark_group("step");
    group.sample_size(20);
    let mut bare = paper();
    bare.track = None;
    // Over soil the track keeps `[solver]`'s contact prediction distance (rapier's 20 mm, not the
    // paper scene's 5 mm on rigid ground): compare the soil against rigid ground at the same one,
    // so that the ratio is the soil's own cost.
    let mut tracked = paper();
    if let Some(t) = &mut tracked.track {
        t.solver.contact_prediction_distance_m = None;
    }
    for (label, scene) in [
        ("bare_rigid", bare.clone()),
        ("bare_soil", on_soil(bare)),
        ("track_rigid", tracked.clone()),
        ("track_soil", on_soil(tracked)),
    ] {
        // rapier's world is not Clone: the samples step on from where the last one stopped.
        let mut sim = warm(&scene);
        group.bench_function(label, |b| {
            b.iter(|| sim.step().unwrap_or_else(|e| panic!("{label}: {e}")))
        });
    }
    group.finish();
}

criterion_group!(benches, step_cost);
criterion_main!(benches);
