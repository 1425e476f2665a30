//! The soil types, owned by `tracksim-soil` and re-exported here for the scene's users: a scene's
//! `[[terrain.soil_patches]]` name a soil of Wong's table or give its parameters, and the loader
//! builds a [`Soil`] from them (checked by [`Soil::check`], reported against the file's keys).

pub use tracksim_soil::soil::{
    DEFAULT_DAMPING_PA_S_PER_M, DEFAULT_UNLOADING_STIFFNESS_PA_PER_M, Soil, named_soil, soil_table,
};

#[cfg(test)]
mod tests {
    use crate::SceneError;

    const PAPER: &str = include_str!("../../../scenes/paper-7wheel-torsion.toml");

    fn load_with_params(params: &str) -> Result<crate::Scene, SceneError> {
        let text = format!(
            "{PAPER}\n[[terrain.soil_patches]]\nsoil_params = {{ {params} }}\nx_min_m = 0.0\nx_max_m = 5.0\ny_min_m = -2.0\ny_max_m = 2.0\n"
        );
        crate::load_str("s.toml", &text, None)
    }

    const SAND: &str = "n = 1.1, k_c_kn_per_m_n1 = 0.99, k_phi_kn_per_m_n2 = 1528.43, cohesion_kpa = 1.04, friction_angle_deg = 28.0, janosi_k_m = 0.025";

    fn message(params: &str) -> String {
        load_with_params(params).unwrap_err().to_string()
    }

    #[test]
    fn soil_params_are_built_in_si_units() {
        let scene = load_with_params(SAND).unwrap();
        let soil = &scene.terrain.soil_patches[0].soil;
        assert_eq!(soil.name, "custom");
        assert_eq!(soil.k_phi, 1_528_430.0);
        assert_eq!(soil.friction_angle_rad, 28f64.to_radians());
        assert_eq!(soil, &{
            let mut s = tracksim_soil::named_soil("dry_sand").unwrap();
            s.name = "custom".into();
            s.description = "given by parameters".into();
            s
        });
    }

    #[test]
    fn bad_soil_params_name_the_key_and_the_value_as_written() {
        let k = "s.toml: terrain.soil_patches[0].soil_params";
        let with = |key: &str, value: &str| {
            let params: Vec<String> = SAND
                .split(", ")
                .map(|kv| {
                    if kv.starts_with(&format!("{key} =")) {
                        format!("{key} = {value}")
                    } else {
                        kv.to_string()
                    }
                })
                .collect();
            message(&params.join(", "))
        };
        assert_eq!(with("n", "0.0"), format!("{k}.n: must be positive, got 0"));
        assert_eq!(
            with("k_c_kn_per_m_n1", "-5.0"),
            format!("{k}.k_c_kn_per_m_n1: must not be negative, got -5")
        );
        assert_eq!(
            message(&SAND.replace("0.99", "0.0").replace("1528.43", "0.0")),
            format!("{k}.k_phi_kn_per_m_n2: k_c and k_phi cannot both be zero")
        );
        assert_eq!(
            with("friction_angle_deg", "90.0"),
            format!("{k}.friction_angle_deg: must be below 90°")
        );
        assert_eq!(
            with("janosi_k_m", "nan"),
            format!("{k}.janosi_k_m: must be a finite number, got NaN")
        );
        assert_eq!(
            message(&format!("{SAND}, unloading_stiffness_mpa_per_m = 0.0")),
            format!("{k}.unloading_stiffness_mpa_per_m: must be positive, got 0")
        );
        assert_eq!(
            message(&format!("{SAND}, damping_kpa_s_per_m = -1.5")),
            format!("{k}.damping_kpa_s_per_m: must not be negative, got -1.5")
        );
    }
}
