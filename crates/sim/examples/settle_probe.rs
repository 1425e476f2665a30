//! Diagnostic: settle a scene (with its track) with settling aids and solver steps overridden
//! from the environment, and print the outcome. `HULLD` hull damping 1/s, `TRACKD` shoe damping
//! 1/s, `HULLDL`/`HULLDA` the hull's linear or angular damping alone, `ARMZ` arm damping ratio,
//! `SOILD` shoe damping over soil 1/s, `THREADS`, `HOLD` seconds parked after settling; over soil
//! `SOILTRACE=s` prints the soil's branch loads every s simulated seconds, `SOILNODES` the nodes'
//! deficit below their memory along x, `FASTEST` where the fastest bodies are at the end.
//! `cargo run --release -p tracksim-sim --example settle_probe -- scenes/paper-7wheel-torsion.toml`

use std::time::Instant;

fn env(name: &str) -> Option<f64> {
    std::env::var(name).ok().map(|v| v.parse().expect(name))
}

fn main() {
    let path = std::env::args()
        .nth(1)
        .unwrap_or("scenes/paper-7wheel-torsion.toml".into());
    let scene = tracksim_scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut opts = tracksim_sim::SimOptions {
        // `START=statics`: from the analytic pose; otherwise the scene's (a drop by default).
        initial_pose: std::env::var("START")
            .is_ok_and(|v| v == "statics")
            .then_some(tracksim_scene::InitialPose::Statics),
        threads: env("THREADS").map(|t| t as u32),
        ..Default::default()
    };
    opts.skip_verification = std::env::var("SKIPV").is_ok();
    // `FRICTIONAL=1`: settle with the ground's friction (no frictionless settle).
    opts.aids.frictionless_settle = std::env::var("FRICTIONAL").is_err();
    if let Some(v) = env("HULLD") {
        opts.aids.hull_linear_damping_per_s = v;
        opts.aids.hull_angular_damping_per_s = v;
    }
    if let Some(v) = env("TRACKD") {
        opts.aids.track_linear_damping_per_s = v;
        opts.aids.track_angular_damping_per_s = v;
    }
    if let Some(v) = env("HULLDL") {
        opts.aids.hull_linear_damping_per_s = v;
    }
    if let Some(v) = env("HULLDA") {
        opts.aids.hull_angular_damping_per_s = v;
    }
    if let Some(v) = env("SOILD") {
        opts.aids.track_damping_over_soil_per_s = v;
    }
    if let Some(v) = env("ARMZ") {
        opts.aids.arm_damping_ratio = v;
    }
    let wall = Instant::now();
    let mut sim = tracksim_sim::Simulation::new(&scene, &opts).unwrap_or_else(|e| panic!("{e}"));
    // `SOILTRACE=s`: every s of simulated time, the soil's unloading share and memory excess.
    let trace = env("SOILTRACE");
    let mut next = 0.0;
    let r = sim
        .settle_observed(|sim, t, _| {
            if let (Some(dt), Some(s)) = (trace, sim.soil_report())
                && t >= next
            {
                next += dt;
                let h = sim.hull_state();
                let tr = sim.track_report();
                let tens = tr.as_ref().map_or(0.0, |r| r.tensioner_force_n.left);
                let mid = tr.as_ref().map_or(0.0, |r| {
                    let t = &r.tension_n.left;
                    t.iter().sum::<f64>() / t.len().max(1) as f64
                });
                let (fv, fp) = sim
                    .world()
                    .bodies
                    .iter()
                    .filter(|(_, b)| b.is_dynamic())
                    .map(|(_, b)| (b.linvel().length(), b.translation()))
                    .fold((0.0, Default::default()), |a, b| if b.0 > a.0 { b } else { a });
                println!("   fastest {fv:.3} m/s at ({:+.2}, {:+.2}, {:+.3})", fp.x, fp.y, fp.z);
                println!(
                    "t {t:.2}: tensioner {:.0} N, mean link tension {:.0} N, reaction {:+.3} %, unloading {:.1} %, excess {:.2} %, mean sinkage {:.2} mm, hull z {:.4} pitch {:+.4}°",
                    tens,
                    mid,
                    100.0 * (s.normal_force_n / sim.weight_n() - 1.0),
                    100.0 * s.unloading_load_fraction,
                    100.0 * s.memory_excess_rel,
                    1e3 * s.mean_sinkage_m,
                    h.clearance_m,
                    h.pitch_deg
                );
            }
            true
        })
        .unwrap_or_else(|e| panic!("{e}"));
    let d = &r.diagnostics;
    println!(
        "settled {} at {:.3} s sim, {} steps, {:.3} s wall ({:.3} incl. build) | hull {:.1e} m/s, drift {:.1e}, gap {:.3} mm, pen {:.3} mm, track {:.1e} m/s",
        r.settled,
        r.settle_sim_s,
        r.steps,
        r.wall_s,
        wall.elapsed().as_secs_f64(),
        d.max_hull_speed_mps,
        d.load_drift_rel,
        1e3 * d.max_pin_gap_m.unwrap_or(0.0),
        1e3 * d.max_penetration_m.unwrap_or(0.0),
        d.max_track_speed_mps.unwrap_or(0.0)
    );
    let loads: Vec<String> = r
        .stations
        .iter()
        .map(|s| format!("{:.0}", s.load_n))
        .collect();
    println!("loads {}", loads.join(" "));
    if let Some(v) = &r.verification {
        println!(
            "verified {} over {:.2} s ({} steps, {:.3} s wall): loads {:.3} % ({}), tensions {:.3} %, hull {:.3} mm, shoes {:.3} mm, pins {:.3} mm",
            v.passed,
            v.hold_s,
            v.steps,
            v.wall_s,
            100.0 * v.load_change_rel,
            v.load_change_station,
            100.0 * v.tension_change_rel.unwrap_or(0.0),
            1e3 * v.hull_drift_m,
            1e3 * v.max_shoe_drift_m.unwrap_or(0.0),
            1e3 * v.max_pin_gap_m.unwrap_or(0.0)
        );
    }
    for k in 0..env("VREPEAT").unwrap_or(0.0) as usize {
        let v = sim
            .verify(env("VHOLD").unwrap_or(1.0), |_, _, _| true)
            .unwrap_or_else(|e| panic!("{e}"));
        println!(
            "again {k}: loads {:.3} % ({}), tensions {:.3} %, hull {:.3} mm, shoes {:.3} mm, pins {:.3} mm, track {:.1e} m/s",
            100.0 * v.load_change_rel,
            v.load_change_station,
            100.0 * v.tension_change_rel.unwrap_or(0.0),
            1e3 * v.hull_drift_m,
            1e3 * v.max_shoe_drift_m.unwrap_or(0.0),
            1e3 * v.max_pin_gap_m.unwrap_or(0.0),
            sim.max_track_speed_mps()
        );
    }
    for why in &r.not_settled_because {
        println!("not settled: {why}");
    }
    if let Some(soil) = &r.soil {
        println!(
            "soil {}: mean sinkage {:.1} mm, uniform track {:.1} mm, deepest {:.1} mm, reaction {:+.3} %, unloading load {:.1} %, memory excess {:.2} %",
            soil.name,
            1e3 * soil.mean_sinkage_m,
            1e3 * soil.uniform_track_sinkage_m.unwrap_or(f64::NAN),
            1e3 * soil.max_sinkage_m,
            100.0 * (soil.normal_force_n / r.weight_n - 1.0),
            100.0 * soil.unloading_load_fraction,
            100.0 * soil.memory_excess_rel
        );
        if let (Some(r), Some(v)) = (&soil.reference, &soil.vs_reference) {
            println!(
                "reference: mean sinkage {:.1} mm, max pressure {:.0} kPa, hull sinkage {:.1} mm, pitch {:+.3}°; simulation against it: shoes RMS {:.1} % of the mean ({} shoes), mean sinkage {:+.1} %, max pressure {:+.1} %, hull sinkage {:+.1} mm, pitch {:+.3}°",
                1e3 * r.mean_sinkage_m,
                1e-3 * r.max_pressure_pa,
                1e3 * r.hull_sinkage_m,
                r.hull_pitch_deg,
                100.0 * v.shoe_sinkage_rms_rel,
                v.shoes_compared,
                100.0 * v.mean_sinkage_rel,
                100.0 * v.max_pressure_rel,
                1e3 * v.hull_sinkage_diff_m,
                v.hull_pitch_diff_deg
            );
        }
        if let Some(e) = &soil.reference_error {
            println!("no reference: {e}");
        }
        // Node by node under the track: the sinkage against Bekker's at the node's own pressure
        // (the track's width as b): what the soil's memory adds beyond the pressure peaks.
        if let Some(t) = &scene.track {
            for g in sim.soil().map(|s| s.grids()).unwrap_or(&[]) {
                let so = g.soil();
                let k = tracksim_soil::closed_form::bekker_modulus(so, t.width_m);
                let (mut z, mut zb, mut n) = (0.0, 0.0, 0.0);
                for c in g.node_contacts() {
                    z += c.sinkage_m;
                    zb += (c.pressure_pa / k).max(0.0).powf(1.0 / so.n);
                    n += 1.0;
                }
                println!(
                    "nodes {n}: mean sinkage {:.1} mm, mean Bekker sinkage of their pressures {:.1} mm",
                    1e3 * z / n,
                    1e3 * zb / n
                );
            }
        }
    }
    // The fastest bodies at the end: where they are.
    if std::env::var("FASTEST").is_ok() {
        let mut v: Vec<(f64, [f64; 3], f64)> = sim
            .world()
            .bodies
            .iter()
            .filter(|(_, b)| b.is_dynamic())
            .map(|(_, b)| {
                let p = b.translation();
                (b.linvel().length(), [p.x, p.y, p.z], b.mass())
            })
            .collect();
        v.sort_by(|a, b| b.0.total_cmp(&a.0));
        for (speed, p, m) in v.iter().take(6) {
            println!(
                "fast body: {speed:.3} m/s at ({:+.3}, {:+.3}, {:+.3}), {m:.1} kg",
                p[0], p[1], p[2]
            );
        }
    }
    // `SOILNODES=1`: the loaded nodes' deficit below their memory pressure, by x bins of 0.25 m.
    if std::env::var("SOILNODES").is_ok() {
        for g in sim.soil().map(|s| s.grids()).unwrap_or(&[]) {
            let mut bins = std::collections::BTreeMap::new();
            for (i, n) in g.nodes().iter().enumerate().filter(|(_, n)| n.in_contact) {
                let (x, _) = g.node_xy(i);
                let e = bins.entry((x / 0.25).floor() as i64).or_insert([0.0; 5]);
                let d = (n.yield_pressure_pa - n.pressure_pa) / n.yield_pressure_pa.max(1.0);
                e[0] += n.pressure_pa;
                e[1] += n.yield_pressure_pa;
                e[2] += if d > 0.02 { n.pressure_pa } else { 0.0 };
                e[3] += if d > 0.10 { n.pressure_pa } else { 0.0 };
                e[4] += 1.0;
            }
            for (b, e) in bins {
                println!(
                    "x {:+.2}..{:+.2}: {:4} nodes, p {:6.1} kPa mean, memory {:+.1} %, load below memory by >2 % {:.0} %, >10 % {:.0} %",
                    b as f64 * 0.25,
                    (b + 1) as f64 * 0.25,
                    e[4],
                    1e-3 * e[0] / e[4],
                    100.0 * (e[1] / e[0] - 1.0),
                    100.0 * e[2] / e[0],
                    100.0 * e[3] / e[0]
                );
            }
        }
    }
    // `HOLD=s`: then stay parked that long and report how far things moved.
    if let Some(h) = env("HOLD") {
        let p = sim.hold(h, |_, _| {}).unwrap_or_else(|e| panic!("{e}"));
        println!(
            "parked {:.1} s: hull {:.3} mm, max shoe {:.3} mm, load change {:.1e}",
            p.duration_s,
            1e3 * p.hull_displacement_norm_m,
            1e3 * p.max_shoe_displacement_m.unwrap_or(0.0),
            p.max_load_change_rel
        );
    }
    if let Some(t) = sim.track_report() {
        let (top, bal) = (
            t.idler_top_strand_tension_n.left,
            t.idler_balance_tension_n.left,
        );
        println!(
            "top strand {top:.0} N vs idler balance {bal:.0} N ({:+.2} %), track {:.1e} m/s",
            100.0 * (top / bal - 1.0),
            sim.max_track_speed_mps()
        );
    }
}
