//! Settle a scene with its track, then drive it and print the instrumented pad's readings.
//! `cargo run --release -p tracksim-sim --example drive_probe -- SCENE [SPEED_KMH] [DISTANCE_M] [SIDE] [SHOE] [EVERY]`
use tracksim_scene::{Drive, InstrumentedPad, Side};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let a: Vec<String> = std::env::args().collect();
    let mut scene = tracksim_scene::load(&a[1])?;
    let speed: f64 = a.get(2).map_or(Ok(0.5), |s| s.parse())?;
    let dist: f64 = a.get(3).map_or(Ok(1.0), |s| s.parse())?;
    let side = if a.get(4).is_some_and(|s| s == "right") {
        Side::Right
    } else {
        Side::Left
    };
    let shoe: u32 = a.get(5).map_or(Ok(1), |s| s.parse())?;
    let every: u64 = a.get(6).map_or(Ok(12), |s| s.parse())?;
    if let Some(t) = scene.track.as_mut()
        && t.instrumented_pad.is_none()
    {
        t.instrumented_pad = Some(InstrumentedPad { side, shoe });
    }
    let mut sim = tracksim_sim::Simulation::new(&scene, &Default::default())?;
    let w = std::time::Instant::now();
    let r = sim.settle(|_, _| {})?;
    eprintln!(
        "settled {} at {:.2} s ({:.1} s wall)",
        r.settled,
        r.settle_sim_s,
        w.elapsed().as_secs_f64()
    );
    for s in &r.stations {
        eprint!("{} {:.0}  ", s.label, s.load_n);
    }
    eprintln!();
    if let Some(t) = &r.track {
        let tl = &t.tension_n.left;
        eprintln!(
            "tension pins: {:?}",
            tl.iter().step_by(8).map(|v| v.round()).collect::<Vec<_>>()
        );
        eprintln!(
            "shoe ground: {:?}",
            t.shoe_ground_force_n
                .left
                .iter()
                .map(|v| v.round())
                .collect::<Vec<_>>()
        );
    }
    let p = sim.instrumented_pad().unwrap();
    eprintln!("pad at start: {p:?}");
    let drive = Drive {
        speed_mps: speed / 3.6,
        distance_m: dist,
        ramp_s: 1.0,
        max_sprocket_torque_nm: None,
    };
    let mut n = 0u64;
    let w = std::time::Instant::now();
    let rep = sim.drive(&drive, |sim, _d, _f| {
        n += 1;
        if n.is_multiple_of(every) {
            let p = sim.instrumented_pad().unwrap();
            let h = sim.hull_state();
            println!("{:.3} d {:.4} up {:.0} down {:.0} T {:.0} {:?} [{}] x {:.3} z {:.3} pitch {:.4} v {:.4} rate {:.4}",
                p.time_s, p.distance_m, p.platform_up_n, p.platform_down_n, p.link_tension_n, p.run, p.on_pad, p.hull_x_m, p.hull_z_m, h.pitch_deg, h.speed_mps,
                sim.sprocket_rate_rad_s(Side::Left).unwrap());
        }
        true
    })?;
    eprintln!("{rep:?} wall {:.1}", w.elapsed().as_secs_f64());
    Ok(())
}
