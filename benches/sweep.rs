//! Sweep throughput (docs/sweeps.md): the shipped study's statics cases per second on one core
//! (each case's scene text edited, loaded and validated, solved and its JSON made; then the same
//! with the case's file written whole, synced and renamed), and a tracked-settle sweep of the
//! M113 (4 cases) with `--jobs 1` against `--jobs 2`.
//! `cargo bench --bench sweep` (`-- sweep_statics` or `-- sweep_tracked` for one group).

use std::path::PathBuf;
use std::time::Duration;

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use tracksim_cli::sweep::{Plan, SweepArgs, statics_json, sweep};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn statics_cases(c: &mut Criterion) {
    let path = PathBuf::from(format!("{ROOT}/scenes/sweeps/paper-design.sweep.toml"));
    let plan = Plan::load(&path).unwrap_or_else(|e| panic!("{e:#}"));
    let cases = &plan.cases[..100];
    let mut group = c.benchmark_group("sweep_statics");
    group.throughput(Throughput::Elements(cases.len() as u64));
    group.bench_function("paper_design_in_memory", |b| {
        b.iter(|| {
            for case in cases {
                let scene = plan.scene(case).unwrap();
                let json = statics_json(&scene, false).unwrap();
                std::hint::black_box(serde_json::to_vec_pretty(&json).unwrap());
            }
        })
    });
    // The case's parts apart: its scene (edit, load, validate), its statics, its JSON.
    group.bench_function("paper_design_scene_only", |b| {
        b.iter(|| {
            for case in cases {
                std::hint::black_box(plan.scene(case).unwrap());
            }
        })
    });
    let scenes: Vec<_> = cases.iter().map(|case| plan.scene(case).unwrap()).collect();
    group.bench_function("paper_design_statics_only", |b| {
        b.iter(|| {
            for scene in &scenes {
                std::hint::black_box(tracksim_statics::solve(&scene.vehicle).unwrap());
            }
        })
    });
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("cases")).unwrap();
    group.bench_function("paper_design_written", |b| {
        b.iter(|| {
            for case in cases {
                plan.run_case(case, None, dir.path()).unwrap();
            }
        })
    });
    group.finish();
}

fn tracked_cases(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("m113.sweep.toml");
    std::fs::write(
        &file,
        format!(
            "scene = \"{ROOT}/scenes/m113-double-pin.toml\"\nrun = \"tracked_settle\"\n\
             [[vary]]\nkey = \"track.tensioner.preload_n\"\nvalues = [18000.0, 20000.0, 22000.0, 24000.0]\n"
        ),
    )
    .unwrap();
    let mut group = c.benchmark_group("sweep_tracked");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(60));
    group.throughput(Throughput::Elements(4));
    for jobs in [1, 2] {
        group.bench_function(format!("m113_4_cases_jobs_{jobs}"), |b| {
            b.iter_batched(
                || tempfile::tempdir().unwrap(),
                |out| {
                    sweep(SweepArgs {
                        command: None,
                        sweep: Some(file.clone()),
                        out: Some(out.path().to_path_buf()),
                        shard: None,
                        shard_count: None,
                        jobs,
                    })
                    .unwrap();
                    out
                },
                BatchSize::PerIteration,
            )
        });
    }
    group.finish();
}

criterion_group!(benches, statics_cases, tracked_cases);
criterion_main!(benches);
