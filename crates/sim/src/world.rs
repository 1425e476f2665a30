//! Building the rapier world from a scene, stepping it with the explicit spring torques, and reading
//! the sensors.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use rapier3d_f64::math::{Pose, Rotation, Vector};
use rapier3d_f64::prelude::*;
use tracksim_scene::{InitialPose, Scene, SettleSettings, Side, Station, Vehicle};
use tracksim_statics::{Equilibrium, HullPose};
use tracksim_suspension::STANDARD_GRAVITY_MPS2 as G;

use crate::{SettlingAids, SimError, SimOptions};

/// The hull is taken as diverged above this speed, m/s.
pub const MAX_HULL_SPEED_MPS: f64 = 20.0;
/// The hull is taken as diverged this far from its start position, m.
pub const MAX_HULL_EXCURSION_M: f64 = 10.0;
/// An arm within this angle of a stop (or past it) is on the stop, rad (0.05°).
pub const STOP_MARGIN_RAD: f64 = 0.05 * std::f64::consts::PI / 180.0;
/// An arm on its stop for this long stops the run (unless the scene allows it), s.
pub const STOP_PERSIST_S: f64 = 0.2;
/// A wheel that touched the ground and then carries no load for this long stops the run, s.
pub const LIFT_OFF_PERSIST_S: f64 = 0.25;
/// A wheel carrying less than this fraction of the mean wheel load counts as off the ground.
pub const LIFT_OFF_LOAD_REL: f64 = 1e-4;
/// Start arms at least this far inside their stops, rad (1°).
const START_STOP_CLEARANCE_RAD: f64 = std::f64::consts::PI / 180.0;
/// Display radius of an arm, m.
const ARM_DISPLAY_RADIUS_M: f64 = 0.05;

const GROUP_WHEEL: Group = Group::GROUP_3;
pub(crate) const GROUP_GROUND: Group = Group::GROUP_4;

/// What a body is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BodyKind {
    /// The hull.
    Hull,
    /// A road arm.
    Arm,
    /// A road wheel.
    Wheel,
    /// A track shoe body (pad, rubber pad, centre guide).
    Shoe,
    /// A track end connector.
    Connector,
    /// A drive sprocket.
    Sprocket,
    /// An idler.
    Idler,
    /// A return roller.
    Roller,
}

/// A body's display shape, in the body's own coordinates.
#[derive(Clone, Debug, PartialEq)]
pub enum BodyShape {
    /// A box.
    Box {
        /// Centre, m.
        centre_m: Vector3<f64>,
        /// Edge lengths (x, y, z), m.
        size_m: Vector3<f64>,
    },
    /// A round rod between two points.
    Rod {
        /// One end, m.
        from_m: Vector3<f64>,
        /// Other end, m.
        to_m: Vector3<f64>,
        /// m.
        radius_m: f64,
    },
    /// A wheel: a cylinder about the body's y axis, centred on the body origin. (Its contact shape
    /// in the simulation is a ball of the same radius.)
    Wheel {
        /// m.
        radius_m: f64,
        /// m.
        width_m: f64,
    },
}

/// One body, for recording: name, world pose of its frame (no parent), shape in that frame.
#[derive(Clone, Debug)]
pub struct BodyView<'a> {
    /// `hull`, `arm_L1`, `wheel_L1`, …
    pub name: &'a str,
    /// What it is.
    pub kind: BodyKind,
    /// World pose of the body frame. The hull frame is the scene's hull coordinates (origin at the
    /// belly centre); an arm frame has its origin on the pivot and turns with the arm; a wheel frame
    /// has its origin at the wheel centre and y along the axle.
    pub pose: Isometry3<f64>,
    /// Display shape in the body frame.
    pub shape: &'a BodyShape,
}

/// Hull sensors.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct HullState {
    /// Pitch, degrees (about y, positive nose down; the statics convention).
    pub pitch_deg: f64,
    /// Roll, degrees (about x, positive right side down).
    pub roll_deg: f64,
    /// World z of the hull's centre of gravity, m.
    pub heave_m: f64,
    /// World z of the hull origin (the belly centre), m.
    pub clearance_m: f64,
    /// World position of the hull origin, m.
    pub origin_m: [f64; 3],
    /// World position of the hull's centre of gravity, m.
    pub cg_m: [f64; 3],
    /// Speed of the hull's centre of gravity, m/s.
    pub speed_mps: f64,
    /// Magnitude of the hull's angular velocity, rad/s.
    pub angular_speed_rad_s: f64,
}

/// Sensors of one station.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct StationState {
    /// `left` or `right`.
    pub side: &'static str,
    /// 1 at the front.
    pub index: usize,
    /// `L3`.
    pub label: String,
    /// `vehicle.left[2]`.
    pub key: String,
    /// Arm angle from the joint, rad.
    pub beta_rad: f64,
    /// Arm rate relative to the hull, rad/s.
    pub beta_rate_rad_s: f64,
    /// Wheel vertical load: the world-z sum of the ground's normal contact impulses on the wheel
    /// over the last step, divided by the step, N.
    pub load_n: f64,
    /// Elastic torque applied on the arm over the last step (the unit's law at the arm angle at the
    /// start of the step), N·m.
    pub spring_torque_nm: f64,
    /// The unit's own damping plus the station's damper, applied over the last step, N·m.
    pub damping_torque_nm: f64,
    /// The settling-aid damper torque applied over the last step, N·m.
    pub aid_torque_nm: f64,
    /// `bump` or `rebound` when the arm is within [`STOP_MARGIN_RAD`] of (or past) that stop.
    pub on_stop: Option<&'static str>,
}

/// A snapshot of every sensor.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Sensors {
    /// Simulated time, s.
    pub time_s: f64,
    /// Hull.
    pub hull: HullState,
    /// Per station, in the scene's order (left from the front, then right).
    pub stations: Vec<StationState>,
    /// Vertical force of the ground on the vehicle, N: the sum of the wheel loads without a track,
    /// of the shoes' ground forces with one.
    pub ground_reaction_n: f64,
    /// Weight of hull, arms, wheels and (with a track) shoes, connectors, sprockets, idlers and
    /// rollers, N.
    pub weight_n: f64,
    /// Track sensors per side (left, right), when the vehicle has a track.
    pub track: Option<[crate::TrackSideReport; 2]>,
}

