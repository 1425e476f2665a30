use crate::StrutLever;

/// How a damper's force grows with its speed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DamperLaw {
    /// Force (or torque) proportional to speed.
    Linear {
        /// N·s/m for a linear damper, N·m·s/rad for a rotary one.
        coefficient: f64,
    },
    /// Force proportional to speed squared, opposing the motion (an orifice).
    Quadratic {
        /// N·s²/m² for a linear damper, N·m·s²/rad² for a rotary one.
        coefficient: f64,
    },
}

impl DamperLaw {
    fn resisting(&self, speed: f64) -> f64 {
        match *self {
            DamperLaw::Linear { coefficient } => -coefficient * speed,
            DamperLaw::Quadratic { coefficient } => -coefficient * speed * speed.abs(),
        }
    }
}

/// A shock absorber on a station.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Damper {
    /// A rotary (vane) damper about the arm pivot.
    Rotary(DamperLaw),
    /// A telescopic damper between a hull anchor and a point on the arm.
    Linear {
        /// Force law on the damper's stroke speed.
        law: DamperLaw,
        /// Where it sits.
        lever: StrutLever,
    },
}

impl Damper {
    /// Damping torque on the arm, N·m, at arm angle `β` and rate `β̇`. It never adds energy.
    pub fn torque_nm(&self, beta_rad: f64, beta_rate_rad_s: f64) -> f64 {
        match self {
            Damper::Rotary(law) => law.resisting(beta_rate_rad_s),
            Damper::Linear { law, lever } => {
                let dl = lever.length_slope_m_per_rad(beta_rad);
                law.resisting(dl * beta_rate_rad_s) * dl
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dampers_dissipate() {
        let lever = StrutLever {
            anchor_along_m: 0.1,
            anchor_up_m: 0.5,
            crank_radius_m: 0.3,
            crank_offset_rad: 0.0,
            extended_beta_rad: 0.6,
        };
        let dampers = [
            Damper::Rotary(DamperLaw::Linear { coefficient: 3e3 }),
            Damper::Linear {
                law: DamperLaw::Quadratic { coefficient: 1e4 },
                lever,
            },
        ];
        for d in dampers {
            for rate in [-1.0, -0.01, 0.01, 1.0] {
                assert!(d.torque_nm(0.3, rate) * rate < 0.0);
            }
            assert_eq!(d.torque_nm(0.3, 0.0), 0.0);
        }
    }
}
