//! Validation and unit conversion from [`crate::file`] to [`crate::model`].

use std::collections::BTreeMap;
use std::path::Path;

use nalgebra::Vector3;
use tracksim_soil::{
    DEFAULT_DAMPING_PA_S_PER_M, DEFAULT_UNLOADING_STIFFNESS_PA_PER_M, Soil, SoilParam, SoilProblem,
    named_soil, soil_table,
};
use tracksim_suspension::{Damper, DamperLaw, HydrogasStrut, SpringUnit, StrutLever, TorsionBar};

use crate::SceneError;
use crate::file::*;
use crate::limits;
use crate::model::*;
use crate::reference::{self, WheelLoadTable};

/// Collects the file name for messages.
pub(crate) struct Resolver<'a> {
    pub file: &'a str,
    /// Directory relative paths in the scene are taken from (None for embedded scenes).
    pub base_dir: Option<&'a Path>,
}

type R<T> = Result<T, SceneError>;

impl Resolver<'_> {
    fn err(&self, key: impl Into<String>, message: impl Into<String>) -> SceneError {
        SceneError::Invalid {
            file: self.file.to_string(),
            key: key.into(),
            message: message.into(),
        }
    }

    fn finite(&self, key: &str, v: f64) -> R<f64> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.err(key, format!("must be a finite number, got {v}")))
        }
    }

    fn positive(&self, key: &str, v: f64) -> R<f64> {
        self.finite(key, v)?;
        if v > 0.0 {
            Ok(v)
        } else {
            Err(self.err(key, format!("must be positive, got {v}")))
        }
    }

    /// A count that must be at least 1 and at most `max` (substeps, iterations, threads), when
    /// given.
    fn count(&self, key: &str, v: Option<u32>, max: u32) -> R<Option<u32>> {
        match v {
            Some(0) => Err(self.err(key, "must be at least 1")),
            Some(n) if n > max => Err(self.err(key, format!("must be at most {max}, got {n}"))),
            v => Ok(v),
        }
    }

    /// A value that must lie in `lo..=hi`.
    fn within(&self, key: &str, v: f64, (lo, hi): (f64, f64)) -> R<f64> {
        self.finite(key, v)?;
        if (lo..=hi).contains(&v) {
            Ok(v)
        } else {
            Err(self.err(key, format!("must be between {lo} and {hi}, got {v}")))
        }
    }

    fn non_negative(&self, key: &str, v: f64) -> R<f64> {
        self.finite(key, v)?;
        if v >= 0.0 {
            Ok(v)
        } else {
            Err(self.err(key, format!("must not be negative, got {v}")))
        }
    }

    /// A size of a part (a length, radius, width or thickness): positive and at most
    /// [`limits::MAX_SIZE_M`].
    fn size(&self, key: &str, v: f64) -> R<f64> {
        self.positive(key, v)?;
        if v <= limits::MAX_SIZE_M {
            Ok(v)
        } else {
            Err(self.err(
                key,
                format!("must be at most {} m, got {v}", limits::MAX_SIZE_M),
            ))
        }
    }

    /// A position in hull coordinates: finite and within [`limits::MAX_POSITION_M`] of the origin.
    fn position(&self, key: &str, v: f64) -> R<f64> {
        self.finite(key, v)?;
        if v.abs() <= limits::MAX_POSITION_M {
            Ok(v)
        } else {
            Err(self.err(
                key,
                format!(
                    "a position on the vehicle must lie within {} m of the hull origin, got {v}",
                    limits::MAX_POSITION_M
                ),
            ))
        }
    }

    /// [`Self::position`] for each component.
    fn position3(&self, key: &str, v: [f64; 3]) -> R<Vector3<f64>> {
        for (i, c) in v.iter().enumerate() {
            self.position(&format!("{key}[{i}]"), *c)?;
        }
        Ok(Vector3::from(v))
    }

    pub fn scene(&self, name_from_path: &str, text: &str, file: SceneFile) -> R<Scene> {
        let vehicle = self.vehicle(&file.vehicle)?;
        let track = file
            .track
            .as_ref()
            .map(|t| self.track(t, &vehicle))
            .transpose()?;
        let terrain = self.terrain(&file.terrain)?;
        let solver = self.solver(&file.solver)?;
        if let Some(t) = &track
            && (t.solver.dt_s.is_some() || t.solver.substeps.is_some())
        {
            self.substep_rate(
                "track.solver",
                t.solver.substeps.unwrap_or(solver.substeps),
                t.solver.dt_s.unwrap_or(solver.dt_s),
            )?;
        }
        let settle = self.settle(&file.settle)?;
        let outputs = Outputs {
            mcap: file.outputs.mcap.clone(),
            json: file.outputs.json.clone(),
            record_rate_hz: match file.outputs.record_rate_hz {
                Some(v) => self.within(
                    "outputs.record_rate_hz",
                    v,
                    (f64::MIN_POSITIVE, limits::MAX_RECORD_RATE_HZ),
                )?,
                None => 50.0,
            },
        };
        let reference = file
            .reference
            .as_ref()
            .map(|r| self.reference(r, &vehicle))
            .transpose()?;
        let expect = match &file.expect {
            Some(e) => self.expect(e, &vehicle, reference.is_some(), "expect")?,
            None => Expectations::default(),
        };
        let drive = file
            .drive
            .as_ref()
            .map(|d| self.drive(d, track.is_some()))
            .transpose()?;
        Ok(Scene {
            drive,
            expect,
            name: file
                .name
                .clone()
                .unwrap_or_else(|| name_from_path.to_string()),
            description: file.description.clone().unwrap_or_default(),
            source: SceneSource {
                path: self.file.to_string(),
                text: text.to_string(),
            },
            vehicle,
            track,
            terrain,
            solver,
            settle,
            outputs,
            reference,
        })
    }

    fn vehicle(&self, v: &VehicleFile) -> R<Vehicle> {
        let h = &v.hull;
        let size = Vector3::new(
            self.size("vehicle.hull.length_m", h.length_m)?,
            self.size("vehicle.hull.width_m", h.width_m)?,
            self.size("vehicle.hull.height_m", h.height_m)?,
        );
        let mass = self.positive("vehicle.hull.mass_kg", h.mass_kg)?;
        let inertia = match h.inertia_kg_m2 {
            Some(i) => {
                for (k, c) in i.iter().enumerate() {
                    self.positive(&format!("vehicle.hull.inertia_kg_m2[{k}]"), *c)?;
                }
                Vector3::from(i)
            }
            // A solid box of the hull's size.
            None => Vector3::new(
                mass * (size.y.powi(2) + size.z.powi(2)) / 12.0,
                mass * (size.x.powi(2) + size.z.powi(2)) / 12.0,
                mass * (size.x.powi(2) + size.y.powi(2)) / 12.0,
            ),
        };
        let hull = Hull {
            mass_kg: mass,
            cg_m: self.position3("vehicle.hull.cg_m", h.cg_m)?,
            inertia_kg_m2: inertia,
            size_m: size,
            design_clearance_m: h
                .clearance_m
                .map(|c| self.positive("vehicle.hull.clearance_m", c))
                .transpose()?,
        };
        let f = self.non_negative(
            "vehicle.rolling_resistance_coefficient",
            v.rolling_resistance_coefficient,
        )?;

        let wheels = self.templates("vehicle.wheels", &v.wheels, |k, w| self.wheel(k, w))?;
        let arms = self.templates("vehicle.arms", &v.arms, |k, a| self.arm(k, a))?;
        let springs = self.templates("vehicle.springs", &v.springs, |k, s| self.spring(k, s))?;
        let dampers = self.templates("vehicle.dampers", &v.dampers, |k, d| self.damper(k, d))?;
        let lib = Templates {
            wheels,
            arms,
            springs,
            dampers,
        };

        if v.left.is_empty() {
            return Err(self.err("vehicle.left", "needs at least one station"));
        }
        for (key, n) in [
            ("vehicle.left", v.left.len()),
            ("vehicle.right", v.right.as_ref().map_or(0, Vec::len)),
        ] {
            if n > limits::MAX_STATIONS_PER_SIDE {
                return Err(self.err(
                    key,
                    format!(
                        "at most {} stations a side, got {n}",
                        limits::MAX_STATIONS_PER_SIDE
                    ),
                ));
            }
        }
        let mut stations = Vec::new();
        for (i, s) in v.left.iter().enumerate() {
            stations.push(self.station(
                Side::Left,
                i,
                s,
                &format!("vehicle.left[{i}]"),
                &lib,
                false,
            )?);
        }
        match &v.right {
            Some(right) => {
                if right.is_empty() {
                    return Err(self.err(
                        "vehicle.right",
                        "needs at least one station (or leave it out to mirror the left)",
                    ));
                }
                for (i, s) in right.iter().enumerate() {
                    stations.push(self.station(
                        Side::Right,
                        i,
                        s,
                        &format!("vehicle.right[{i}]"),
                        &lib,
                        false,
                    )?);
                }
            }
            None => {
                for (i, s) in v.left.iter().enumerate() {
                    let key = format!("vehicle.left[{i}] (mirrored to the right)");
                    stations.push(self.station(Side::Right, i, s, &key, &lib, true)?);
                }
            }
        }
        for side in [Side::Left, Side::Right] {
            let on_side: Vec<_> = stations.iter().filter(|s| s.side == side).collect();
            for pair in on_side.windows(2) {
                let x = |s: &Station| {
                    s.wheel_centre_m(0.5 * (s.arm.bump_stop_rad + s.arm.rebound_stop_rad))
                        .x
                };
                if x(pair[1]) >= x(pair[0]) {
                    return Err(self.err(
                        &pair[1].key,
                        format!("stations must be listed from the front: this wheel is not behind the one of {}", pair[0].key),
                    ));
                }
            }
        }
        Ok(Vehicle {
            hull,
            stations,
            rolling_resistance_coefficient: f,
        })
    }

    fn templates<F, T>(
        &self,
        key: &str,
        map: &BTreeMap<String, F>,
        f: impl Fn(&str, &F) -> R<T>,
    ) -> R<BTreeMap<String, T>> {
        map.iter()
            .map(|(name, v)| Ok((name.clone(), f(&format!("{key}.{name}"), v)?)))
            .collect()
    }

    fn wheel(&self, key: &str, w: &WheelFile) -> R<RoadWheel> {
        let r = self.size(&format!("{key}.radius_m"), w.radius_m)?;
        let width = self.size(&format!("{key}.width_m"), w.width_m)?;
        let m = self.positive(&format!("{key}.mass_kg"), w.mass_kg)?;
        let gap = self.non_negative(&format!("{key}.twin_gap_m"), w.twin_gap_m)?;
        if gap >= width {
            return Err(self.err(
                format!("{key}.twin_gap_m"),
                format!("the gap between the discs ({gap} m) must be smaller than the wheel width ({width} m)"),
            ));
        }
        let (axial, diametral) = match w.inertia_kg_m2 {
            Some([a, d]) => (
                self.positive(&format!("{key}.inertia_kg_m2[0]"), a)?,
                self.positive(&format!("{key}.inertia_kg_m2[1]"), d)?,
            ),
            // A solid disc.
            None => (m * r * r / 2.0, m * (3.0 * r * r + width * width) / 12.0),
        };
        Ok(RoadWheel {
            radius_m: r,
            width_m: width,
            mass_kg: m,
            inertia_axial_kg_m2: axial,
            inertia_diametral_kg_m2: diametral,
            twin_gap_m: gap,
        })
    }

    fn arm(&self, key: &str, a: &ArmFile) -> R<RoadArm> {
        let len = self.size(&format!("{key}.length_m"), a.length_m)?;
        let m = self.positive(&format!("{key}.mass_kg"), a.mass_kg)?;
        let cg = match a.cg_from_pivot_m {
            Some(c) => self.non_negative(&format!("{key}.cg_from_pivot_m"), c)?,
            None => len / 2.0,
        };
        if cg > len {
            return Err(self.err(
                format!("{key}.cg_from_pivot_m"),
                format!("the arm's centre of mass must lie between its pivot and its wheel (0 to length_m = {len} m), got {cg} m"),
            ));
        }
        let inertia = match a.inertia_kg_m2 {
            Some(i) => self.positive(&format!("{key}.inertia_kg_m2"), i)?,
            // A slender rod.
            None => m * len * len / 12.0,
        };
        let bump = self.finite(&format!("{key}.bump_stop_deg"), a.bump_stop_deg)?;
        let rebound = self.finite(&format!("{key}.rebound_stop_deg"), a.rebound_stop_deg)?;
        if !(-90.0..90.0).contains(&bump) || !(-90.0..90.0).contains(&rebound) {
            return Err(self.err(
                format!("{key}.bump_stop_deg"),
                "arm stops must lie between -90° and 90° from the hull's horizontal",
            ));
        }
        if bump >= rebound {
            return Err(self.err(
                format!("{key}.bump_stop_deg"),
                format!("the bump stop ({bump}°) must be below the rebound stop ({rebound}°)"),
            ));
        }
        Ok(RoadArm {
            direction: match a.direction {
                ArmDirectionFile::Trailing => ArmDirection::Trailing,
                ArmDirectionFile::Leading => ArmDirection::Leading,
            },
            length_m: len,
            mass_kg: m,
            cg_from_pivot_m: cg,
            inertia_kg_m2: inertia,
            bump_stop_rad: bump.to_radians(),
            rebound_stop_rad: rebound.to_radians(),
        })
    }

    fn lever(&self, key: &str, l: &LeverFile, extended_beta_rad: f64) -> R<StrutLever> {
        let lever = StrutLever {
            anchor_along_m: self.finite(&format!("{key}.anchor_along_m"), l.anchor_along_m)?,
            anchor_up_m: self.finite(&format!("{key}.anchor_up_m"), l.anchor_up_m)?,
            crank_radius_m: self.positive(&format!("{key}.crank_radius_m"), l.crank_radius_m)?,
            crank_offset_rad: self
                .finite(&format!("{key}.crank_offset_deg"), l.crank_offset_deg)?
                .to_radians(),
            extended_beta_rad,
        };
        if lever.length_m(extended_beta_rad) < 1e-3 {
            return Err(self.err(key, "the strut anchor coincides with the crank pin"));
        }
        Ok(lever)
    }

    /// Springs are resolved with a placeholder free angle; each station sets its own.
    fn spring(&self, key: &str, s: &SpringFile) -> R<SpringUnit> {
        let tb = &s.torsion_bar;
        let bar = TorsionBar {
            shear_modulus_pa: self.positive(
                &format!("{key}.torsion_bar.shear_modulus_gpa"),
                tb.shear_modulus_gpa,
            )? * 1e9,
            diameter_m: self.positive(&format!("{key}.torsion_bar.diameter_m"), tb.diameter_m)?,
            active_length_m: self.positive(
                &format!("{key}.torsion_bar.active_length_m"),
                tb.active_length_m,
            )?,
            free_angle_rad: 0.0,
        };
        if bar.diameter_m >= bar.active_length_m {
            return Err(self.err(
                format!("{key}.torsion_bar.diameter_m"),
                format!(
                    "a torsion bar's diameter must be smaller than its active length ({} m), got {} m",
                    bar.active_length_m, bar.diameter_m
                ),
            ));
        }
        let Some(h) = &s.hydrogas else {
            return Ok(SpringUnit::TorsionBar(bar));
        };
        let hk = format!("{key}.hydrogas");
        let d = self.positive(&format!("{hk}.piston_diameter_m"), h.piston_diameter_m)?;
        let p_atm = self.non_negative(
            &format!("{hk}.atmospheric_pressure_kpa"),
            h.atmospheric_pressure_kpa,
        )? * 1e3;
        let p0 = self.positive(&format!("{hk}.charge_pressure_mpa"), h.charge_pressure_mpa)? * 1e6;
        if p0 <= p_atm {
            return Err(self.err(
                format!("{hk}.charge_pressure_mpa"),
                "the charge pressure (absolute) must exceed the atmospheric pressure",
            ));
        }
        let gamma = self.positive(&format!("{hk}.polytropic_index"), h.polytropic_index)?;
        if !(1.0..=1.7).contains(&gamma) {
            return Err(self.err(
                format!("{hk}.polytropic_index"),
                format!("must be between 1 (isothermal) and 1.7, got {gamma}"),
            ));
        }
        let extended = self
            .finite(&format!("{hk}.extended_beta_deg"), h.extended_beta_deg)?
            .to_radians();
        let strut = HydrogasStrut {
            piston_area_m2: std::f64::consts::PI * d * d / 4.0,
            charge_pressure_pa: p0,
            gas_volume_m3: self.positive(&format!("{hk}.gas_volume_l"), h.gas_volume_l)? * 1e-3,
            polytropic_index: gamma,
            atmospheric_pressure_pa: p_atm,
            damping_linear_n_s_per_m: self
                .non_negative(&format!("{hk}.damping_n_s_per_m"), h.damping_n_s_per_m)?,
            damping_quadratic_n_s2_per_m2: self
                .non_negative(&format!("{hk}.damping_n_s2_per_m2"), h.damping_n_s2_per_m2)?,
            lever: self.lever(&format!("{hk}.lever"), &h.lever, extended)?,
        };
        Ok(SpringUnit::Hybrid { bar, strut })
    }

    fn damper(&self, key: &str, d: &DamperFile) -> R<Damper> {
        let pick = |pairs: &[(&str, Option<f64>, bool)]| -> R<DamperLaw> {
            let given: Vec<_> = pairs.iter().filter(|p| p.1.is_some()).collect();
            let names: Vec<_> = pairs.iter().map(|p| p.0).collect();
            match given.as_slice() {
                [(name, Some(v), quadratic)] => {
                    let c = self.positive(&format!("{key}.{name}"), *v)?;
                    Ok(if *quadratic {
                        DamperLaw::Quadratic { coefficient: c }
                    } else {
                        DamperLaw::Linear { coefficient: c }
                    })
                }
                _ => Err(self.err(key, format!("give exactly one of {}", names.join(", ")))),
            }
        };
        match d.kind {
            DamperKindFile::Rotary => {
                if d.coefficient_n_s_per_m.is_some()
                    || d.coefficient_n_s2_per_m2.is_some()
                    || d.lever.is_some()
                {
                    return Err(self.err(key, "a rotary damper takes coefficient_nm_s_per_rad or coefficient_nm_s2_per_rad2, and no lever"));
                }
                Ok(Damper::Rotary(pick(&[
                    (
                        "coefficient_nm_s_per_rad",
                        d.coefficient_nm_s_per_rad,
                        false,
                    ),
                    (
                        "coefficient_nm_s2_per_rad2",
                        d.coefficient_nm_s2_per_rad2,
                        true,
                    ),
                ])?))
            }
            DamperKindFile::Linear => {
                if d.coefficient_nm_s_per_rad.is_some() || d.coefficient_nm_s2_per_rad2.is_some() {
                    return Err(self.err(
                        key,
                        "a linear damper takes coefficient_n_s_per_m or coefficient_n_s2_per_m2",
                    ));
                }
                let law = pick(&[
                    ("coefficient_n_s_per_m", d.coefficient_n_s_per_m, false),
                    ("coefficient_n_s2_per_m2", d.coefficient_n_s2_per_m2, true),
                ])?;
                let Some(lever) = &d.lever else {
                    return Err(self.err(
                        format!("{key}.lever"),
                        "a linear damper needs its lever geometry",
                    ));
                };
                Ok(Damper::Linear {
                    law,
                    lever: self.lever(&format!("{key}.lever"), lever, 0.0)?,
                })
            }
        }
    }

    fn station(
        &self,
        side: Side,
        i: usize,
        s: &StationFile,
        key: &str,
        lib: &Templates,
        mirrored: bool,
    ) -> R<Station> {
        let find = |kind: &str, name: &str| -> SceneError {
            let names: Vec<_> = match kind {
                "wheel" => lib.wheels.keys().collect(),
                "arm" => lib.arms.keys().collect(),
                "spring" => lib.springs.keys().collect(),
                _ => lib.dampers.keys().collect(),
            };
            self.err(
                format!("{key}.{kind}"),
                format!(
                    "no {kind} named `{name}` in vehicle.{kind}s (defined: {})",
                    if names.is_empty() {
                        "none".to_string()
                    } else {
                        names
                            .iter()
                            .map(|n| format!("`{n}`"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    }
                ),
            )
        };
        let arm = *lib.arms.get(&s.arm).ok_or_else(|| find("arm", &s.arm))?;
        let wheel = *lib
            .wheels
            .get(&s.wheel)
            .ok_or_else(|| find("wheel", &s.wheel))?;
        let mut spring = *lib
            .springs
            .get(&s.spring)
            .ok_or_else(|| find("spring", &s.spring))?;
        let damper = match &s.damper {
            Some(d) => Some(*lib.dampers.get(d).ok_or_else(|| find("damper", d))?),
            None => None,
        };
        let free = self.finite(&format!("{key}.free_angle_deg"), s.free_angle_deg)?;
        if !(-90.0..=120.0).contains(&free) {
            return Err(self.err(
                format!("{key}.free_angle_deg"),
                format!("{free}° is not a plausible torsion-bar free angle (−90° to 120°)"),
            ));
        }
        spring.bar_mut().free_angle_rad = free.to_radians();
        let mut pivot = self.position3(&format!("{key}.pivot_m"), s.pivot_m)?;
        let mut wheel_y = match s.wheel_y_m {
            Some(y) => self.position(&format!("{key}.wheel_y_m"), y)?,
            None => pivot.y,
        };
        if mirrored {
            pivot.y = -pivot.y;
            wheel_y = -wheel_y;
        }
        let (ok, want) = match side {
            Side::Left => (pivot.y > 0.0 && wheel_y > 0.0, "positive (left is +y)"),
            Side::Right => (pivot.y < 0.0 && wheel_y < 0.0, "negative (right is −y)"),
        };
        if !ok {
            return Err(self.err(
                format!("{key}.pivot_m[1]"),
                format!("pivot and wheel y must be {want}"),
            ));
        }
        Ok(Station {
            side,
            index: i + 1,
            key: key.to_string(),
            pivot_m: pivot,
            wheel_y_m: wheel_y,
            arm,
            wheel,
            spring,
            damper,
        })
    }

    fn track(&self, t: &TrackFile, vehicle: &Vehicle) -> R<Track> {
        let k = "track";
        if !(8..=limits::MAX_SHOES_PER_SIDE).contains(&t.shoes_per_side) {
            return Err(self.err(
                format!("{k}.shoes_per_side"),
                format!(
                    "a loop needs 8 to {} shoes, got {}",
                    limits::MAX_SHOES_PER_SIDE,
                    t.shoes_per_side
                ),
            ));
        }
        if t.return_rollers.len() > limits::MAX_RETURN_ROLLERS {
            return Err(self.err(
                format!("{k}.return_rollers"),
                format!(
                    "at most {} return rollers, got {}",
                    limits::MAX_RETURN_ROLLERS,
                    t.return_rollers.len()
                ),
            ));
        }
        let pitch = self.size(&format!("{k}.pitch_m"), t.pitch_m)?;
        let ls = match t.shoe_pin_spacing_m {
            Some(v) => self.positive(&format!("{k}.shoe_pin_spacing_m"), v)?,
            None => 0.65 * pitch,
        };
        if ls >= pitch - 1e-3 {
            return Err(self.err(
                format!("{k}.shoe_pin_spacing_m"),
                format!("the shoe's pins ({ls} m apart) leave no room for the end connector in a pitch of {pitch} m"),
            ));
        }
        let lc = pitch - ls;
        let width = self.size(&format!("{k}.width_m"), t.width_m)?;
        let pad_len = match t.pad_length_m {
            Some(v) => self.size(&format!("{k}.pad_length_m"), v)?,
            None => pitch - 0.004,
        };
        if pad_len > pitch {
            return Err(self.err(
                format!("{k}.pad_length_m"),
                format!("the pad ({pad_len} m) is longer than the pitch ({pitch} m)"),
            ));
        }
        let pad = self.size(&format!("{k}.pad_thickness_m"), t.pad_thickness_m)?;
        let rubber = match t.rubber_pad_thickness_m {
            0.0 => 0.0,
            v => self.size(&format!("{k}.rubber_pad_thickness_m"), v)?,
        };
        let shoe_mass = self.positive(&format!("{k}.shoe_mass_kg"), t.shoe_mass_kg)?;
        let conn_mass =
            self.non_negative(&format!("{k}.connector_mass_kg"), t.connector_mass_kg)?;
        let inertia3 = |key: &str, v: Option<[f64; 3]>, dflt: Vector3<f64>| -> R<Vector3<f64>> {
            match v {
                Some(i) => {
                    for (n, c) in i.iter().enumerate() {
                        self.positive(&format!("{k}.{key}[{n}]"), *c)?;
                    }
                    Ok(Vector3::from(i))
                }
                None => Ok(dflt),
            }
        };
        let h = pad + rubber;
        let shoe_inertia = inertia3(
            "shoe_inertia_kg_m2",
            t.shoe_inertia_kg_m2,
            Vector3::new(
                shoe_mass * (width * width + h * h) / 12.0,
                shoe_mass * (pad_len * pad_len + h * h) / 12.0,
                shoe_mass * (pad_len * pad_len + width * width) / 12.0,
            ),
        )?;
        let conn_r = match t.connector_radius_m {
            Some(v) => self.size(&format!("{k}.connector_radius_m"), v)?,
            None => 0.02,
        };
        let conn_m = conn_mass.max(1e-3);
        let conn_inertia = inertia3(
            "connector_inertia_kg_m2",
            t.connector_inertia_kg_m2,
            Vector3::new(
                conn_m * (width * width) / 12.0,
                conn_m * (lc * lc) / 12.0 + 0.5 * conn_m * conn_r * conn_r,
                conn_m * (width * width + lc * lc) / 12.0,
            ),
        )?;
        let conn_y = match t.connector_y_m {
            Some(v) => self.size(&format!("{k}.connector_y_m"), v)?,
            None => 0.5 * width,
        };
        let guide_h = self.size(&format!("{k}.guide_height_m"), t.guide_height_m)?;
        let guide_w = match t.guide_width_m {
            Some(v) => self.size(&format!("{k}.guide_width_m"), v)?,
            None => 0.04,
        };
        let guide_l = match t.guide_length_m {
            Some(v) => self.size(&format!("{k}.guide_length_m"), v)?,
            None => 0.4 * ls,
        };
        let centre_y = self.size(&format!("{k}.centre_y_m"), t.centre_y_m)?;

        // Road wheels must straddle the guide.
        let first = vehicle
            .stations
            .first()
            .map(|s| s.wheel)
            .ok_or_else(|| self.err("vehicle.left", "needs at least one station"))?;
        for st in &vehicle.stations {
            if st.wheel.twin_gap_m <= guide_w {
                return Err(self.err(
                    format!("{}.wheel", st.key),
                    format!(
                        "the road wheel's twin gap ({} m) must exceed the track's guide width ({guide_w} m) so that the wheel straddles the guide",
                        st.wheel.twin_gap_m
                    ),
                ));
            }
        }

        let sp = &t.sprocket;
        let teeth = if (6..=limits::MAX_SPROCKET_TEETH).contains(&sp.teeth) {
            sp.teeth
        } else {
            return Err(self.err(
                format!("{k}.sprocket.teeth"),
                format!(
                    "a sprocket needs 6 to {} teeth, got {}",
                    limits::MAX_SPROCKET_TEETH,
                    sp.teeth
                ),
            ));
        };
        let fit = crate::wrap::sprocket_pitch_radius(teeth, ls, lc);
        if let Some(r) = sp.pitch_radius_m {
            let r = self.positive(&format!("{k}.sprocket.pitch_radius_m"), r)?;
            if ((r - fit) / fit).abs() > 0.005 {
                let pitch_fit = 2.0 * r * (std::f64::consts::PI / teeth as f64).sin();
                return Err(self.err(
                    format!("{k}.sprocket.pitch_radius_m"),
                    format!(
                        "the pitch does not fit the sprocket: {teeth} teeth with shoe pins {ls:.4} m and connector pins {lc:.4} m apart need a pin-circle radius of {fit:.4} m, not {r} m (or, at {r} m, a pitch of about {pitch_fit:.4} m)"
                    ),
                ));
            }
        }
        let sp_mass = self.positive(&format!("{k}.sprocket.mass_kg"), sp.mass_kg)?;
        let sprocket = Sprocket {
            x_m: self.position(&format!("{k}.sprocket.x_m"), sp.x_m)?,
            z_m: self.position(&format!("{k}.sprocket.z_m"), sp.z_m)?,
            pitch_radius_m: fit,
            teeth,
            mass_kg: sp_mass,
            inertia_axial_kg_m2: match sp.inertia_kg_m2 {
                Some(v) => self.positive(&format!("{k}.sprocket.inertia_kg_m2"), v)?,
                None => 0.5 * sp_mass * fit * fit,
            },
        };
        let wheel = |wk: &str, w: &TrackWheelFile, default_mass: Option<f64>| -> R<TrackWheel> {
            let r = self.size(&format!("{wk}.radius_m"), w.radius_m)?;
            let m = match (w.mass_kg, default_mass) {
                (Some(m), _) => self.positive(&format!("{wk}.mass_kg"), m)?,
                (None, Some(m)) => m,
                (None, None) => return Err(self.err(format!("{wk}.mass_kg"), "is required")),
            };
            let width_w = match w.width_m {
                Some(v) => self.size(&format!("{wk}.width_m"), v)?,
                None => first.width_m,
            };
            let gap = match w.twin_gap_m {
                Some(v) => self.non_negative(&format!("{wk}.twin_gap_m"), v)?,
                None => first.twin_gap_m,
            };
            if gap <= guide_w || gap >= width_w {
                return Err(self.err(
                    format!("{wk}.twin_gap_m"),
                    format!("the gap between the discs ({gap} m) must exceed the guide width ({guide_w} m) and be smaller than the width ({width_w} m)"),
                ));
            }
            Ok(TrackWheel {
                x_m: self.position(&format!("{wk}.x_m"), w.x_m)?,
                z_m: self.position(&format!("{wk}.z_m"), w.z_m)?,
                radius_m: r,
                width_m: width_w,
                twin_gap_m: gap,
                mass_kg: m,
                inertia_axial_kg_m2: match w.inertia_kg_m2 {
                    Some(v) => self.positive(&format!("{wk}.inertia_kg_m2"), v)?,
                    None => 0.5 * m * r * r,
                },
            })
        };
        let idler = wheel(&format!("{k}.idler"), &t.idler, None)?;
        let rollers = t
            .return_rollers
            .iter()
            .enumerate()
            .map(|(i, r)| wheel(&format!("{k}.return_rollers[{i}]"), r, Some(30.0)))
            .collect::<R<Vec<_>>>()?;

        let tensioner = &t.tensioner;
        let kind = match tensioner.kind {
            TensionerKindFile::Spring => TensionerKind::Spring {
                preload_n: self
                    .positive(&format!("{k}.tensioner.preload_n"), tensioner.preload_n)?,
                stiffness_n_per_m: self.positive(
                    &format!("{k}.tensioner.stiffness_n_per_m"),
                    tensioner.stiffness_n_per_m,
                )?,
            },
            TensionerKindFile::Fixed => TensionerKind::Fixed,
        };
        let no_settle = TrackSettleFile::default();
        let ts = t.settle.as_ref().unwrap_or(&no_settle);
        let track = Track {
            shoes_per_side: t.shoes_per_side,
            pitch_m: pitch,
            shoe_pin_spacing_m: ls,
            connector_pin_spacing_m: lc,
            width_m: width,
            pad_length_m: pad_len,
            shoe_mass_kg: shoe_mass,
            shoe_inertia_kg_m2: shoe_inertia,
            connector_mass_kg: conn_mass,
            connector_inertia_kg_m2: conn_inertia,
            connector_radius_m: conn_r,
            connector_y_m: conn_y,
            pad_thickness_m: pad,
            rubber_pad_thickness_m: rubber,
            guide_height_m: guide_h,
            guide_width_m: guide_w,
            guide_length_m: guide_l,
            tread_friction_coefficient: t
                .tread_friction_coefficient
                .map(|v| self.non_negative(&format!("{k}.tread_friction_coefficient"), v))
                .transpose()?,
            bushing_stiffness_nm_per_rad: t
                .bushing_stiffness_nm_per_rad
                .map(|v| self.positive(&format!("{k}.bushing_stiffness_nm_per_rad"), v))
                .transpose()?,
            centre_y_m: centre_y,
            sprocket,
            idler,
            tensioner: Tensioner {
                kind,
                travel_m: self.positive(&format!("{k}.tensioner.travel_m"), tensioner.travel_m)?,
                direction_rad: self
                    .finite(
                        &format!("{k}.tensioner.direction_deg"),
                        tensioner.direction_deg,
                    )?
                    .to_radians(),
            },
            return_rollers: rollers,
            solver: match &t.solver {
                None => TrackSolver::default(),
                Some(ts) => TrackSolver {
                    dt_s: ts
                        .dt_s
                        .map(|v| self.within(&format!("{k}.solver.dt_s"), v, limits::DT_RANGE_S))
                        .transpose()?,
                    substeps: self.count(
                        &format!("{k}.solver.substeps"),
                        ts.substeps,
                        limits::MAX_SUBSTEPS,
                    )?,
                    internal_pgs_iterations: self.count(
                        &format!("{k}.solver.internal_pgs_iterations"),
                        ts.internal_pgs_iterations,
                        limits::MAX_PGS_ITERATIONS,
                    )?,
                    contact_damping_ratio: ts
                        .contact_damping_ratio
                        .map(|v| self.non_negative(&format!("{k}.solver.contact_damping_ratio"), v))
                        .transpose()?,
                    contact_prediction_distance_m: ts
                        .contact_prediction_distance_m
                        .map(|v| {
                            self.positive(&format!("{k}.solver.contact_prediction_distance_m"), v)
                        })
                        .transpose()?,
                },
            },
            settle: TrackSettle {
                initial_pose: ts.initial_pose.map(initial_pose),
                drop_height_m: ts
                    .drop_height_m
                    .map(|v| self.non_negative(&format!("{k}.settle.drop_height_m"), v))
                    .transpose()?,
                connector_inertial_mass_kg: ts
                    .connector_inertial_mass_kg
                    .map(|v| {
                        let key = format!("{k}.settle.connector_inertial_mass_kg");
                        let v = self.positive(&key, v)?;
                        if v < conn_mass {
                            return Err(self.err(
                                key,
                                format!(
                                    "must be at least the connector's mass, {conn_mass} kg \
                                     (track.connector_mass_kg), got {v} kg"
                                ),
                            ));
                        }
                        Ok(v)
                    })
                    .transpose()?,
                hull_inertial_mass_kg: ts
                    .hull_inertial_mass_kg
                    .map(|v| self.positive(&format!("{k}.settle.hull_inertial_mass_kg"), v))
                    .transpose()?,
                internal_pgs_iterations: self.count(
                    &format!("{k}.settle.internal_pgs_iterations"),
                    ts.internal_pgs_iterations,
                    limits::MAX_PGS_ITERATIONS,
                )?,
                friction_in_bias_pass: ts.friction_in_bias_pass.unwrap_or(false),
            },
            instrumented_pad: t
                .instrumented_pad
                .as_ref()
                .map(|p| self.instrumented_pad(p, t.shoes_per_side))
                .transpose()?,
        };
        self.check_loop(&track, vehicle)?;
        Ok(track)
    }

    fn instrumented_pad(&self, p: &InstrumentedPadFile, shoes: u32) -> R<InstrumentedPad> {
        let k = "track.instrumented_pad";
        let side = match p.side.as_str() {
            "left" => Side::Left,
            "right" => Side::Right,
            other => {
                return Err(self.err(
                    format!("{k}.side"),
                    format!("must be \"left\" or \"right\", got \"{other}\""),
                ));
            }
        };
        if p.shoe < 1 || p.shoe > shoes {
            return Err(self.err(
                format!("{k}.shoe"),
                format!(
                    "must be a shoe of the loop, 1 to {shoes} (track.shoes_per_side), got {}",
                    p.shoe
                ),
            ));
        }
        Ok(InstrumentedPad { side, shoe: p.shoe })
    }

    fn drive(&self, d: &DriveFile, has_track: bool) -> R<Drive> {
        if !has_track {
            return Err(self.err(
                "drive",
                "the drive-over is driven by the track's sprockets: the scene needs a [track]",
            ));
        }
        let speed = self.positive("drive.speed_kmh", d.speed_kmh)?;
        if speed > 20.0 {
            return Err(self.err(
                "drive.speed_kmh",
                format!("the drive-over is a creep at walking pace: at most 20 km/h, got {speed}"),
            ));
        }
        let distance = self.positive("drive.distance_m", d.distance_m)?;
        if distance > limits::MAX_DRIVE_DISTANCE_M {
            return Err(self.err(
                "drive.distance_m",
                format!(
                    "must be at most {} m, got {distance}",
                    limits::MAX_DRIVE_DISTANCE_M
                ),
            ));
        }
        if distance / (speed / 3.6) > limits::MAX_DRIVE_TIME_S {
            return Err(self.err(
                "drive.speed_kmh",
                format!(
                    "{distance} m at {speed} km/h take {:.0} s: the drive may take at most {} s",
                    distance / (speed / 3.6),
                    limits::MAX_DRIVE_TIME_S
                ),
            ));
        }
        Ok(Drive {
            speed_mps: speed / 3.6,
            distance_m: distance,
            ramp_s: match d.ramp_s {
                Some(v) => self.non_negative("drive.ramp_s", v)?,
                None => 1.0,
            },
            max_sprocket_torque_nm: d
                .max_sprocket_torque_knm
                .map(|v| {
                    self.positive("drive.max_sprocket_torque_knm", v)
                        .map(|v| v * 1e3)
                })
                .transpose()?,
        })
    }

    /// The loop must close at the design pose (level hull at the design clearance, every road wheel
    /// on the track on the ground) within the tensioner's travel.
    fn check_loop(&self, track: &Track, vehicle: &Vehicle) -> R<()> {
        match crate::wrap::design_closure(track, vehicle) {
            None | Some(Ok(Ok(_))) => Ok(()),
            Some(Err(e)) => Err(self.err("track", e)),
            Some(Ok(Err(e))) => Err(self.err(
                "track.shoes_per_side",
                crate::wrap::closure_message(track, &e),
            )),
        }
    }

    fn terrain(&self, t: &TerrainFile) -> R<Terrain> {
        let mu = self.non_negative("terrain.friction_coefficient", t.friction_coefficient)?;
        if t.soil_patches.len() > limits::MAX_SOIL_PATCHES {
            return Err(self.err(
                "terrain.soil_patches",
                format!(
                    "at most {} soil patches, got {}",
                    limits::MAX_SOIL_PATCHES,
                    t.soil_patches.len()
                ),
            ));
        }
        let mut nodes = 0.0;
        let patches = t
            .soil_patches
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let k = format!("terrain.soil_patches[{i}]");
                let soil = match (&p.soil, &p.soil_params) {
                    (Some(name), None) => named_soil(name).ok_or_else(|| {
                        let names: Vec<_> = soil_table().into_iter().map(|s| s.name).collect();
                        self.err(format!("{k}.soil"), format!("unknown soil `{name}`; known soils: {}", names.join(", ")))
                    })?,
                    (None, Some(params)) => self.soil_params(&format!("{k}.soil_params"), params)?,
                    _ => return Err(self.err(&k, "give either `soil` (a name from the soil table) or `soil_params`, not both")),
                };
                let (x0, x1) = (self.finite(&format!("{k}.x_min_m"), p.x_min_m)?, self.finite(&format!("{k}.x_max_m"), p.x_max_m)?);
                let (y0, y1) = (self.finite(&format!("{k}.y_min_m"), p.y_min_m)?, self.finite(&format!("{k}.y_max_m"), p.y_max_m)?);
                if x1 <= x0 {
                    return Err(self.err(format!("{k}.x_max_m"), "must be larger than x_min_m"));
                }
                if y1 <= y0 {
                    return Err(self.err(format!("{k}.y_max_m"), "must be larger than y_min_m"));
                }
                let spacing = self.positive(&format!("{k}.node_spacing_m"), p.node_spacing_m)?;
                nodes += ((x1 - x0) / spacing + 1.0) * ((y1 - y0) / spacing + 1.0);
                if nodes > limits::MAX_SOIL_NODES {
                    return Err(self.err(
                        format!("{k}.node_spacing_m"),
                        format!(
                            "the soil patches would need {nodes:.3e} grid nodes at this spacing; at most {:.0e} over all patches",
                            limits::MAX_SOIL_NODES
                        ),
                    ));
                }
                Ok(SoilPatch {
                    soil,
                    x_min_m: x0,
                    x_max_m: x1,
                    y_min_m: y0,
                    y_max_m: y1,
                    node_spacing_m: spacing,
                })
            })
            .collect::<R<Vec<_>>>()?;
        Ok(Terrain {
            friction_coefficient: mu,
            soil_patches: patches,
        })
    }

    /// A soil from its parameters in the file's units, checked by [`Soil::check`]; an error names
    /// the file's key and gives the value as written.
    fn soil_params(&self, k: &str, p: &SoilParamsFile) -> R<Soil> {
        let soil = Soil {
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
        };
        soil.check().map_err(|e| {
            // The defaults pass the check, so the optional keys fail only when given.
            let (key, v) = match e.param {
                SoilParam::N => ("n", p.n),
                SoilParam::KC => ("k_c_kn_per_m_n1", p.k_c_kn_per_m_n1),
                SoilParam::KPhi => ("k_phi_kn_per_m_n2", p.k_phi_kn_per_m_n2),
                SoilParam::Cohesion => ("cohesion_kpa", p.cohesion_kpa),
                SoilParam::FrictionAngle => ("friction_angle_deg", p.friction_angle_deg),
                SoilParam::JanosiK => ("janosi_k_m", p.janosi_k_m),
                SoilParam::UnloadingStiffness => (
                    "unloading_stiffness_mpa_per_m",
                    p.unloading_stiffness_mpa_per_m.unwrap_or(e.value),
                ),
                SoilParam::Damping => (
                    "damping_kpa_s_per_m",
                    p.damping_kpa_s_per_m.unwrap_or(e.value),
                ),
            };
            let message = match e.problem {
                SoilProblem::NoModulus | SoilProblem::NotBelowRightAngle => e.problem.to_string(),
                problem => format!("{problem}, got {v}"),
            };
            self.err(format!("{k}.{key}"), message)
        })?;
        Ok(soil)
    }

    fn solver(&self, s: &SolverFile) -> R<SolverSettings> {
        let d = SolverSettings::default();
        let settings = SolverSettings {
            dt_s: s
                .dt_s
                .map(|v| self.within("solver.dt_s", v, limits::DT_RANGE_S))
                .transpose()?
                .unwrap_or(d.dt_s),
            substeps: self
                .count("solver.substeps", s.substeps, limits::MAX_SUBSTEPS)?
                .unwrap_or(d.substeps),
            internal_pgs_iterations: self
                .count(
                    "solver.internal_pgs_iterations",
                    s.internal_pgs_iterations,
                    limits::MAX_PGS_ITERATIONS,
                )?
                .unwrap_or(d.internal_pgs_iterations),
            warmstart_joints: s.warmstart_joints.unwrap_or(d.warmstart_joints),
            contact_natural_frequency_hz: s
                .contact_natural_frequency_hz
                .map(|v| self.positive("solver.contact_natural_frequency_hz", v))
                .transpose()?
                .unwrap_or(d.contact_natural_frequency_hz),
            contact_damping_ratio: s
                .contact_damping_ratio
                .map(|v| self.positive("solver.contact_damping_ratio", v))
                .transpose()?
                .unwrap_or(d.contact_damping_ratio),
            contact_prediction_distance_m: s
                .contact_prediction_distance_m
                .map(|v| self.positive("solver.contact_prediction_distance_m", v))
                .transpose()?
                .unwrap_or(d.contact_prediction_distance_m),
            threads: self
                .count("solver.threads", s.threads, limits::MAX_THREADS)?
                .unwrap_or(d.threads),
        };
        self.substep_rate("solver", settings.substeps, settings.dt_s)?;
        Ok(settings)
    }

    /// `substeps / dt_s` within [`limits::MAX_SUBSTEP_RATE_HZ`] (`table`: `solver` or
    /// `track.solver`).
    fn substep_rate(&self, table: &str, substeps: u32, dt_s: f64) -> R<()> {
        let rate = f64::from(substeps) / dt_s;
        if rate > limits::MAX_SUBSTEP_RATE_HZ {
            return Err(self.err(
                format!("{table}.substeps"),
                format!(
                    "{substeps} substeps of a {dt_s} s step are {rate:.3e} substeps a simulated second; at most {:.0e}",
                    limits::MAX_SUBSTEP_RATE_HZ
                ),
            ));
        }
        Ok(())
    }

    fn settle(&self, s: &SettleFile) -> R<SettleSettings> {
        let d = SettleSettings::default();
        let pos = |key: &str, v: Option<f64>, dflt: f64| -> R<f64> {
            v.map(|v| self.positive(key, v))
                .transpose()
                .map(|v| v.unwrap_or(dflt))
        };
        Ok(SettleSettings {
            initial_pose: s.initial_pose.map_or(d.initial_pose, initial_pose),
            drop_height_m: match s.drop_height_m {
                Some(v) => self.non_negative("settle.drop_height_m", v)?,
                None => d.drop_height_m,
            },
            max_time_s: match s.max_time_s {
                Some(v) => self.within(
                    "settle.max_time_s",
                    v,
                    (f64::MIN_POSITIVE, limits::MAX_SETTLE_TIME_S),
                )?,
                None => d.max_time_s,
            },
            hull_speed_tol_mps: pos(
                "settle.hull_speed_tol_mps",
                s.hull_speed_tol_mps,
                d.hull_speed_tol_mps,
            )?,
            hull_angular_speed_tol_rad_s: pos(
                "settle.hull_angular_speed_tol_deg_s",
                s.hull_angular_speed_tol_deg_s,
                d.hull_angular_speed_tol_rad_s.to_degrees(),
            )?
            .to_radians(),
            load_window_s: pos("settle.load_window_s", s.load_window_s, d.load_window_s)?,
            load_steady_tol_rel: pos(
                "settle.load_steady_tol_rel",
                s.load_steady_tol_rel,
                d.load_steady_tol_rel,
            )?,
            allow_arm_on_stop: s.allow_arm_on_stop.unwrap_or(d.allow_arm_on_stop),
        })
    }

    fn reference(&self, r: &ReferenceFile, vehicle: &Vehicle) -> R<WheelLoadTable> {
        let key = "reference.wheel_loads";
        let table = if let Some(t) = reference::builtin(&r.wheel_loads) {
            t
        } else if r.wheel_loads.ends_with(".csv") {
            let path = match self.base_dir {
                Some(dir) => dir.join(&r.wheel_loads),
                None => Path::new(&r.wheel_loads).to_path_buf(),
            };
            let text = std::fs::read_to_string(&path)
                .map_err(|e| self.err(key, format!("cannot read {}: {e}", path.display())))?;
            reference::parse_wheel_loads(&path.display().to_string(), &text)
                .map_err(|e| self.err(key, format!("{}: {e}", path.display())))?
        } else {
            return Err(self.err(
                key,
                format!(
                    "`{}` is neither a built-in table (paper-table1) nor a .csv path",
                    r.wheel_loads
                ),
            ));
        };
        let n = vehicle.side(Side::Left).count();
        if table.rows.len() != n {
            return Err(self.err(
                key,
                format!(
                    "the table has {} stations, the vehicle {n} per side",
                    table.rows.len()
                ),
            ));
        }
        Ok(table)
    }
}

