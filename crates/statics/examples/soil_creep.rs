//! The 2D reference creeping forward on a soil that remembers (`bekker_track::creep_on_soil`):
//! the vehicle of a scene with a soil patch, from rest on the undisturbed soil, moved `DIST` m
//! (default the scene's drive distance, else 5.5) in steps of `1/STEPS` of a pitch (default 8), its
//! loop at the tensioner's balance on rigid ground, or with `TOP` and `BOTTOM` (N) at those strand
//! tensions on both sides (a driven loop: the bottom strand, sprocket to ground run, tighter). Prints every `EVERY` m (default
//! 0.25) the hull's drop and pitch, the loaded shoes' mean sinkage, the deepest shoe so far,
//! the largest pad pressure, the wheel loads of the left side and the rut behind the rear wheel.
//! Then, as the instrumented pad reads it, the soil's force on one shoe of the left side (`PAD`
//! pitches ahead of the front shoe at the start, default 2: it lays down after about two pitches)
//! as each road wheel passes over it: its peak, and the wheel's load there. The figures of
//! docs/soil.md, "The drive on soil".
//!
//! `cargo run --release -p tracksim-statics --example soil_creep -- scenes/drive/heavy-6wheel-hybrid-drive-sandy-loam.toml`

use tracksim_scene::Side;
use tracksim_statics::bekker_track::{CreepOptions, creep_on_soil};
use tracksim_statics::{PerSideStrandTensions, StrandTensions};

fn env(name: &str) -> Option<f64> {
    std::env::var(name)
        .ok()
        .map(|v| v.parse().unwrap_or_else(|e| panic!("{name}={v}: {e}")))
}

fn main() {
    let path = std::env::args()
        .nth(1)
        .unwrap_or("scenes/drive/heavy-6wheel-hybrid-drive-sandy-loam.toml".into());
    let scene = tracksim_scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let soil = &scene
        .terrain
        .soil_patches
        .first()
        .unwrap_or_else(|| panic!("{path} has no soil patch"))
        .soil;
    let track = scene.track.as_ref().expect("a tracked scene");
    let distance = env("DIST")
        .or(scene.drive.as_ref().map(|d| d.distance_m))
        .unwrap_or(5.5);
    let step = track.pitch_m / env("STEPS").unwrap_or(8.0);
    let every = env("EVERY").unwrap_or(0.25);
    let strands = match (env("TOP"), env("BOTTOM")) {
        (Some(top_n), Some(bottom_n)) => {
            let s = StrandTensions { top_n, bottom_n };
            Some(PerSideStrandTensions { left: s, right: s })
        }
        (None, None) => None,
        _ => panic!("give both TOP and BOTTOM, or neither"),
    };
    let options = CreepOptions {
        distance_m: distance,
        step_m: step,
        strand_tensions: strands,
        shoe_offset_m: 0.0,
    };
    println!(
        "{} on {}: {distance} m in steps of {:.1} mm",
        scene.name,
        soil.name,
        step * 1e3
    );
    println!(
        "distance_m,hull_drop_mm,pitch_deg,mean_sinkage_mm,deepest_shoe_so_far_mm,max_pad_pressure_kpa,max_peak_pressure_kpa,rut_left_mm,left_wheel_loads_kn"
    );
    let (mut first, mut next, mut deepest) = (None, 0.0, 0.0_f64);
    let ahead = env("PAD").unwrap_or(2.0) as i64;
    let area = track.pad_length_m * track.width_m;
    let (mut pad, mut passes) = (None, Vec::<(f64, f64, f64)>::new());
    let t0 = std::time::Instant::now();
    let creep = creep_on_soil(&scene, soil, &options, |s| {
        let eq = &s.equilibrium;
        let start = *first.get_or_insert(eq.hull_sinkage_m);
        let left = &eq.sides[0];
        if s.distance_m == 0.0 {
            println!(
                "ground-run tension {:.1} kN, chain: {} shoes on the ground",
                left.ground_run_tension_n * 1e-3,
                left.shoe_x_m.len()
            );
        }
        let j = *pad.get_or_insert(left.shoe_grid_index.iter().max().unwrap() + ahead);
        let wheels: Vec<_> = eq
            .stations
            .iter()
            .filter(|st| st.side == Side::Left)
            .collect();
        passes.resize(wheels.len(), (0.0, 0.0, 0.0));
        if let Some(i) = left.shoe_grid_index.iter().position(|&g| g == j) {
            let force = left.shoe_pressure_pa[i] * area;
            let x = left.shoe_x_m[i];
            let w = (0..wheels.len())
                .min_by(|&a, &b| {
                    (wheels[a].wheel_x_m - x)
                        .abs()
                        .total_cmp(&(wheels[b].wheel_x_m - x).abs())
                })
                .unwrap();
            if force > passes[w].0 {
                passes[w] = (force, wheels[w].load_n, s.distance_m);
            }
        }
        deepest = deepest.max(eq.max_sinkage_m);
        if s.distance_m + 1e-9 >= next || s.distance_m >= distance {
            next += every;
            let loads: Vec<String> = eq
                .stations
                .iter()
                .filter(|st| st.side == Side::Left)
                .map(|st| format!("{:.1}", st.load_n * 1e-3))
                .collect();
            println!(
                "{:.3},{:.1},{:+.3},{:.1},{:.1},{:.0},{:.0},{},{}",
                s.distance_m,
                (eq.hull_sinkage_m - start) * 1e3,
                eq.hull.pitch_rad.to_degrees(),
                eq.mean_sinkage_m * 1e3,
                deepest * 1e3,
                eq.max_pressure_pa * 1e-3,
                eq.max_peak_pressure_pa * 1e-3,
                s.rut_depth_m[0].map_or("-".into(), |r| format!("{:.1}", r * 1e3)),
                loads.join(" ")
            );
        }
    })
    .unwrap_or_else(|e| panic!("{e}"));
    println!(
        "pad (left grid shoe {}): wheel, distance_m, peak_kn, wheel_load_kn, peak/load",
        pad.unwrap()
    );
    for (w, (f, load, d)) in passes.iter().enumerate() {
        println!(
            "L{},{d:.3},{:.2},{:.2},{:+.1} %",
            w + 1,
            f * 1e-3,
            load * 1e-3,
            100.0 * (f / load - 1.0)
        );
    }
    println!(
        "{} positions in {:.0} s",
        creep.steps.len(),
        t0.elapsed().as_secs_f64()
    );
}
