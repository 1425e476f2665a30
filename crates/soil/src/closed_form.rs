//! Closed forms of terramechanics for checks (Bekker, Wong, Janosi–Hanamoto, Rowland).
//!
//! Sources: M. G. Bekker, *Theory of Land Locomotion* (1956) and *Introduction to Terrain–Vehicle
//! Systems* (1969); J. Y. Wong, *Theory of Ground Vehicles*, 4th ed. (2008), §2.2–2.4 (pressure–
//! sinkage, motion resistance of a track with uniform pressure, thrust of a track with uniform
//! pressure from the Janosi–Hanamoto shear curve); E. Rowland, *Tracked vehicle ground pressure and
//! its effect on soft ground performance*, 4th ISTVS conference (1972), mean maximum pressure.

use crate::soil::Soil;

/// [`Soil::bekker_modulus`]: `k_c/b + k_φ`, N/m^(n+2).
pub fn bekker_modulus(soil: &Soil, width_m: f64) -> f64 {
    soil.bekker_modulus(width_m)
}

/// [`Soil::bekker_pressure_pa`]: `(k_c/b + k_φ)·zⁿ`, Pa.
pub fn bekker_pressure_pa(soil: &Soil, width_m: f64, sinkage_m: f64) -> f64 {
    soil.bekker_pressure_pa(width_m, sinkage_m)
}

/// Sinkage of a rigid plate `b × l` under load `W` with uniform pressure:
/// `z_0 = (W / (b·l·(k_c/b + k_φ)))^(1/n)`, m.
pub fn uniform_track_sinkage_m(soil: &Soil, width_m: f64, length_m: f64, load_n: f64) -> f64 {
    (load_n / (width_m * length_m * bekker_modulus(soil, width_m))).powf(1.0 / soil.n)
}

/// Compaction (motion) resistance of one track with uniform pressure sunk to `z_0`:
/// `R_c = b·(k_c/b + k_φ)·z_0^(n+1)/(n+1)`, N (Bekker): the work of making a rut of
/// width `b` and depth `z_0`, per unit length.
pub fn compaction_resistance_n(soil: &Soil, width_m: f64, sinkage_m: f64) -> f64 {
    width_m * bekker_modulus(soil, width_m) * sinkage_m.max(0.0).powf(soil.n + 1.0) / (soil.n + 1.0)
}

/// Thrust of a track `b × l` with uniform pressure under load `W` at slip `i`, shear displacement
/// `j = i·x` from the front (Wong, §2.4):
/// `F = (A·c + W·tan φ)·[1 − K/(i·l)·(1 − e^(−i·l/K))]`, N. Zero at zero slip.
pub fn janosi_thrust_n(soil: &Soil, width_m: f64, length_m: f64, load_n: f64, slip: f64) -> f64 {
    let f_max = width_m * length_m * soil.cohesion_pa + load_n * soil.friction_angle_rad.tan();
    f_max * janosi_mean_factor(slip * length_m, soil.janosi_k_m)
}

/// Mean of `1 − e^(−j/K)` over `j ∈ [0, j_max]`: `1 − K/j_max·(1 − e^(−j_max/K))`.
pub fn janosi_mean_factor(j_max_m: f64, janosi_k_m: f64) -> f64 {
    if janosi_k_m <= 0.0 {
        return if j_max_m > 0.0 { 1.0 } else { 0.0 };
    }
    let x = j_max_m / janosi_k_m;
    if x.abs() < 1e-8 {
        return 0.5 * x;
    }
    1.0 + (-x).exp_m1() / x
}

/// Rowland's mean maximum pressure of a tracked vehicle of weight `W` on two tracks of width `b`,
/// `n` road wheels per track of diameter `D`, track pitch `p`:
/// `MMP = 1.26·W / (2·n·b·√(p·D))`, Pa (W in N, lengths in m).
pub fn rowland_mmp_pa(
    weight_n: f64,
    wheels_per_track: usize,
    track_width_m: f64,
    track_pitch_m: f64,
    wheel_diameter_m: f64,
) -> f64 {
    1.26 * weight_n
        / (2.0
            * wheels_per_track as f64
            * track_width_m
            * (track_pitch_m * wheel_diameter_m).sqrt())
}

/// Sinkage of a rigid wheel of diameter `D` and width `b` under load `W` (Bekker, Wong §2.5,
/// small-sinkage approximation of the contact arc):
/// `z = [3W / ((3 − n)·(k_c + b·k_φ)·√D)]^(2/(2n+1))`, m.
pub fn rigid_wheel_sinkage_m(soil: &Soil, width_m: f64, diameter_m: f64, load_n: f64) -> f64 {
    let d = (3.0 - soil.n) * (soil.k_c + width_m * soil.k_phi) * diameter_m.sqrt();
    (3.0 * load_n.max(0.0) / d).powf(2.0 / (2.0 * soil.n + 1.0))
}
