//! The drive sprocket: a body on a revolute joint to the hull, with two rings of teeth at the end
//! connectors' lateral positions. Each tooth is a ball; two neighbouring teeth form a 90° V pocket
//! that holds a connector radially and tangentially. Braked (the joint's rotation locked) for
//! settling; released, it is driven by an explicit torque or a velocity motor.

use rapier3d_f64::math::Pose;
use rapier3d_f64::prelude::*;
use tracksim_scene::Track;

use crate::bodies::{GROUP_CONNECTOR, GROUP_TOOTH, attach_collider, groups};

/// The sprocket of one side.
pub(crate) struct SprocketPart {
    pub(crate) hull: RigidBodyHandle,
    pub(crate) body: RigidBodyHandle,
    pub(crate) joint: ImpulseJointHandle,
    pub(crate) braked: bool,
    /// Explicit drive torque about hull +y, N·m.
    pub(crate) drive_torque_nm: f64,
}

/// Geometry of the teeth: (tooth centre radius, tooth ball radius) for connectors seated at radius
/// `rc`, `teeth` pockets around.
pub(crate) fn tooth_geometry(t: &Track) -> (f64, f64, f64) {
    let n = t.sprocket.teeth as f64;
    let rs = t.sprocket.pitch_radius_m;
    let lc = t.connector_pin_spacing_m;
    let rc = (rs * rs - 0.25 * lc * lc).sqrt();
    let phi = std::f64::consts::PI / n;
    // Pocket flanks at 45° to the radial: the tooth centre lies inside and beside the connector.
    let rt = rc / (phi.cos() + phi.sin());
    let dist = std::f64::consts::SQRT_2 * rt * phi.sin();
    (rc, rt, dist - t.connector_radius_m)
}

/// Build the sprocket at `centre` (world pose, hull rotation); `seat_angle` is the in-plane angle
/// (about the sprocket centre, hull x–z, `atan2(z, x)`) of one connector seated on it.
pub(crate) fn add_sprocket(
    world: &mut PhysicsWorld,
    hull: RigidBodyHandle,
    t: &Track,
    anchor_hull: Vector,
    pose: Pose,
    seat_angle: f64,
) -> SprocketPart {
    let s = &t.sprocket;
    let body = world.bodies.insert(
        RigidBodyBuilder::dynamic()
            .pose(pose)
            .additional_mass_properties(MassProperties::new(
                Vector::ZERO,
                s.mass_kg,
                Vector::new(
                    0.5 * s.inertia_axial_kg_m2,
                    s.inertia_axial_kg_m2,
                    0.5 * s.inertia_axial_kg_m2,
                ),
            ))
            .can_sleep(false),
    );
    let (_, rt, r_tooth) = tooth_geometry(t);
    let n = s.teeth as usize;
    let mut teeth = Vec::new();
    for k in 0..n {
        let a = seat_angle + (k as f64 + 0.5) * std::f64::consts::TAU / n as f64;
        for side in [-1.0, 1.0] {
            let at = Vector::new(rt * a.cos(), side * t.connector_y_m, rt * a.sin());
            let tooth = groups(GROUP_TOOTH, GROUP_CONNECTOR);
            teeth.push(attach_collider(
                world,
                body,
                SharedShape::ball(r_tooth),
                at,
                0.0,
                tooth,
            ));
        }
    }
    let mut joint = RevoluteJointBuilder::new(Vector::Y)
        .local_anchor1(anchor_hull)
        .local_anchor2(Vector::ZERO)
        .contacts_enabled(false)
        .build();
    joint.data.locked_axes |= JointAxesMask::ANG_X;
    let joint = world.impulse_joints.insert(hull, body, joint, true);
    SprocketPart {
        hull,
        body,
        joint,
        braked: true,
        drive_torque_nm: 0.0,
    }
}

impl SprocketPart {
    /// Lock (brake) or free the sprocket's rotation.
    pub(crate) fn set_brake(&mut self, world: &mut PhysicsWorld, braked: bool) {
        if let Some(j) = world.impulse_joints.get_mut(self.joint, true) {
            if braked {
                j.data.locked_axes |= JointAxesMask::ANG_X;
            } else {
                j.data.locked_axes = JointAxesMask::LOCKED_REVOLUTE_AXES;
            }
        }
        self.braked = braked;
    }

    /// A velocity motor on the (released) sprocket: target rate about hull +y, rad/s, limited to
    /// `max_torque_nm`; `None` removes it.
    pub(crate) fn set_speed(&mut self, world: &mut PhysicsWorld, rate: Option<(f64, f64)>) {
        if let Some(j) = world.impulse_joints.get_mut(self.joint, true) {
            match rate {
                Some((w, tmax)) => {
                    j.data
                        .set_motor_model(JointAxis::AngX, MotorModel::ForceBased)
                        .set_motor_velocity(JointAxis::AngX, w, 1e9)
                        .set_motor_max_force(JointAxis::AngX, tmax);
                }
                None => {
                    j.data.set_motor_velocity(JointAxis::AngX, 0.0, 0.0);
                    j.data.set_motor_max_force(JointAxis::AngX, 0.0);
                }
            }
        }
    }

    /// Sprocket rotation rate about hull +y relative to the hull, rad/s.
    pub(crate) fn rate(&self, world: &PhysicsWorld) -> f64 {
        let h = &world.bodies[self.hull];
        let b = &world.bodies[self.body];
        (b.angvel() - h.angvel()).dot(*h.rotation() * Vector::Y)
    }

    /// Apply the explicit drive torque (on the sprocket, opposite on the hull).
    pub(crate) fn apply(&self, world: &mut PhysicsWorld) {
        let yw = *world.bodies[self.hull].rotation() * Vector::Y;
        let t = yw * self.drive_torque_nm;
        let b = &mut world.bodies[self.body];
        b.reset_torques(false);
        b.add_torque(t, false);
        world.bodies[self.hull].add_torque(-t, false);
    }
}
