use crate::StrutLever;

/// A hydrogas strut: a piston compressing a polytropic gas charge, acting on the arm through a lever.
///
/// Strut force at travel `s` (compression positive): `F = A·(p₀·(V₀/(V₀ − A·s))^γ − p_atm)`; the gas
/// pushes the strut apart, so the torque on the arm is `−F·ds/dβ` (positive, wheel down, when the
/// strut shortens as the wheel rises). Orifice damping acts on the strut speed `ds/dt`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HydrogasStrut {
    /// Piston area `A`, m².
    pub piston_area_m2: f64,
    /// Gas pressure at full extension (`s = 0`), `p₀`, Pa absolute.
    pub charge_pressure_pa: f64,
    /// Gas volume at full extension, `V₀`, m³.
    pub gas_volume_m3: f64,
    /// Polytropic index `γ` (1 isothermal, 1.4 adiabatic for a diatomic gas).
    pub polytropic_index: f64,
    /// Ambient pressure on the rod side, Pa.
    pub atmospheric_pressure_pa: f64,
    /// Linear orifice damping, N·s/m, on the strut speed.
    pub damping_linear_n_s_per_m: f64,
    /// Quadratic orifice damping, N·s²/m², on the strut speed (`F = c·v·|v|`).
    pub damping_quadratic_n_s2_per_m2: f64,
    /// Lever geometry from the strut to the arm.
    pub lever: StrutLever,
}

impl HydrogasStrut {
    /// Gas volume left at travel `s`, m³.
    pub fn gas_volume_at_m3(&self, travel_m: f64) -> f64 {
        self.gas_volume_m3 - self.piston_area_m2 * travel_m
    }

    /// Largest travel before the gas volume vanishes, m.
    pub fn max_travel_m(&self) -> f64 {
        self.gas_volume_m3 / self.piston_area_m2
    }

    /// True when the strut at travel `s` has bottomed out: at 0.98 of [`Self::max_travel_m`],
    /// its gas at 50 times the charge's volume ratio. One threshold for the statics and the
    /// simulation, so that both name the strut alike.
    pub fn is_bottomed(&self, travel_m: f64) -> bool {
        travel_m >= 0.98 * self.max_travel_m()
    }

    /// Gas pressure at travel `s`, Pa absolute: infinite at and past [`Self::max_travel_m`], where
    /// the polytropic law has no meaning (the gas cannot be compressed to nothing), so that no
    /// solver finds a false equilibrium there.
    pub fn pressure_pa(&self, travel_m: f64) -> f64 {
        let v = self.gas_volume_at_m3(travel_m);
        if v <= 0.0 {
            return f64::INFINITY;
        }
        self.charge_pressure_pa * (self.gas_volume_m3 / v).powf(self.polytropic_index)
    }

    /// Strut force at travel `s`, N (positive pushes the strut apart).
    pub fn force_n(&self, travel_m: f64) -> f64 {
        self.piston_area_m2 * (self.pressure_pa(travel_m) - self.atmospheric_pressure_pa)
    }

    /// `dF/ds`, N/m (infinite where the gas volume is used up).
    pub fn force_slope_n_per_m(&self, travel_m: f64) -> f64 {
        let v = self.gas_volume_at_m3(travel_m);
        if v <= 0.0 {
            return f64::INFINITY;
        }
        self.piston_area_m2
            * self.pressure_pa(travel_m)
            * self.polytropic_index
            * self.piston_area_m2
            / v
    }

    /// Gas torque on the arm at arm angle `β`, N·m.
    pub fn torque_nm(&self, beta_rad: f64) -> f64 {
        let s = self.lever.travel_m(beta_rad);
        -self.force_n(s) * self.lever.travel_slope_m_per_rad(beta_rad)
    }

