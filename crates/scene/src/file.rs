//! The scene file as written: serde types in the file's units (degrees, kN, MPa, litres), every key
//! named with its unit. Unknown keys are errors. [`crate::resolve`] turns these into the model.

use serde::Deserialize;
use std::collections::BTreeMap;

/// A whole scene file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    pub name: Option<String>,
    pub description: Option<String>,
    pub vehicle: VehicleFile,
    pub track: Option<TrackFile>,
    #[serde(default)]
    pub terrain: TerrainFile,
    #[serde(default)]
    pub solver: SolverFile,
    #[serde(default)]
    pub settle: SettleFile,
    #[serde(default)]
    pub outputs: OutputsFile,
    pub reference: Option<ReferenceFile>,
    pub expect: Option<ExpectFile>,
    /// The drive-over experiment (docs/instrumented-pad.md).
    pub drive: Option<DriveFile>,
}

/// `[drive]`: after settling, the sprockets drive the vehicle forward at creep speed.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriveFile {
    /// Creep speed, km/h (forward).
    pub speed_kmh: f64,
    /// Distance to travel, m.
    pub distance_m: f64,
    /// Time over which the sprocket speed ramps up from rest, s (default 1).
    pub ramp_s: Option<f64>,
    /// Torque limit of each sprocket's speed control, kN·m (default: the traction limit, ground
    /// friction times half the weight times the pin-circle radius).
    pub max_sprocket_torque_knm: Option<f64>,
}

