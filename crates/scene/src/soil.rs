//! Named soils: the repository's copy of Wong's table (`data/soils.csv`), in SI units.

use crate::file::SoilParamsFile;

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

const SOILS_CSV: &str = include_str!("../../../data/soils.csv");

impl Soil {
    /// Bekker–Wong pressure at sinkage `z` under a patch of smaller side `b`, Pa.
    pub fn bekker_pressure_pa(&self, width_m: f64, sinkage_m: f64) -> f64 {
        (self.k_c / width_m + self.k_phi) * sinkage_m.max(0.0).powf(self.n)
    }

    /// Build from explicit parameters (file units).
    pub fn from_params(p: &SoilParamsFile) -> Soil {
        Soil {
            name: "custom".into(),
            description: "given by parameters".into(),
            n: p.n,
            k_c: p.k_c_kn_per_m_n1 * 1e3,
            k_phi: p.k_phi_kn_per_m_n2 * 1e3,
            cohesion_pa: p.cohesion_kpa * 1e3,
            friction_angle_rad: p.friction_angle_deg.to_radians(),
            janosi_k_m: p.janosi_k_m,
            unloading_stiffness_pa_per_m: p
                .unloading_stiffness_mpa_per_m
                .map_or(DEFAULT_UNLOADING_STIFFNESS_PA_PER_M, |v| v * 1e6),
            damping_pa_s_per_m: p
                .damping_kpa_s_per_m
                .map_or(DEFAULT_DAMPING_PA_S_PER_M, |v| v * 1e3),
        }
    }
}

/// Every soil of the table.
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
    fn the_table_loads_with_si_units() {
        let table = soil_table();
        assert_eq!(table.len(), 14);
        let sand = named_soil("dry_sand").unwrap();
        assert_eq!(sand.n, 1.1);
        assert_eq!(sand.k_phi, 1_528_430.0);
        assert!((sand.friction_angle_rad - 28f64.to_radians()).abs() < 1e-15);
        assert!(named_soil("moon_dust").is_none());
    }
}
