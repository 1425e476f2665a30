//! Diagnostic for issue 21, item 5 (the drive on soil): settle a tracked drive scene over soil
//! from the analytic pose, drive it, and print every `EVERY` simulated seconds (default 1) the
//! distance, the hull's speed, sinkage and pitch, the sprockets' rate and the slip
//! `1 − v/(ω·r)`, each track's soil force (longitudinal and vertical), the largest and smallest
//! link tension per side, the deepest rut and the mean sinkage of the loaded shoes.
//!
//! `cargo run --release -p tracksim-sim --example drive_soil_probe -- scenes/drive/heavy-6wheel-hybrid-drive-sandy-loam.toml`

fn main() {
    let path = std::env::args()
        .nth(1)
        .unwrap_or("scenes/drive/heavy-6wheel-hybrid-drive-sandy-loam.toml".into());
    let every: f64 = std::env::var("EVERY").map_or(1.0, |v| v.parse().expect("EVERY"));
    let scene = tracksim_scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let drive = scene.drive.expect("a [drive] section");
    let opts = tracksim_sim::SimOptions {
        initial_pose: Some(tracksim_scene::InitialPose::Statics),
        ..Default::default()
    };
    let mut sim = tracksim_sim::Simulation::new(&scene, &opts).unwrap_or_else(|e| panic!("{e}"));
    let r = sim.settle(|_, _| {}).unwrap_or_else(|e| panic!("{e}"));
    let clearance0 = r.hull.clearance_m;
    println!(
        "settled {} at {:.2} s, clearance {:.4} m, pitch {:+.3}°",
        r.settled, r.settle_sim_s, clearance0, r.hull.pitch_deg
    );
    let radius = scene.track.as_ref().unwrap().sprocket.pitch_radius_m;
    let t0 = sim.time_s();
    let mut next = 0.0;
    println!(
        "t_s,distance_m,speed_mps,sprocket_rate_rad_s,slip,hull_drop_mm,pitch_deg,soil_fx_left_kn,soil_fz_left_kn,soil_fx_right_kn,tension_max_left_kn,at_pin,tension_min_left_kn,at_pin,tensioner_left_kn,tensioner_travel_mm,max_rut_mm,mean_shoe_sinkage_mm"
    );
    let res = sim.drive(&drive, |sim, d, _| {
        let t = sim.time_s() - t0;
        if t >= next {
            next += every;
            let h = sim.hull_state();
            let w = sim
                .sprocket_rate_rad_s(tracksim_scene::Side::Left)
                .unwrap_or(0.0)
                .abs();
            let slip = if w > 0.0 {
                1.0 - h.speed_mps / (w * radius)
            } else {
                f64::NAN
            };
            let (mut fxl, mut fzl, mut fxr, mut zs, mut n) = (0.0, 0.0, 0.0, 0.0, 0.0_f64);
            if let Some(soil) = sim.soil() {
                for (name, s) in soil.body_states() {
                    if name.starts_with("shoe_L") {
                        fxl += s.force_n[0];
                        fzl += s.force_n[2];
                    } else if name.starts_with("shoe_R") {
                        fxr += s.force_n[0];
                    }
                    if s.contact_area_m2 > 0.0 {
                        zs += s.mean_sinkage_m;
                        n += 1.0;
                    }
                }
            }
            let sides = sim.track_sides();
            let arg = |f: fn(f64, f64) -> bool| {
                sides.as_ref().map_or((0.0, 0), |[l, _]| {
                    l.tension_n
                        .iter()
                        .enumerate()
                        .fold((l.tension_n[0], 0), |a, (i, &t)| if f(t, a.0) { (t, i) } else { a })
                })
            };
            let ((tmax, imax), (tmin, imin)) = (arg(|a, b| a > b), arg(|a, b| a < b));
            let (tf, tt) = sides
                .as_ref()
                .map_or((0.0, 0.0), |[l, _]| (l.tensioner_force_n, l.tensioner_travel_m));
            let rut = sim.soil_report().map_or(0.0, |s| s.max_rut_depth_m);
            println!(
                "{t:.2},{d:.3},{:.4},{w:.4},{slip:.4},{:.1},{:+.3},{:.2},{:.1},{:.2},{:.1},{imax},{:.1},{imin},{:.1},{:.1},{:.1},{:.1}",
                h.speed_mps,
                1e3 * (clearance0 - h.clearance_m),
                h.pitch_deg,
                1e-3 * fxl,
                1e-3 * fzl,
                1e-3 * fxr,
                1e-3 * tmax,
                1e-3 * tmin,
                1e-3 * tf,
                1e3 * tt,
                1e3 * rut,
                1e3 * zs / n.max(1.0)
            );
        }
        true
    });
    match res {
        Ok(d) => println!(
            "drove {:.2} m in {:.1} s, max sprocket torque {:.0} N·m",
            d.distance_m, d.drive_sim_s, d.max_sprocket_torque_nm
        ),
        Err(e) => println!("drive failed: {e}"),
    }
}
