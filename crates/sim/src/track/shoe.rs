//! The double-pin shoe (pad, optional rubber pad, centre guide) and its end connector, joined by two
//! revolute impulse pins per pitch; optional rubber-bushing stiffness about each pin as explicit
//! torques.

use rapier3d_f64::math::{Pose, Rotation};
use rapier3d_f64::prelude::*;
use tracksim_scene::Track;
use tracksim_suspension::STANDARD_GRAVITY_MPS2 as G;

use crate::bodies::{
    GROUP_CONNECTOR, GROUP_FLANK, GROUP_GROUND, GROUP_GUIDE, GROUP_PAD_IN, GROUP_PAD_OUT,
    GROUP_TOOTH, GROUP_TREAD, attach_collider, groups,
};

/// One pitch of the loop: a shoe and the connector ahead of it.
pub(crate) struct Link {
    pub(crate) shoe: RigidBodyHandle,
    /// The collider that touches the ground (rubber pad, or the steel pad without one).
    pub(crate) ground_face: ColliderHandle,
    /// Every collider of the shoe and the connector (for contact sums).
    pub(crate) shoe_colliders: Vec<ColliderHandle>,
    pub(crate) connector_colliders: Vec<ColliderHandle>,
}

/// A pin: body1's front pin on body2's rear pin.
pub(crate) struct Pin {
    pub(crate) body1: RigidBodyHandle,
    pub(crate) body2: RigidBodyHandle,
    pub(crate) anchor1: Vector,
    pub(crate) anchor2: Vector,
}

/// Rotation of a loop body in hull coordinates from its in-plane direction angle `atan2(t_z, t_x)`
/// (local x along the track, local z towards the inside of the loop, local y = hull y).
pub(crate) fn plane_rotation(angle: f64) -> Rotation {
    Rotation::from_axis_angle(Vector::Y, -angle)
}

/// The shoe body at `pose` (world), with `damping` (linear, angular) 1/s.
pub(crate) fn add_shoe(
    world: &mut PhysicsWorld,
    t: &Track,
    pose: Pose,
    (lin_damping, ang_damping): (f64, f64),
) -> (RigidBodyHandle, ColliderHandle, Vec<ColliderHandle>) {
    let i = t.shoe_inertia_kg_m2;
    let body = world.bodies.insert(
        RigidBodyBuilder::dynamic()
            .pose(pose)
            .additional_mass_properties(MassProperties::new(
                Vector::ZERO,
                t.shoe_mass_kg,
                Vector::new(i.x, i.y, i.z),
            ))
            .linear_damping(lin_damping)
            .angular_damping(ang_damping)
            .can_sleep(false),
    );
    let (hl, hw) = (0.5 * t.pad_length_m, 0.5 * t.width_m);
    let hp = 0.5 * t.pad_thickness_m;
    let mut cols = Vec::new();
    let rubber = t.rubber_pad_thickness_m > 0.0;
    // Steel pad: its top face is the wheel path; without a rubber pad its bottom meets the ground.
    let steel_filter = if rubber {
        groups(GROUP_PAD_IN, GROUP_TREAD)
    } else {
        groups(GROUP_PAD_IN | GROUP_PAD_OUT, GROUP_TREAD | GROUP_GROUND)
    };
    // Friction combines by `Min`: the wheel treads carry 0, so the wheel path stays frictionless
    // either way; a steel pad that meets the ground must carry 1 so that the ground's own
    // coefficient acts there (with 0 a steel-padded track slid on the ground frictionlessly).
    let steel_friction = if rubber { 0.0 } else { 1.0 };
    let steel = world.colliders.insert_with_parent(
        ColliderBuilder::new(SharedShape::cuboid(hl, hw, hp))
            .density(0.0)
            .friction(steel_friction)
            .friction_combine_rule(CoefficientCombineRule::Min)
            .collision_groups(steel_filter),
        body,
        &mut world.bodies,
    );
    cols.push(steel);
    let mut ground_face = steel;
    if rubber {
        let hr = 0.5 * t.rubber_pad_thickness_m;
        let c = attach_collider(
            world,
            body,
            SharedShape::cuboid(hl, hw, hr),
            Vector::new(0.0, 0.0, -hp - hr),
            1.0,
            groups(GROUP_PAD_OUT, GROUP_GROUND),
        );
        cols.push(c);
        ground_face = c;
    }
    let hg = 0.5 * t.guide_height_m;
    let guide = world.colliders.insert_with_parent(
        ColliderBuilder::new(SharedShape::cuboid(
            0.5 * t.guide_length_m,
            0.5 * t.guide_width_m,
            hg,
        ))
        .translation(Vector::new(0.0, 0.0, hp + hg))
        .density(0.0)
        .friction(0.0)
        .collision_groups(groups(GROUP_GUIDE, GROUP_FLANK)),
        body,
        &mut world.bodies,
    );
    cols.push(guide);
    (body, ground_face, cols)
}

