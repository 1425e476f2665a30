//! Diagnostic: min wall time of a 10 s paper-scene run (no track) over interleaved repeats, per
//! recorder configuration. `cargo run --release -p tracksim-record --example overhead`.

use std::time::Instant;

use tracksim_record::{Recorder, RecorderOptions};
use tracksim_sim::{SimOptions, Simulation};

fn main() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/paper-7wheel-torsion.toml"
    );
    let mut scene = tracksim_scene::load(path).unwrap();
    scene.track = None;
    let dir = std::env::temp_dir().join(format!("tracksim-overhead-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let configs: Vec<(&str, Option<RecorderOptions>)> = vec![
        ("no recording", None),
        (
            "default (3D 50 Hz, series every step, zstd 1)",
            Some(RecorderOptions::from_scene(&scene)),
        ),
        (
            "default, zstd level 3",
            Some(RecorderOptions {
                zstd_level: 3,
                ..RecorderOptions::from_scene(&scene)
            }),
        ),
        (
            "series at 60 Hz",
            Some(RecorderOptions {
                series_rate_hz: Some(60.0),
                ..RecorderOptions::from_scene(&scene)
            }),
        ),
        (
            "series only (3D at 0.01 Hz)",
            Some(RecorderOptions {
                rate_hz: 0.01,
                ..RecorderOptions::from_scene(&scene)
            }),
        ),
    ];
    let t = Instant::now();
    for k in 0..5 {
        let r = Recorder::create(
            dir.join(format!("e{k}.mcap")),
            &scene,
            RecorderOptions::default(),
        )
        .unwrap();
        r.finish(&()).unwrap();
    }
    println!(
        "create + finish of an empty recording: {:.1} ms",
        t.elapsed().as_secs_f64() * 200.0
    );
    let mut best = vec![f64::INFINITY; configs.len()];
    let mut in_record = vec![f64::INFINITY; configs.len()];
    let mut in_finish = vec![f64::INFINITY; configs.len()];
    let mut size = vec![0u64; configs.len()];
    for _ in 0..7 {
        for (i, (_, opts)) in configs.iter().enumerate() {
            let t = Instant::now();
            let mut sim = Simulation::new(&scene, &SimOptions::default()).unwrap();
            let out = dir.join(format!("c{i}.mcap"));
            let mut rec = opts.map(|o| Recorder::create(&out, &scene, o).unwrap());
            let mut acc = 0.0;
            for _ in 0..1200 {
                sim.step().unwrap();
                if let Some(r) = rec.as_mut() {
                    let t = Instant::now();
                    r.record(&sim).unwrap();
                    acc += t.elapsed().as_secs_f64();
                }
            }
            in_record[i] = in_record[i].min(acc);
            if let Some(r) = rec {
                let t = Instant::now();
                size[i] = std::fs::metadata(r.finish(&()).unwrap()).unwrap().len();
                in_finish[i] = in_finish[i].min(t.elapsed().as_secs_f64());
            }
            best[i] = best[i].min(t.elapsed().as_secs_f64());
        }
    }
    for (i, (name, _)) in configs.iter().enumerate() {
        println!(
            "{name:40} {:7.1} ms  {:+6.1} %  {:6.2} MB  in record {:5.1} ms  in finish {:5.1} ms",
            best[i] * 1e3,
            (best[i] / best[0] - 1.0) * 100.0,
            size[i] as f64 / 1e6,
            in_record[i] * 1e3,
            if in_finish[i].is_finite() {
                in_finish[i] * 1e3
            } else {
                0.0
            }
        );
    }
    let sim = Simulation::new(&scene, &SimOptions::default()).unwrap();
    pieces(&sim);
    let _ = std::fs::remove_dir_all(&dir);
}

#[allow(dead_code)]
fn pieces(sim: &Simulation) {
    use tracksim_record::messages::{GroundMsg, HullMsg, StationsMsg};
    let n = 2000;
    let t = Instant::now();
    for _ in 0..n {
        std::hint::black_box(StationsMsg::from_sim(sim));
    }
    let build = t.elapsed().as_secs_f64() / n as f64;
    let m = StationsMsg::from_sim(sim);
    let t = Instant::now();
    let mut buf = Vec::new();
    for _ in 0..n {
        buf.clear();
        serde_json::to_writer(&mut buf, &m).unwrap();
    }
    let ser = t.elapsed().as_secs_f64() / n as f64;
    let t = Instant::now();
    for _ in 0..n {
        std::hint::black_box((HullMsg::from_sim(sim), GroundMsg::from_sim(sim)));
    }
    let hg = t.elapsed().as_secs_f64() / n as f64;
    println!(
        "per sample: stations build {:.1} µs, stations JSON {:.1} µs ({} B), hull+ground build {:.1} µs",
        build * 1e6,
        ser * 1e6,
        buf.len(),
        hg * 1e6
    );
}
