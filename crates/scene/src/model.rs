//! The resolved scene: SI units, radians, templates expanded per station, both sides present.

use nalgebra::Vector3;
use tracksim_suspension::{Damper, SpringUnit};

use crate::reference::WheelLoadTable;
use crate::soil::Soil;

/// Vehicle side.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Side {
    /// +y.
    Left,
    /// −y.
    Right,
}

impl Side {
    /// `"left"` or `"right"`.
    pub fn name(self) -> &'static str {
        match self {
            Side::Left => "left",
            Side::Right => "right",
        }
    }
}

/// Which way a road arm points from its pivot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ArmDirection {
    /// The wheel is behind the pivot.
    Trailing,
    /// The wheel is ahead of the pivot.
    Leading,
}

impl ArmDirection {
    /// Sign of the wheel's x offset from the pivot: −1 trailing, +1 leading.
    pub fn sign(self) -> f64 {
        match self {
            ArmDirection::Trailing => -1.0,
            ArmDirection::Leading => 1.0,
        }
    }
}

/// A whole scene, ready to solve or simulate.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Scene name (the file stem when the file gives none).
    pub name: String,
    /// Free text.
    pub description: String,
    /// Where it came from and its text, kept for recordings and error messages.
    pub source: SceneSource,
    /// The vehicle.
    pub vehicle: Vehicle,
    /// The track, when the scene has one.
    pub track: Option<Track>,
    /// The ground.
    pub terrain: Terrain,
    /// Physics solver settings.
    pub solver: SolverSettings,
    /// When a run counts as settled.
    pub settle: SettleSettings,
    /// Files a run writes.
    pub outputs: Outputs,
    /// Measured wheel loads to compare with.
    pub reference: Option<WheelLoadTable>,
    /// What a run must show (empty when the scene has no `[expect]`).
    pub expect: Expectations,
}

/// The file a scene was read from, and its text.
#[derive(Clone, Debug)]
pub struct SceneSource {
    /// Path as given (or `<embedded>/NAME.toml`).
    pub path: String,
    /// The whole file.
    pub text: String,
}

/// Hull and running gear.
#[derive(Clone, Debug)]
pub struct Vehicle {
    /// The hull body.
    pub hull: Hull,
    /// All stations, left side first, each side from the front.
    pub stations: Vec<Station>,
    /// Rolling-resistance coefficient `f` of eq (2).
    pub rolling_resistance_coefficient: f64,
}

impl Vehicle {
    /// Stations of one side, from the front.
    pub fn side(&self, side: Side) -> impl Iterator<Item = &Station> {
        self.stations.iter().filter(move |s| s.side == side)
    }

    /// Mass of everything (hull, arms, wheels), kg.
    pub fn mass_kg(&self) -> f64 {
        self.hull.mass_kg + self.unsprung_mass_kg()
    }

    /// Mass of arms and wheels, kg.
    pub fn unsprung_mass_kg(&self) -> f64 {
        self.stations
            .iter()
            .map(|s| s.arm.mass_kg + s.wheel.mass_kg)
            .sum()
    }
}

/// The hull: one rigid body. Hull coordinates: x forward, y left, z up, origin at the centre of the
/// belly (the bottom plane of the hull box) at mid-length.
#[derive(Clone, Debug)]
pub struct Hull {
    /// kg.
    pub mass_kg: f64,
    /// Centre of gravity in hull coordinates, m.
    pub cg_m: Vector3<f64>,
    /// Principal moments of inertia about the centre of gravity (x, y, z), kg·m².
    pub inertia_kg_m2: Vector3<f64>,
    /// Box dimensions (length, width, height), m. The box spans z from 0 to height.
    pub size_m: Vector3<f64>,
    /// Design ground clearance (belly above ground, level hull), m.
    pub design_clearance_m: Option<f64>,
}

/// One road-arm station: pivot, arm, wheel, spring unit, damper.
#[derive(Clone, Debug)]
pub struct Station {
    /// Side of the vehicle.
    pub side: Side,
    /// 1 at the front.
    pub index: usize,
    /// Where it is in the scene file, for messages (`vehicle.left[2]`).
    pub key: String,
    /// Arm pivot in hull coordinates, m.
    pub pivot_m: Vector3<f64>,
    /// y of the wheel centre in hull coordinates, m.
    pub wheel_y_m: f64,
    /// The road arm.
    pub arm: RoadArm,
    /// The road wheel.
    pub wheel: RoadWheel,
    /// Spring unit (torsion bar, or hybrid).
    pub spring: SpringUnit,
    /// Shock absorber, if any.
    pub damper: Option<Damper>,
}

impl Station {
    /// Short label, `L3` / `R3`.
    pub fn label(&self) -> String {
        let s = match self.side {
            Side::Left => 'L',
            Side::Right => 'R',
        };
        format!("{s}{}", self.index)
    }

