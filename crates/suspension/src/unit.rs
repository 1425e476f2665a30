use crate::{HydrogasStrut, TorsionBar};

/// The elastic element of one station: a torsion bar, or a hybrid unit of a torsion bar and a
/// hydrogas strut acting on the same arm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SpringUnit {
    /// A torsion bar alone.
    TorsionBar(TorsionBar),
    /// Torsion bar plus hydrogas strut.
    Hybrid {
        /// The torsion bar.
        bar: TorsionBar,
        /// The hydrogas strut.
        strut: HydrogasStrut,
    },
}

impl SpringUnit {
    /// The unit's torsion bar.
    pub fn bar(&self) -> &TorsionBar {
        match self {
            SpringUnit::TorsionBar(bar) | SpringUnit::Hybrid { bar, .. } => bar,
        }
    }

    /// Mutable access to the torsion bar (design mode changes its free angle).
    pub fn bar_mut(&mut self) -> &mut TorsionBar {
        match self {
            SpringUnit::TorsionBar(bar) | SpringUnit::Hybrid { bar, .. } => bar,
        }
    }

    /// The hydrogas strut of a hybrid unit.
    pub fn strut(&self) -> Option<&HydrogasStrut> {
        match self {
            SpringUnit::TorsionBar(_) => None,
            SpringUnit::Hybrid { strut, .. } => Some(strut),
        }
    }

    /// Short name of the kind of unit.
    pub fn kind(&self) -> &'static str {
        match self {
            SpringUnit::TorsionBar(_) => "torsion_bar",
            SpringUnit::Hybrid { .. } => "hybrid",
        }
    }

    /// Total elastic torque on the arm at `β`, N·m (positive pushes the wheel down).
    pub fn torque_nm(&self, beta_rad: f64) -> f64 {
        match self {
            SpringUnit::TorsionBar(bar) => bar.torque_nm(beta_rad),
            SpringUnit::Hybrid { bar, strut } => {
                bar.torque_nm(beta_rad) + strut.torque_nm(beta_rad)
            }
        }
    }

    /// `d(torque)/dβ`, N·m/rad.
    pub fn torque_slope_nm_per_rad(&self, beta_rad: f64) -> f64 {
        match self {
            SpringUnit::TorsionBar(bar) => bar.torque_slope_nm_per_rad(),
            SpringUnit::Hybrid { bar, strut } => {
                bar.torque_slope_nm_per_rad() + strut.torque_slope_nm_per_rad(beta_rad)
            }
        }
    }

    /// Damping torque of the unit itself (the strut's orifice), N·m.
    pub fn damping_torque_nm(&self, beta_rad: f64, beta_rate_rad_s: f64) -> f64 {
        match self {
            SpringUnit::TorsionBar(_) => 0.0,
            SpringUnit::Hybrid { strut, .. } => strut.damping_torque_nm(beta_rad, beta_rate_rad_s),
        }
    }
}
