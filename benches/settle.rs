//! Wall time to settle each reference scene without its track, and each tracked one with both
//! tracks on 1 and 2 threads, from the scene's own start pose (without the track a drop, but the
//! paper vehicle's analytic pose; with it the paper vehicle's drop, the hybrid's and the M113's
//! analytic pose): build the world, step until settled.
//! `cargo bench --bench settle`.

use criterion::{Criterion, criterion_group, criterion_main};
use tracksim_sim::{SimOptions, Simulation};

const SCENES: &[&str] = &[
    "paper-7wheel-torsion",
    "heavy-6wheel-hybrid",
    "m113-double-pin",
    "mixed-5wheel-asymmetric",
];

/// Settle once, check that it settles and print its start, bodies and steps, so that the README can
/// quote them beside the time.
fn report_once(what: &str, scene: &tracksim_scene::Scene) {
    let report = Simulation::new(scene, &SimOptions::default())
        .and_then(|mut s| s.settle(|_, _| {}))
        .unwrap_or_else(|e| panic!("{what}: {e}"));
    assert!(report.settled, "{what} settles");
    eprintln!(
        "{what}: from the {} pose, {} bodies, {} steps, {:.3} s simulated",
        report.initial_pose, report.bodies, report.steps, report.settle_sim_s
    );
}

fn settle(c: &mut Criterion) {
    let mut group = c.benchmark_group("settle_no_track");
    group.sample_size(20);
    for name in SCENES {
        let path = format!("{}/scenes/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        let mut scene = tracksim_scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        scene.track = None;
        report_once(name, &scene);
        group.bench_function(*name, |b| {
            b.iter(|| {
                let mut sim = Simulation::new(&scene, &SimOptions::default()).unwrap();
                sim.settle(|_, _| {}).unwrap()
            })
        });
    }
    group.finish();
}

/// The reference scenes with a track.
const TRACKED_SCENES: &[&str] = &[
    "paper-7wheel-torsion",
    "heavy-6wheel-hybrid",
    "m113-double-pin",
];

fn settle_with_track(c: &mut Criterion) {
    let mut group = c.benchmark_group("settle_track");
    // A tracked settle takes seconds: few samples.
    group.sample_size(10);
    for name in TRACKED_SCENES {
        let path = format!("{}/scenes/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        let scene = tracksim_scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        assert!(scene.track.is_some(), "{name} has its tracks");
        report_once(&format!("{name} with tracks"), &scene);
        for threads in [1, 2] {
            let options = SimOptions {
                threads: Some(threads),
                ..SimOptions::default()
            };
            group.bench_function(format!("{name}/{threads}-threads"), |b| {
                b.iter(|| {
                    let mut sim = Simulation::new(&scene, &options).unwrap();
                    sim.settle(|_, _| {}).unwrap()
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, settle, settle_with_track);
criterion_main!(benches);
