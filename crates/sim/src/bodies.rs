//! Shared basics of every subsystem: the records of the vehicle's bodies (name, kind, display
//! shape), the collision groups (all of them, here only), collider helpers and the conversions
//! between rapier's glam types and nalgebra.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use rapier3d_f64::math::{Pose, Rotation, Vector};
use rapier3d_f64::prelude::*;

/// Bare road wheels (without a track): they meet the ground.
pub(crate) const GROUP_WHEEL: Group = Group::GROUP_3;
/// The ground halfspace.
pub(crate) const GROUP_GROUND: Group = Group::GROUP_4;
/// A road wheel's, idler's or roller's tread balls on the track.
pub(crate) const GROUP_TREAD: Group = Group::GROUP_5;
/// A shoe's wheel path (the steel pad's inner face).
pub(crate) const GROUP_PAD_IN: Group = Group::GROUP_6;
/// A shoe's ground face.
pub(crate) const GROUP_PAD_OUT: Group = Group::GROUP_7;
/// A shoe's centre guide.
pub(crate) const GROUP_GUIDE: Group = Group::GROUP_8;
/// A twin wheel's disc flanks, which take the guide.
pub(crate) const GROUP_FLANK: Group = Group::GROUP_9;
/// An end connector's ends, which the sprocket teeth take.
pub(crate) const GROUP_CONNECTOR: Group = Group::GROUP_10;
/// A sprocket tooth.
pub(crate) const GROUP_TOOTH: Group = Group::GROUP_11;

/// Collision groups `member` that meet `filter` (both ways).
pub(crate) fn groups(member: Group, filter: Group) -> InteractionGroups {
    InteractionGroups::new(member, filter, InteractionTestMode::And)
}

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

/// A body of the vehicle: its name, kind, handle and display shape.
pub(crate) struct BodyRec {
    pub(crate) name: String,
    pub(crate) kind: BodyKind,
    pub(crate) handle: RigidBodyHandle,
    pub(crate) shape: BodyShape,
}

impl BodyRec {
    /// The record's view at the body's present pose.
    pub(crate) fn view<'a>(&'a self, world: &PhysicsWorld) -> BodyView<'a> {
        BodyView {
            name: &self.name,
            kind: self.kind,
            pose: to_isometry(world.bodies[self.handle].position()),
            shape: &self.shape,
        }
    }
}

/// `L` or `R`, the letter of a side in body names.
pub(crate) fn side_letter(side: tracksim_scene::Side) -> char {
    match side {
        tracksim_scene::Side::Left => 'L',
        tracksim_scene::Side::Right => 'R',
    }
}

/// A massless collider on `body` (the bodies carry explicit mass properties) at `offset` in the
/// body frame, its friction combined by `Min`.
pub(crate) fn attach_collider(
    world: &mut PhysicsWorld,
    body: RigidBodyHandle,
    shape: SharedShape,
    offset: Vector,
    friction: f64,
    collision_groups: InteractionGroups,
) -> ColliderHandle {
    let c = ColliderBuilder::new(shape)
        .translation(offset)
        .density(0.0)
        .friction(friction)
        .friction_combine_rule(CoefficientCombineRule::Min)
        .collision_groups(collision_groups);
    world
        .colliders
        .insert_with_parent(c, body, &mut world.bodies)
}

/// A twin wheel's contact with the track: a ball per disc (exact on the flat pad: the normal passes
/// through the axle, so no false rolling torque), plus a cylinder per disc whose flanks take the
/// centre guide. Returns (tread colliders, flank colliders).
pub(crate) fn twin_wheel_colliders(
    world: &mut PhysicsWorld,
    body: RigidBodyHandle,
    radius_m: f64,
    width_m: f64,
    gap_m: f64,
) -> (Vec<ColliderHandle>, Vec<ColliderHandle>) {
    let disc = 0.5 * (width_m - gap_m);
    let y = 0.5 * gap_m + 0.5 * disc;
    let mut treads = Vec::new();
    let mut flanks = Vec::new();
    for s in [-1.0, 1.0] {
        let at = Vector::new(0.0, s * y, 0.0);
        let tread = groups(GROUP_TREAD, GROUP_PAD_IN);
        treads.push(attach_collider(
            world,
            body,
            SharedShape::ball(radius_m),
            at,
            0.0,
            tread,
        ));
        let flank = groups(GROUP_FLANK, GROUP_GUIDE);
        let disc_shape = SharedShape::cylinder(0.5 * disc, radius_m);
        flanks.push(attach_collider(world, body, disc_shape, at, 0.0, flank));
    }
    (treads, flanks)
}

/// nalgebra's vector as rapier's.
pub(crate) fn v3(p: &Vector3<f64>) -> Vector {
    Vector::new(p.x, p.y, p.z)
}

/// rapier's pose as nalgebra's isometry.
pub(crate) fn to_isometry(p: &Pose) -> Isometry3<f64> {
    let t = p.translation;
    Isometry3::from_parts(
        Translation3::new(t.x, t.y, t.z),
        to_unit_quaternion(&p.rotation),
    )
}

/// rapier's rotation as nalgebra's unit quaternion.
pub(crate) fn to_unit_quaternion(q: &Rotation) -> UnitQuaternion<f64> {
    UnitQuaternion::new_unchecked(Quaternion::new(q.w, q.x, q.y, q.z))
}

/// Per side pair, for the JSON (`{"left": …, "right": …}`).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct PerSide<T> {
    /// Left side.
    pub left: T,
    /// Right side.
    pub right: T,
}
