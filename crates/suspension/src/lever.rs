/// The crank and strut geometry that turns a strut's travel into arm rotation.
///
/// Coordinates are in the arm's own plane, relative to the arm pivot: `along` points horizontally from
/// the pivot towards the wheel side of the arm (backwards for a trailing arm, forwards for a leading
/// one), `up` is the hull's z. The arm line is at `(cos β, −sin β)`; the crank pin sits at radius
/// `crank_radius_m` on the line at angle `β + crank_offset_rad`. The strut runs from the hull anchor to
/// the crank pin; its travel `s` is the shortening from the length it has at `extended_beta_rad`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StrutLever {
    /// Hull anchor of the strut, along the arm direction, m.
    pub anchor_along_m: f64,
    /// Hull anchor of the strut, up, m.
    pub anchor_up_m: f64,
    /// Distance from the pivot to the crank pin, m.
    pub crank_radius_m: f64,
    /// Angle of the crank ahead of the arm line, rad (same sense as `β`).
    pub crank_offset_rad: f64,
    /// Arm angle at which the strut is fully extended (travel zero), rad.
    pub extended_beta_rad: f64,
}

impl StrutLever {
    fn crank_pin(&self, beta_rad: f64) -> (f64, f64) {
        let a = beta_rad + self.crank_offset_rad;
        (
            self.crank_radius_m * a.cos(),
            -self.crank_radius_m * a.sin(),
        )
    }

    /// Strut length between anchor and crank pin, m.
    pub fn length_m(&self, beta_rad: f64) -> f64 {
        let (px, pz) = self.crank_pin(beta_rad);
        (px - self.anchor_along_m).hypot(pz - self.anchor_up_m)
    }

    /// `dL/dβ`, m/rad, in closed form.
    pub fn length_slope_m_per_rad(&self, beta_rad: f64) -> f64 {
        let (px, pz) = self.crank_pin(beta_rad);
        // d(pin)/dβ = (−r sin a, −r cos a) = (pz, −px)
        let (dx, dz) = (px - self.anchor_along_m, pz - self.anchor_up_m);
        (dx * pz - dz * px) / dx.hypot(dz)
    }

    /// Strut travel `s(β)` (compression positive), m.
    pub fn travel_m(&self, beta_rad: f64) -> f64 {
        self.length_m(self.extended_beta_rad) - self.length_m(beta_rad)
    }

    /// `ds/dβ`, m/rad.
    pub fn travel_slope_m_per_rad(&self, beta_rad: f64) -> f64 {
        -self.length_slope_m_per_rad(beta_rad)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slope_matches_a_finite_difference() {
        let lever = StrutLever {
            anchor_along_m: -0.55,
            anchor_up_m: 0.12,
            crank_radius_m: 0.16,
            crank_offset_rad: -1.4,
            extended_beta_rad: 0.7,
        };
        for i in 0..20 {
            let b = -0.2 + 0.05 * i as f64;
            let h = 1e-6;
            let fd = (lever.length_m(b + h) - lever.length_m(b - h)) / (2.0 * h);
            assert!((lever.length_slope_m_per_rad(b) - fd).abs() < 1e-8, "β={b}");
        }
        assert_eq!(lever.travel_m(0.7), 0.0);
    }
}
