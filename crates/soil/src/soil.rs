//! A soil's parameters in SI units: Bekker's pressure–sinkage law, the one check of the parameters,
//! and the named soils of Wong's table (`data/soils.csv`).

use std::f64::consts::FRAC_PI_2;

/// Bekker–Wong and Mohr–Coulomb parameters of a soil, SI units.
#[derive(Clone, Debug, PartialEq)]
pub struct Soil {
    /// Table name, or `custom`.
    pub name: String,
    /// Free text.
    pub description: String,
    /// Sinkage exponent `n`.
    pub n: f64,
    /// Cohesive modulus `k_c`, N/m^(n+1).
    pub k_c: f64,
    /// Frictional modulus `k_φ`, N/m^(n+2).
    pub k_phi: f64,
    /// Cohesion `c`, Pa.
    pub cohesion_pa: f64,
    /// Internal friction angle `φ`, rad.
    pub friction_angle_rad: f64,
    /// Janosi–Hanamoto shear deformation modulus `K`, m.
    pub janosi_k_m: f64,
    /// Elastic unloading/reloading stiffness `K_e`, Pa/m.
    pub unloading_stiffness_pa_per_m: f64,
    /// Vertical damping, Pa·s/m.
    pub damping_pa_s_per_m: f64,
}

/// Default `K_e`, Pa/m: the value of Chrono's SCM demos (their tables give none).
pub const DEFAULT_UNLOADING_STIFFNESS_PA_PER_M: f64 = 4.0e7;
/// Default vertical soil damping, Pa·s/m: the value of Chrono's SCM demos.
pub const DEFAULT_DAMPING_PA_S_PER_M: f64 = 3.0e4;

/// A parameter of [`Soil`], for [`SoilParamError`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SoilParam {
    /// `n`.
    N,
    /// `k_c`.
    KC,
    /// `k_phi`.
    KPhi,
    /// `cohesion_pa`.
    Cohesion,
    /// `friction_angle_rad`.
    FrictionAngle,
    /// `janosi_k_m`.
    JanosiK,
    /// `unloading_stiffness_pa_per_m`.
    UnloadingStiffness,
    /// `damping_pa_s_per_m`.
    Damping,
}

impl SoilParam {
    /// The field's name in [`Soil`].
    pub fn name(self) -> &'static str {
        match self {
            SoilParam::N => "n",
            SoilParam::KC => "k_c",
            SoilParam::KPhi => "k_phi",
            SoilParam::Cohesion => "cohesion_pa",
            SoilParam::FrictionAngle => "friction_angle_rad",
            SoilParam::JanosiK => "janosi_k_m",
            SoilParam::UnloadingStiffness => "unloading_stiffness_pa_per_m",
            SoilParam::Damping => "damping_pa_s_per_m",
        }
    }
}

/// What is wrong with a soil parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SoilProblem {
    /// NaN or infinite.
    #[error("must be a finite number")]
    NotFinite,
    /// Zero or negative where only positive values make sense.
    #[error("must be positive")]
    NotPositive,
    /// Negative.
    #[error("must not be negative")]
    Negative,
    /// `k_c = k_φ = 0`: the soil would carry nothing (reported on `k_phi`).
    #[error("k_c and k_phi cannot both be zero")]
    NoModulus,
    /// A friction angle of 90° or more.
    #[error("must be below 90°")]
    NotBelowRightAngle,
}

/// A soil parameter out of range: which, its value (SI) and what is wrong.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("soil parameter {} {problem}, got {value}", param.name())]
pub struct SoilParamError {
    /// The parameter.
    pub param: SoilParam,
    /// Its value, SI units.
    pub value: f64,
    /// What is wrong.
    pub problem: SoilProblem,
}

impl Soil {
    /// Bekker modulus `k_c/b + k_φ` for a contact patch of smaller side `b`, N/m^(n+2).
    pub fn bekker_modulus(&self, width_m: f64) -> f64 {
        self.k_c / width_m + self.k_phi
    }

    /// Bekker–Wong pressure `p = (k_c/b + k_φ)·zⁿ` at sinkage `z` under a patch of smaller side
    /// `b`, Pa (0 for `z ≤ 0`). The one place the law is written: the grid's loading, the closed
    /// forms and the plate test's comparison all call it.
    pub fn bekker_pressure_pa(&self, width_m: f64, sinkage_m: f64) -> f64 {
        self.bekker_modulus(width_m) * sinkage_m.max(0.0).powf(self.n)
    }

