//! Bekker soil under the vehicle: the coupling of `tracksim-soil`'s grids to the rapier world.
//!
//! Each step, before rapier steps, every body that can touch the ground (the track shoes' ground
//! faces with a track, the bare road wheels without one) is handed to the grid of each soil patch it
//! is over, as an [`OrientedBox`] (shoe) or a [`Cylinder`] (wheel) with its rigid motion; the soil's
//! force and moment on it are applied explicitly (`add_force` / `add_torque` at the centre of mass,
//! reset every step), like the suspension torques.
//!
//! Rigid contact with the ground is kept only where the ground is rigid: a contact-modification hook
//! ([`PatchHooks`]) drops every solver contact between the ground halfspace and a body whose contact
//! point lies over a patch. A shoe straddling a patch edge therefore keeps its rigid contact points
//! outside the patch, while the soil carries the nodes of the patch under it: each on its part.
//!
//! The coupling is explicit (the soil force is computed from the pose at the start of the step and
//! held over it), so the step must resolve the soil's elastic stiffness: see
//! [`SoilContact::stability`], checked when the simulation is built.

use nalgebra::{Point3, Vector3};
use rapier3d_f64::prelude::*;
use tracksim_scene::{Side, SoilPatch, Track};
use tracksim_soil::{
    BearingFace, BodyForce, BodyQuery, ContactShape, Cylinder, OrientedBox, RigidMotion, SoilGrid,
    XyBounds,
};

use super::pad_source::{PadFootprint, PadGroundSource, PlatformDown};
use crate::bodies::{PerSide, to_unit_quaternion};
use crate::error::SimError;

/// The explicit coupling is refused when `ω·dt` exceeds this, with `ω = √(K_e·A/m)` the elastic
/// soil frequency of the lightest-per-area body alone on its footprint (a wheel's at a third of its
/// radius of sinkage, a shoe's pad): an undamped spring stepped with symplectic Euler diverges
/// above 2. The check is necessary, not sufficient: explicit damping (the arm aids, a scene's
/// dampers) lowers the limit, and a run that diverges anyway stops with [`SimError::Diverged`].
pub const SOIL_MAX_OMEGA_DT: f64 = 2.0;
/// A body deeper than this in the soil stops the run as diverged, m.
pub const SOIL_MAX_SINKAGE_M: f64 = 1.0;

/// What a soil-coupled body is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum SoilOwner {
    /// A bare road wheel: the station's index.
    Wheel(usize),
    /// A track shoe: side and index in the loop.
    Shoe(Side, usize),
}

/// A body's underside as the grid sees it.
#[derive(Clone, Copy, Debug)]
enum Underside {
    /// The collider's cuboid (half extents), at the collider's pose.
    Box {
        collider: ColliderHandle,
        half_extents: Vector3<f64>,
    },
    /// A wheel: cylinder about the body's y axis.
    Wheel { radius_m: f64, half_width_m: f64 },
}

#[derive(Clone, Copy, Debug)]
enum WorldShape {
    Pad(BearingFace),
    Cyl(Cylinder),
}

impl ContactShape for WorldShape {
    fn xy_bounds(&self) -> XyBounds {
        match self {
            WorldShape::Pad(b) => b.xy_bounds(),
            WorldShape::Cyl(c) => c.xy_bounds(),
        }
    }
    fn bottom_z(&self, x: f64, y: f64) -> Option<f64> {
        match self {
            WorldShape::Pad(b) => b.bottom_z(x, y),
            WorldShape::Cyl(c) => c.bottom_z(x, y),
        }
    }
    fn bottom_z_covered(&self, x: f64, y: f64, half_cell: (f64, f64)) -> Option<(f64, f64)> {
        match self {
            WorldShape::Pad(b) => b.bottom_z_covered(x, y, half_cell),
            WorldShape::Cyl(c) => c.bottom_z_covered(x, y, half_cell),
        }
    }
}

/// One body that may touch the soil.
pub(crate) struct SoilBody {
    pub(crate) owner: SoilOwner,
    /// Display name (`wheel_L3`, `shoe_L12`).
    pub(crate) name: String,
    handle: RigidBodyHandle,
    underside: Underside,
    /// Whether this coupling resets the body's torques (nobody else does).
    resets_torques: bool,
    /// Footprint area used for the stability estimate, m².
    footprint_m2: f64,
    /// Mass used for the stability estimate, kg.
    mass_kg: f64,
}

/// A track shoe that may touch the soil.
pub(crate) struct SoilShoe {
    pub(crate) side: Side,
    /// Index in the loop.
    pub(crate) index: usize,
    /// Display name (`shoe_L12`).
    pub(crate) name: String,
    pub(crate) handle: RigidBodyHandle,
    /// Its ground face, a cuboid collider.
    pub(crate) collider: ColliderHandle,
    pub(crate) mass_kg: f64,
    /// Whether something else (the bushings) resets its torques.
    pub(crate) torques_reset_elsewhere: bool,
}

impl SoilBody {
    /// A bare road wheel (station `index`).
    pub(crate) fn wheel(
        index: usize,
        name: String,
        handle: RigidBodyHandle,
        radius_m: f64,
        width_m: f64,
        mass_kg: f64,
    ) -> SoilBody {
        SoilBody {
            owner: SoilOwner::Wheel(index),
            name,
            handle,
            underside: Underside::Wheel {
                radius_m,
                half_width_m: 0.5 * width_m,
            },
            resets_torques: true,
            // The wheel's footprint at a sinkage of a third of its radius: chord × width.
            footprint_m2: width_m
                * 2.0
                * (2.0 * radius_m * radius_m / 3.0 - radius_m * radius_m / 9.0).sqrt(),
            mass_kg,
        }
    }

