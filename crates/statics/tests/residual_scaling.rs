//! The statics' residuals are scaled by the running gear's own sizes (wheelbase, track width), not
//! by the hull's display box (issue 22, item 4): a huge box once gave a silently wrong pitch, or a
//! solve that did not converge (the scale multiplied the convergence tolerance). The expected pose is the same scene's with its shipped box: the
//! box takes no part in the equilibrium (the hull's inertia is given in the file).

const MIXED: &str = include_str!("../../../scenes/mixed-5wheel-asymmetric.toml");

fn solve(text: &str) -> tracksim_statics::Equilibrium {
    let scene = tracksim_scene::load_str("mixed.toml", text, None).expect("scene loads");
    tracksim_statics::solve(&scene.vehicle).expect("an equilibrium")
}

#[test]
fn the_display_box_does_not_move_the_equilibrium() {
    assert!(MIXED.contains("length_m = 5.0\nwidth_m = 2.0\n"));
    let shipped = solve(MIXED);
    // The asymmetric vehicle pitches and rolls: a wrong moment scale would show in both.
    assert!(shipped.pose.pitch_rad.abs() > 1e-3 && shipped.pose.roll_rad.abs() > 1e-2);
    // From a millimetre box to the largest the scene allows (100 m: crates/scene/src/limits.rs;
    // a 5e9 m box, which once gave "diverged after 60 iterations", is now refused with its key).
    for (l, w) in [("5e-3", "2e-3"), ("50.0", "20.0"), ("100.0", "100.0")] {
        let text = MIXED.replacen(
            "length_m = 5.0\nwidth_m = 2.0\n",
            &format!("length_m = {l}\nwidth_m = {w}\n"),
            1,
        );
        let eq = solve(&text);
        assert!(
            (eq.pose.pitch_rad - shipped.pose.pitch_rad).abs() < 1e-12
                && (eq.pose.roll_rad - shipped.pose.roll_rad).abs() < 1e-12
                && (eq.pose.clearance_m - shipped.pose.clearance_m).abs() < 1e-12,
            "box {l} × {w} m: pose {:?} against {:?}",
            eq.pose,
            shipped.pose
        );
        for (a, b) in eq.stations.iter().zip(&shipped.stations) {
            assert!((a.load_n - b.load_n).abs() < 1e-6 * b.load_n);
        }
    }
}

#[test]
fn a_box_past_the_largest_size_names_its_key() {
    let text = MIXED.replacen("length_m = 5.0\n", "length_m = 5e9\n", 1);
    let err = tracksim_scene::load_str("mixed.toml", &text, None).unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains("vehicle.hull.length_m") && msg.contains("at most 100 m"),
        "{msg}"
    );
}
