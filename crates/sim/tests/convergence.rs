//! The answer does not depend on the numerics (issue 20, item 4): the paper vehicle's verified
//! wheel loads at the defaults against those with the step halved (1/480 s, the substep kept at
//! 1/3840 s). The other refinements (the PGS iterations halved and quadrupled, the substep
//! halved too) and the other vehicles are in docs/convergence.md (`--example convergence`); this
//! one comparison is the test.
//!
//! Limit: the issue's, 0.5 % per wheel. The reference is the refined run, not a value from the
//! code. Measured: 0.31 % at L1 (docs/convergence.md); not every refinement holds it there.

use tracksim_sim::{SettleReport, SimOptions, Simulation};

/// The limit on a wheel load's change under a refinement of the numerics.
const LIMIT_REL: f64 = 5e-3;

fn paper_text() -> String {
    let path = format!(
        "{}/../../scenes/paper-7wheel-torsion.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::read_to_string(path).expect("scene file")
}

/// Settle and verify the paper scene with `track_solver` as its `[track.solver]` (none: the
/// defaults), one thread; the run must have taken the step `dt_s`, `substeps` and `pgs` PGS
/// iterations a substep.
fn settle(track_solver: &str, dt_s: f64, substeps: usize, pgs: usize) -> SettleReport {
    let mut text = paper_text();
    if !track_solver.is_empty() {
        assert!(!text.contains("\n[track.solver]"), "the scene has its own");
        text = text.replacen(
            "\n[track.sprocket]",
            &format!("\n[track.solver]\n{track_solver}\n\n[track.sprocket]"),
            1,
        );
    }
    let scene = tracksim_scene::load_str("paper-7wheel-torsion.toml", &text, None).expect("scene");
    let opts = SimOptions {
        threads: Some(1),
        ..SimOptions::default()
    };
    let mut sim = Simulation::new(&scene, &opts).expect("simulation");
    let r = sim.settle(|_, _| {}).expect("settle");
    let p = &sim.world().integration_parameters;
    assert_eq!(p.num_internal_pgs_iterations, pgs);
    assert!((p.dt - dt_s).abs() < 1e-12 && p.num_solver_iterations == substeps);
    r
}

#[test]
fn paper_vehicle_loads_hold_within_half_a_percent_with_the_step_halved() {
    let pgs = tracksim_sim::TRACK_MIN_PGS_ITERATIONS as usize;
    // The two runs are independent: one thread each, side by side.
    let (defaults, halved) = std::thread::scope(|s| {
        let a = s.spawn(|| settle("", 1.0 / 240.0, 16, pgs));
        let b = s.spawn(|| {
            settle(
                "dt_s = 0.0020833333333333333\nsubsteps = 8",
                1.0 / 480.0,
                8,
                pgs,
            )
        });
        (a.join().expect("defaults"), b.join().expect("dt/2"))
    });
    for (name, r) in [("defaults", &defaults), ("dt/2", &halved)] {
        assert!(
            r.settled,
            "{name}: not settled: {:?}",
            r.not_settled_because
        );
        let v = r.verification.as_ref().expect("a verification");
        assert!(v.passed, "{name}: {v:?}");
    }
    assert_eq!(defaults.stations.len(), 14);
    assert_eq!(halved.stations.len(), defaults.stations.len());
    let mut worst = (0.0f64, String::new());
    for (a, b) in defaults.stations.iter().zip(&halved.stations) {
        assert_eq!(a.label, b.label);
        let d = (a.load_n - b.load_n).abs() / b.load_n;
        println!(
            "{}: {:.1} N (defaults) against {:.1} N (dt/2): {:.4} %",
            a.label,
            a.load_n,
            b.load_n,
            100.0 * d
        );
        if d > worst.0 {
            worst = (d, a.label.clone());
        }
    }
    assert!(
        worst.0 <= LIMIT_REL,
        "wheel {} moved {:.3} % (limit {:.1} %)",
        worst.1,
        100.0 * worst.0,
        100.0 * LIMIT_REL
    );
}
