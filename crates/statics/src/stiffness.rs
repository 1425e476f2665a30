//! Stiffness of one road-arm station on a level hull.
//!
//! Two notions, both in N/m of vertical wheel travel:
//! - the paper's **secant** stiffness of a torsion-bar arm, eq (2): the wheel load over the wheel's rise
//!   from its free position, `c = Q/(b·(sin β₀ − sin β))` with `Q = k_t·(β₀ − β)/(b·(cos β + f·sin β))`;
//!   eq (3) is eq (2) at `f = 0`, and eq (5) the ratio `c(β)/c(β_s)` of Figure 4;
//! - the **tangent** wheel rate `dQ/dw` of any unit (hybrid ones have no free position to measure a
//!   secant from), with `w` the wheel's rise and `Q` the spring share of the load on a level hull.

use tracksim_scene::Station;

/// Spring share of the wheel load on a level hull at arm angle `β`, eq (7) generalised to any unit:
/// `T(β)/(b·cos β)`, N.
pub fn spring_load_n(st: &Station, beta_rad: f64) -> f64 {
    st.spring.torque_nm(beta_rad) / (st.arm.length_m * beta_rad.cos())
}

/// The wheel's rise above its position at the rebound stop, on a level hull, m.
pub fn wheel_rise_m(st: &Station, beta_rad: f64) -> f64 {
    st.arm.length_m * (st.arm.rebound_stop_rad.sin() - beta_rad.sin())
}

/// Eq (2): secant stiffness of a torsion-bar station with rolling resistance `f`, N/m. Only the
/// station's torsion bar counts (for a hybrid unit this is the bar's share).
pub fn torsion_bar_stiffness_n_per_m(st: &Station, beta_rad: f64, f: f64) -> f64 {
    let bar = st.spring.bar();
    let b = st.arm.length_m;
    let (b0, beta) = (bar.free_angle_rad, beta_rad);
    let lever = b * (beta.cos() + f * beta.sin());
    // (β₀ − β)/(sin β₀ − sin β) → 1/cos β₀ as β → β₀.
    let ratio = if (b0 - beta).abs() < 1e-7 {
        1.0 / b0.cos()
    } else {
        (b0 - beta) / (b0.sin() - beta.sin())
    };
    bar.rate_nm_per_rad() * ratio / (b * lever)
}

/// Eq (3), written out as printed: `π·G·d⁴·(β₀ − β)/(32·L_a·b²·(sin β₀ − sin β)·cos β)`, N/m.
pub fn torsion_bar_stiffness_no_rolling_n_per_m(st: &Station, beta_rad: f64) -> f64 {
    let bar = st.spring.bar();
    let b = st.arm.length_m;
    let (b0, beta) = (bar.free_angle_rad, beta_rad);
    let g_pi_d4 = std::f64::consts::PI * bar.shear_modulus_pa * bar.diameter_m.powi(4);
    let travel = if (b0 - beta).abs() < 1e-7 {
        b0.cos()
    } else {
        (b0.sin() - beta.sin()) / (b0 - beta)
    };
    g_pi_d4 / (32.0 * bar.active_length_m * b * b * travel * beta.cos())
}

/// Eq (5): `c(β)/c_s` with `c_s` the eq (3) stiffness at the static angle `β_s`.
pub fn stiffness_ratio(st: &Station, beta_rad: f64, static_beta_rad: f64) -> f64 {
    torsion_bar_stiffness_no_rolling_n_per_m(st, beta_rad)
        / torsion_bar_stiffness_no_rolling_n_per_m(st, static_beta_rad)
}

/// Tangent wheel rate `dQ/dw` of the whole unit at `β` on a level hull, N/m:
/// `−(T′·cos β + T·sin β)/(b²·cos³ β)`.
pub fn wheel_rate_n_per_m(st: &Station, beta_rad: f64) -> f64 {
    let b = st.arm.length_m;
    let (c, s) = (beta_rad.cos(), beta_rad.sin());
    let t = st.spring.torque_nm(beta_rad);
    let dt = st.spring.torque_slope_nm_per_rad(beta_rad);
    -(dt * c + t * s) / (b * b * c * c * c)
}
