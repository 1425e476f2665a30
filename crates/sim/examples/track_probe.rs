//! Diagnostic: settle a tracked scene and print the track's state as it goes.
//! `cargo run -p tracksim-sim --example track_probe -- scenes/paper-7wheel-torsion.toml [statics|drop] [max_s]`

use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = args
        .get(1)
        .map(String::as_str)
        .unwrap_or("scenes/paper-7wheel-torsion.toml");
    let mut scene = tracksim_scene::load(path).unwrap_or_else(|e| panic!("{e}"));
    let mut opts = tracksim_sim::SimOptions::default();
    match args.get(2).map(String::as_str) {
        Some("drop") => opts.initial_pose = Some(tracksim_scene::InitialPose::Drop),
        _ => opts.initial_pose = Some(tracksim_scene::InitialPose::Statics),
    }
    if let Some(t) = args.get(3) {
        scene.settle.max_time_s = t.parse().unwrap();
    }
    let env = |k: &str| std::env::var(k).ok().map(|v| v.parse::<f64>().unwrap());
    if let Some(v) = env("PGS") {
        scene.solver.internal_pgs_iterations = v as u32;
    }
    if let Some(v) = env("SUB") {
        scene.solver.substeps = v as u32;
    }
    if let Some(v) = env("HZ") {
        scene.solver.contact_natural_frequency_hz = v;
    }
    if let Some(v) = env("DT") {
        scene.solver.dt_s = 1.0 / v;
    }
    if let Some(v) = env("THREADS") {
        scene.solver.threads = v as u32;
    }
    if let (Some(v), Some(t)) = (env("CONNI"), scene.track.as_mut()) {
        t.connector_inertia_kg_m2 = nalgebra::Vector3::repeat(v);
    }
    if let (Some(v), Some(t)) = (env("CONNM"), scene.track.as_mut()) {
        t.connector_mass_kg = v;
    }
    if let Some(v) = env("TRACKD") {
        opts.aids.track_linear_damping_per_s = v;
        opts.aids.track_angular_damping_per_s = v;
    }
    if let Some(v) = env("MAXT") {
        scene.settle.max_time_s = v;
    }
    let wall = Instant::now();
    let mut sim = tracksim_sim::Simulation::new(&scene, &opts).unwrap_or_else(|e| panic!("{e}"));
    println!(
        "built in {:.3} s: {} bodies, {} joints",
        wall.elapsed().as_secs_f64(),
        sim.body_count(),
        sim.joint_count()
    );
    let w = sim.weight_n();
    if std::env::var("SETTLE").is_ok() {
        let r = sim.settle(|_, _| {}).unwrap_or_else(|e| panic!("{e}"));
        println!(
            "settled {} at {:.3} s, {} steps, {:.3} s wall; R/W-1 {:+.2e}; drift {:.2e}; {:?}",
            r.settled,
            r.settle_sim_s,
            r.steps,
            r.wall_s,
            r.ground_reaction_n / r.weight_n - 1.0,
            r.diagnostics.load_drift_rel,
            r.diagnostics
        );
        let t = r.track.as_ref().unwrap();
        println!(
            "tensioner {:.0} N, top {:.0} balance {:.0} ({:+.2} %), pen {:.3} mm",
            t.tensioner_force_n.left,
            t.idler_top_strand_tension_n.left,
            t.idler_balance_tension_n.left,
            100.0 * (t.idler_top_strand_tension_n.left / t.idler_balance_tension_n.left - 1.0),
            1e3 * t.max_penetration_m
        );
        let h = sim.hold(5.0, |_, _| {}).unwrap();
        println!(
            "hold: hull {:.2e} m, max shoe {:?} m, load change {:.2e}, wall {:.2} s",
            h.hull_displacement_norm_m, h.max_shoe_displacement_m, h.max_load_change_rel, h.wall_s
        );
        return;
    }
    let mut next = 0.0;
    let report = {
        let probe = |sim: &tracksim_sim::Simulation| {
            let s = sim.track_sides().unwrap();
            let h = sim.hull_state();
            println!(
                "t {:.3} gap {:.2} mm pen {:.2} mm R/W-1 {:+.4} hull v {:.1e} track v {:.1e} tens L {:.0} N x {:+.4} m  T_top {:.0} bal {:.0} resid {:.0} pitch {:.4} clr {:.4}",
                sim.time_s(),
                1e3 * sim.max_pin_gap_m().unwrap(),
                1e3 * sim.max_penetration_m(),
                sim.ground_reaction_n() / w - 1.0,
                h.speed_mps,
                sim.max_track_speed_mps(),
                s[0].tensioner_force_n,
                s[0].tensioner_travel_m,
                s[0].idler_top_strand_tension_n,
                s[0].idler_balance_tension_n,
                s[0].loop_force_residual_n,
                h.pitch_deg,
                h.clearance_m,
            );
        };
        probe(&sim);
        let t0 = Instant::now();
        let mut steps = 0;
        let max = scene.settle.max_time_s;
        let dt = sim.dt_s();
        let mut out = None;
        while sim.time_s() < max {
            sim.step().unwrap_or_else(|e| panic!("{e}"));
            steps += 1;
            if sim.time_s() >= next {
                probe(&sim);
                if std::env::var("EXTREMES").is_ok() {
                    print!("{}", sim.debug_track_extremes());
                }
                next += 0.1;
            }
            let _ = dt;
        }
        println!("{steps} steps in {:.3} s wall", t0.elapsed().as_secs_f64());
        out.get_or_insert(0);
        out
    };
    let _ = report;
    let q: Vec<String> = sim
        .station_states()
        .iter()
        .map(|s| format!("{:.0}", s.load_n))
        .collect();
    println!("loads {}", q.join(" "));
    if let Some(eq) = sim.track_statics() {
        let q: Vec<String> = eq
            .stations
            .iter()
            .map(|s| format!("{:.0}", s.load_n))
            .collect();
        println!("track statics {}", q.join(" "));
    }
    if let Some(eq) = sim.statics() {
        let q: Vec<String> = eq
            .stations
            .iter()
            .map(|s| format!("{:.0}", s.load_n))
            .collect();
        println!("bare statics  {}", q.join(" "));
    }
    let s = sim.track_sides().unwrap();
    let t: Vec<String> = s[0].tension_n.iter().map(|t| format!("{:.0}", t)).collect();
    println!("tension L {}", t.join(" "));
    let g: Vec<String> = s[0]
        .shoe_ground_force_n
        .iter()
        .map(|t| format!("{:.0}", t))
        .collect();
    println!("ground L {}", g.join(" "));
}