    /// `d(gas torque)/dβ`, N·m/rad: closed form, with the lever's second derivative taken as a central
    /// difference of its closed-form first derivative (the lever is smooth; one formula for it).
    pub fn torque_slope_nm_per_rad(&self, beta_rad: f64) -> f64 {
        let s = self.lever.travel_m(beta_rad);
        let ds = self.lever.travel_slope_m_per_rad(beta_rad);
        let h = 1e-5;
        let d2s = (self.lever.travel_slope_m_per_rad(beta_rad + h)
            - self.lever.travel_slope_m_per_rad(beta_rad - h))
            / (2.0 * h);
        -(self.force_slope_n_per_m(s) * ds * ds + self.force_n(s) * d2s)
    }

    /// Orifice damping torque on the arm at arm angle `β` and arm rate `β̇`, N·m.
    pub fn damping_torque_nm(&self, beta_rad: f64, beta_rate_rad_s: f64) -> f64 {
        let ds = self.lever.travel_slope_m_per_rad(beta_rad);
        let v = ds * beta_rate_rad_s;
        let f =
            self.damping_linear_n_s_per_m * v + self.damping_quadratic_n_s2_per_m2 * v * v.abs();
        // f has the sign of v, so the power −f·ds·β̇ = −f·v is never positive.
        -f * ds
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn strut() -> HydrogasStrut {
        HydrogasStrut {
            piston_area_m2: 5.0e-3,
            charge_pressure_pa: 5.0e6,
            gas_volume_m3: 6.0e-4,
            polytropic_index: 1.3,
            atmospheric_pressure_pa: 101_325.0,
            damping_linear_n_s_per_m: 2.0e4,
            damping_quadratic_n_s2_per_m2: 1.0e5,
            lever: StrutLever {
                anchor_along_m: -0.6,
                anchor_up_m: 0.15,
                crank_radius_m: 0.15,
                crank_offset_rad: -std::f64::consts::FRAC_PI_2,
                extended_beta_rad: 0.7,
            },
        }
    }

    #[test]
    fn force_at_full_extension_is_the_charge_less_ambient() {
        let s = strut();
        let expected = 5.0e-3 * (5.0e6 - 101_325.0);
        assert!((s.force_n(0.0) - expected).abs() < 1e-9 * expected);
        // Isothermal check of the polytropic law at half the volume: p doubles when γ = 1.
        let iso = HydrogasStrut {
            polytropic_index: 1.0,
            ..s
        };
        let half = iso.max_travel_m() / 2.0;
        assert!((iso.pressure_pa(half) - 1.0e7).abs() < 1e-3);
    }

    #[test]
    fn the_pressure_has_no_finite_value_once_the_gas_is_used_up() {
        let s = strut();
        let max = s.max_travel_m();
        // Just inside, Boyle–polytropic: p0·(V0/V)^γ with V = V0/1000 is finite and huge.
        let inside = s.pressure_pa(max * 0.999);
        let expected = s.charge_pressure_pa * 1000f64.powf(s.polytropic_index);
        assert!(
            ((inside - expected) / expected).abs() < 1e-6,
            "{inside} vs {expected}"
        );
        for travel in [max, 1.5 * max, 10.0 * max] {
            assert_eq!(s.pressure_pa(travel), f64::INFINITY, "travel {travel}");
            assert_eq!(s.force_slope_n_per_m(travel), f64::INFINITY);
        }
    }

    #[test]
    fn torque_slope_matches_a_finite_difference() {
        let s = strut();
        for i in 0..12 {
            let b = 0.0 + 0.05 * i as f64;
            let h = 1e-6;
            let fd = (s.torque_nm(b + h) - s.torque_nm(b - h)) / (2.0 * h);
            let an = s.torque_slope_nm_per_rad(b);
            assert!(
                (an - fd).abs() < 1e-5 * fd.abs().max(1.0),
                "β={b}: {an} vs {fd}"
            );
        }
    }

    #[test]
    fn the_gas_pushes_the_wheel_down_and_damping_dissipates() {
        let s = strut();
        for b in [0.1, 0.3, 0.5] {
            assert!(s.torque_nm(b) > 0.0);
            for rate in [-2.0, -0.1, 0.1, 2.0] {
                assert!(s.damping_torque_nm(b, rate) * rate < 0.0);
            }
        }
    }
}
