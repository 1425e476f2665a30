//! Wall time of the instrumented pad's drive-over: the 6-station hybrid vehicle
//! (`scenes/drive/heavy-6wheel-hybrid-drive.toml`) driven 10 m at 0.5 km/h (72 s simulated) by its
//! speed-controlled sprockets, from the settled state (the settle is set-up, not timed), reading the
//! pad every step as the recorder does. `cargo bench --bench drive` (about 11 runs of a few minutes
//! each on the 2-core build machine: criterion's minimum of 10 samples plus a warm-up).

use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use tracksim_sim::{SimOptions, Simulation};

fn drive(c: &mut Criterion) {
    let path = format!(
        "{}/scenes/drive/heavy-6wheel-hybrid-drive.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let scene = tracksim_scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let plan = scene.drive.expect("the scene has a [drive]");
    let settled = || {
        let mut sim = Simulation::new(&scene, &SimOptions::default()).unwrap();
        let r = sim.settle(|_, _| {}).unwrap();
        assert!(r.settled, "the hybrid vehicle settles on its track");
        sim
    };
    let mut group = c.benchmark_group("drive_over");
    group.sample_size(10);
    group.warm_up_time(Duration::from_millis(1));
    group.measurement_time(Duration::from_secs(1));
    group.bench_function("heavy-6wheel-hybrid/10m-0.5kmh", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            for _ in 0..iters {
                let mut sim = settled();
                let start = Instant::now();
                let report = sim
                    .drive(&plan, |sim, _, _| {
                        std::hint::black_box(sim.instrumented_pad());
                        true
                    })
                    .unwrap();
                total += start.elapsed();
                eprintln!(
                    "drive: {:.3} m in {:.2} s simulated, {} steps, {:.1} s wall",
                    report.distance_m, report.drive_sim_s, report.steps, report.wall_s
                );
            }
            total
        })
    });
    group.finish();
}

criterion_group!(benches, drive);
criterion_main!(benches);
