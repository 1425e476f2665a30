//! The statics' residuals are scaled by the running gear's own sizes (wheelbase, track width), not
//! by the hull's display box (issue 22, item 4): a huge box once gave a silently wrong pitch, or a
//! solve that did not converge. The expected pose is the same scene's with its shipped box: the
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
    for (l, w) in [("5e-3", "2e-3"), ("5e3", "2e3"), ("5e9", "2e9")] {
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