impl Resolver<'_> {
    fn expect(
        &self,
        e: &ExpectFile,
        vehicle: &Vehicle,
        has_reference: bool,
        prefix: &str,
    ) -> R<Expectations> {
        let pos = |key: &str, v: Option<f64>| {
            v.map(|v| self.positive(&format!("{prefix}.{key}"), v))
                .transpose()
        };
        let band = |key: &str, v: Option<[f64; 2]>| -> R<Option<[f64; 2]>> {
            match v {
                Some([lo, hi]) => {
                    self.finite(&format!("{prefix}.{key}[0]"), lo)?;
                    self.finite(&format!("{prefix}.{key}[1]"), hi)?;
                    if lo > hi {
                        return Err(self.err(
                            format!("{prefix}.{key}"),
                            format!("the band [{lo}, {hi}] is upside down"),
                        ));
                    }
                    Ok(Some([lo, hi]))
                }
                None => Ok(None),
            }
        };
        let loads_n = match (&e.loads_n, e.loads_tol_rel) {
            (None, None) => None,
            (Some(q), Some(tol)) => {
                let q = vehicle.per_station(q).ok_or_else(|| {
                    let (n, per_side) = (vehicle.stations.len(), vehicle.side(Side::Left).count());
                    self.err(format!("{prefix}.loads_n"), format!("{} loads given; give one per station of a side ({per_side}) or one per station ({n})", q.len()))
                })?;
                for (i, v) in q.iter().enumerate() {
                    self.positive(&format!("{prefix}.loads_n[{i}]"), *v)?;
                }
                Some((q, self.positive(&format!("{prefix}.loads_tol_rel"), tol)?))
            }
            (Some(_), None) => {
                return Err(self.err(
                    format!("{prefix}.loads_tol_rel"),
                    format!("{prefix}.loads_n needs its tolerance"),
                ));
            }
            (None, Some(_)) => {
                return Err(self.err(
                    format!("{prefix}.loads_n"),
                    format!("{prefix}.loads_tol_rel given without the loads"),
                ));
            }
        };
        if e.loads_vs_reference_rel.is_some() && !has_reference {
            return Err(self.err(
                format!("{prefix}.loads_vs_reference_rel"),
                "the scene has no [reference] table to compare with",
            ));
        }
        let no_track = match &e.no_track {
            Some(_) if prefix != "expect" => {
                return Err(self.err(
                    format!("{prefix}.no_track"),
                    "[expect.no_track] cannot have a no_track of its own",
                ));
            }
            Some(n) => Some(Box::new(self.expect(
                n,
                vehicle,
                has_reference,
                "expect.no_track",
            )?)),
            None => None,
        };
        Ok(Expectations {
            settled: e.settled,
            settle_within_s: pos("settle_within_s", e.settle_within_s)?,
            loads_vs_statics_rel: pos("loads_vs_statics_rel", e.loads_vs_statics_rel)?,
            ground_reaction_vs_weight_rel: pos(
                "ground_reaction_vs_weight_rel",
                e.ground_reaction_vs_weight_rel,
            )?,
            pitch_vs_statics_deg: pos("pitch_vs_statics_deg", e.pitch_vs_statics_deg)?,
            roll_vs_statics_deg: pos("roll_vs_statics_deg", e.roll_vs_statics_deg)?,
            pitch_band_deg: band("pitch_deg", e.pitch_deg)?,
            roll_band_deg: band("roll_deg", e.roll_deg)?,
            max_spring_law_error_rel: pos("max_spring_law_error_rel", e.max_spring_law_error_rel)?,
            loads_n,
            loads_vs_reference_rel: pos("loads_vs_reference_rel", e.loads_vs_reference_rel)?,
            no_track,
        })
    }
}

