//! The resolved scene: SI units, radians, templates expanded per station, both sides present.

use nalgebra::Vector3;
use tracksim_suspension::{Damper, SpringUnit};

use crate::reference::WheelLoadTable;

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
    /// The drive-over experiment after settling, when the scene has a `[drive]` section.
    pub drive: Option<Drive>,
}

/// The drive-over experiment (`[drive]`): the settled vehicle is driven forward by its sprockets
/// (speed-controlled) at creep speed for a distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drive {
    /// Forward speed, m/s.
    pub speed_mps: f64,
    /// Distance to travel, m.
    pub distance_m: f64,
    /// Ramp of the sprocket speed from rest, s.
    pub ramp_s: f64,
    /// Torque limit of each sprocket's speed control, N·m (`None`: the traction limit).
    pub max_sprocket_torque_nm: Option<f64>,
}

/// The instrumented pad: one shoe of one side (`[track.instrumented_pad]`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InstrumentedPad {
    /// Side.
    pub side: Side,
    /// Shoe number along that side's loop, 1-based.
    pub shoe: u32,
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

    /// One value per station, from either one per station (vehicle order) or one per station of a
    /// side, given to both sides; `None` when the count fits neither.
    pub fn per_station(&self, values: &[f64]) -> Option<Vec<f64>> {
        let per_side = self.side(Side::Left).count();
        if values.len() == self.stations.len() {
            Some(values.to_vec())
        } else if values.len() == per_side && self.side(Side::Right).count() == per_side {
            Some(values.iter().chain(values).copied().collect())
        } else {
            None
        }
    }

    /// Mass of everything (hull, arms, wheels), kg.
    pub fn mass_kg(&self) -> f64 {
        self.hull.mass_kg + self.unsprung_mass_kg()
    }

    /// The wheelbase: the longitudinal span of the wheel centres with every arm midway between its
    /// stops, m (one arm length when all wheels stand at one x). The length the statics scale pitch
    /// moments by: a physical size of the running gear, never the hull's display box.
    pub fn wheelbase_m(&self) -> f64 {
        self.span_m(|s| {
            s.wheel_centre_m(0.5 * (s.arm.bump_stop_rad + s.arm.rebound_stop_rad))
                .x
        })
    }

    /// The track width: the lateral span of the wheel centres, m (one arm length when all wheels
    /// stand at one y). The length the statics scale roll moments by.
    pub fn track_width_m(&self) -> f64 {
        self.span_m(|s| s.wheel_y_m)
    }

    /// The span of `coordinate` over the stations, and at least the longest arm.
    fn span_m(&self, coordinate: impl Fn(&Station) -> f64) -> f64 {
        let (lo, hi) = self
            .stations
            .iter()
            .map(coordinate)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                (lo.min(x), hi.max(x))
            });
        let arm = self
            .stations
            .iter()
            .map(|s| s.arm.length_m)
            .fold(0.0, f64::max);
        (hi - lo).max(arm)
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

/// Default Coulomb friction against a road wheel's side slip on a shoe, over soil
/// (`[track] tread_friction_coefficient`): rubber on steel, dry, is 0.5–0.8. With frictionless
/// tread balls a vehicle rolled by 0.006° on soil slid sideways on its tracks (docs/soil.md, "At
/// the solver's defaults"). On rigid ground the default is 0: there the slide is 7e-6 m/s, and
/// with the friction the rigid-ground drive-over's pad trace drops out within the wheel passages
/// (docs/track.md, "Friction across the treads").
pub const TREAD_FRICTION_COEFFICIENT: f64 = 0.5;