pub(crate) struct BodyRec {
    pub(crate) name: String,
    pub(crate) kind: BodyKind,
    pub(crate) handle: RigidBodyHandle,
    shape: BodyShape,
}

pub(crate) struct SimStation {
    pub(crate) st: Station,
    pub(crate) label: String,
    arm: RigidBodyHandle,
    /// The road wheel.
    wheel: RigidBodyHandle,
    /// Colliders whose contacts make the wheel load: the ground ball without a track, the tread
    /// balls on the shoes with one.
    pub(crate) wheel_colliders: Vec<ColliderHandle>,
    joint: ImpulseJointHandle,
    /// Joint axis in hull coordinates (`+y` leading, `−y` trailing): positive torque about it
    /// increases β.
    axis_hull: Vector,
    /// Settling-aid damper, N·m·s/rad.
    pub(crate) aid_damping: f64,
    /// The same for the hull's real inertial mass, once the settle settings end.
    pub(crate) aid_damping_after_settle: f64,
    /// Inertia of the arm and wheel about the pivot, kg·m²: what an arm damper acts on when
    /// nothing implicit holds the wheel (see [`Simulation::apply_torques`]).
    arm_inertia_kg_m2: f64,
    // Latest readings.
    pub(crate) beta: f64,
    pub(crate) beta_rate: f64,
    pub(crate) load_n: f64,
    pub(crate) spring_torque: f64,
    damping_torque: f64,
    aid_torque: f64,
    touched: bool,
    off_since: Option<f64>,
    stop_since: Option<f64>,
}

impl SimStation {
    fn on_stop(&self) -> Option<(&'static str, f64)> {
        let arm = &self.st.arm;
        if self.beta <= arm.bump_stop_rad + STOP_MARGIN_RAD {
            Some(("bump", arm.bump_stop_rad))
        } else if self.beta >= arm.rebound_stop_rad - STOP_MARGIN_RAD {
            Some(("rebound", arm.rebound_stop_rad))
        } else {
            None
        }
    }
}

/// A vehicle (hull, arms, wheels, and the track when the scene has one) on flat rigid ground, in
/// rapier.
pub struct Simulation {
    pub(crate) world: PhysicsWorld,
    pub(crate) hull: RigidBodyHandle,
    pub(crate) ground_collider: ColliderHandle,
    /// Material changed: the next step must rebuild the contacts instead of recycling them.
    refresh_contacts: bool,
    pub(crate) stations: Vec<SimStation>,
    pub(crate) bodies: Vec<BodyRec>,
    pub(crate) scene: Scene,
    statics: Option<Equilibrium>,
    aids: SettlingAids,
    /// Whether the aids that drag on absolute velocities act ([`Simulation::set_drag_aids`]).
    pub(crate) drag_aids_on: bool,
    threads: u32,
    initial_pose: InitialPose,
    start_origin: Vector,
    pub(crate) time_s: f64,
    pub(crate) steps: u64,
    weight_n: f64,
    /// Left then right track, when the scene has a track.
    pub(crate) tracks: Vec<crate::track::TrackSide>,
    /// The track-augmented statics used for the start pose (see [`Simulation::track_statics`]).
    pub(crate) track_statics: Option<Equilibrium>,
    /// The soil patches and the bodies over them, when the terrain has patches.
    pub(crate) soil: Option<crate::soil_contact::SoilContact>,
    /// The instrumented pad, when the scene has one and the track is simulated.
    pub(crate) pad: Option<crate::track::pad::PadChoice>,
    /// Where the drive-over started (None before it).
    pub(crate) drive_origin: Option<crate::drive::DriveOrigin>,
    /// Extra distance the hull may travel from its start before it counts as diverged, m (the
    /// drive's distance).
    pub(crate) excursion_allowance_m: f64,
    /// PGS iterations per substep once the settle settings end ([`Simulation::end_settle_settings`]).
    drive_pgs_iterations: usize,
    /// The hull's inertial mass over its real mass (`[track.settle] hull_inertial_mass_kg`; 1 once
    /// the settle settings end, or without it).
    hull_inertia_scale: f64,
}

/// Damping ratio of the dynamic–dynamic (track) contacts when `[track.solver]` does not give one.
pub const TRACK_CONTACT_DAMPING_RATIO: f64 = 1.0;

/// `[track.settle]`'s settings for the settle's solver (connector and hull inertia, iterations,
/// friction pass). They were tuned on rigid ground: over soil patches none of them applies (the
/// soil runs need `[track.solver]`'s iterations and were verified with the real masses;
/// docs/soil.md).
fn settle_solver(scene: &Scene) -> tracksim_scene::TrackSettle {
    let mut s = scene.track.as_ref().map(|t| t.settle).unwrap_or_default();
    if !scene.terrain.soil_patches.is_empty() {
        s.connector_inertial_mass_kg = None;
        s.hull_inertial_mass_kg = None;
        s.internal_pgs_iterations = None;
        s.friction_in_bias_pass = false;
    }
    s
}

/// The hull's mass properties with its inertial mass (and inertia tensor) times `scale`.
fn hull_mass_properties(h: &tracksim_scene::Hull, scale: f64) -> MassProperties {
    MassProperties::new(v3(&h.cg_m), scale * h.mass_kg, scale * v3(&h.inertia_kg_m2))
}

/// The hull's linear and angular damping of the settling aids, 1/s (0 when they are off). They keep
/// their fraction of critical when its inertial mass is `scale` times the real one: the hull's
/// natural frequencies go as `1/√scale`.
fn hull_aid_damping_per_s(aids: &SettlingAids, on: bool, scale: f64) -> (f64, f64) {
    if !on {
        return (0.0, 0.0);
    }
    let k = 1.0 / scale.sqrt();
    (
        k * aids.hull_linear_damping_per_s,
        k * aids.hull_angular_damping_per_s,
    )
}

fn v3(p: &Vector3<f64>) -> Vector {
    Vector::new(p.x, p.y, p.z)
}