    /// A track shoe, its underside the cuboid of its ground face.
    pub(crate) fn shoe(world: &PhysicsWorld, s: SoilShoe) -> Result<SoilBody, SimError> {
        let he = world.colliders[s.collider]
            .shape()
            .as_cuboid()
            .map(|b| b.half_extents)
            .ok_or_else(|| SimError::Scene("a shoe's ground face is not a box".into()))?;
        let half_extents = Vector3::new(he.x, he.y, he.z);
        Ok(SoilBody {
            owner: SoilOwner::Shoe(s.side, s.index),
            name: s.name,
            handle: s.handle,
            underside: Underside::Box {
                collider: s.collider,
                half_extents,
            },
            resets_torques: !s.torques_reset_elsewhere,
            footprint_m2: 4.0 * half_extents.x * half_extents.y,
            mass_kg: s.mass_kg,
        })
    }
}

/// One body's soil result of the last step (summed over the patches it is over).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SoilBodyState {
    /// Force of the soil on the body, world frame, N (shear included only when applied).
    pub force_n: [f64; 3],
    /// Loaded area, m².
    pub contact_area_m2: f64,
    /// Largest sinkage under the body, m (0 off the soil).
    pub max_sinkage_m: f64,
    /// Mean sinkage over the body's loaded nodes, m (0 off the soil).
    pub mean_sinkage_m: f64,
    /// Largest node pressure under the body, Pa.
    pub peak_pressure_pa: f64,
    /// Mean pressure: vertical soil force over loaded area, Pa (0 off the soil).
    pub mean_pressure_pa: f64,
    /// Moment of the soil on the body about its centre of mass, world frame, N·m.
    pub moment_nm: [f64; 3],
    /// A shoe's ground-joint force of the step (the implicit part of the soil's normal force:
    /// zero when the shoe does not move within the step), world frame, N; `force_n` is the grid's.
    pub joint_force_n: [f64; 3],
    /// The ground joint's moment about the centre of mass, world frame, N·m.
    pub joint_moment_nm: [f64; 3],
}

impl SoilBodyState {
    /// All the soil applied in the step: the grid's force and the ground joint's, N.
    pub fn total_force_n(&self) -> [f64; 3] {
        std::array::from_fn(|i| self.force_n[i] + self.joint_force_n[i])
    }

    /// All the soil's moment about the centre of mass in the step, N·m.
    pub fn total_moment_nm(&self) -> [f64; 3] {
        std::array::from_fn(|i| self.moment_nm[i] + self.joint_moment_nm[i])
    }
}

/// The contact-modification hook: no rigid response from the ground over a soil patch.
pub(crate) struct PatchHooks {
    ground: ColliderHandle,
    patches: Vec<XyBounds>,
}

impl PatchHooks {
    fn over_patch(&self, x: f64, y: f64) -> bool {
        self.patches
            .iter()
            .any(|b| x >= b.x_min && x < b.x_max && y >= b.y_min && y < b.y_max)
    }
}

impl PhysicsHooks for PatchHooks {
    fn modify_solver_contacts(&self, context: &mut ContactModificationContext) {
        if context.collider1 != self.ground && context.collider2 != self.ground {
            return;
        }
        if let ModifiableContacts::Rigid(m) = &mut context.contacts {
            // Inside the hook both anchors are world points; their midpoint is the contact.
            m.solver_contacts.retain(|c| {
                let p = 0.5 * (c.anchor1 + c.anchor2);
                !self.over_patch(p.x, p.y)
            });
        }
    }
}

/// The soil patches of the terrain, their grids and the bodies over them.
pub struct SoilContact {
    grids: Vec<SoilGrid>,
    bodies: Vec<SoilBody>,
    /// Track end connectors with the indices (in `bodies`) of the shoes behind and ahead of them:
    /// they keep the smaller of their neighbours' velocity shares.
    connectors: Vec<(RigidBodyHandle, usize, usize)>,
    /// Per body, the share of its horizontal velocity it kept in the last step
    /// ([`step_retention`]).
    retained: Vec<f64>,
    /// Per body, its centre of mass and rotation when the grids last saw it (a step ago: the
    /// step is fixed): the grids take a body's motion from its displacement over the last step.
    last_poses: Vec<Option<(rapier3d_f64::math::Vector, Rotation)>>,
    /// Per shoe, the joint to the fixed ground that carries the soil's normal stiffness
    /// implicitly ([`SoilContact::apply`]); `None` for the bare wheels.
    anchors: Vec<Option<ImpulseJointHandle>>,
    /// Per body, the second moments of its loaded nodes' horizontal offsets from its centre of
    /// mass, `(Σx², Σy², Σxy)`, m² (the soil's rotational stiffness over the node stiffness).
    second_moments: Vec<[f64; 3]>,
    /// Per body, the shear's tangent stiffness over its loaded nodes, `Σ A·dτ/dj`, N/m (0 with the
    /// shear off).
    shear_stiffness: Vec<f64>,
    pub(crate) hooks: PatchHooks,
    states: Vec<SoilBodyState>,
    // Per-step scratch.
    shapes: Vec<WorldShape>,
    motions: Vec<RigidMotion>,
    members: Vec<usize>,
}

