//! `tracksim plate-test`: the bevameter — a rigid plate pressed into a soil patch at constant slow
//! speed, then unloaded; pressure against sinkage, beside Bekker's law.

use anyhow::{Result, bail};
use clap::Args;
use tracksim_soil::experiments::{Phase, PlateTestConfig, plate_sinkage_test};

use crate::output::Table;

#[derive(Args, Debug)]
pub struct PlateTestArgs {
    /// Soil name from the soil table (`data/soils.csv`).
    #[arg(long)]
    pub soil: String,
    /// Plate width (its smaller side, the Bekker width), m.
    #[arg(long)]
    pub plate_width_m: f64,
    /// Plate length, m.
    #[arg(long)]
    pub plate_length_m: f64,
    /// Sinkage at which loading turns to unloading, m.
    #[arg(long)]
    pub max_sinkage_m: f64,
    /// One JSON object on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
}

pub fn plate_test(a: PlateTestArgs) -> Result<()> {
    for (flag, v) in [
        ("--plate-width-m", a.plate_width_m),
        ("--plate-length-m", a.plate_length_m),
        ("--max-sinkage-m", a.max_sinkage_m),
    ] {
        if !(v.is_finite() && v > 0.0) {
            bail!("{flag}: must be a positive number of metres, got {v}");
        }
    }
    let Some(soil) = tracksim_scene::soil::named_soil(&a.soil) else {
        let names: Vec<_> = tracksim_scene::soil::soil_table()
            .into_iter()
            .map(|s| s.name)
            .collect();
        bail!(
            "--soil: unknown soil `{}`; known soils: {}",
            a.soil,
            names.join(", ")
        );
    };
    let result = plate_sinkage_test(
        &soil,
        &PlateTestConfig::new(a.plate_width_m, a.plate_length_m, a.max_sinkage_m),
    );
    if a.json {
        let mut out = std::io::stdout().lock();
        serde_json::to_writer_pretty(&mut out, &result)?;
        use std::io::Write;
        writeln!(out)?;
        return Ok(());
    }
    let b = a.plate_width_m.min(a.plate_length_m);
    println!(
        "plate test on {} ({}): plate {} x {} m, to {} m; Bekker: p = (k_c/b + k_phi)·z^n with k_c = {:.2} kN/m^(n+1), k_phi = {:.2} kN/m^(n+2), n = {}",
        soil.name,
        soil.description,
        a.plate_width_m,
        a.plate_length_m,
        a.max_sinkage_m,
        soil.k_c / 1e3,
        soil.k_phi / 1e3,
        soil.n
    );
    let mut t = Table::new(&["phase", "sinkage_mm", "pressure_kPa", "bekker_kPa"]);
    // Every tenth sample keeps the table readable; --json has them all.
    for s in result.samples.iter().step_by(10) {
        let (phase, bekker) = match s.phase {
            Phase::Load => (
                "load",
                format!("{:.2}", soil.bekker_pressure_pa(b, s.sinkage_m) / 1e3),
            ),
            Phase::Unload => ("unload", "-".to_string()),
        };
        t.row(vec![
            phase.to_string(),
            format!("{:.2}", 1e3 * s.sinkage_m),
            format!("{:.2}", s.pressure_pa / 1e3),
            bekker,
        ]);
    }
    print!("{}", t.render());
    Ok(())
}