fn to_isometry(p: &Pose) -> Isometry3<f64> {
    let t = p.translation;
    let q = p.rotation;
    Isometry3::from_parts(
        Translation3::new(t.x, t.y, t.z),
        UnitQuaternion::new_unchecked(Quaternion::new(q.w, q.x, q.y, q.z)),
    )
}

fn hull_rotation(pose: &HullPose) -> Rotation {
    Rotation::from_axis_angle(Vector::Y, pose.pitch_rad)
        * Rotation::from_axis_angle(Vector::X, pose.roll_rad)
}

/// Start pose of the hull and arm angles, per the scene's (or the options') initial pose.
fn start_pose(
    v: &Vehicle,
    settle: &SettleSettings,
    kind: InitialPose,
    statics: &Result<Equilibrium, tracksim_statics::StaticsError>,
) -> Result<(HullPose, Vec<f64>), SimError> {
    match kind {
        InitialPose::Statics => {
            let eq = statics.as_ref().map_err(|e| SimError::Statics(e.clone()))?;
            Ok((eq.pose, eq.stations.iter().map(|s| s.beta_rad).collect()))
        }
        InitialPose::Drop => {
            let base = match (v.hull.design_clearance_m, statics) {
                (Some(c), _) => c,
                (None, Ok(eq)) => eq.pose.clearance_m,
                (None, Err(e)) => return Err(SimError::Statics(e.clone())),
            };
            let pose = HullPose::level(base + settle.drop_height_m);
            let betas = v
                .stations
                .iter()
                .map(|st| {
                    let lo = st.arm.bump_stop_rad + START_STOP_CLEARANCE_RAD;
                    let hi = st.arm.rebound_stop_rad - START_STOP_CLEARANCE_RAD;
                    match tracksim_statics::contact_angle(st, &pose) {
                        Some(b) => b.clamp(lo, hi),
                        None => {
                            // Out of reach: hang just off the rebound stop when the wheel is above the
                            // ground there, else (buried) sit just off the bump stop.
                            let z = pose.to_world(&st.wheel_centre_m(hi)).z;
                            if z > st.wheel.radius_m { hi } else { lo }
                        }
                    }
                })
                .collect();
            Ok((pose, betas))
        }
    }
}

impl Simulation {
    /// Build the world: hull, one arm per station on a revolute joint (joint angle = β, limits at
    /// the stops), one wheel per station on a free revolute joint at the arm end, a fixed halfspace
    /// ground; solver settings from `scene.solver`; start pose per `scene.settle` (or `options`).
    /// `scene.track` is ignored for now.
    pub fn new(scene: &Scene, options: &SimOptions) -> Result<Simulation, SimError> {
        let v = &scene.vehicle;
        if v.stations.is_empty() {
            return Err(SimError::Scene("the vehicle has no stations".into()));
        }
        let statics = tracksim_statics::solve(v);
        // With the track, `[track.settle]` may start it otherwise than `[settle]` (the paper scene:
        // bare from the analytic pose, tracked from a drop; docs/simulation.md, "Speed").
        let scene_pose = match &scene.track {
            Some(t) => t.settle.initial_pose.unwrap_or(scene.settle.initial_pose),
            None => scene.settle.initial_pose,
        };
        let initial_pose = options.initial_pose.unwrap_or(scene_pose);
        // With a track the wheels stand on the shoes: start from the statics of the vehicle with the
        // track under its wheels and the track's hull-borne weight on the hull (two passes: the
        // second with the off-ground shoes of the loop wrapped at the first pass's pose).
        let (start_statics, pose, betas) = match &scene.track {
            None => {
                let (pose, betas) = start_pose(v, &scene.settle, initial_pose, &statics)?;
                (statics.clone(), pose, betas)
            }
            Some(t) => {
                let mut settle = scene.settle;
                settle.drop_height_m = t.settle.drop_height_m.unwrap_or(settle.drop_height_m);
                let aug0 = crate::track::augmented_vehicle(v, t, &[]);
                let eq0 = tracksim_statics::solve(&aug0);
                let (pose0, betas0) = start_pose(&aug0, &settle, initial_pose, &eq0)?;
                let off = crate::track::offground_masses(t, v, &pose0, &betas0)?;
                let aug = crate::track::augmented_vehicle(v, t, &off);
                let eq = tracksim_statics::solve(&aug);
                let (pose, betas) = start_pose(&aug, &settle, initial_pose, &eq)?;
                (eq, pose, betas)
            }
        };
        let threads = options.threads.unwrap_or(scene.solver.threads).max(1);

        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, 0.0, -G);
        // PGS iterations of a drive; a tracked settle may take `[track.settle]`'s instead.
        let drive_pgs_iterations;
        let settle_solver = settle_solver(scene);
        {
            let mut s = scene.solver;
            if let Some(t) = &scene.track {
                s.dt_s = t.solver.dt_s.unwrap_or(s.dt_s);
                s.substeps = t.solver.substeps.unwrap_or(s.substeps);
                // On rigid ground only: over soil the shoes flick at up to 1 m/s while settling, and
                // at 5 mm the paper vehicle did not settle on dry sand in 10 s (docs/simulation.md).
                if scene.terrain.soil_patches.is_empty() {
                    s.contact_prediction_distance_m = t
                        .solver
                        .contact_prediction_distance_m
                        .unwrap_or(s.contact_prediction_distance_m);
                }
                s.internal_pgs_iterations = t
                    .solver
                    .internal_pgs_iterations
                    .unwrap_or(s.internal_pgs_iterations);
            }
            let s = &s;
            drive_pgs_iterations = s.internal_pgs_iterations as usize;
            let settle_pgs_iterations = settle_solver
                .internal_pgs_iterations
                .unwrap_or(s.internal_pgs_iterations);
            let p = &mut world.integration_parameters;
            p.dt = s.dt_s;
            p.num_solver_iterations = s.substeps as usize;
            p.num_internal_pgs_iterations = settle_pgs_iterations as usize;
            p.warmstart_joints = s.warmstart_joints;
            // Only the wheel–ground contacts exist, and the ground is fixed: the static softness is
            // the one that acts.
            p.static_contact_softness =
                SpringCoefficients::new(s.contact_natural_frequency_hz, s.contact_damping_ratio);
            // With a track the wheels press on shoes (dynamic–dynamic contacts): those are soft in
            // proportion to the lighter body, so they take the same stiff setting, but with a
            // damping ratio of 1 (not the ground's 10): at ζ = 10 the wheel–shoe contacts keep the
            // light shoes jittering at up to 0.05–0.09 m/s and the vehicle never rests; at ζ = 1
            // the jitter falls to mm/s and penetration from 1.1 to 0.75 mm (docs/track.md,
            // "Settling").
            if let Some(t) = &scene.track {
                p.contact_softness = SpringCoefficients::new(
                    s.contact_natural_frequency_hz,
                    t.solver
                        .contact_damping_ratio
                        .unwrap_or(TRACK_CONTACT_DAMPING_RATIO),
                );
            }
            p.friction_model = FrictionModel::Simplified;
            p.friction_in_bias_pass = settle_solver.friction_in_bias_pass;
            // `length_unit` is 1 (metres), so the normalised distance is in metres.
            p.normalized_prediction_distance = s.contact_prediction_distance_m;
        }
        world
            .configure_thread_pool(threads as usize)
            .map_err(|e| SimError::ThreadPool {
                threads,
                reason: e.to_string(),
            })?;