/// The stiffest body's elastic soil frequency against the step.
#[derive(Clone, Debug, PartialEq)]
pub struct SoilStability {
    /// The body, `wheel_L3` or `shoe_L12`.
    pub body: String,
    /// `ω = √(K_e·A/m)`, rad/s.
    pub omega_rad_s: f64,
    /// `ω·dt`.
    pub omega_dt: f64,
}

impl SoilContact {
    /// Grids over `patches` (terrain order), the candidate bodies, the ground collider.
    pub(crate) fn new(
        patches: &[SoilPatch],
        bodies: Vec<SoilBody>,
        ground: ColliderHandle,
    ) -> Result<SoilContact, SimError> {
        let mut grids = Vec::with_capacity(patches.len());
        for (i, p) in patches.iter().enumerate() {
            grids.push(SoilGrid::new(p).map_err(|e| {
                SimError::Scene(format!("terrain.soil_patches[{i}] ({}): {e}", p.soil.name))
            })?);
        }
        let hooks = PatchHooks {
            ground,
            patches: grids.iter().map(|g| g.bounds()).collect(),
        };
        let n = bodies.len();
        Ok(SoilContact {
            grids,
            bodies,
            connectors: Vec::new(),
            retained: vec![1.0; n],
            anchors: vec![None; n],
            last_poses: vec![None; n],
            second_moments: vec![[0.0; 3]; n],
            shear_stiffness: vec![0.0; n],
            hooks,
            states: vec![SoilBodyState::default(); n],
            shapes: Vec::new(),
            motions: Vec::new(),
            members: Vec::new(),
        })
    }

    /// The grids, in the terrain's order.
    pub fn grids(&self) -> &[SoilGrid] {
        &self.grids
    }

    /// The stiffest body's `ω = √(K_e·A/m)` on the stiffest soil, and `ω·dt`, among the bodies
    /// that take the soil's normal stiffness explicitly: the bare wheels (the shoes take it
    /// implicitly, through their ground joints).
    pub fn stability(&self, dt: f64) -> Option<SoilStability> {
        let ke = self.max_unloading_stiffness_pa_per_m();
        self.bodies
            .iter()
            .zip(&self.anchors)
            .filter(|(_, a)| a.is_none())
            .map(|(b, _)| {
                let w = (ke * b.footprint_m2 / b.mass_kg.max(1e-9)).sqrt();
                SoilStability {
                    body: b.name.clone(),
                    omega_rad_s: w,
                    omega_dt: w * dt,
                }
            })
            .max_by(|a, b| a.omega_rad_s.total_cmp(&b.omega_rad_s))
    }

