//! Write a recording of the paper scene (no track): settle, then hold parked for `HOLD_S` seconds;
//! with `STOP_STEPS`, stop after that many steps and finish the file as interrupted (what Ctrl-C
//! does). `cargo run -p tracksim-record --example record_paper -- OUT.mcap [HOLD_S [STOP_STEPS]]`
//! (used for the docs' pictures and the Python reader check).

use tracksim_record::{Recorder, RecorderOptions};
use tracksim_sim::{SimOptions, Simulation};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out = args.next().ok_or("usage: record_paper OUT.mcap [HOLD_S]")?;
    let hold_s: f64 = args.next().map_or(Ok(0.0), |s| s.parse())?;
    let stop: Option<u64> = args.next().map(|s| s.parse()).transpose()?;
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/paper-7wheel-torsion.toml"
    );
    let mut scene = tracksim_scene::load(path)?;
    scene.track = None;
    // The reference report from settle(), then the same steps replayed while recording.
    let report = Simulation::new(&scene, &SimOptions::default())?.settle(|_, _| {})?;
    let mut sim = Simulation::new(&scene, &SimOptions::default())?;
    let friction = sim.ground_friction();
    sim.set_ground_friction(0.0);
    let mut rec = Recorder::create(&out, &scene, RecorderOptions::from_scene(&scene))?;
    rec.record(&sim)?;
    if let Some(stop) = stop {
        for _ in 0..stop {
            sim.step()?;
            rec.record(&sim)?;
        }
        let path = rec.finish_interrupted(&serde_json::Value::Null)?;
        eprintln!("{}: interrupted after {stop} steps", path.display());
        return Ok(());
    }
    for _ in 0..report.steps {
        sim.step()?;
        rec.record(&sim)?;
    }
    sim.set_ground_friction(friction);
    let n = (hold_s / sim.dt_s()).round() as u64;
    for _ in 0..n {
        sim.step()?;
        rec.record(&sim)?;
    }
    rec.record_now(&sim)?;
    let path = rec.finish(&report)?;
    eprintln!(
        "{}: {} steps settled, {n} held, {} bytes",
        path.display(),
        report.steps,
        std::fs::metadata(&path)?.len()
    );
    Ok(())
}