        let mu = scene.terrain.friction_coefficient;
        let ground = world.bodies.insert(RigidBodyBuilder::fixed());
        // Wheels carry the same coefficient; `Min` lets the ground alone switch friction off.
        let ground_collider = world.colliders.insert_with_parent(
            ColliderBuilder::new(SharedShape::halfspace(Vector::Z))
                .friction(mu)
                .friction_combine_rule(CoefficientCombineRule::Min)
                .collision_groups(InteractionGroups::new(
                    GROUP_GROUND,
                    GROUP_WHEEL | crate::track::GROUP_PAD_OUT,
                    InteractionTestMode::And,
                )),
            ground,
            &mut world.bodies,
        );

        let aids = options.aids;
        // On soil, start with the running gear part-way into it (see `soil_contact::start_sinkage_m`).
        let mut pose = pose;
        pose.clearance_m -= crate::soil_contact::start_sinkage_m(scene, &start_statics);
        let hull_rot = hull_rotation(&pose);
        let hull_pose = Pose::from_parts(Vector::new(0.0, 0.0, pose.clearance_m), hull_rot);
        let h = &v.hull;
        // The hull's inertia over its mass while settling (1 without the setting).
        let hull_inertia_scale = settle_solver
            .hull_inertial_mass_kg
            .map_or(1.0, |m| m / h.mass_kg);
        let (lin_d, ang_d) = hull_aid_damping_per_s(&aids, aids.enabled, hull_inertia_scale);
        let hull = world.bodies.insert(
            RigidBodyBuilder::dynamic()
                .pose(hull_pose)
                .additional_mass_properties(hull_mass_properties(h, hull_inertia_scale))
                .linear_damping(lin_d)
                .angular_damping(ang_d)
                .can_sleep(false),
        );
        let mut bodies = vec![BodyRec {
            name: "hull".into(),
            kind: BodyKind::Hull,
            handle: hull,
            shape: BodyShape::Box {
                centre_m: Vector3::new(0.0, 0.0, 0.5 * h.size_m.z),
                size_m: h.size_m,
            },
        }];