    /// Per body (`wheel_L3`, `shoe_R12`), the last step's result.
    pub fn body_states(&self) -> impl Iterator<Item = (&str, &SoilBodyState)> + '_ {
        self.bodies
            .iter()
            .map(|b| b.name.as_str())
            .zip(self.states.iter())
    }

    /// Per body, the last step's result, with its owner.
    pub(crate) fn states(&self) -> impl Iterator<Item = (SoilOwner, &SoilBodyState)> + '_ {
        self.bodies.iter().map(|b| b.owner).zip(self.states.iter())
    }

    /// The last step's result of the body owned by `owner`.
    pub(crate) fn state_of(&self, owner: SoilOwner) -> Option<&SoilBodyState> {
        self.bodies
            .iter()
            .position(|b| b.owner == owner)
            .map(|i| &self.states[i])
    }

    /// Total vertical soil force on the vehicle in the last step, N.
    pub fn total_normal_force_n(&self) -> f64 {
        self.states.iter().map(|s| s.total_force_n()[2]).sum()
    }

    /// After the step: each shoe's ground-joint force (the implicit part of the soil's normal
    /// force, zero when the shoe did not move within the step), so that the balances count all
    /// the soil applied (`SoilBodyState::total_force_n`). The motors' impulses are their last
    /// substep's.
    pub(crate) fn add_joint_forces(&mut self, world: &PhysicsWorld) {
        let p = &world.integration_parameters;
        let per_s = p.num_solver_iterations.max(1) as f64 / p.dt;
        for (s, anchor) in self.states.iter_mut().zip(&self.anchors) {
            let Some(j) = anchor.and_then(|h| world.impulse_joints.get(h)) else {
                continue;
            };
            if !j.data.is_enabled() {
                continue;
            }
            // The motor's impulse acts on the shoe (body 2) with the opposite sign: with it the
            // paper vehicle's soil carries its weight to 1e-5 at rest, against +0.067 % from the
            // grid alone and +0.133 % with the other sign.
            let motor = |axis: JointAxis| -j.data.motors[axis as usize].impulse * per_s;
            s.joint_force_n = [0.0, 0.0, motor(JointAxis::LinZ)];
            s.joint_moment_nm = [motor(JointAxis::AngX), motor(JointAxis::AngY), 0.0];
        }
    }

    /// Each body's underside shape and rigid motion at its present pose.
    fn read_bodies(&mut self, world: &PhysicsWorld, dt: f64) {
        self.shapes.clear();
        self.motions.clear();
        for (b, last) in self.bodies.iter().zip(&mut self.last_poses) {
            let rb = &world.bodies[b.handle];
            let com = rb.center_of_mass();
            let shape = match b.underside {
                Underside::Box {
                    collider,
                    half_extents,
                } => {
                    let p = world.colliders[collider].position();
                    let t = p.translation;
                    WorldShape::Pad(BearingFace::of(&OrientedBox {
                        center: Point3::new(t.x, t.y, t.z),
                        rotation: to_unit_quaternion(&p.rotation),
                        half_extents,
                    }))
                }
                Underside::Wheel {
                    radius_m,
                    half_width_m,
                } => {
                    let p = rb.position();
                    let t = p.translation;
                    let a = p.rotation * rapier3d_f64::math::Vector::Y;
                    WorldShape::Cyl(Cylinder {
                        center: Point3::new(t.x, t.y, t.z),
                        axis: Vector3::new(a.x, a.y, a.z).normalize(),
                        radius_m,
                        half_width_m,
                    })
                }
            };
            // The body's motion over the last step, from its displacement (the first step takes
            // rapier's velocity): the velocity rapier reports after its relaxation pass keeps a
            // residual that moves nothing, and integrated into the shear displacement it loaded
            // the shoes' shear at rest (docs/soil.md, "The shear from the displacement").
            let rot = *rb.rotation();
            let (v, w) = match *last {
                Some((c0, r0)) if dt > 0.0 => {
                    let mut turn = rot * r0.inverse();
                    if turn.w < 0.0 {
                        turn = -turn;
                    }
                    ((com - c0) / dt, turn.to_scaled_axis() / dt)
                }
                _ => (rb.linvel(), rb.angvel()),
            };
            *last = Some((com, rot));
            self.shapes.push(shape);
            self.motions.push(RigidMotion {
                point: Point3::new(com.x, com.y, com.z),
                linvel: Vector3::new(v.x, v.y, v.z),
                angvel: Vector3::new(w.x, w.y, w.z),
            });
        }
    }

    /// Step every grid with the bodies over it: each body's soil force and moment about its centre
    /// of mass (normal pressures only without `shear`), and its state.
    fn step_grids(&mut self, dt: f64, shear: bool) -> Vec<(Vector3<f64>, Vector3<f64>)> {
        let mut forces = vec![(Vector3::zeros(), Vector3::zeros()); self.bodies.len()];
        for s in &mut self.states {
            *s = SoilBodyState::default();
        }
        for m in &mut self.second_moments {
            *m = [0.0; 3];
        }
        for k in &mut self.shear_stiffness {
            *k = 0.0;
        }
        for grid in &mut self.grids {
            let gb = grid.bounds();
            self.members.clear();
            self.members.extend(
                (0..self.shapes.len()).filter(|&k| self.shapes[k].xy_bounds().overlaps(&gb)),
            );
            if self.members.is_empty() {
                continue;
            }
            let queries: Vec<BodyQuery<'_>> = self
                .members
                .iter()
                .map(|&k| BodyQuery {
                    shape: &self.shapes[k],
                    motion: self.motions[k],
                })
                .collect();
            let out: Vec<BodyForce> = grid.step(dt, &queries).to_vec();
            drop(queries);
            let contacts = grid.node_contacts();
            let janosi_k_m = grid.soil().janosi_k_m;
            for (q, &k) in self.members.iter().enumerate() {
                let bf = &out[q];
                if bf.node_count == 0 {
                    continue;
                }
                // The shoes' stiffnesses for their ground joints and shear damping (`apply`), each
                // node by the area the body bears on (an edge row's covered share); the wheels
                // take none.
                if matches!(self.bodies[k].owner, SoilOwner::Shoe(..)) {
                    let c = self.motions[k].point;
                    let sm = &mut self.second_moments[k];
                    let kt = &mut self.shear_stiffness[k];
                    for nc in &contacts[bf.contacts.clone()] {
                        let (x, y, a) = (nc.point.x - c.x, nc.point.y - c.y, nc.area_m2);
                        sm[0] += a * x * x;
                        sm[1] += a * y * y;
                        sm[2] += a * x * y;
                        // Janosi–Hanamoto: dτ/dj = (τ_max − τ)/K.
                        if shear && janosi_k_m > 0.0 {
                            *kt += a * (nc.shear_capacity_pa - nc.shear_stress_pa).max(0.0)
                                / janosi_k_m;
                        }
                    }
                }
                let (f, m) = if shear {
                    (bf.force, bf.moment)
                } else {
                    let c = self.motions[k].point;
                    let mut f = Vector3::zeros();
                    let mut m = Vector3::zeros();
                    for nc in &contacts[bf.contacts.clone()] {
                        let fz = Vector3::new(0.0, 0.0, nc.force.z);
                        f += fz;
                        m += (nc.point - c).cross(&fz);
                    }
                    (f, m)
                };
                forces[k].0 += f;
                forces[k].1 += m;
                let s = &mut self.states[k];
                let area0 = s.contact_area_m2;
                s.contact_area_m2 += bf.contact_area_m2;
                if s.contact_area_m2 > 0.0 {
                    s.mean_sinkage_m = (s.mean_sinkage_m * area0
                        + bf.mean_sinkage_m * bf.contact_area_m2)
                        / s.contact_area_m2;
                }
                s.max_sinkage_m = s.max_sinkage_m.max(bf.max_sinkage_m);
                s.peak_pressure_pa = s.peak_pressure_pa.max(bf.peak_pressure_pa);
            }
        }
        forces
    }

    /// Step the grids with the bodies at their current poses and apply the soil's forces to them
    /// (after resetting their forces, and their torques where nothing else resets them). With
    /// `shear` false only the normal pressures act (the frictionless settle aid).
    /// `track_damping_per_s` is the settling aid's damping of the shoes and connectors (linear,
    /// angular; zero when the drag aids are off), to which the soil's implicit damping is added.
    pub(crate) fn apply(
        &mut self,
        world: &mut PhysicsWorld,
        dt: f64,
        shear: bool,
        time_s: f64,
        track_damping_per_s: (f64, f64),
    ) -> Result<(), SimError> {
        let ke = self.max_unloading_stiffness_pa_per_m();
        self.read_bodies(world, dt);
        let forces = self.step_grids(dt, shear);
        for (k, b) in self.bodies.iter().enumerate() {
            let (f, m) = forces[k];
            let s = &mut self.states[k];
            s.force_n = [f.x, f.y, f.z];
            s.moment_nm = [m.x, m.y, m.z];
            if s.contact_area_m2 > 0.0 {
                s.mean_pressure_pa = f.z / s.contact_area_m2;
            }
            if !(f.iter().all(|v| v.is_finite()) && m.iter().all(|v| v.is_finite())) {
                return Err(SimError::Diverged {
                    what: format!("the soil force on {} is not finite", b.name),
                    time_s,
                });
            }
            if s.max_sinkage_m > SOIL_MAX_SINKAGE_M {
                return Err(SimError::Diverged {
                    what: format!(
                        "{} sank {:.3} m into the soil (limit {SOIL_MAX_SINKAGE_M} m)",
                        b.name, s.max_sinkage_m
                    ),
                    time_s,
                });
            }
            // The soil's force is from the start-of-step pose. On a shoe, light and stiff on the
            // soil (`ω·dt` up to 1.8 at 1/240 s), that explicit force alone limit-cycles under
            // the chain's pins, so its normal stiffness also acts implicitly: the shoe's ground
            // joint pulls it back to its start-of-step pose along the vertical and about the
            // horizontal axes with the stiffness `K_e` over the loaded area (an upper bound of
            // the plastic slope) and critical damping for the shoe on it. At rest that joint's
            // force is zero, and the soil's force is the grid's. The shear stays explicit: its
            // tangent stiffness is small (`ω·dt` ≤ 0.2), and a loaded shoe keeps the share
            // `step_retention` of its horizontal speed by it (zero at `τ_max`: no drag on a
            // full slip).
            let retained = match b.owner {
                SoilOwner::Shoe(..) if s.contact_area_m2 > 0.0 => {
                    step_retention(self.shear_stiffness[k] / world.bodies[b.handle].mass(), dt)
                }
                _ => 1.0,
            };
            self.retained[k] = retained;
            if let Some(joint) = self.anchors[k] {
                let rb = &world.bodies[b.handle];
                let [sxx, syy, _] = self.second_moments[k];
                let stiffness = [ke * s.contact_area_m2, ke * syy, ke * sxx];
                let (mass, inertia) = (rb.mass(), world_horizontal_inertia(rb));
                let frame1 = Pose::from_translation(rb.center_of_mass());
                let frame2 = Pose::from_parts(
                    rb.mass_properties().local_mprops.local_com,
                    rb.rotation().inverse(),
                );
                let j = &mut world
                    .impulse_joints
                    .get_mut(joint, false)
                    .expect("the shoe's ground joint")
                    .data;
                if s.contact_area_m2 > 0.0 {
                    j.set_local_frame1(frame1).set_local_frame2(frame2);
                    let axes = [JointAxis::LinZ, JointAxis::AngX, JointAxis::AngY];
                    for ((axis, k_axis), m_axis) in axes
                        .into_iter()
                        .zip(stiffness)
                        .zip([mass, inertia[0], inertia[1]])
                    {
                        let c = 2.0 * SOIL_NORMAL_DAMPING_RATIO * (k_axis * m_axis).max(0.0).sqrt();
                        j.set_motor_position(axis, 0.0, k_axis, c);
                    }
                    j.set_enabled(true);
                } else {
                    j.set_enabled(false);
                }
            }
            let rb = &mut world.bodies[b.handle];
            if matches!(b.owner, SoilOwner::Shoe(..)) {
                let (lin, ang) = track_damping_per_s;
                rb.set_linear_damping(lin);
                rb.set_angular_damping(ang);
                damp_horizontal_motion(rb, retained);
            }
            rb.reset_forces(false);
            if b.resets_torques {
                rb.reset_torques(false);
            }
            if s.contact_area_m2 > 0.0 {
                rb.add_force(rapier3d_f64::math::Vector::new(f.x, f.y, f.z), false);
                rb.add_torque(rapier3d_f64::math::Vector::new(m.x, m.y, m.z), false);
            }
        }
        // A light connector pinned between two soil-damped shoes jitters unless the chain is
        // damped at one rate: it keeps the smaller of its neighbours' shares.
        let (lin, ang) = track_damping_per_s;
        for &(h, a, b) in &self.connectors {
            let rb = &mut world.bodies[h];
            rb.set_linear_damping(lin);
            rb.set_angular_damping(ang);
            damp_horizontal_motion(rb, self.retained[a].min(self.retained[b]));
        }
        Ok(())
    }
}