/// The end connector at `pose` (world), with `damping` (linear, angular) 1/s: one body carrying
/// both ends, each a ball the sprocket teeth take.
pub(crate) fn add_connector(
    world: &mut PhysicsWorld,
    t: &Track,
    pose: Pose,
    (lin_damping, ang_damping): (f64, f64),
) -> (RigidBodyHandle, Vec<ColliderHandle>) {
    let props = connector_mass_properties(t, t.settle.connector_inertial_mass_kg);
    let body = world.bodies.insert(
        RigidBodyBuilder::dynamic()
            .pose(pose)
            .additional_mass_properties(props)
            .linear_damping(lin_damping)
            .angular_damping(ang_damping)
            .can_sleep(false),
    );
    // With a settling inertia, gravity pulls on it: lift the difference to the real weight. rapier
    // keeps a body's forces until they are reset, and nothing else sets a connector's;
    // `TrackSide::restore_connector_mass` takes it off.
    let lift_n = G * (props.mass() - connector_mass_kg(t));
    if lift_n != 0.0 {
        world.bodies[body].add_force(Vector::new(0.0, 0.0, lift_n), false);
    }
    let mut cols = Vec::new();
    for s in [-1.0, 1.0] {
        cols.push(attach_collider(
            world,
            body,
            SharedShape::ball(t.connector_radius_m),
            Vector::new(0.0, s * t.connector_y_m, 0.0),
            0.0,
            groups(GROUP_CONNECTOR, GROUP_TOOTH),
        ));
    }
    (body, cols)
}

/// The connector's mass, kg, as rapier carries it (its weight).
pub(crate) fn connector_mass_kg(t: &Track) -> f64 {
    t.connector_mass_kg.max(1e-3)
}

/// A connector's mass properties: its real mass, or `inertial_mass_kg` while settling (the weight
/// is then kept by a lift, [`add_connector`]).
pub(crate) fn connector_mass_properties(
    t: &Track,
    inertial_mass_kg: Option<f64>,
) -> MassProperties {
    let i = t.connector_inertia_kg_m2;
    MassProperties::new(
        Vector::ZERO,
        inertial_mass_kg
            .unwrap_or(t.connector_mass_kg)
            .max(connector_mass_kg(t)),
        Vector::new(i.x, i.y, i.z),
    )
}

/// A pin: a revolute impulse joint about the local y axes.
pub(crate) fn add_pin(
    world: &mut PhysicsWorld,
    body1: RigidBodyHandle,
    anchor1: Vector,
    body2: RigidBodyHandle,
    anchor2: Vector,
) -> Pin {
    world.impulse_joints.insert(
        body1,
        body2,
        RevoluteJointBuilder::new(Vector::Y)
            .local_anchor1(anchor1)
            .local_anchor2(anchor2)
            .contacts_enabled(false),
        true,
    );
    Pin {
        body1,
        body2,
        anchor1,
        anchor2,
    }
}

/// In-plane direction angle of a body's x axis relative to the hull, rad.
pub(crate) fn plane_angle(
    world: &PhysicsWorld,
    hull: RigidBodyHandle,
    body: RigidBodyHandle,
) -> f64 {
    let hr = *world.bodies[hull].rotation();
    let x = hr.inverse() * (*world.bodies[body].rotation() * Vector::X);
    x.z.atan2(x.x)
}

/// The force with which `pair`'s contacts in the last step pressed on `shoe`, one of its
/// colliders, along `-normal` (the shoe's outward normal `normal`: positive when pressing in), N.
pub(crate) fn pressing_force_n(
    pair: &ContactPair,
    shoe: ColliderHandle,
    normal: Vector,
    dt: f64,
) -> f64 {
    let sign = if pair.collider2 == shoe { 1.0 } else { -1.0 };
    -(pair.total_impulse() * (sign / dt)).dot(normal)
}