/// The double-pin track of each side (the right mirrors the left).
///
/// Shoe frame: origin midway between the shoe's two pins, x along the track (towards the next
/// shoe), y across (the pin axes), z towards the inside of the loop (the wheels). The pins lie on the
/// shoe's x axis at `±shoe_pin_spacing_m/2`; the steel pad spans `z ∈ [−pad/2, pad/2]` (its top face is
/// the wheel path), the rubber pad (if any) hangs below it, the centre guide stands on top of it.
/// The end connector joins the front pin of one shoe to the rear pin of the next
/// (`connector_pin_spacing_m = pitch − shoe_pin_spacing_m`).
#[derive(Clone, Debug)]
pub struct Track {
    /// Shoes in each loop.
    pub shoes_per_side: u32,
    /// Pin-to-pin pitch (shoe plus connector), m.
    pub pitch_m: f64,
    /// Distance between the two pins of a shoe, m.
    pub shoe_pin_spacing_m: f64,
    /// Distance between the two pins of an end connector, m.
    pub connector_pin_spacing_m: f64,
    /// Shoe width (pad length across the track), m.
    pub width_m: f64,
    /// Length of the pad along the track (wheel path and ground face), m.
    pub pad_length_m: f64,
    /// Shoe body mass (pad, rubber pad, guide), kg.
    pub shoe_mass_kg: f64,
    /// Principal inertia of the shoe about its centre of mass (x, y, z of the shoe frame), kg·m².
    pub shoe_inertia_kg_m2: Vector3<f64>,
    /// End-connector mass per shoe (one connector body per pitch, carrying both ends), kg.
    pub connector_mass_kg: f64,
    /// Principal inertia of the connector, kg·m².
    pub connector_inertia_kg_m2: Vector3<f64>,
    /// Radius of the connector's sprocket-contact surface, m.
    pub connector_radius_m: f64,
    /// Lateral distance of each end connector from the track centre line, m.
    pub connector_y_m: f64,
    /// Steel pad thickness, m.
    pub pad_thickness_m: f64,
    /// Rubber pad thickness (0: none), m.
    pub rubber_pad_thickness_m: f64,
    /// Centre-guide height above the wheel path, m.
    pub guide_height_m: f64,
    /// Centre-guide width (across), m.
    pub guide_width_m: f64,
    /// Centre-guide length (along), m.
    pub guide_length_m: f64,
    /// Coulomb friction against a road wheel's side slip on the shoes under it (none in the
    /// wheel's plane). None: `TREAD_FRICTION_COEFFICIENT` over soil, 0 on rigid ground
    /// (`Track::tread_friction`).
    pub tread_friction_coefficient: Option<f64>,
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
    /// Solver settings for the run with the track (each `None` keeps `[solver]`'s).
    pub solver: TrackSolver,
    /// Settle settings for the run with the track (each `None` keeps `[settle]`'s).
    pub settle: TrackSettle,
    /// The instrumented pad, when the scene has one.
    pub instrumented_pad: Option<InstrumentedPad>,
}

/// Solver settings that replace the scene's when the track is simulated.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TrackSolver {
    /// Step, s.
    pub dt_s: Option<f64>,
    /// Substeps per step.
    pub substeps: Option<u32>,
    /// Internal PGS iterations per substep.
    pub internal_pgs_iterations: Option<u32>,
    /// Damping ratio of the dynamic–dynamic contacts (wheels, rollers, idler and sprocket teeth on
    /// the shoes and connectors; the ground keeps `[solver]`'s). `None`: the simulator's default
    /// (1.0; docs/track.md, "Settling").
    pub contact_damping_ratio: Option<f64>,
    /// Contact prediction distance on rigid ground, m (`[solver]`'s when `None`; over soil patches
    /// the simulator keeps `[solver]`'s).
    pub contact_prediction_distance_m: Option<f64>,
}

/// Settle settings that replace the scene's when the track is simulated.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TrackSettle {
    /// Start pose, in place of `[settle]`'s (the CLI's `--from-statics` overrides both).
    pub initial_pose: Option<InitialPose>,
    /// Drop height for [`InitialPose::Drop`], m: the hull starts level this far above the design
    /// clearance, with every road wheel touching the track.
    pub drop_height_m: Option<f64>,
    /// While settling (and parked after it), each end connector's inertial mass, kg, at least
    /// [`Track::connector_mass_kg`]; its weight stays that of `connector_mass_kg`. A light
    /// connector between heavy shoes is what the solver converges on slowest; at the shoe's mass
    /// the pins close in fewer iterations (docs/simulation.md, "Speed"). The
    /// statics do not depend on inertia; a drive restores the real mass. `None`: the real mass.
    /// On rigid ground only (over soil patches the simulator keeps the real mass).
    pub connector_inertial_mass_kg: Option<f64>,
    /// While settling (and parked after it), the hull's inertial mass, kg (its inertia tensor
    /// scaled alike); its weight stays that of `vehicle.hull.mass_kg`, and the settling aids that
    /// damp it (the arm dampers, the hull's damping) keep their fraction of critical for the
    /// lighter hull. The hull's slow heave and pitch on its springs then die sooner. A drive
    /// restores the real mass and damping. `None`: the real mass. On rigid ground only.
    pub hull_inertial_mass_kg: Option<f64>,
    /// While settling (and parked after it), PGS iterations per substep in place of
    /// `[track.solver]`'s; a drive goes back to `[track.solver]`'s. On rigid ground only, like
    /// `connector_inertial_mass_kg` (over soil patches `[track.solver]`'s hold).
    pub internal_pgs_iterations: Option<u32>,
    /// While settling (and parked after it), solve friction in every PGS iteration, not only in
    /// the relax pass (rapier's `friction_in_bias_pass`; false, rapier's default, otherwise): with
    /// few iterations the relax pass alone lets a lightly loaded shoe creep along the ground
    /// (docs/simulation.md, "The connectors' settling inertia"). On rigid ground only, like
    /// `internal_pgs_iterations`; a drive goes back to the default.
    pub friction_in_bias_pass: bool,
}

impl Track {
    /// The treads' side-friction coefficient: the scene's, or by default
    /// `TREAD_FRICTION_COEFFICIENT` over soil and 0 on rigid ground.
    pub fn tread_friction(&self, over_soil: bool) -> f64 {
        self.tread_friction_coefficient.unwrap_or(if over_soil {
            TREAD_FRICTION_COEFFICIENT
        } else {
            0.0
        })
    }