/// `[track.instrumented_pad]`: the shoe fitted with the weighing platform and tension link.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InstrumentedPadFile {
    /// `"left"` or `"right"`.
    pub side: String,
    /// Shoe number along the loop, 1 to `shoes_per_side` (the recorder's `shoe_L1` … numbering).
    pub shoe: u32,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleFile {
    pub hull: HullFile,
    /// Rolling-resistance coefficient `f` of the road wheel on the track (eq 2).
    #[serde(default)]
    pub rolling_resistance_coefficient: f64,
    pub wheels: BTreeMap<String, WheelFile>,
    pub arms: BTreeMap<String, ArmFile>,
    pub springs: BTreeMap<String, SpringFile>,
    #[serde(default)]
    pub dampers: BTreeMap<String, DamperFile>,
    pub left: Vec<StationFile>,
    /// When absent, the right side mirrors the left (y → −y).
    pub right: Option<Vec<StationFile>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HullFile {
    pub mass_kg: f64,
    pub cg_m: [f64; 3],
    pub inertia_kg_m2: Option<[f64; 3]>,
    pub length_m: f64,
    pub width_m: f64,
    pub height_m: f64,
    pub clearance_m: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelFile {
    pub radius_m: f64,
    pub width_m: f64,
    pub mass_kg: f64,
    /// `[axial, diametral]` about the wheel centre.
    pub inertia_kg_m2: Option<[f64; 2]>,
    /// Gap between the two discs of a twin wheel (0: single disc).
    #[serde(default)]
    pub twin_gap_m: f64,
}

#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ArmDirectionFile {
    Trailing,
    Leading,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmFile {
    pub direction: ArmDirectionFile,
    pub length_m: f64,
    pub mass_kg: f64,
    pub cg_from_pivot_m: Option<f64>,
    /// About the arm's centre of gravity, about the pivot axis direction.
    pub inertia_kg_m2: Option<f64>,
    pub bump_stop_deg: f64,
    pub rebound_stop_deg: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpringFile {
    pub torsion_bar: TorsionBarFile,
    /// Present: a hybrid unit (torsion bar + hydrogas strut).
    pub hydrogas: Option<HydrogasFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TorsionBarFile {
    pub shear_modulus_gpa: f64,
    pub diameter_m: f64,
    pub active_length_m: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HydrogasFile {
    pub piston_diameter_m: f64,
    pub charge_pressure_mpa: f64,
    pub gas_volume_l: f64,
    #[serde(default = "default_polytropic_index")]
    pub polytropic_index: f64,
    #[serde(default = "default_atmospheric_pressure_kpa")]
    pub atmospheric_pressure_kpa: f64,
    #[serde(default)]
    pub damping_n_s_per_m: f64,
    #[serde(default)]
    pub damping_n_s2_per_m2: f64,
    pub lever: LeverFile,
    pub extended_beta_deg: f64,
}

fn default_polytropic_index() -> f64 {
    1.0
}

fn default_atmospheric_pressure_kpa() -> f64 {
    101.325
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LeverFile {
    pub anchor_along_m: f64,
    pub anchor_up_m: f64,
    pub crank_radius_m: f64,
    pub crank_offset_deg: f64,
}

#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum DamperKindFile {
    Rotary,
    Linear,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DamperFile {
    #[serde(rename = "type")]
    pub kind: DamperKindFile,
    pub coefficient_nm_s_per_rad: Option<f64>,
    pub coefficient_nm_s2_per_rad2: Option<f64>,
    pub coefficient_n_s_per_m: Option<f64>,
    pub coefficient_n_s2_per_m2: Option<f64>,
    pub lever: Option<LeverFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StationFile {
    pub pivot_m: [f64; 3],
    pub wheel_y_m: Option<f64>,
    pub arm: String,
    pub wheel: String,
    pub spring: String,
    pub free_angle_deg: f64,
    pub damper: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackFile {
    pub shoes_per_side: u32,
    pub pitch_m: f64,
    /// Distance between the two pins of a shoe (default 0.65 of the pitch); the connector takes the
    /// rest of the pitch.
    pub shoe_pin_spacing_m: Option<f64>,
    pub width_m: f64,
    /// Pad length along the track (default: the pitch less 4 mm).
    pub pad_length_m: Option<f64>,
    pub shoe_mass_kg: f64,
    /// `[x, y, z]` of the shoe frame about the centre of mass (default: a solid box).
    pub shoe_inertia_kg_m2: Option<[f64; 3]>,
    #[serde(default)]
    pub connector_mass_kg: f64,
    pub connector_inertia_kg_m2: Option<[f64; 3]>,
    /// Radius of the connector where the sprocket teeth take it (default 0.02 m).
    pub connector_radius_m: Option<f64>,
    /// Lateral distance of each end connector from the track centre line (default: half the width).
    pub connector_y_m: Option<f64>,
    pub pad_thickness_m: f64,
    #[serde(default)]
    pub rubber_pad_thickness_m: f64,
    pub guide_height_m: f64,
    /// Default 0.04 m.
    pub guide_width_m: Option<f64>,
    /// Default 0.4 of the shoe pin spacing.
    pub guide_length_m: Option<f64>,
    /// Friction against the road wheels' side slip on the shoes (default 0.5 over soil, 0 on
    /// rigid ground: `Track::tread_friction`).
    pub tread_friction_coefficient: Option<f64>,
    pub bushing_stiffness_nm_per_rad: Option<f64>,
    /// Track centre line, y of the left side in hull coordinates (the right mirrors it).
    pub centre_y_m: f64,
    pub sprocket: SprocketFile,
    pub idler: TrackWheelFile,
    pub tensioner: TensionerFile,
    #[serde(default)]
    pub return_rollers: Vec<TrackWheelFile>,
    /// Solver settings that replace `[solver]`'s when the track is simulated.
    pub solver: Option<TrackSolverFile>,
    /// Settle settings that replace `[settle]`'s when the track is simulated.
    pub settle: Option<TrackSettleFile>,
    /// The instrumented pad (docs/instrumented-pad.md).
    pub instrumented_pad: Option<InstrumentedPadFile>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackSolverFile {
    pub dt_s: Option<f64>,
    pub substeps: Option<u32>,
    pub internal_pgs_iterations: Option<u32>,
    pub contact_damping_ratio: Option<f64>,
    pub contact_prediction_distance_m: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackSettleFile {
    pub initial_pose: Option<InitialPoseFile>,
    pub drop_height_m: Option<f64>,
    pub connector_inertial_mass_kg: Option<f64>,
    pub hull_inertial_mass_kg: Option<f64>,
    pub internal_pgs_iterations: Option<u32>,
    pub friction_in_bias_pass: Option<bool>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SprocketFile {
    pub x_m: f64,
    pub z_m: f64,
    /// Radius of the pin circle; when given it must fit the teeth and the pitch (within 0.5 %).
    pub pitch_radius_m: Option<f64>,
    pub teeth: u32,
    pub mass_kg: f64,
    /// About the axle (default: a disc of the pitch radius).
    pub inertia_kg_m2: Option<f64>,
}

/// Idler or return roller.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackWheelFile {
    pub x_m: f64,
    pub z_m: f64,
    pub radius_m: f64,
    /// Default 30 kg for a roller; required for the idler.
    pub mass_kg: Option<f64>,
    /// Overall width of the twin discs (default: that of the first road wheel).
    pub width_m: Option<f64>,
    /// Gap between the discs (default: that of the first road wheel).
    pub twin_gap_m: Option<f64>,
    /// About the axle (default: a disc).
    pub inertia_kg_m2: Option<f64>,
}

#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum TensionerKindFile {
    Spring,
    Fixed,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TensionerFile {
    #[serde(rename = "type")]
    pub kind: TensionerKindFile,
    #[serde(default)]
    pub preload_n: f64,
    #[serde(default)]
    pub stiffness_n_per_m: f64,
    /// Total travel, half inwards and half outwards of the idler's given position.
    pub travel_m: f64,
    /// Direction of travel outwards (tensioning) in the x–z plane, degrees from the hull's +x
    /// (forward), positive up: 0 for a front idler pushed forwards, 180 for a rear idler.
    #[serde(default)]
    pub direction_deg: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TerrainFile {
    #[serde(default = "default_friction")]
    pub friction_coefficient: f64,
    #[serde(default)]
    pub soil_patches: Vec<SoilPatchFile>,
}

impl Default for TerrainFile {
    fn default() -> Self {
        TerrainFile {
            friction_coefficient: default_friction(),
            soil_patches: Vec::new(),
        }
    }
}

fn default_friction() -> f64 {
    0.8
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SoilPatchFile {
    pub soil: Option<String>,
    pub soil_params: Option<SoilParamsFile>,
    pub x_min_m: f64,
    pub x_max_m: f64,
    pub y_min_m: f64,
    pub y_max_m: f64,
    #[serde(default = "default_node_spacing_m")]
    pub node_spacing_m: f64,
}

fn default_node_spacing_m() -> f64 {
    0.05
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SoilParamsFile {
    pub n: f64,
    pub k_c_kn_per_m_n1: f64,
    pub k_phi_kn_per_m_n2: f64,
    pub cohesion_kpa: f64,
    pub friction_angle_deg: f64,
    pub janosi_k_m: f64,
    pub unloading_stiffness_mpa_per_m: Option<f64>,
    pub damping_kpa_s_per_m: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverFile {
    pub dt_s: Option<f64>,
    pub substeps: Option<u32>,
    pub internal_pgs_iterations: Option<u32>,
    pub warmstart_joints: Option<bool>,
    pub contact_natural_frequency_hz: Option<f64>,
    pub contact_damping_ratio: Option<f64>,
    pub contact_prediction_distance_m: Option<f64>,
    pub threads: Option<u32>,
}

#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum InitialPoseFile {
    Drop,
    Statics,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SettleFile {
    pub initial_pose: Option<InitialPoseFile>,
    pub drop_height_m: Option<f64>,
    pub max_time_s: Option<f64>,
    pub hull_speed_tol_mps: Option<f64>,
    pub hull_angular_speed_tol_deg_s: Option<f64>,
    pub load_window_s: Option<f64>,
    pub load_steady_tol_rel: Option<f64>,
    pub allow_arm_on_stop: Option<bool>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputsFile {
    pub mcap: Option<String>,
    pub json: Option<String>,
    pub record_rate_hz: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceFile {
    /// A built-in table (`paper-table1`) or a CSV path relative to the scene file.
    pub wheel_loads: String,
}

/// What a run of this scene must show; `tracksim run` checks each given item.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExpectFile {
    pub settled: Option<bool>,
    pub settle_within_s: Option<f64>,
    pub loads_vs_statics_rel: Option<f64>,
    pub ground_reaction_vs_weight_rel: Option<f64>,
    pub pitch_vs_statics_deg: Option<f64>,
    pub roll_vs_statics_deg: Option<f64>,
    pub pitch_deg: Option<[f64; 2]>,
    pub roll_deg: Option<[f64; 2]>,
    pub max_spring_law_error_rel: Option<f64>,
    pub loads_n: Option<Vec<f64>>,
    pub loads_tol_rel: Option<f64>,
    pub loads_vs_reference_rel: Option<f64>,
    /// What a run without the track (`--no-track`) must show instead (`[expect.no_track]`).
    pub no_track: Option<Box<ExpectFile>>,
}