    /// Unit vector along the arm (pivot → wheel) in hull coordinates at arm angle `β`.
    pub fn arm_direction(&self, beta_rad: f64) -> Vector3<f64> {
        Vector3::new(
            self.arm.direction.sign() * beta_rad.cos(),
            0.0,
            -beta_rad.sin(),
        )
    }

    /// `d(arm_direction)/dβ`.
    pub fn arm_direction_slope(&self, beta_rad: f64) -> Vector3<f64> {
        Vector3::new(
            -self.arm.direction.sign() * beta_rad.sin(),
            0.0,
            -beta_rad.cos(),
        )
    }

    /// Wheel centre in hull coordinates at `β`, m.
    pub fn wheel_centre_m(&self, beta_rad: f64) -> Vector3<f64> {
        let mut p = self.pivot_m + self.arm.length_m * self.arm_direction(beta_rad);
        p.y = self.wheel_y_m;
        p
    }

    /// Arm centre of gravity in hull coordinates at `β`, m (midway in y between pivot and wheel).
    pub fn arm_cg_m(&self, beta_rad: f64) -> Vector3<f64> {
        let mut p = self.pivot_m + self.arm.cg_from_pivot_m * self.arm_direction(beta_rad);
        p.y = 0.5 * (self.pivot_m.y + self.wheel_y_m);
        p
    }
}

/// A road arm.
#[derive(Clone, Copy, Debug)]
pub struct RoadArm {
    /// Trailing or leading.
    pub direction: ArmDirection,
    /// Pivot to wheel centre, `b`, m.
    pub length_m: f64,
    /// kg.
    pub mass_kg: f64,
    /// Pivot to the arm's centre of gravity along the arm, m.
    pub cg_from_pivot_m: f64,
    /// About its centre of gravity, about the pivot axis, kg·m².
    pub inertia_kg_m2: f64,
    /// Smallest arm angle (wheel up), rad.
    pub bump_stop_rad: f64,
    /// Largest arm angle (wheel down), rad.
    pub rebound_stop_rad: f64,
}

/// A road wheel (single or twin disc).
#[derive(Clone, Copy, Debug)]
pub struct RoadWheel {
    /// m.
    pub radius_m: f64,
    /// Overall width, m.
    pub width_m: f64,
    /// kg.
    pub mass_kg: f64,
    /// About the axle, kg·m².
    pub inertia_axial_kg_m2: f64,
    /// About a diameter, kg·m².
    pub inertia_diametral_kg_m2: f64,
    /// Gap between the discs of a twin wheel, m (0 for a single disc).
    pub twin_gap_m: f64,
}

/// The track of each side (the right mirrors the left).
#[derive(Clone, Debug)]
pub struct Track {
    /// Shoes in each loop.
    pub shoes_per_side: u32,
    /// Pin-to-pin pitch, m.
    pub pitch_m: f64,
    /// Shoe width, m.
    pub width_m: f64,
    /// Shoe body mass, kg.
    pub shoe_mass_kg: f64,
    /// End-connector mass per shoe, kg.
    pub connector_mass_kg: f64,
    /// Steel pad thickness, m.
    pub pad_thickness_m: f64,
    /// Rubber pad thickness (0: none), m.
    pub rubber_pad_thickness_m: f64,
    /// Centre-guide height, m.
    pub guide_height_m: f64,
    /// Rubber bushing stiffness about each pin, N·m/rad (None: free pins).
    pub bushing_stiffness_nm_per_rad: Option<f64>,
    /// Track centre line y (left side), hull coordinates, m.
    pub centre_y_m: f64,
    /// Drive sprocket.
    pub sprocket: Sprocket,
    /// Idler.
    pub idler: Idler,
    /// Idler tensioner.
    pub tensioner: Tensioner,
    /// Return rollers.
    pub return_rollers: Vec<Roller>,
}

impl Track {
    /// Mass of one side's loop, kg.
    pub fn loop_mass_kg(&self) -> f64 {
        self.shoes_per_side as f64 * (self.shoe_mass_kg + self.connector_mass_kg)
    }
}

/// Drive sprocket (hull coordinates x, z).
#[derive(Clone, Copy, Debug)]
pub struct Sprocket {
    /// m.
    pub x_m: f64,
    /// m.
    pub z_m: f64,
    /// m.
    pub pitch_radius_m: f64,
    /// Number of teeth.
    pub teeth: u32,
    /// kg.
    pub mass_kg: f64,
}

/// Idler wheel (hull coordinates x, z, at the tensioner's nominal position).
#[derive(Clone, Copy, Debug)]
pub struct Idler {
    /// m.
    pub x_m: f64,
    /// m.
    pub z_m: f64,
    /// m.
    pub radius_m: f64,
    /// kg.
    pub mass_kg: f64,
}

/// How the idler is held.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TensionerKind {
    /// A spring with a preload.
    Spring {
        /// N.
        preload_n: f64,
        /// N/m.
        stiffness_n_per_m: f64,
    },
    /// Fixed after adjustment.
    Fixed,
}