        let n = v.stations.len() as f64;
        let mut stations = Vec::with_capacity(v.stations.len());
        for (i, st) in v.stations.iter().enumerate() {
            let label = st.label();
            let d = st.arm.direction.sign();
            let b = st.arm.length_m;
            let dy = st.wheel_y_m - st.pivot_m.y;
            let axis_hull = Vector::Y * d;
            let beta = betas[i];
            let arm_rot = hull_rot * Rotation::from_axis_angle(axis_hull, beta);
            let arm_pose = Pose::from_parts(hull_pose.transform_point(v3(&st.pivot_m)), arm_rot);
            let i_arm = st.arm.inertia_kg_m2.max(1e-6);
            // About the pivot axis the scene's inertia; about the other two axes the joint holds the
            // arm to the hull, and the same value keeps the body well conditioned.
            let arm = world.bodies.insert(
                RigidBodyBuilder::dynamic()
                    .pose(arm_pose)
                    .additional_mass_properties(MassProperties::new(
                        Vector::new(d * st.arm.cg_from_pivot_m, 0.5 * dy, 0.0),
                        st.arm.mass_kg,
                        Vector::splat(i_arm),
                    ))
                    .can_sleep(false),
            );
            let wheel_local = Vector::new(d * b, dy, 0.0);
            let wheel_pose = Pose::from_parts(arm_pose.transform_point(wheel_local), arm_rot);
            let w = &st.wheel;
            let wheel = world.bodies.insert(
                RigidBodyBuilder::dynamic()
                    .pose(wheel_pose)
                    .additional_mass_properties(MassProperties::new(
                        Vector::ZERO,
                        w.mass_kg,
                        Vector::new(
                            w.inertia_diametral_kg_m2,
                            w.inertia_axial_kg_m2,
                            w.inertia_diametral_kg_m2,
                        ),
                    ))
                    .can_sleep(false),
            );
            let wheel_colliders = if scene.track.is_some() {
                crate::track::twin_wheel_colliders(
                    &mut world,
                    wheel,
                    w.radius_m,
                    w.width_m,
                    w.twin_gap_m,
                )
                .0
            } else {
                vec![
                    world.colliders.insert_with_parent(
                        ColliderBuilder::new(SharedShape::ball(w.radius_m))
                            .density(0.0)
                            .friction(mu)
                            .collision_groups(InteractionGroups::new(
                                GROUP_WHEEL,
                                GROUP_GROUND,
                                InteractionTestMode::And,
                            )),
                        wheel,
                        &mut world.bodies,
                    ),
                ]
            };
            let joint = world.impulse_joints.insert(
                hull,
                arm,
                RevoluteJointBuilder::new(axis_hull)
                    .local_anchor1(v3(&st.pivot_m))
                    .local_anchor2(Vector::ZERO)
                    .limits([st.arm.bump_stop_rad, st.arm.rebound_stop_rad]),
                true,
            );
            world.impulse_joints.insert(
                arm,
                wheel,
                RevoluteJointBuilder::new(Vector::Y)
                    .local_anchor1(wheel_local)
                    .local_anchor2(Vector::ZERO),
                true,
            );

            // Settling aid: ζ of critical for a hull share m = M/N on the wheel rate k_w, turned
            // into a rotary coefficient through the lever b·cos β.
            let beta_ref = start_statics
                .as_ref()
                .map(|eq| eq.stations[i].beta_rad)
                .unwrap_or(beta);
            let k_w = tracksim_statics::stiffness::wheel_rate_n_per_m(st, beta_ref).max(0.0);
            let lever = b * beta_ref.cos();
            // (For the hull's inertial mass while it settles, and for its real mass afterwards.)
            let aid_wanted = |scale: f64| {
                aids.arm_damping_ratio * 2.0 * (k_w * scale * h.mass_kg / n).sqrt() * lever * lever
            };
            // The aid is an explicit torque, applied once a step: with the wheel off the ground it
            // acts on the arm and wheel alone, and c·dt/I above 2 would make it blow up (a light
            // M113 arm hanging from a drop did). Keep the explicit damping on the arm, aid plus the
            // scene's own rotary damper, to c·dt/I ≤ 1 (an explicit step then never overshoots).
            let inertia_about_pivot = st.arm.inertia_kg_m2
                + st.arm.mass_kg * st.arm.cg_from_pivot_m.powi(2)
                + st.wheel.mass_kg * b * b;
            let scene_rotary = match st.damper {
                Some(tracksim_suspension::Damper::Rotary(
                    tracksim_suspension::DamperLaw::Linear { coefficient },
                )) => coefficient,
                _ => 0.0,
            };
            let dt = world.integration_parameters.dt;
            let aid_cap = (inertia_about_pivot / dt - scene_rotary).max(0.0);
            let aid_damping = aid_wanted(hull_inertia_scale).min(aid_cap);
            let aid_damping_after_settle = aid_wanted(1.0).min(aid_cap);

            bodies.push(BodyRec {
                name: format!("arm_{label}"),
                kind: BodyKind::Arm,
                handle: arm,
                shape: BodyShape::Rod {
                    from_m: Vector3::zeros(),
                    to_m: Vector3::new(wheel_local.x, wheel_local.y, wheel_local.z),
                    radius_m: ARM_DISPLAY_RADIUS_M,
                },
            });
            bodies.push(BodyRec {
                name: format!("wheel_{label}"),
                kind: BodyKind::Wheel,
                handle: wheel,
                shape: BodyShape::Wheel {
                    radius_m: w.radius_m,
                    width_m: w.width_m,
                },
            });
            stations.push(SimStation {
                st: st.clone(),
                label,
                arm,
                wheel,
                wheel_colliders,
                joint,
                axis_hull,
                aid_damping,
                aid_damping_after_settle,
                arm_inertia_kg_m2: inertia_about_pivot,
                beta,
                beta_rate: 0.0,
                load_n: 0.0,
                spring_torque: st.spring.torque_nm(beta),
                damping_torque: 0.0,
                aid_torque: 0.0,
                touched: false,
                off_since: None,
                stop_since: None,
            });
        }

        let mut tracks = Vec::new();
        let mut weight_kg = v.mass_kg();
        if let Some(t) = &scene.track {
            // The connectors read their settling inertia from the track's settle settings.
            let mut t = t.clone();
            t.settle = settle_solver;
            let t = &t;
            let mut names = Vec::new();
            let mut layouts = crate::track::layout::LayoutCache::default();
            for side in [Side::Left, Side::Right] {
                let idx: Vec<usize> = (0..v.stations.len())
                    .filter(|&i| v.stations[i].side == side)
                    .collect();
                let sts: Vec<Station> = idx.iter().map(|&i| v.stations[i].clone()).collect();
                let bs: Vec<f64> = idx.iter().map(|&i| betas[i]).collect();
                tracks.push(crate::track::build_side(
                    &mut world,
                    hull,
                    &hull_pose,
                    t,
                    side,
                    &sts,
                    &bs,
                    &aids,
                    ground_collider,
                    &mut names,
                    &mut layouts,
                )?);
                weight_kg += t.loop_mass_kg() + t.running_gear_mass_kg();
            }
            for nb in names {
                bodies.push(BodyRec {
                    name: nb.name,
                    kind: nb.kind,
                    handle: nb.handle,
                    shape: nb.shape,
                });
            }
        }