/// The share of its velocity a mode of `ω² = omega_sq` keeps through one step under the soil's
/// explicit force, chosen to damp it fastest: the step's map `v' = a·v − dt·ω²·x`,
/// `x' = x + dt·v'` has spectral radius `|1 − ω·dt|` at `a = (1 − ω·dt)²` (critical damping; for
/// small `ω·dt`, a damping rate of `2ω`), and is stable for `ω·dt < 2`.
fn step_retention(omega_sq: f64, dt: f64) -> f64 {
    (1.0 - omega_sq.max(0.0).sqrt() * dt)
        .powi(2)
        .clamp(STEP_MIN_RETENTION, 1.0)
}

/// The least share of its velocity a body keeps through [`step_retention`] (at `ω·dt` near 1
/// the critical damping is unbounded).
const STEP_MIN_RETENTION: f64 = 0.01;

/// Scale a body's horizontal velocity by `retained`, before the step.
fn damp_horizontal_motion(rb: &mut rapier3d_f64::prelude::RigidBody, retained: f64) {
    if retained == 1.0 {
        return;
    }
    let mut v = rb.linvel();
    v.x *= retained;
    v.y *= retained;
    rb.set_linvel(v, false);
}

/// The damping ratio of the soil's implicit normal stiffness on a shoe (heave and rocking),
/// against the shoe alone on it: critical, the fastest decay without overshoot.
pub const SOIL_NORMAL_DAMPING_RATIO: f64 = 1.0;

