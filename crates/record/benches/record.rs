//! Cost of recording: a 10 s run of the paper scene (no track; drop start, then parked) stepped
//! with and without a recorder (3D at the scene's 50 Hz, series at every 120 Hz step), and the size
//! of the 10 s recording. `cargo bench -p tracksim-record --bench record`.

use std::time::Instant;

use criterion::{Criterion, criterion_group, criterion_main};
use tracksim_record::{Recorder, RecorderOptions};
use tracksim_scene::Scene;
use tracksim_sim::{SimOptions, Simulation};

const RUN_S: f64 = 10.0;

fn scene() -> Scene {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/paper-7wheel-torsion.toml"
    );
    let mut scene = tracksim_scene::load(path).unwrap_or_else(|e| panic!("{e}"));
    scene.track = None;
    scene
}

fn run(scene: &Scene, out: Option<&std::path::Path>) -> u64 {
    let mut sim = Simulation::new(scene, &SimOptions::default()).unwrap();
    let steps = (RUN_S / sim.dt_s()).round() as u64;
    let mut rec =
        out.map(|p| Recorder::create(p, scene, RecorderOptions::from_scene(scene)).unwrap());
    if let Some(r) = rec.as_mut() {
        r.record(&sim).unwrap();
    }
    for _ in 0..steps {
        sim.step().unwrap();
        if let Some(r) = rec.as_mut() {
            r.record(&sim).unwrap();
        }
    }
    match rec {
        Some(r) => std::fs::metadata(r.finish(&sim.sensors()).unwrap())
            .unwrap()
            .len(),
        None => 0,
    }
}

fn record(c: &mut Criterion) {
    let scene = scene();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bench.mcap");
    let t = Instant::now();
    let bytes = run(&scene, Some(&path));
    eprintln!(
        "10 s recording of {}: {bytes} bytes ({:.2} MB), written in {:.3} s wall",
        scene.name,
        bytes as f64 / 1e6,
        t.elapsed().as_secs_f64()
    );
    let mut group = c.benchmark_group("paper_10s_no_track");
    group.sample_size(10);
    group.bench_function("without_recording", |b| b.iter(|| run(&scene, None)));
    group.bench_function("with_recording", |b| b.iter(|| run(&scene, Some(&path))));
    group.finish();
}

criterion_group!(benches, record);
criterion_main!(benches);
