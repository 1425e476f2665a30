//! `tracksim bench` and `tracksim plate-test`: their JSON contracts and their numbers.

mod common;

use common::json;
use std::process::Command;

const PAPER: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/scenes/paper-7wheel-torsion.toml"
);

#[test]
fn bench_json_has_one_run_per_scene_and_thread_count() {
    let v = json(&["bench", PAPER, "--no-track", "--repeats", "1", "--json"]);
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2);
    for (r, threads) in runs.iter().zip([1, 2]) {
        assert_eq!(r["scene"], "paper-7wheel-torsion");
        assert_eq!(r["threads"], threads);
        assert_eq!(r["bodies"], 29);
        // The paper scene starts its bare settle from the analytic pose (scenes/…toml, [settle]).
        assert_eq!(r["initial_pose"], "statics");
        assert!(r["steps"].as_u64().unwrap() > 10);
        for k in ["wall_s_median", "settle_sim_s", "step_ms_median"] {
            assert!(r[k].as_f64().unwrap() > 0.0, "{k}");
        }
        // The simulated time is the steps at the scene's 1/120 s step.
        let sim = r["settle_sim_s"].as_f64().unwrap();
        assert!((sim - r["steps"].as_f64().unwrap() / 120.0).abs() < 1e-9);
        // A 2-core machine (CI's, this project's) measures how far apart its cores are: a round
        // trip between two threads takes at least a cache line's two transfers, tens of ns (and a
        // few ms when a test beside this one keeps the other core busy).
        let (lo, hi) = (
            r["core_round_trip_ns_min"].as_f64().unwrap(),
            r["core_round_trip_ns_max"].as_f64().unwrap(),
        );
        assert!(
            10.0 < lo && lo <= hi && hi < 1e8,
            "round trip {lo}..{hi} ns"
        );
    }
    // The speedup is the median of each round's own ratio: 1 against itself, and for 2 threads
    // within the spread of the two counts' runs.
    assert_eq!(runs[0]["speedup_vs_1_thread"], 1.0);
    let s = runs[1]["speedup_vs_1_thread"].as_f64().unwrap();
    let (one, two) = (&runs[0], &runs[1]);
    let lo = one["wall_s_min"].as_f64().unwrap() / two["wall_s_max"].as_f64().unwrap();
    let hi = one["wall_s_max"].as_f64().unwrap() / two["wall_s_min"].as_f64().unwrap();
    // (serde_json's default parsing may round the last bit.)
    assert!(
        lo * (1.0 - 1e-12) <= s && s <= hi * (1.0 + 1e-12),
        "speedup {s} outside {lo}..{hi}"
    );
}

#[test]
fn bench_speedup_is_against_the_1_thread_runs_wherever_they_are_listed() {
    let v = json(&[
        "bench",
        PAPER,
        "--no-track",
        "--repeats",
        "3",
        "--threads",
        "2,1",
        "--json",
    ]);
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs[0]["threads"], 2);
    assert_eq!(runs[1]["threads"], 1);
    assert_eq!(runs[1]["speedup_vs_1_thread"], 1.0);
    assert!(runs[0]["speedup_vs_1_thread"].as_f64().unwrap() > 0.0);
    assert_eq!(runs[0]["repeats"], 3);
}

#[test]
fn plate_test_json_follows_bekker_on_loading() {
    let v = json(&[
        "plate-test",
        "--soil",
        "clayey_soil_thai_38",
        "--plate-width-m",
        "0.1",
        "--plate-length-m",
        "0.5",
        "--max-sinkage-m",
        "0.04",
        "--json",
    ]);
    assert_eq!(v["soil"], "clayey_soil_thai_38");
    assert_eq!(v["plate_width_m"], 0.1);
    let samples = v["samples"].as_array().unwrap();
    assert!(samples.iter().any(|s| s["phase"] == "unload"));
    // Wong's table: n = 0.5, k_c = 13.19 kN/m^1.5, k_phi = 692.15 kN/m^2.5.
    let bekker = |z: f64| (13.19e3 / 0.1 + 692.15e3) * z.powf(0.5);
    for s in samples.iter().filter(|s| s["phase"] == "load") {
        let (z, p) = (
            s["sinkage_m"].as_f64().unwrap(),
            s["pressure_pa"].as_f64().unwrap(),
        );
        if z > 0.005 {
            assert!(
                (p - bekker(z)).abs() < 0.02 * bekker(z),
                "z = {z}: {p} vs {}",
                bekker(z)
            );
        }
    }
}

#[test]
fn plate_test_rejects_an_unknown_soil() {
    let out = Command::new(env!("CARGO_BIN_EXE_tracksim"))
        .args([
            "plate-test",
            "--soil",
            "mud",
            "--plate-width-m",
            "0.1",
            "--plate-length-m",
            "0.5",
            "--max-sinkage-m",
            "0.04",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown soil `mud`"));
}