    /// Mass of one shoe plus its connector, kg.
    pub fn link_mass_kg(&self) -> f64 {
        self.shoe_mass_kg + self.connector_mass_kg
    }

    /// Mass of one side's loop, kg.
    pub fn loop_mass_kg(&self) -> f64 {
        self.shoes_per_side as f64 * self.link_mass_kg()
    }

    /// Mass of one side's hull-mounted track parts (sprocket, idler, rollers), kg.
    pub fn running_gear_mass_kg(&self) -> f64 {
        self.sprocket.mass_kg
            + self.idler.mass_kg
            + self.return_rollers.iter().map(|r| r.mass_kg).sum::<f64>()
    }

    /// Height of the wheel path above the pin line, m.
    pub fn inner_height_m(&self) -> f64 {
        0.5 * self.pad_thickness_m
    }

    /// Depth of the ground face below the pin line, m.
    pub fn outer_depth_m(&self) -> f64 {
        0.5 * self.pad_thickness_m + self.rubber_pad_thickness_m
    }

    /// Thickness of the track under a road wheel (wheel path to ground face), m.
    pub fn thickness_m(&self) -> f64 {
        self.pad_thickness_m + self.rubber_pad_thickness_m
    }

    /// Area of the ground face of one shoe, m².
    pub fn pad_area_m2(&self) -> f64 {
        self.pad_length_m * self.width_m
    }
}

/// Drive sprocket (hull coordinates x, z). Two toothed rings at the end connectors' lateral
/// positions; the connectors seat between the teeth.
#[derive(Clone, Copy, Debug)]
pub struct Sprocket {
    /// m.
    pub x_m: f64,
    /// m.
    pub z_m: f64,
    /// Radius of the pin circle, m (the one that fits the teeth, the shoe and the connector).
    pub pitch_radius_m: f64,
    /// Number of teeth.
    pub teeth: u32,
    /// kg.
    pub mass_kg: f64,
    /// About the axle, kg·m².
    pub inertia_axial_kg_m2: f64,
}

/// A track wheel that runs on the shoes' wheel path (idler, return roller): twin discs that straddle
/// the centre guide.
#[derive(Clone, Copy, Debug)]
pub struct TrackWheel {
    /// Hull x, m (for the idler: at the tensioner's nominal position).
    pub x_m: f64,
    /// Hull z, m.
    pub z_m: f64,
    /// m.
    pub radius_m: f64,
    /// Overall width of the two discs, m.
    pub width_m: f64,
    /// Gap between the discs, m.
    pub twin_gap_m: f64,
    /// kg.
    pub mass_kg: f64,
    /// About the axle, kg·m².
    pub inertia_axial_kg_m2: f64,
}

/// Idler wheel.
pub type Idler = TrackWheel;
/// Return (support) roller.
pub type Roller = TrackWheel;

/// How the idler is held.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TensionerKind {
    /// A spring with a preload: force `preload − k·x` outwards at extension `x` from the nominal
    /// idler position.
    Spring {
        /// N.
        preload_n: f64,
        /// N/m.
        stiffness_n_per_m: f64,
    },
    /// Fixed after adjustment (at the position that closes the loop).
    Fixed,
}

/// Idler tensioner: a slide along `direction` through the idler's nominal position, with
/// `travel_m/2` either way.
#[derive(Clone, Copy, Debug)]
pub struct Tensioner {
    /// Spring or fixed.
    pub kind: TensionerKind,
    /// Total travel (half inwards, half outwards of the nominal position), m.
    pub travel_m: f64,
    /// Direction of travel (outwards, tensioning) in the x–z plane from +x, rad.
    pub direction_rad: f64,
}

/// The ground.
#[derive(Clone, Debug)]
pub struct Terrain {
    /// Coulomb friction coefficient of the rigid ground.
    pub friction_coefficient: f64,
    /// Bekker soil patches in the flat ground.
    pub soil_patches: Vec<SoilPatch>,
}

/// A rectangle of soil in the ground plane (world x, y), the soil grid's input.
pub use tracksim_soil::SoilPatch;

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
    /// Distance within which two shapes get a contact constraint before they touch, m (rapier's
    /// prediction distance; its default is 0.02 m).
    pub contact_prediction_distance_m: f64,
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
    /// What a run without the scene's track must show instead (`[expect.no_track]`; `None`: the
    /// same items).
    pub no_track: Option<Box<Expectations>>,
}

impl Expectations {
    /// True when the scene expects nothing.
    pub fn is_empty(&self) -> bool {
        *self == Expectations::default()
    }

    /// The items a run checks: `[expect.no_track]` for a run that left the scene's track out,
    /// when the scene gives it, else `[expect]`'s.
    pub fn for_run(&self, tracked: bool) -> &Expectations {
        match (&self.no_track, tracked) {
            (Some(e), false) => e,
            _ => self,
        }
    }
}