struct Templates {
    wheels: BTreeMap<String, RoadWheel>,
    arms: BTreeMap<String, RoadArm>,
    springs: BTreeMap<String, SpringUnit>,
    dampers: BTreeMap<String, Damper>,
}

impl Default for SolverSettings {
    fn default() -> Self {
        SolverSettings {
            // Measured on rapier 0.36 (docs/simulation.md): a 1/120 s step in 4 substeps with 8
            // internal PGS iterations closes the arm joints to ~0.02 mm, and a 480 Hz ground contact
            // keeps penetration to micrometres; rapier's defaults give 0.16 % load errors.
            dt_s: 1.0 / 120.0,
            substeps: 4,
            internal_pgs_iterations: 8,
            warmstart_joints: true,
            contact_natural_frequency_hz: 480.0,
            contact_damping_ratio: 10.0,
            // Rapier's. The paper vehicle's track settles at 5 mm for a third less per step, but the
            // hybrid's drive-over diverged at 36 s with 5 mm (docs/simulation.md, "Speed").
            contact_prediction_distance_m: 0.02,
            threads: 1,
        }
    }
}

impl Default for SettleSettings {
    fn default() -> Self {
        SettleSettings {
            initial_pose: InitialPose::Drop,
            drop_height_m: 0.02,
            max_time_s: 10.0,
            hull_speed_tol_mps: 1e-4,
            hull_angular_speed_tol_rad_s: 1e-3f64.to_radians() * 10.0,
            load_window_s: 0.5,
            load_steady_tol_rel: 0.002,
            allow_arm_on_stop: false,
        }
    }
}

fn initial_pose(p: InitialPoseFile) -> InitialPose {
    match p {
        InitialPoseFile::Drop => InitialPose::Drop,
        InitialPoseFile::Statics => InitialPose::Statics,
    }
}