        let pad = match scene.track.as_ref().and_then(|t| t.instrumented_pad) {
            Some(p) => Some(crate::track::pad::PadChoice {
                track: tracks
                    .iter()
                    .position(|t| t.side == p.side)
                    .ok_or_else(|| {
                        SimError::Scene("the instrumented pad's side has no track".into())
                    })?,
                shoe: p.shoe as usize - 1,
                source: Box::new(crate::track::pad::RigidGround),
            }),
            None => None,
        };
        let mut sim = Simulation {
            drag_aids_on: true,
            pad,
            drive_origin: None,
            excursion_allowance_m: 0.0,
            drive_pgs_iterations,
            hull_inertia_scale,
            world,
            hull,
            ground_collider,
            refresh_contacts: false,
            stations,
            bodies,
            scene: scene.clone(),
            statics: statics.ok(),
            aids,
            threads,
            initial_pose,
            start_origin: hull_pose.translation,
            time_s: 0.0,
            steps: 0,
            weight_n: G * weight_kg,
            tracks,
            track_statics: if scene.track.is_some() {
                start_statics.ok()
            } else {
                None
            },
            soil: None,
        };
        sim.soil = crate::soil_contact::build(&mut sim)?;
        if sim.soil.is_some() {
            sim.set_pad_ground_source(Box::new(crate::track::pad::SoilGround));
        }
        // The drag aids' rates depend on the soil just attached.
        sim.apply_drag_aids();
        sim.read_arms();
        Ok(sim)
    }

    /// Simulated time since the start, s.
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Steps taken since the start.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The step, s.
    pub fn dt_s(&self) -> f64 {
        self.world.integration_parameters.dt
    }

    /// Dynamic bodies (hull, arms, wheels; the fixed ground not counted).
    pub fn body_count(&self) -> usize {
        self.bodies.len()
    }

    /// Joints (two per station).
    pub fn joint_count(&self) -> usize {
        self.world.impulse_joints.len()
    }

    /// Worker threads of the solver's pool.
    pub fn threads(&self) -> u32 {
        self.threads
    }

    /// The start pose used.
    pub fn initial_pose(&self) -> InitialPose {
        self.initial_pose
    }

    /// The scene simulated.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The analytic equilibrium of the vehicle, when it has one.
    pub fn statics(&self) -> Option<&Equilibrium> {
        self.statics.as_ref()
    }

    /// Total weight (hull, arms, wheels, and the track parts when there is a track), N.
    pub fn weight_n(&self) -> f64 {
        self.weight_n
    }

    /// The settling aids in force.
    pub fn aids(&self) -> SettlingAids {
        self.aids
    }

    /// Per station, the settling-aid arm damper coefficient (N·m·s/rad), in the scene's order.
    pub fn aid_arm_damping_nm_s_per_rad(&self) -> Vec<f64> {
        self.stations.iter().map(|s| s.aid_damping).collect()
    }

    /// End `[track.settle]`'s settings that only serve the settle (and the parked check after
    /// it): back to `[track.solver]`'s PGS iterations, friction in the relax pass only (rapier's
    /// default), the hull and every connector back to their real inertial mass, and the arm
    /// dampers and hull damping of the settling aids back to their values for the real hull.
    /// Releasing a sprocket calls it ([`Simulation::set_sprocket_brake`], as [`Simulation::drive`]
    /// does); without a track, or once called, it changes nothing.
    pub fn end_settle_settings(&mut self) {
        let p = &mut self.world.integration_parameters;
        p.num_internal_pgs_iterations = self.drive_pgs_iterations;
        p.friction_in_bias_pass = false;
        for side in &mut self.tracks {
            side.restore_connector_mass(&mut self.world);
        }
        if self.hull_inertia_scale != 1.0 {
            self.hull_inertia_scale = 1.0;
            let props = hull_mass_properties(&self.scene.vehicle.hull, 1.0);
            self.world.bodies[self.hull].set_additional_mass_properties(props, true);
            for s in &mut self.stations {
                s.aid_damping = s.aid_damping_after_settle;
            }
            self.apply_drag_aids();
        }
    }

    /// Switch the settling aids (arm dampers and the drag aids) on or off.
    pub fn set_aids_enabled(&mut self, enabled: bool) {
        self.aids.enabled = enabled;
        self.apply_drag_aids();
    }

    /// The settling aid's damping of the track's shoes and connectors, (linear, angular) 1/s:
    /// [`SettlingAids::track_damping_over_soil_per_s`] with soil patches, the rigid-ground rates
    /// otherwise, nothing when the aids or the drag aids are off.
    pub(crate) fn track_aid_damping_per_s(&self) -> (f64, f64) {
        let a = &self.aids;
        if !(a.enabled && self.drag_aids_on) {
            (0.0, 0.0)
        } else if self.soil.is_some() {
            (
                a.track_damping_over_soil_per_s,
                a.track_damping_over_soil_per_s,
            )
        } else {
            (a.track_linear_damping_per_s, a.track_angular_damping_per_s)
        }
    }

    /// Set the bodies' damping of the aids that drag on absolute velocities from the switches
    /// (`aids.enabled`, [`Simulation::set_drag_aids`]): the hull's, the track bodies' and, with a
    /// track on soil, the road wheels' spin ([`SettlingAids::wheel_spin_damping_per_s`]). Over soil
    /// the coupling sets the shoes' damping again every step, the aid's plus its own.
    pub(crate) fn apply_drag_aids(&mut self) {
        let a = self.aids;
        let on = a.enabled && self.drag_aids_on;
        let (hl, ha) = hull_aid_damping_per_s(&a, on, self.hull_inertia_scale);
        let hull = &mut self.world.bodies[self.hull];
        hull.set_linear_damping(hl);
        hull.set_angular_damping(ha);
        let (tl, ta) = self.track_aid_damping_per_s();
        for side in &self.tracks {
            for h in &side.chain {
                let b = &mut self.world.bodies[*h];
                b.set_linear_damping(tl);
                b.set_angular_damping(ta);
            }
        }
        let spin = if on && self.has_track() && self.soil.is_some() {
            a.wheel_spin_damping_per_s
        } else {
            0.0
        };
        for st in &self.stations {
            self.world.bodies[st.wheel].set_angular_damping(spin);
        }
    }

    /// The ground's friction coefficient now in force.
    pub fn ground_friction(&self) -> f64 {
        self.world.colliders[self.ground_collider].friction()
    }

    /// Set the ground's friction coefficient (the scene's is `scene().terrain.friction_coefficient`).
    pub fn set_ground_friction(&mut self, coefficient: f64) {
        if let Some(ground) = self.world.colliders.get_mut(self.ground_collider) {
            ground.set_friction(coefficient);
        }
        // Recycled contact pairs keep the friction of their last full update: rebuild them.
        self.refresh_contacts = true;
    }

    /// The rapier world, read-only (for recorders and diagnostics).
    pub fn world(&self) -> &PhysicsWorld {
        &self.world
    }

    /// Every body with its name, world pose and display shape, hull first, then arm and wheel of
    /// each station in the scene's order.
    pub fn bodies(&self) -> impl Iterator<Item = BodyView<'_>> + '_ {
        self.bodies.iter().map(|b| BodyView {
            name: &b.name,
            kind: b.kind,
            pose: to_isometry(self.world.bodies[b.handle].position()),
            shape: &b.shape,
        })
    }

    /// The name of a body (`wheel_L3`), when it is one of the vehicle's.
    pub(crate) fn body_name(&self, handle: RigidBodyHandle) -> Option<&str> {
        self.bodies
            .iter()
            .find(|b| b.handle == handle)
            .map(|b| b.name.as_str())
    }

    /// Arm angle (from the joint) and its rate relative to the hull.
    fn arm_state(&self, s: &SimStation) -> (f64, f64) {
        let hb = &self.world.bodies[self.hull];
        let ab = &self.world.bodies[s.arm];
        let joint = self.world.impulse_joints.get(s.joint).expect("arm joint");
        let beta = joint
            .data
            .as_revolute()
            .expect("revolute arm joint")
            .angle(hb.rotation(), ab.rotation());
        let axis = *hb.rotation() * s.axis_hull;
        let rate = (ab.angvel() - hb.angvel()).dot(axis);
        (beta, rate)
    }

    fn read_arms(&mut self) {
        for i in 0..self.stations.len() {
            let (b, r) = self.arm_state(&self.stations[i]);
            let s = &mut self.stations[i];
            s.beta = b;
            s.beta_rate = r;
        }
    }

    /// Spring, unit damping, damper and aid torques from the current arm states, applied on the
    /// arms and, opposite, on the hull (forces are reset first: they persist in rapier).
    ///
    /// The torques are explicit, once a step. An explicit damper `c` on an inertia `I` overshoots
    /// (reverses the motion it damps) for `c·dt/I > 1` and blows up for `c·dt/I > 2`. On rigid
    /// ground the wheel's support is one of rapier's implicit contacts, the arm cannot turn without
    /// moving the hull, and the inertia the damper meets is large. Over soil the support is the
    /// soil's explicit force, so the damper meets little more than the arm and wheel's own inertia
    /// `I_a`: there the hybrid's rotary dampers (`c·dt/I_a` ≈ 1.4) and orifice struts (`c ∝ |v|`)
    /// blew up within 0.03 s of the start. So over soil the dampers' total coefficient (the secant
    /// `−τ(β̇)/β̇` of the damping laws and the aid) is capped at `I_a/dt`, the most an explicit step
    /// can take without reversing the arm: below the cap nothing changes, above it the damper stops
    /// the arm's own motion in one step. (Backward Euler on `I_a`, `τ = −c·β̇/(1 + c·dt/I_a)`, weakens
    /// every damper: the bare M113 then no longer settled on clay. A rapier joint motor would be
    /// implicit on the true inertia, but it also damps the solver's position-correction velocities:
    /// it held about 1 kN·m on each arm at rest and moved the paper vehicle's settled loads by 6 %.)
    fn apply_torques(&mut self) {
        let hull_rot = *self.world.bodies[self.hull].rotation();
        let aids_on = self.aids.enabled;
        let soil_dt = self
            .soil
            .is_some()
            .then_some(self.world.integration_parameters.dt);
        let mut hull_torque = Vector::ZERO;
        for s in &mut self.stations {
            let (beta, rate) = (s.beta, s.beta_rate);
            s.spring_torque = s.st.spring.torque_nm(beta);
            s.damping_torque = s.st.spring.damping_torque_nm(beta, rate)
                + s.st.damper.map_or(0.0, |d| d.torque_nm(beta, rate));
            s.aid_torque = if aids_on { -s.aid_damping * rate } else { 0.0 };
            if let Some(dt) = soil_dt {
                // The secant coefficient of the damping torques, capped at I_a/dt.
                let c = if rate.abs() > 1e-12 {
                    (-(s.damping_torque + s.aid_torque) / rate).max(0.0)
                } else {
                    0.0
                };
                let cap = s.arm_inertia_kg_m2 / dt;
                if c > cap {
                    s.damping_torque *= cap / c;
                    s.aid_torque *= cap / c;
                }
            }
            let t = (hull_rot * s.axis_hull) * (s.spring_torque + s.damping_torque + s.aid_torque);
            let arm = &mut self.world.bodies[s.arm];
            arm.reset_torques(false);
            arm.add_torque(t, false);
            hull_torque -= t;
        }
        let hull = &mut self.world.bodies[self.hull];
        hull.reset_torques(false);
        hull.reset_forces(false);
        hull.add_torque(hull_torque, false);
        if self.hull_inertia_scale != 1.0 {
            // Gravity pulls on the settling (inertial) mass: add the rest of the hull's weight.
            let m = self.scene.vehicle.hull.mass_kg;
            hull.add_force(
                Vector::new(0.0, 0.0, -(1.0 - self.hull_inertia_scale) * m * G),
                false,
            );
        }
        let hull = self.hull;
        for side in &mut self.tracks {
            side.apply_forces(&mut self.world, hull, aids_on);
            side.sprocket.apply(&mut self.world);
        }
    }

    fn read_loads(&mut self) {
        let dt = self.dt_s();
        for (i, s) in self.stations.iter_mut().enumerate() {
            let mut fz = 0.0;
            for c in &s.wheel_colliders {
                for pair in self.world.narrow_phase.contact_pairs_with(*c) {
                    // The impulse acts on collider2 along the manifold normal.
                    let sign = if pair.collider2 == *c { 1.0 } else { -1.0 };
                    fz += sign * pair.total_impulse().z / dt;
                }
            }
            // A bare wheel over soil: the soil's vertical force of the step, too.
            if let Some(soil) = &self.soil
                && let Some(st) = soil.state_of(crate::soil_contact::SoilOwner::Wheel(i))
            {
                fz += st.force_n[2];
            }
            s.load_n = fz;
        }
    }

    /// Advance one step: apply the suspension torques, step rapier, read the sensors and check for
    /// divergence, arms on their stops and wheels off the ground.
    pub fn step(&mut self) -> Result<(), SimError> {
        self.apply_torques();
        let track_damping = self.track_aid_damping_per_s();
        if let Some(soil) = &mut self.soil {
            // Shear follows the ground's friction (off during the frictionless settle aid).
            let shear = self.world.colliders[self.ground_collider].friction() > 0.0;
            let dt = self.world.integration_parameters.dt;
            soil.apply(&mut self.world, dt, shear, self.time_s, track_damping)?;
        }
        let recycling = self.world.integration_parameters.contact_recycling;
        if self.refresh_contacts {
            self.world.integration_parameters.contact_recycling = false;
        }
        match &self.soil {
            Some(soil) => self.world.step_with_events(&soil.hooks, &()),
            None => self.world.step(),
        }
        if self.refresh_contacts {
            self.world.integration_parameters.contact_recycling = recycling;
            self.refresh_contacts = false;
        }
        self.steps += 1;
        self.time_s = self.steps as f64 * self.dt_s();
        self.check_finite()?;
        self.read_arms();
        self.read_loads();
        self.check_hull()?;
        self.check_stations()
    }

    fn check_finite(&self) -> Result<(), SimError> {
        for b in &self.bodies {
            let rb = &self.world.bodies[b.handle];
            let p = rb.position();
            let finite_pose = p.translation.is_finite() && p.rotation.is_finite();
            let finite_vel = rb.linvel().is_finite() && rb.angvel().is_finite();
            if !finite_pose || !finite_vel {
                return Err(SimError::NonFinite {
                    body: b.name.clone(),
                    what: if finite_pose { "velocity" } else { "position" },
                    time_s: self.time_s,
                });
            }
        }
        Ok(())
    }

    fn check_hull(&self) -> Result<(), SimError> {
        let hb = &self.world.bodies[self.hull];
        let speed = hb.linvel().length();
        if speed > MAX_HULL_SPEED_MPS {
            return Err(SimError::Diverged {
                what: format!("the hull moves at {speed:.1} m/s (limit {MAX_HULL_SPEED_MPS} m/s)"),
                time_s: self.time_s,
            });
        }
        let dist = (hb.translation() - self.start_origin).length();
        let limit = MAX_HULL_EXCURSION_M + self.excursion_allowance_m;
        if dist > limit {
            return Err(SimError::Diverged {
                what: format!("the hull is {dist:.1} m from where it started (limit {limit} m)"),
                time_s: self.time_s,
            });
        }
        Ok(())
    }

    fn check_stations(&mut self) -> Result<(), SimError> {
        let t = self.time_s;
        let allow_stop = self.scene.settle.allow_arm_on_stop;
        let threshold = LIFT_OFF_LOAD_REL * self.weight_n / self.stations.len() as f64;
        for s in &mut self.stations {
            if s.load_n > threshold {
                s.touched = true;
                s.off_since = None;
            } else if s.touched {
                let since = *s.off_since.get_or_insert(t);
                if t - since >= LIFT_OFF_PERSIST_S {
                    return Err(SimError::WheelOffGround {
                        station: s.label.clone(),
                        key: s.st.key.clone(),
                        since_s: since,
                        duration_s: t - since,
                    });
                }
            }
            match s.on_stop() {
                Some((stop, stop_rad)) if !allow_stop => {
                    let since = *s.stop_since.get_or_insert(t);
                    if t - since >= STOP_PERSIST_S {
                        return Err(SimError::ArmOnStop {
                            station: s.label.clone(),
                            key: s.st.key.clone(),
                            stop,
                            beta_deg: s.beta.to_degrees(),
                            stop_deg: stop_rad.to_degrees(),
                            time_s: t,
                        });
                    }
                }
                _ => s.stop_since = None,
            }
        }
        Ok(())
    }

    /// Hull sensors.
    pub fn hull_state(&self) -> HullState {
        let hb = &self.world.bodies[self.hull];
        let q = hb.rotation();
        let uq = UnitQuaternion::new_unchecked(Quaternion::new(q.w, q.x, q.y, q.z));
        // nalgebra: R = Rz(yaw)·Ry(pitch)·Rx(roll); the statics' pose is Ry(pitch)·Rx(roll).
        let (roll, pitch, _yaw) = uq.euler_angles();
        let o = hb.translation();
        let cg = hb.center_of_mass();
        HullState {
            pitch_deg: pitch.to_degrees(),
            roll_deg: roll.to_degrees(),
            heave_m: cg.z,
            clearance_m: o.z,
            origin_m: [o.x, o.y, o.z],
            cg_m: [cg.x, cg.y, cg.z],
            speed_mps: hb.linvel().length(),
            angular_speed_rad_s: hb.angvel().length(),
        }
    }

    /// Per-station sensors, in the scene's order.
    pub fn station_states(&self) -> Vec<StationState> {
        self.stations
            .iter()
            .map(|s| StationState {
                side: match s.st.side {
                    Side::Left => "left",
                    Side::Right => "right",
                },
                index: s.st.index,
                label: s.label.clone(),
                key: s.st.key.clone(),
                beta_rad: s.beta,
                beta_rate_rad_s: s.beta_rate,
                load_n: s.load_n,
                spring_torque_nm: s.spring_torque,
                damping_torque_nm: s.damping_torque,
                aid_torque_nm: s.aid_torque,
                on_stop: s.on_stop().map(|(n, _)| n),
            })
            .collect()
    }

    /// Vertical force of the ground on the vehicle, N: the sum of the wheel loads without a track,
    /// the sum of the shoes' ground forces with one.
    pub fn ground_reaction_n(&self) -> f64 {
        if self.tracks.is_empty() {
            return self.stations.iter().map(|s| s.load_n).sum();
        }
        let dt = self.dt_s();
        let rigid: f64 = self
            .tracks
            .iter()
            .flat_map(|t| t.links.iter())
            .map(|l| {
                crate::track::sensors::ground_force(
                    &self.world,
                    l.ground_face,
                    self.ground_collider,
                    dt,
                )
            })
            .sum();
        rigid + self.soil.as_ref().map_or(0.0, |s| s.total_normal_force_n())
    }

    /// Every sensor.
    pub fn sensors(&self) -> Sensors {
        Sensors {
            time_s: self.time_s,
            hull: self.hull_state(),
            stations: self.station_states(),
            ground_reaction_n: self.ground_reaction_n(),
            weight_n: self.weight_n,
            track: self.track_sides(),
        }
    }

    /// Largest relative difference between the elastic torque applied in the last step and the
    /// unit's law at the arm angle measured now (after the step).
    pub fn spring_law_error_rel(&self) -> f64 {
        self.stations
            .iter()
            .map(|s| {
                let law = s.st.spring.torque_nm(s.beta);
                (s.spring_torque - law).abs() / law.abs().max(1.0)
            })
            .fold(0.0, f64::max)
    }
}
