//! The closed-form helpers against hand calculations and their defining integrals.

use tracksim_soil::closed_form::*;
use tracksim_soil::named_soil;

#[test]
fn rowland_mmp_by_hand() {
    // 1.26 · 500 kN / (2 · 7 · 0.635 m · √(0.184 m · 0.7 m)) = 197.45 kPa.
    let mmp = rowland_mmp_pa(500e3, 7, 0.635, 0.184, 0.7);
    assert!((mmp - 197_450.0).abs() < 50.0, "{mmp}");
}

#[test]
fn sinkage_and_compaction_resistance_are_consistent_with_bekker() {
    let soil = named_soil("sandy_loam_lll_15").unwrap();
    let (b, l, w) = (0.635, 4.0, 120e3);
    let z0 = uniform_track_sinkage_m(&soil, b, l, w);
    // The plate's pressure at z_0 carries the load.
    assert!((bekker_pressure_pa(&soil, b, z0) * b * l - w).abs() < 1e-6 * w);
    // R_c is the work per unit length of pressing a rut of width b to z_0: b·∫p dz.
    let n = 10_000;
    let dz = z0 / n as f64;
    let work: f64 = (0..n)
        .map(|k| bekker_pressure_pa(&soil, b, (k as f64 + 0.5) * dz) * dz)
        .sum();
    let rc = compaction_resistance_n(&soil, b, z0);
    assert!((rc - b * work).abs() < 1e-4 * rc, "{rc} vs {}", b * work);
}

#[test]
fn janosi_thrust_limits() {
    let soil = named_soil("clayey_soil_thai_38").unwrap();
    let (b, l, w) = (0.5, 3.0, 80e3);
    let f_max = b * l * soil.cohesion_pa + w * soil.friction_angle_rad.tan();
    assert_eq!(janosi_thrust_n(&soil, b, l, w, 0.0), 0.0);
    assert!((janosi_thrust_n(&soil, b, l, w, 1.0) - f_max).abs() < 0.01 * f_max);
    // Small slip: the mean of 1 − e^(−j/K) over j ∈ [0, i·l] is ≈ i·l/(2K).
    let x = 1e-5 * l / soil.janosi_k_m;
    assert!((janosi_mean_factor(1e-5 * l, soil.janosi_k_m) - (x / 2.0 - x * x / 6.0)).abs() < 1e-6);
}