/// A body's moments of inertia about the world's horizontal axes through its centre of mass,
/// kg·m².
fn world_horizontal_inertia(rb: &rapier3d_f64::prelude::RigidBody) -> [f64; 2] {
    let mp = &rb.mass_properties().local_mprops;
    let frame = *rb.rotation() * mp.principal_inertia_local_frame;
    let ip = mp.principal_inertia();
    let axes = [
        frame * rapier3d_f64::math::Vector::X,
        frame * rapier3d_f64::math::Vector::Y,
        frame * rapier3d_f64::math::Vector::Z,
    ];
    let (mut ixx, mut iyy) = (0.0, 0.0);
    for (a, i) in axes.iter().zip([ip.x, ip.y, ip.z]) {
        // `I = Σ I_k·a_k·a_kᵀ` over the principal moments `I_k` along the world axes `a_k`.
        ixx += i * a.x * a.x;
        iyy += i * a.y * a.y;
    }
    [ixx, iyy]
}

impl SoilContact {
    /// The soil coupling of the bodies that can touch `patches` (the shoes with a track, the bare
    /// wheels without one); `connectors` are the track's end connectors with the indices (in
    /// `bodies`) of the shoes behind and ahead of them. Checks that the step resolves the soil's
    /// elastic stiffness ([`SOIL_MAX_OMEGA_DT`]; `dt_key` is the scene key that sets the step) and
    /// hooks the ground's solver contacts.
    pub(crate) fn attach(
        world: &mut PhysicsWorld,
        patches: &[SoilPatch],
        bodies: Vec<SoilBody>,
        connectors: Vec<(RigidBodyHandle, usize, usize)>,
        ground: ColliderHandle,
        dt_key: &str,
    ) -> Result<SoilContact, SimError> {
        let mut soil = SoilContact::new(patches, bodies, ground)?;
        soil.connectors = connectors;
        // Each shoe's ground joint: free, its motors set in every step (`apply`); off until the
        // shoe bears on the soil.
        let fixed = world.colliders[ground]
            .parent()
            .expect("the ground collider is on the terrain's fixed body");
        for (b, anchor) in soil.bodies.iter().zip(&mut soil.anchors) {
            if let SoilOwner::Shoe(..) = b.owner {
                let mut joint = GenericJointBuilder::new(JointAxesMask::empty())
                    .contacts_enabled(true)
                    .build();
                for axis in [JointAxis::LinZ, JointAxis::AngX, JointAxis::AngY] {
                    joint.set_motor_model(axis, MotorModel::ForceBased);
                }
                joint.set_enabled(false);
                *anchor = Some(world.impulse_joints.insert(fixed, b.handle, joint, false));
            }
        }
        let dt = world.integration_parameters.dt;
        if let Some(st) = soil.stability(dt)
            && st.omega_dt > SOIL_MAX_OMEGA_DT
        {
            return Err(SimError::Scene(format!(
                "solver.dt_s = {dt} s is too large for the soil: {} on K_e = {:.0} MPa/m has ω = {:.0} rad/s, ω·dt = {:.2} > {SOIL_MAX_OMEGA_DT}; use dt_s ≤ {:.5} s ({dt_key})",
                st.body,
                soil.max_unloading_stiffness_pa_per_m() / 1e6,
                st.omega_rad_s,
                st.omega_dt,
                SOIL_MAX_OMEGA_DT / st.omega_rad_s,
            )));
        }
        world.colliders[ground].set_active_hooks(ActiveHooks::MODIFY_SOLVER_CONTACTS);
        Ok(soil)
    }

    /// The stiffest soil's `K_e`, Pa/m.
    fn max_unloading_stiffness_pa_per_m(&self) -> f64 {
        self.grids
            .iter()
            .map(|g| g.soil().unloading_stiffness_pa_per_m)
            .fold(0.0, f64::max)
    }

    /// Each shoe's vertical soil force of the last step: (side, shoe index, N), in loop order.
    /// The soil's force and moment (about the centre of mass, world frame) on each shoe of
    /// `side`, indexed by shoe (zero off the soil): what the chain's force balance must count.
    pub(crate) fn shoe_wrenches(&self, side: Side, shoes: usize) -> Vec<([f64; 3], [f64; 3])> {
        let mut out = vec![([0.0; 3], [0.0; 3]); shoes];
        for (owner, s) in self.states() {
            if let SoilOwner::Shoe(sd, k) = owner
                && sd == side
                && k < shoes
            {
                out[k] = (s.total_force_n(), s.total_moment_nm());
            }
        }
        out
    }