    /// The first parameter out of range, in field order: `n > 0`; `k_c`, `k_φ ≥ 0`, not both 0;
    /// `c ≥ 0`; `0 ≤ φ < 90°`; `K > 0`; `K_e > 0`; damping `≥ 0`; all finite. The scene loader
    /// reports it against the file's key, the grid refuses to build on it.
    pub fn check(&self) -> Result<(), SoilParamError> {
        use SoilProblem::*;
        let fail = |param, value, problem| SoilParamError {
            param,
            value,
            problem,
        };
        let holds = |param, value: f64, ok: bool, problem| {
            if !value.is_finite() {
                Err(fail(param, value, NotFinite))
            } else if !ok {
                Err(fail(param, value, problem))
            } else {
                Ok(())
            }
        };
        let positive = |param, value: f64| holds(param, value, value > 0.0, NotPositive);
        let non_negative = |param, value: f64| holds(param, value, value >= 0.0, Negative);
        positive(SoilParam::N, self.n)?;
        non_negative(SoilParam::KC, self.k_c)?;
        non_negative(SoilParam::KPhi, self.k_phi)?;
        if self.k_c + self.k_phi <= 0.0 {
            return Err(fail(SoilParam::KPhi, self.k_phi, NoModulus));
        }
        non_negative(SoilParam::Cohesion, self.cohesion_pa)?;
        non_negative(SoilParam::FrictionAngle, self.friction_angle_rad)?;
        if self.friction_angle_rad >= FRAC_PI_2 {
            return Err(fail(
                SoilParam::FrictionAngle,
                self.friction_angle_rad,
                NotBelowRightAngle,
            ));
        }
        positive(SoilParam::JanosiK, self.janosi_k_m)?;
        positive(
            SoilParam::UnloadingStiffness,
            self.unloading_stiffness_pa_per_m,
        )?;
        non_negative(SoilParam::Damping, self.damping_pa_s_per_m)
    }
}

const SOILS_CSV: &str = include_str!("../../../data/soils.csv");

/// Every soil of the table, converted from its units (kN/m^(n+1), kN/m^(n+2), kPa, degrees) to SI,
/// with the default `K_e` and damping.
pub fn soil_table() -> Vec<Soil> {
    let mut reader = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .from_reader(SOILS_CSV.as_bytes());
    reader
        .records()
        .map(|r| {
            let r = r.expect("data/soils.csv is well formed");
            let num = |i: usize| -> f64 { r[i].trim().parse().expect("numeric soil field") };
            Soil {
                name: r[0].to_string(),
                description: r[1].to_string(),
                n: num(2),
                k_c: num(3) * 1e3,
                k_phi: num(4) * 1e3,
                cohesion_pa: num(5) * 1e3,
                friction_angle_rad: num(6).to_radians(),
                janosi_k_m: num(7),
                unloading_stiffness_pa_per_m: DEFAULT_UNLOADING_STIFFNESS_PA_PER_M,
                damping_pa_s_per_m: DEFAULT_DAMPING_PA_S_PER_M,
            }
        })
        .collect()
}

/// A soil of the table by name.
pub fn named_soil(name: &str) -> Option<Soil> {
    soil_table().into_iter().find(|s| s.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_loads_with_si_units_and_passes_the_check() {
        let table = soil_table();
        assert_eq!(table.len(), 14);
        for soil in &table {
            assert_eq!(soil.check(), Ok(()), "{}", soil.name);
        }
        let sand = named_soil("dry_sand").unwrap();
        assert_eq!(sand.n, 1.1);
        assert_eq!(sand.k_phi, 1_528_430.0);
        assert!((sand.friction_angle_rad - 28f64.to_radians()).abs() < 1e-15);
        assert!(named_soil("moon_dust").is_none());
    }

    #[test]
    fn the_check_names_the_first_bad_parameter() {
        let sand = named_soil("dry_sand").unwrap();
        let bad = |f: fn(&mut Soil)| {
            let mut s = sand.clone();
            f(&mut s);
            s.check().unwrap_err()
        };
        let e = bad(|s| s.n = 0.0);
        assert_eq!(
            (e.param, e.problem),
            (SoilParam::N, SoilProblem::NotPositive)
        );
        let e = bad(|s| {
            s.k_c = 0.0;
            s.k_phi = 0.0;
        });
        assert_eq!(
            (e.param, e.problem),
            (SoilParam::KPhi, SoilProblem::NoModulus)
        );
        let e = bad(|s| s.friction_angle_rad = FRAC_PI_2);
        assert_eq!(e.problem, SoilProblem::NotBelowRightAngle);
        let e = bad(|s| s.damping_pa_s_per_m = f64::NAN);
        assert_eq!(
            (e.param, e.problem),
            (SoilParam::Damping, SoilProblem::NotFinite)
        );
        assert_eq!(
            bad(|s| s.cohesion_pa = -1.0).to_string(),
            "soil parameter cohesion_pa must not be negative, got -1"
        );
    }
}
