//! Wall time to settle each reference scene without its track, from its own start pose (a drop):
//! build the world, step until settled. `cargo bench --bench settle`.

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
            "{name}: {} steps, {:.3} s simulated",
            report.steps, report.settle_sim_s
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

criterion_group!(benches, settle);
criterion_main!(benches);
