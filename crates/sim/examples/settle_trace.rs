//! Diagnostic: which settle criterion is met last. Steps a scene (with its track) and prints, every
//! `EVERY` s, the hull speed, pin gap, penetration, ground reaction, track speed, spring-law error
//! and the hull CG and pitch. `START=statics` starts from the analytic pose.
//! `cargo run --release -p tracksim-sim --example settle_trace -- scenes/paper-7wheel-torsion.toml 2`

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = args
        .get(1)
        .map(String::as_str)
        .unwrap_or("scenes/paper-7wheel-torsion.toml");
    let max: f64 = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(2.0);
    let every: f64 = std::env::var("EVERY")
        .ok()
        .map(|v| v.parse().unwrap())
        .unwrap_or(0.05);
    let scene = tracksim_scene::load(path).unwrap_or_else(|e| panic!("{e}"));
    let opts = tracksim_sim::SimOptions {
        initial_pose: std::env::var("START")
            .is_ok_and(|v| v == "statics")
            .then_some(tracksim_scene::InitialPose::Statics),
        ..Default::default()
    };
    let mut sim = tracksim_sim::Simulation::new(&scene, &opts).unwrap_or_else(|e| panic!("{e}"));
    let mut next = 0.0;
    let h0 = sim.hull_state();
    println!(
        "start: cg {:?} pitch {:.4} deg clearance {:.5} m",
        h0.cg_m, h0.pitch_deg, h0.clearance_m
    );
    println!("t_s hull_mps hull_w_rad_s gap_mm pen_mm R/W-1 track_mps spring_err");
    while sim.time_s() < max {
        sim.step().unwrap_or_else(|e| panic!("{e}"));
        if sim.time_s() + 1e-9 >= next {
            next += every;
            let h = sim.hull_state();
            println!(
                "{:.3} {:.1e} {:.1e} {:.3} {:.3} {:+.1e} {:.1e} {:.1e} cg {:.6} {:.6} {:.6} pitch {:.5}",
                sim.time_s(),
                h.speed_mps,
                h.angular_speed_rad_s,
                1e3 * sim.max_pin_gap_m().unwrap_or(0.0),
                1e3 * sim.max_penetration_m(),
                sim.ground_reaction_n() / sim.weight_n() - 1.0,
                sim.max_track_speed_mps(),
                sim.spring_law_error_rel(),
                h.cg_m[0],
                h.cg_m[1],
                h.cg_m[2],
                h.pitch_deg
            );
        }
    }
    let h = sim.hull_state();
    println!(
        "end: cg {:?} pitch {:.4} deg clearance {:.5} m",
        h.cg_m, h.pitch_deg, h.clearance_m
    );
}
