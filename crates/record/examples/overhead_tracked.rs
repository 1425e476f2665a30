//! Recording overhead on the tracked settle: the paper vehicle on its tracks (drop start), a fixed
//! number of steps, stepped without and with a recorder (the command line's options: 3D and track
//! at the scene's rate, series at every step), interleaved in pairs so that the machine's drift
//! hits both alike. Prints each pair, the medians, the median of the pairs' ratios, the file size
//! and the time spent inside `record` on the stepping thread.
//!
//! `cargo run --release -p tracksim-record --example overhead_tracked -- [PAIRS] [STEPS]`
//! (defaults 7 pairs of 360 steps: 1.5 s simulated at 1/240 s).

use std::time::Instant;

use tracksim_record::{Recorder, RecorderOptions};
use tracksim_sim::{SimOptions, Simulation};

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let pairs: usize = args.next().map_or(7, |a| a.parse().expect("PAIRS"));
    let steps: usize = args.next().map_or(360, |a| a.parse().expect("STEPS"));
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/paper-7wheel-torsion.toml"
    );
    let scene = tracksim_scene::load(path).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tracked.mcap");
    let run = |record: bool| -> (f64, f64, u64) {
        let t = Instant::now();
        let mut sim = Simulation::new(&scene, &SimOptions::default()).unwrap();
        let mut rec = record
            .then(|| Recorder::create(&out, &scene, RecorderOptions::from_scene(&scene)).unwrap());
        let mut inside = 0.0;
        if let Some(r) = rec.as_mut() {
            r.record(&sim).unwrap();
        }
        for _ in 0..steps {
            sim.step().unwrap();
            if let Some(r) = rec.as_mut() {
                let t = Instant::now();
                r.record(&sim).unwrap();
                inside += t.elapsed().as_secs_f64();
            }
        }
        let size = rec.map_or(0, |r| {
            std::fs::metadata(r.finish(&()).unwrap()).unwrap().len()
        });
        (t.elapsed().as_secs_f64(), inside, size)
    };
    let (mut without, mut with, mut ratios, mut inside) = (vec![], vec![], vec![], vec![]);
    let mut size = 0;
    for k in 0..pairs {
        // Alternate which goes first, so neither always runs on a warmer machine.
        let (a, b) = if k % 2 == 0 {
            let a = run(false);
            (a, run(true))
        } else {
            let b = run(true);
            (run(false), b)
        };
        println!(
            "pair {k}: without {:.3} s, with {:.3} s ({:+.1} %), in record {:.1} ms",
            a.0,
            b.0,
            (b.0 / a.0 - 1.0) * 100.0,
            b.1 * 1e3
        );
        without.push(a.0);
        with.push(b.0);
        ratios.push(b.0 / a.0);
        inside.push(b.1);
        size = b.2;
    }
    let (mw, mr) = (median(&mut without), median(&mut with));
    println!(
        "{steps} steps, {pairs} pairs: median without {mw:.3} s, with {mr:.3} s; median of the \
         pair ratios {:+.1} %; in record (median) {:.1} ms = {:.1} % of the run; file {:.2} MB",
        (median(&mut ratios) - 1.0) * 100.0,
        median(&mut inside) * 1e3,
        median(&mut inside) / mr * 100.0,
        size as f64 / 1e6
    );
}