/// Idler tensioner.
#[derive(Clone, Copy, Debug)]
pub struct Tensioner {
    /// Spring or fixed.
    pub kind: TensionerKind,
    /// Available travel, m.
    pub travel_m: f64,
    /// Direction of travel in the x–z plane from +x, rad.
    pub direction_rad: f64,
}

/// Return (support) roller (hull coordinates x, z).
#[derive(Clone, Copy, Debug)]
pub struct Roller {
    /// m.
    pub x_m: f64,
    /// m.
    pub z_m: f64,
    /// m.
    pub radius_m: f64,
    /// kg.
    pub mass_kg: f64,
}

/// The ground.
#[derive(Clone, Debug)]
pub struct Terrain {
    /// Coulomb friction coefficient of the rigid ground.
    pub friction_coefficient: f64,
    /// Bekker soil patches in the flat ground.
    pub soil_patches: Vec<SoilPatch>,
}

/// A rectangle of soil in the ground plane (world x, y).
#[derive(Clone, Debug)]
pub struct SoilPatch {
    /// The soil.
    pub soil: Soil,
    /// m.
    pub x_min_m: f64,
    /// m.
    pub x_max_m: f64,
    /// m.
    pub y_min_m: f64,
    /// m.
    pub y_max_m: f64,
    /// Grid spacing, m.
    pub node_spacing_m: f64,
}

/// How a settle run starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InitialPose {
    /// Level at the design clearance, lifted by the drop height.
    Drop,
    /// At the analytic equilibrium.
    Statics,
}

/// Physics solver settings.
#[derive(Clone, Copy, Debug)]
pub struct SolverSettings {
    /// Step, s.
    pub dt_s: f64,
    /// Solver substeps per step.
    pub substeps: u32,
    /// Internal PGS iterations per substep.
    pub internal_pgs_iterations: u32,
    /// Warm-start joint impulses.
    pub warmstart_joints: bool,
    /// Contact stiffness as a natural frequency, Hz.
    pub contact_natural_frequency_hz: f64,
    /// Contact damping ratio.
    pub contact_damping_ratio: f64,
    /// Worker threads.
    pub threads: u32,
}

/// When a run counts as settled.
#[derive(Clone, Copy, Debug)]
pub struct SettleSettings {
    /// Start pose.
    pub initial_pose: InitialPose,
    /// Drop height for [`InitialPose::Drop`], m.
    pub drop_height_m: f64,
    /// Give up after this much simulated time, s.
    pub max_time_s: f64,
    /// Hull speed tolerance, m/s.
    pub hull_speed_tol_mps: f64,
    /// Hull angular speed tolerance, rad/s.
    pub hull_angular_speed_tol_rad_s: f64,
    /// Window over which wheel loads must be steady, s.
    pub load_window_s: f64,
    /// Relative band the loads must stay in over the window.
    pub load_steady_tol_rel: f64,
    /// Whether an arm may rest on a stop (otherwise that stops the run with an error).
    pub allow_arm_on_stop: bool,
}

/// Output files a run writes.
#[derive(Clone, Debug)]
pub struct Outputs {
    /// MCAP recording path (relative paths are taken from the working directory).
    pub mcap: Option<String>,
    /// JSON result path.
    pub json: Option<String>,
    /// Rate of 3D frames in the recording, Hz.
    pub record_rate_hz: f64,
}

/// A scene's own expectations of a run, each optional (`[expect]`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Expectations {
    /// The run settles (or, when false, must not).
    pub settled: Option<bool>,
    /// Settled within this simulated time, s.
    pub settle_within_s: Option<f64>,
    /// Every wheel load within this relative band of the analytic statics.
    pub loads_vs_statics_rel: Option<f64>,
    /// Ground reaction within this relative band of the weight.
    pub ground_reaction_vs_weight_rel: Option<f64>,
    /// Hull pitch within this many degrees of the analytic statics.
    pub pitch_vs_statics_deg: Option<f64>,
    /// Hull roll within this many degrees of the analytic statics.
    pub roll_vs_statics_deg: Option<f64>,
    /// Hull pitch inside this band, degrees.
    pub pitch_band_deg: Option<[f64; 2]>,
    /// Hull roll inside this band, degrees.
    pub roll_band_deg: Option<[f64; 2]>,
    /// Simulated spring torque against the unit's law, relative.
    pub max_spring_law_error_rel: Option<f64>,
    /// Given wheel loads (vehicle order, both sides) with their relative tolerance, N.
    pub loads_n: Option<(Vec<f64>, f64)>,
    /// Every wheel load within this relative band of the reference table's calculated column.
    pub loads_vs_reference_rel: Option<f64>,
}

impl Expectations {
    /// True when the scene expects nothing.
    pub fn is_empty(&self) -> bool {
        *self == Expectations::default()
    }
}
