use std::f64::consts::PI;

/// A torsion bar of circular section, clamped in the hull at one end and in the road arm at the other.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TorsionBar {
    /// Shear modulus `G`, Pa.
    pub shear_modulus_pa: f64,
    /// Bar diameter `d`, m.
    pub diameter_m: f64,
    /// Active length `L_a`, m.
    pub active_length_m: f64,
    /// Free (pre-wind) angle `β₀`: the arm angle at which the bar carries no torque, rad.
    pub free_angle_rad: f64,
}

impl TorsionBar {
    /// Torsional rate `k_t = G·π·d⁴/(32·L_a)`, N·m/rad.
    pub fn rate_nm_per_rad(&self) -> f64 {
        self.shear_modulus_pa * PI * self.diameter_m.powi(4) / (32.0 * self.active_length_m)
    }

    /// Torque on the arm at arm angle `beta_rad`: `k_t·(β₀ − β)`, N·m (positive pushes the wheel down).
    pub fn torque_nm(&self, beta_rad: f64) -> f64 {
        self.rate_nm_per_rad() * (self.free_angle_rad - beta_rad)
    }

    /// `d(torque)/dβ`, N·m/rad.
    pub fn torque_slope_nm_per_rad(&self) -> f64 {
        -self.rate_nm_per_rad()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rate_is_the_closed_form() {
        // G·π·d⁴/(32·L): 80 GPa, 60 mm, 2 m → 80e9·π·1.296e-5/64 = 50 893.8 N·m/rad.
        let bar = TorsionBar {
            shear_modulus_pa: 80e9,
            diameter_m: 0.06,
            active_length_m: 2.0,
            free_angle_rad: 0.5,
        };
        let expected = 80e9 * PI * 1.296e-5 / 64.0;
        assert!((bar.rate_nm_per_rad() - expected).abs() < 1e-9 * expected);
        assert!((bar.torque_nm(0.3) - expected * 0.2).abs() < 1e-9 * expected);
        assert_eq!(bar.torque_nm(0.5), 0.0);
    }
}
