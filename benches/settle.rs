//! Wall time to settle each reference scene without its track, and the paper vehicle with both
//! tracks, each from its own start pose (a drop, but the paper vehicle without its track, which
//! starts from the analytic pose): build the world, step until settled.
//! `cargo bench --bench settle`.

use criterion::{Criterion, criterion_group, criterion_main};
use tracksim_sim::{SimOptions, Simulation};

const SCENES: &[&str] = &[
    "paper-7wheel-torsion",
    "heavy-6wheel-hybrid",
    "m113-double-pin",
    "mixed-5wheel-asymmetric",
];

fn settle(c: &mut Criterion) {
    let mut group = c.benchmark_group("settle_no_track");
    group.sample_size(20);
    for name in SCENES {
        let path = format!("{}/scenes/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        let mut scene = tracksim_scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        scene.track = None;
        // Report the steps once, so the README can quote them beside the time.
        let report = Simulation::new(&scene, &SimOptions::default())
            .and_then(|mut s| s.settle(|_, _| {}))
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(report.settled, "{name} settles");
        eprintln!(
            "{name}: from the {} pose, {} steps, {:.3} s simulated",
            report.initial_pose, report.steps, report.settle_sim_s
        );
        group.bench_function(*name, |b| {
            b.iter(|| {
                let mut sim = Simulation::new(&scene, &SimOptions::default()).unwrap();
                sim.settle(|_, _| {}).unwrap()
            })
        });
    }
    group.finish();
}

fn settle_with_track(c: &mut Criterion) {
    let mut group = c.benchmark_group("settle_track");
    // A tracked settle takes seconds: few samples.
    group.sample_size(10);
    let path = format!(
        "{}/scenes/paper-7wheel-torsion.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let scene = tracksim_scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    assert!(scene.track.is_some(), "the paper scene has its tracks");
    let report = Simulation::new(&scene, &SimOptions::default())
        .and_then(|mut s| s.settle(|_, _| {}))
        .unwrap_or_else(|e| panic!("paper with tracks: {e}"));
    assert!(report.settled, "the paper vehicle with its tracks settles");
    eprintln!(
        "paper-7wheel-torsion with tracks: {} bodies, {} steps, {:.3} s simulated",
        report.bodies, report.steps, report.settle_sim_s
    );
    for threads in [1, 2] {
        let options = SimOptions {
            threads: Some(threads),
            ..SimOptions::default()
        };
        group.bench_function(format!("paper-7wheel-torsion/{threads}-threads"), |b| {
            b.iter(|| {
                let mut sim = Simulation::new(&scene, &options).unwrap();
                sim.settle(|_, _| {}).unwrap()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, settle, settle_with_track);
criterion_main!(benches);
