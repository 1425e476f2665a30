//! The statics with the track against the simulation's tracked settle: per wheel the simulated
//! load, the statics with the track (tension from the tensioner, and with the simulation's strand
//! tensions), the bare statics; and the tensions. Left side (the right mirrors it).
//!
//! `cargo run -p tracksim-statics --example track_vs_sim -- [OUT_DIR] [SCENE…]`, with `OUT_DIR`
//! holding `NAME.settle-track.json` (`tracksim settle SCENE --json --track`); defaults: the baseline
//! directory and the three reference scenes. Tables for docs/track-statics.md.

use serde_json::Value;
use tracksim_scene::{Side, wrap};
use tracksim_statics::{PerSideStrandTensions, StrandTensions, solve, track};

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

/// The simulation's tensions where the strands leave the sprocket: two pins clear of the shoes it
/// labels `sprocket`, on the `top` side and on the other.
fn sim_strands(t: &Value, side: &str) -> Option<StrandTensions> {
    let run: Vec<&str> = t["shoe_run"][side]
        .as_array()?
        .iter()
        .map(|v| v.as_str().unwrap_or(""))
        .collect();
    let ten: Vec<f64> = t["tension_n"][side].as_array()?.iter().map(f).collect();
    let n = run.len();
    let first = (0..n).find(|&k| run[k] == "sprocket" && run[(k + n - 1) % n] != "sprocket")?;
    let mut last = first;
    while run[(last + 1) % n] == "sprocket" {
        last = (last + 1) % n;
    }
    let np = ten.len() as isize;
    let pin = |j: isize| ten[j.rem_euclid(np) as usize];
    // Shoe k lies between pins 2k − 1 and 2k.
    let before = pin(2 * first as isize - 3);
    let after = pin(2 * last as isize + 2);
    if run[(first + n - 1) % n] == "top" {
        Some(StrandTensions {
            top_n: before,
            bottom_n: after,
        })
    } else {
        Some(StrandTensions {
            top_n: after,
            bottom_n: before,
        })
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let dir = args
        .first()
        .cloned()
        .unwrap_or_else(|| "/work/baseline/out".into());
    let scenes: Vec<String> = if args.len() > 1 {
        args[1..].to_vec()
    } else {
        [
            "paper-7wheel-torsion",
            "heavy-6wheel-hybrid",
            "m113-double-pin",
        ]
        .iter()
        .map(|s| format!("{}/../../scenes/{s}.toml", env!("CARGO_MANIFEST_DIR")))
        .collect()
    };
    for path in scenes {
        let scene = tracksim_scene::load(&path)?;
        let Some(tr) = &scene.track else {
            continue;
        };
        let v = &scene.vehicle;
        let json: Value = serde_json::from_str(&std::fs::read_to_string(format!(
            "{dir}/{}.settle-track.json",
            scene.name
        ))?)?;
        let t = &json["track"];
        let sim: Vec<&Value> = json["stations"]
            .as_array()
            .ok_or("no stations")?
            .iter()
            .filter(|s| s["side"] == "left")
            .collect();
        // The loop the simulation settled in: its path at the simulated arm angles and tensioner
        // travel, the top run hanging at the simulated tension, against the nominal chain.
        let left: Vec<tracksim_scene::Station> = v.side(Side::Left).cloned().collect();
        let betas: Vec<f64> = sim.iter().map(|s| f(&s["beta_deg"]).to_radians()).collect();
        let cs = wrap::circles(tr, &left, &betas, f(&t["tensioner_travel_m"]["left"]));
        let sag = wrap::Sag {
            weight_n_per_m: tr.link_mass_kg() * tracksim_suspension::STANDARD_GRAVITY_MPS2
                / tr.pitch_m,
            tension_n: f(&t["idler_top_strand_tension_n"]["left"]),
            shoe_pin_spacing_m: tr.shoe_pin_spacing_m,
        };
        let belt = wrap::Belt::around(&cs)?.sagged(&cs, &sag);
        let over = belt.closure_m(
            &[tr.shoe_pin_spacing_m, tr.connector_pin_spacing_m],
            2 * tr.shoes_per_side as usize,
        );
        // The same vehicle on a chain that long: every pin spacing stretched alike.
        let stretch = 1.0 - over / (tr.shoes_per_side as f64 * tr.pitch_m);
        let mut long = tr.clone();
        long.shoe_pin_spacing_m *= stretch;
        long.connector_pin_spacing_m *= stretch;
        long.pitch_m *= stretch;
        let longer = track::solve_with_track(v, &long)?;
        let bare = solve(v)?;
        let own = track::solve_with_track(v, tr)?;
        let strands = PerSideStrandTensions {
            left: sim_strands(t, "left").ok_or("no sprocket run")?,
            right: sim_strands(t, "right").ok_or("no sprocket run")?,
        };
        let given = track::solve_with_track_tensions(v, tr, strands)?;
        println!(
            "## {} (sim settled {}, from {})\n",
            scene.name, json["settled"], json["initial_pose"]
        );
        println!(
            "The simulated loop's path is {:.1} mm longer than the nominal chain ({:.3} mm per pin).\n",
            -1e3 * over,
            -1e3 * over / (2.0 * tr.shoes_per_side as f64)
        );
        println!(
            "| station | simulated | statics with track, tensioner | err | chain as long as simulated | err | with the sim's tensions | err | bare statics | err |"
        );
        println!("|---|---|---|---|---|---|---|---|---|---|");
        let (mut sum_sim, mut sum_own, mut sum_long, mut sum_given) = (0.0, 0.0, 0.0, 0.0);
        let mut worst = [0.0f64; 4];
        for s in &sim {
            let i = s["index"].as_u64().unwrap_or(0) as usize;
            let pick = |st: &[track::TrackStationLoad]| {
                st.iter()
                    .find(|x| x.side == Side::Left && x.index == i)
                    .map(|x| x.load_with_track_n)
                    .unwrap_or(f64::NAN)
            };
            let ls = f(&s["load_n"]);
            let lo = pick(&own.stations);
            let lg = pick(&given.stations);
            let ll = pick(&longer.stations);
            let lb = bare
                .stations
                .iter()
                .find(|x| x.side == Side::Left && x.index == i)
                .map(|x| x.load_n)
                .unwrap_or(f64::NAN);
            let e = |x: f64| 100.0 * (x / ls - 1.0);
            for (k, x) in [lo, ll, lg, lb].into_iter().enumerate() {
                worst[k] = worst[k].max(e(x).abs());
            }
            sum_sim += ls;
            sum_own += lo;
            sum_given += lg;
            sum_long += ll;
            println!(
                "| L{i} | {ls:.0} | {lo:.0} | {:+.2} % | {ll:.0} | {:+.2} % | {lg:.0} | {:+.2} % | {lb:.0} | {:+.2} % |",
                e(lo),
                e(ll),
                e(lg),
                e(lb)
            );
        }
        println!(
            "| Σ left | {sum_sim:.0} | {sum_own:.0} | {:+.2} % | {sum_long:.0} | {:+.2} % | {sum_given:.0} | {:+.2} % | | |",
            100.0 * (sum_own / sum_sim - 1.0),
            100.0 * (sum_long / sum_sim - 1.0),
            100.0 * (sum_given / sum_sim - 1.0)
        );
        println!(
            "\nlargest per-wheel difference: tensioner {:.2} %, chain as long as simulated {:.2} %, sim tensions {:.2} %, bare {:.2} %\n",
            worst[0], worst[1], worst[2], worst[3]
        );
        let (so, sg) = (&own.sides[0], &given.sides[0]);
        println!(
            "| left track | simulated | statics, tensioner | statics, sim tensions | statics, tensioner, chain as long as simulated |"
        );
        println!("|---|---|---|---|---|");
        let ground: f64 = t["shoe_ground_force_n"]["left"]
            .as_array()
            .map(|a| a.iter().map(f).sum())
            .unwrap_or(f64::NAN);
        let wheels: f64 = sim.iter().map(|s| f(&s["load_n"])).sum();
        // Σ wheel loads − the ground's force on the shoes, per result.
        let lift = |eq: &track::TrackEquilibrium| {
            eq.stations
                .iter()
                .filter(|s| s.side == Side::Left)
                .map(|s| s.load_with_track_n - s.ground_push_n)
                .sum::<f64>()
                - eq.sides[0].ground_run_weight_n
        };
        let row = |name: &str, sim: String, val: &dyn Fn(&track::TrackEquilibrium) -> String| {
            println!(
                "| {name} | {sim} | {} | {} | {} |",
                val(&own),
                val(&given),
                val(&longer)
            );
        };
        row(
            "tensioner travel, mm",
            format!("{:+.2}", 1e3 * f(&t["tensioner_travel_m"]["left"])),
            &|e| format!("{:+.2}", 1e3 * e.sides[0].tensioner_extension_m),
        );
        row(
            "tensioner force / the idler's balance, N",
            format!("{:.0}", f(&t["tensioner_force_n"]["left"])),
            &|e| {
                format!(
                    "{:.0} / {:.0}",
                    e.sides[0].tensioner_force_n.unwrap_or(f64::NAN),
                    e.sides[0].idler_balance_force_n
                )
            },
        );
        row(
            "idler's top strand, N",
            format!(
                "{:.0} (balance {:.0})",
                f(&t["idler_top_strand_tension_n"]["left"]),
                f(&t["idler_balance_tension_n"]["left"])
            ),
            &|e| format!("{:.0}", e.sides[0].idler_strand_tension_n[0]),
        );
        row("idler's strand to the ground, N", String::new(), &|e| {
            format!("{:.0}", e.sides[0].idler_strand_tension_n[1])
        });
        row(
            "sprocket top / bottom strand, N",
            format!("{:.0} / {:.0}", strands.left.top_n, strands.left.bottom_n),
            &|e| {
                format!(
                    "{:.0} / {:.0}",
                    e.sides[0].top_strand_tension_n, e.sides[0].bottom_strand_tension_n
                )
            },
        );
        row(
            "Σ wheel loads − ground force on the shoes, N",
            format!("{:.0}", wheels - ground),
            &|e| format!("{:.0}", lift(e)),
        );
        row(
            "hull pitch, deg",
            format!("{:+.4}", f(&json["hull"]["pitch_deg"])),
            &|e| format!("{:+.4}", e.equilibrium.pose.pitch_rad.to_degrees()),
        );
        row(
            "hull clearance, m",
            format!("{:.4}", f(&json["hull"]["clearance_m"])),
            &|e| format!("{:.4}", e.equilibrium.pose.clearance_m),
        );
        println!(
            "\nstatics with the track: ground run {:.3} m ({:.0} N on the ground), supported chain {:.0} N, top run on rollers {:?} and wheels {:?}; sprocket {:.0?} N, idler {:.0?} N, rollers {:?}; sprocket couple {:.0} N·m; unbalanced horizontal {:.0} N (given tensions)\n",
            so.ground_run_length_m,
            so.ground_run_weight_n,
            so.supported_weight_n,
            so.top_run_on_rollers,
            so.top_run_on_wheels,
            so.sprocket.force_n,
            so.idler.force_n,
            so.rollers
                .iter()
                .map(|r| format!("{:.0}", r.vertical_n))
                .collect::<Vec<_>>(),
            sg.sprocket_torque_nm,
            sg.unbalanced_horizontal_n
        );
        println!(
            "track forces on the wheels (hull x, z), N: {}\n",
            so.road_wheels
                .iter()
                .map(|r| format!("[{:.0}, {:.0}]", r.force_n[0], r.force_n[1]))
                .collect::<Vec<_>>()
                .join(" ")
        );
    }
    Ok(())
}