    pub(crate) fn shoe_forces_z_n(&self) -> impl Iterator<Item = (Side, usize, f64)> + '_ {
        self.states().filter_map(|(owner, s)| match owner {
            SoilOwner::Shoe(side, k) => Some((side, k, s.total_force_n()[2])),
            SoilOwner::Wheel(_) => None,
        })
    }
}

/// The soil as the pad's ground: the soil's node pressures under the pad's ground face (summed by
/// the grid as the shoe's soil force), plus the rigid contacts where the pad stands off the patches
/// (a pad straddling a patch edge gets both, each on its part). The pressure is that force over
/// the footprint.
#[derive(Clone, Copy, Debug, Default)]
pub struct SoilGround;

impl PadGroundSource for SoilGround {
    fn name(&self) -> &'static str {
        "soil"
    }
    fn platform_down(&self, pad: &PadFootprint) -> PlatformDown {
        PlatformDown::over_footprint(pad.rigid_contact_n + pad.soil_contact_n, pad)
    }
}

/// The soil part of the settle report (`"soil"` in `settle --json`).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SoilReport {
    /// Soil name (the patches' names joined by `+` when they differ).
    pub name: String,
    /// `shoe` with a track (the per-body lists are per shoe, loop order from shoe 1), `wheel` on
    /// bare road wheels (per wheel, front to rear).
    pub per: &'static str,
    /// Deepest node under the vehicle, m.
    pub max_sinkage_m: f64,
    /// Mean sinkage over every loaded node under the vehicle (area-weighted), m.
    pub mean_sinkage_m: f64,
    /// Largest node pressure under the vehicle, Pa.
    pub peak_pressure_pa: f64,
    /// Vertical soil force over the loaded area, Pa.
    pub mean_pressure_pa: f64,
    /// Rowland's mean maximum pressure `1.26·W/(2·n·b·√(p·D))`, Pa (`None` without a track).
    pub rowland_mmp_pa: Option<f64>,
    /// Closed-form sinkage of a uniformly loaded track `z_0 = (W/(b·l·(k_c/b + k_φ)))^(1/n)` with
    /// `W` half the weight, `b` the track width and `l` the mean of the sides' first-to-last road
    /// wheel spans, m (`None` without a track).
    pub uniform_track_sinkage_m: Option<f64>,
    /// The `l` of that closed form, m (`None` without a track).
    pub track_contact_length_m: Option<f64>,
    /// Vertical soil force on the vehicle, N.
    pub normal_force_n: f64,
    /// Loaded area, m².
    pub contact_area_m2: f64,
    /// Deepest rut (plastic sinkage) in the patches, m.
    pub max_rut_depth_m: f64,
    /// Mean sinkage of each shoe (each bare wheel), m; 0 off the soil.
    pub shoe_sinkage_m: PerSide<Vec<f64>>,
    /// Each shoe's vertical soil force over its pad area (each bare wheel's over its loaded area),
    /// Pa.
    pub shoe_pressure_pa: PerSide<Vec<f64>>,
    /// Largest node pressure under each shoe (wheel), Pa.
    pub shoe_peak_pressure_pa: PerSide<Vec<f64>>,
    /// Fraction of the soil's load carried by nodes on their unloading–reloading branch (below
    /// the pressure their memory holds): the ratchet the loading path left.
    pub unloading_load_fraction: f64,
    /// Over those nodes, the memory's pressure minus the present one, as a fraction of the soil's
    /// load: how much harder than now the soil was once pressed.
    pub memory_excess_rel: f64,
    /// The independent 2D reference for the tracked vehicle on this soil (in the settle report,
    /// with a track; `None` elsewhere).
    pub reference: Option<super::soil_reference::SoilReference>,
    /// The settled state against [`SoilReport::reference`].
    pub vs_reference: Option<super::soil_reference::SoilVsReference>,
    /// Why a settle report has no reference, when it has none.
    pub reference_error: Option<String>,
}

/// What the soil report needs of the vehicle.
pub(crate) struct ReportVehicle<'a> {
    /// Weight, N.
    pub(crate) weight_n: f64,
    /// The side of each station, in the scene's order (for bare wheels).
    pub(crate) station_sides: Vec<Side>,
    /// The track (left side's), when the vehicle runs on one.
    pub(crate) track: Option<&'a Track>,
    /// Road stations on the left side.
    pub(crate) left_stations: usize,
    /// Diameter of the front left road wheel, m.
    pub(crate) wheel_diameter_m: f64,
    /// Mean over the sides of the x span between the first and last road wheel centres, m.
    pub(crate) road_wheel_span_m: f64,
}

