//! The bevameter: a simulated plate-sinkage test against Bekker's law (verification ladder step 4).
//!
//! Expected values: Bekker–Wong `p = (k_c/b + k_φ)·zⁿ` with the soil's own table parameters
//! (`data/soils.csv`, Wong's *Theory of Ground Vehicles* Table 2.3), `b` the plate width; the
//! unloading slope is the soil's `K_e` (Chrono SCM's default, 40 MPa/m, as given by
//! `tracksim_soil::soil`). Tolerances from issue 6: 2 % on the curve above 5 mm, 3 % on the
//! recovered parameters.

use tracksim_soil::experiments::{PlateTestConfig, fit_bekker, plate_sinkage_test};
use tracksim_soil::named_soil;

const SOILS: [&str; 3] = ["sandy_loam_lll_15", "clayey_soil_thai_38", "dry_sand"];
/// Two plates, 5 cm and 20 cm wide, 40 cm long: a fourfold spread of `k_c/b`.
const WIDTHS: [f64; 2] = [0.05, 0.2];
const LENGTH: f64 = 0.4;
const MAX_SINKAGE: f64 = 0.05;

#[test]
fn loading_curve_follows_bekker_within_2_percent_above_5_mm() {
    for name in SOILS {
        let soil = named_soil(name).unwrap();
        for b in WIDTHS {
            let r = plate_sinkage_test(&soil, &PlateTestConfig::new(b, LENGTH, MAX_SINKAGE));
            let err = r.max_relative_error_vs_bekker(&soil, 0.005);
            println!(
                "{name} b={b}: max deviation from Bekker above 5 mm {:.4} %",
                err * 100.0
            );
            assert!(err < 0.02, "{name} b={b}: {err}");
        }
    }
}

#[test]
fn two_widths_recover_k_c_k_phi_and_n_within_3_percent() {
    for name in SOILS {
        let soil = named_soil(name).unwrap();
        let runs: Vec<_> = WIDTHS
            .iter()
            .map(|&b| plate_sinkage_test(&soil, &PlateTestConfig::new(b, LENGTH, MAX_SINKAGE)))
            .collect();
        for r in &runs {
            let f = r.fit_power_law(0.005);
            println!("{name} b={}: k={:.1} n={:.4}", r.plate_width_m, f.k, f.n);
            assert!((f.n - soil.n).abs() / soil.n < 0.03);
        }
        let fit = fit_bekker(&[&runs[0], &runs[1]], 0.005);
        let rel = |a: f64, b: f64| (a - b).abs() / b;
        println!(
            "{name}: k_c {:.1} (table {:.1}), k_phi {:.1} (table {:.1}), n {:.4} (table {})",
            fit.k_c, soil.k_c, fit.k_phi, soil.k_phi, fit.n, soil.n
        );
        assert!(rel(fit.k_c, soil.k_c) < 0.03, "{name} k_c {}", fit.k_c);
        assert!(
            rel(fit.k_phi, soil.k_phi) < 0.03,
            "{name} k_phi {}",
            fit.k_phi
        );
        assert!(rel(fit.n, soil.n) < 0.03, "{name} n {}", fit.n);
    }
}

#[test]
fn unloading_follows_k_e() {
    for name in SOILS {
        let soil = named_soil(name).unwrap();
        let r = plate_sinkage_test(&soil, &PlateTestConfig::new(0.1, LENGTH, MAX_SINKAGE));
        let ke = r.unloading_stiffness_pa_per_m();
        let unload: Vec<_> = r
            .samples
            .iter()
            .filter(|s| s.phase == tracksim_soil::experiments::Phase::Unload)
            .collect();
        println!(
            "{name}: unloading slope {:.4e} Pa/m (K_e {:.4e}), {} unload samples, rut {:.4} mm",
            ke,
            soil.unloading_stiffness_pa_per_m,
            unload.len(),
            unload.last().unwrap().sinkage_m * 1e3
        );
        assert!(unload.len() >= 5);
        assert!(
            (ke - soil.unloading_stiffness_pa_per_m).abs() / soil.unloading_stiffness_pa_per_m
                < 0.01
        );
        // The plate lets go at the plastic sinkage z_m − p_m/K_e.
        let p_max = r.samples.iter().map(|s| s.pressure_pa).fold(0.0, f64::max);
        let rut = MAX_SINKAGE - p_max / soil.unloading_stiffness_pa_per_m;
        let last = unload.last().unwrap();
        assert_eq!(last.pressure_pa, 0.0);
        assert!((last.sinkage_m - rut).abs() < 2.0 * (MAX_SINKAGE / 400.0));
    }
}
