//! Step a scene on soil and print, per step, the hull height and speed and the soil's reaction
//! (a diagnostic for the explicit soil coupling): `cargo run --release -p tracksim-sim --example
//! soil_probe -- SCENE [STEPS]`.

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let mut scene = tracksim_scene::load(&args[1])?;
    if std::env::var("NO_TRACK").is_ok() {
        scene.track = None;
    }
    let steps: usize = args.get(2).map_or(Ok(50), |s| s.parse())?;
    let mut sim = tracksim_sim::Simulation::new(&scene, &Default::default())?;
    for _ in 0..steps {
        let r = sim.step();
        let h = sim.hull_state();
        let s = sim.soil_report().expect("soil");
        let worst = sim
            .station_states()
            .into_iter()
            .map(|s| (s.label, s.load_n))
            .fold((String::new(), 0.0_f64), |a, b| {
                if b.1.abs() > a.1.abs() { b } else { a }
            });
        println!(
            "t {:.4} z {:.4} v {:+.3} track v {:.3} soil {:.0} N / W {:.0} N, max sinkage {:.4} m, area {:.3}, max load {} {:.0}",
            sim.time_s(),
            h.clearance_m,
            h.speed_mps,
            sim.max_track_speed_mps(),
            s.normal_force_n,
            sim.weight_n(),
            s.max_sinkage_m,
            s.contact_area_m2,
            worst.0,
            worst.1
        );
        if std::env::var("FASTEST").is_ok() && sim.max_track_speed_mps() > 0.1 {
            let w = sim.world();
            let (mut best, mut v) = (String::new(), 0.0);
            let mut pos = [0.0; 3];
            for b in sim.bodies() {
                if !(b.name.starts_with("shoe_") || b.name.starts_with("connector_")) {
                    continue;
                }
                let rb = w
                    .bodies
                    .iter()
                    .find(|(_, rb)| {
                        let p = rb.translation();
                        (p.x - b.pose.translation.x).abs() < 1e-12
                            && (p.y - b.pose.translation.y).abs() < 1e-12
                    })
                    .map(|(_, rb)| rb.linvel().length());
                if let Some(s) = rb
                    && s > v
                {
                    v = s;
                    best = b.name.to_string();
                    pos = [
                        b.pose.translation.x,
                        b.pose.translation.y,
                        b.pose.translation.z,
                    ];
                }
            }
            println!("  fastest {best} {v:.3} m/s at {pos:.3?}");
        }
        if std::env::var("LOADS").is_ok() {
            let l: Vec<String> = sim
                .station_states()
                .iter()
                .map(|s| format!("{:.0}", s.load_n))
                .collect();
            println!("  loads {}", l.join(" "));
        }
        r?;
    }
    Ok(())
}
