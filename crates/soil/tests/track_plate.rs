//! A uniformly loaded rigid track plate: static sinkage and Janosi–Hanamoto thrust at a set slip
//! (verification ladder step 4).
//!
//! Expected values: `z_0 = (W/(b·l·(k_c/b + k_φ)))^(1/n)` (Bekker; Wong, *Theory of Ground
//! Vehicles*, §2.2) and `F = (A·c + W·tan φ)·[1 − K/(i·l)·(1 − e^(−i·l/K))]` (Janosi–Hanamoto
//! shear under uniform pressure with `j = i·x`; Wong §2.4), with the soil's table parameters.
//! Tolerances from issue 6: 3 % on the sinkage, 5 % on the thrust.

use tracksim_soil::closed_form;
use tracksim_soil::experiments::{
    DragConfig, TrackPlateConfig, drag_track_plate, repeated_passes, settle_track_plate,
};
use tracksim_soil::named_soil;

const SOILS: [&str; 3] = ["sandy_loam_lll_15", "clayey_soil_thai_38", "dry_sand"];
/// A 0.3 m × 1.0 m plate at 40 kPa mean pressure.
const WIDTH: f64 = 0.3;
const LENGTH: f64 = 1.0;
const PRESSURE: f64 = 40e3;

fn plate() -> TrackPlateConfig {
    TrackPlateConfig::new(WIDTH, LENGTH, PRESSURE * WIDTH * LENGTH)
}

#[test]
fn loaded_plate_sinks_to_the_closed_form_within_3_percent() {
    for name in SOILS {
        let soil = named_soil(name).unwrap();
        let r = settle_track_plate(&soil, &plate());
        let err = (r.sinkage_m - r.closed_form_sinkage_m).abs() / r.closed_form_sinkage_m;
        println!(
            "{name}: sinkage {:.3} mm, z_0 {:.3} mm ({:+.3} %), soil force {:.1} N of {:.1} N, rest after {:.2} s",
            r.sinkage_m * 1e3,
            r.closed_form_sinkage_m * 1e3,
            err * 100.0,
            r.soil_force_n,
            PRESSURE * WIDTH * LENGTH,
            r.settle_time_s
        );
        assert!(r.settled, "{name} did not come to rest");
        assert!(err < 0.03, "{name}: {err}");
        let z0 =
            closed_form::uniform_track_sinkage_m(&soil, WIDTH, LENGTH, PRESSURE * WIDTH * LENGTH);
        assert_eq!(z0, r.closed_form_sinkage_m);
    }
}

#[test]
fn dragged_plate_gives_janosi_thrust_within_5_percent() {
    for name in SOILS {
        let soil = named_soil(name).unwrap();
        for slip in [0.05, 0.2, 0.6] {
            let r = drag_track_plate(&soil, &DragConfig::new(plate(), slip));
            let err = (r.thrust_n - r.closed_form_thrust_n).abs() / r.closed_form_thrust_n;
            println!(
                "{name} i={slip}: thrust {:.1} N, closed form {:.1} N ({:+.3} %), sinkage {:.3} mm",
                r.thrust_n,
                r.closed_form_thrust_n,
                (r.thrust_n / r.closed_form_thrust_n - 1.0) * 100.0,
                r.sinkage_m * 1e3
            );
            assert!(err < 0.05, "{name} i={slip}: {err}");
        }
    }
}

#[test]
fn second_pass_sinks_less_than_the_first() {
    for name in SOILS {
        let soil = named_soil(name).unwrap();
        let passes = repeated_passes(&soil, &plate(), 3.0 * LENGTH, 0.5, 2);
        for (k, p) in passes.iter().enumerate() {
            println!(
                "{name} pass {}: rut before {:.3} mm, sinkage {:.3} mm, increment {:.3} mm, rut after {:.3} mm",
                k + 1,
                p.rut_depth_before_m * 1e3,
                p.sinkage_m * 1e3,
                p.sinkage_increment_m * 1e3,
                p.rut_depth_after_m * 1e3
            );
        }
        let (first, second) = (passes[0], passes[1]);
        assert_eq!(first.rut_depth_before_m, 0.0);
        assert!(second.sinkage_increment_m < first.sinkage_increment_m);
        // Same load, same ground: the second pass only compresses the rut elastically, p/K_e.
        let elastic = PRESSURE / soil.unloading_stiffness_pa_per_m;
        assert!((second.sinkage_increment_m - elastic).abs() < 0.1 * elastic + 1e-4);
        assert!((second.rut_depth_after_m - first.rut_depth_after_m).abs() < 1e-4);
    }
}