impl SoilContact {
    /// The soil results of the last step.
    pub(crate) fn report(&self, v: &ReportVehicle<'_>) -> SoilReport {
        let mut names: Vec<&str> = Vec::new();
        for g in &self.grids {
            if !names.contains(&g.soil().name.as_str()) {
                names.push(&g.soil().name);
            }
        }
        let (mut area, mut fz, mut zsum, mut zmax, mut pmax) = (0.0, 0.0, 0.0, 0.0, 0.0_f64);
        for s in &self.states {
            area += s.contact_area_m2;
            fz += s.total_force_n()[2];
            zsum += s.mean_sinkage_m * s.contact_area_m2;
            zmax = f64::max(zmax, s.max_sinkage_m);
            pmax = pmax.max(s.peak_pressure_pa);
        }
        let mut lists = [
            [Vec::new(), Vec::new()],
            [Vec::new(), Vec::new()],
            [Vec::new(), Vec::new()],
        ];
        for (owner, s) in self.states() {
            let (side, pressure) = match owner {
                SoilOwner::Shoe(side, _) => {
                    let a = v.track.map_or(1.0, |t| t.pad_area_m2());
                    (side, s.force_n[2] / a)
                }
                SoilOwner::Wheel(i) => (v.station_sides[i], s.mean_pressure_pa),
            };
            let k = usize::from(side == Side::Right);
            lists[0][k].push(s.mean_sinkage_m);
            lists[1][k].push(pressure);
            lists[2][k].push(s.peak_pressure_pa);
        }
        let [[zl, zr], [pl, pr], [ql, qr]] = lists;
        let branches = self.grids.iter().map(|g| g.branch_loads()).fold(
            tracksim_soil::BranchLoads::default(),
            |a, b| tracksim_soil::BranchLoads {
                total_n: a.total_n + b.total_n,
                unloading_n: a.unloading_n + b.unloading_n,
                memory_excess_n: a.memory_excess_n + b.memory_excess_n,
            },
        );
        let of_total = |x: f64| {
            if branches.total_n > 0.0 {
                x / branches.total_n
            } else {
                0.0
            }
        };
        let (rowland, z0, length) = match v.track {
            Some(t) => {
                let w = v.weight_n;
                let mmp = tracksim_soil::closed_form::rowland_mmp_pa(
                    w,
                    v.left_stations,
                    t.width_m,
                    t.pitch_m,
                    v.wheel_diameter_m,
                );
                let l = v.road_wheel_span_m;
                let z0 = self.grids.first().map(|g| {
                    tracksim_soil::closed_form::uniform_track_sinkage_m(
                        g.soil(),
                        t.width_m,
                        l,
                        0.5 * w,
                    )
                });
                (Some(mmp), z0, Some(l))
            }
            None => (None, None, None),
        };
        SoilReport {
            name: names.join("+"),
            per: if v.track.is_some() { "shoe" } else { "wheel" },
            max_sinkage_m: zmax,
            mean_sinkage_m: if area > 0.0 { zsum / area } else { 0.0 },
            peak_pressure_pa: pmax,
            mean_pressure_pa: if area > 0.0 { fz / area } else { 0.0 },
            rowland_mmp_pa: rowland,
            uniform_track_sinkage_m: z0,
            track_contact_length_m: length,
            normal_force_n: fz,
            contact_area_m2: area,
            max_rut_depth_m: self
                .grids
                .iter()
                .map(|g| g.max_rut_depth_m())
                .fold(0.0, f64::max),
            shoe_sinkage_m: PerSide {
                left: zl,
                right: zr,
            },
            shoe_pressure_pa: PerSide {
                left: pl,
                right: pr,
            },
            shoe_peak_pressure_pa: PerSide {
                left: ql,
                right: qr,
            },
            unloading_load_fraction: of_total(branches.unloading_n),
            memory_excess_rel: of_total(branches.memory_excess_n),
            reference: None,
            vs_reference: None,
            reference_error: None,
        }
    }
}

/// Fraction of the closed-form sinkage at which bare road wheels start in the soil.
pub const SOIL_START_FRACTION: f64 = 0.5;

/// How far the whole vehicle starts below its rigid-ground start pose on soil, m.
///
/// With a track, zero: the shoes meet the soil at its undisturbed surface. Their normal stiffness
/// acts implicitly through their ground joints, so the plunge into soil that gives no support at
/// the surface is stable, and any start depth would be a pressure that the soil's memory keeps.
///
/// Bare road wheels start half ([`SOIL_START_FRACTION`]) of the rigid wheel's closed-form sinkage
/// (Bekker) under the mean wheel load into the first patch's soil. At the surface Bekker's law
/// gives no support while the springs push with the full static load: the light wheels then
/// plunge in fast enough to make their explicit coupling blow up (from the surface, 3 of the 12
/// bare pairs of the soil test did not settle; docs/soil.md). Zero without patches.
pub(crate) fn start_sinkage_m(
    scene: &tracksim_scene::Scene,
    statics: &Result<tracksim_statics::Equilibrium, tracksim_statics::StaticsError>,
) -> f64 {
    let Some(patch) = scene.terrain.soil_patches.first() else {
        return 0.0;
    };
    if scene.track.is_some() {
        return 0.0;
    }
    let v = &scene.vehicle;
    let n = v.stations.len().max(1) as f64;
    let load = statics
        .as_ref()
        .map(|eq| eq.stations.iter().map(|s| s.load_n).sum::<f64>() / n)
        .unwrap_or(tracksim_suspension::STANDARD_GRAVITY_MPS2 * v.mass_kg() / n);
    let w = &v.stations[0].wheel;
    let z = tracksim_soil::closed_form::rigid_wheel_sinkage_m(
        &patch.soil,
        w.width_m,
        2.0 * w.radius_m,
        load,
    );
    if z.is_finite() {
        SOIL_START_FRACTION * z
    } else {
        0.0
    }
}
