//! Return (support) rollers: twin-disc wheels on free revolute joints to the hull, running on the
//! shoes' wheel path under the top run.

use rapier3d_f64::math::Pose;
use rapier3d_f64::prelude::*;
use tracksim_scene::Roller;

/// A return roller.
pub(crate) struct RollerPart {
    pub(crate) body: RigidBodyHandle,
}

/// Build a roller at its hull position.
pub(crate) fn add_roller(
    world: &mut PhysicsWorld,
    hull: RigidBodyHandle,
    hull_pose: &Pose,
    r: &Roller,
    centre_y: f64,
) -> RollerPart {
    let anchor = Vector::new(r.x_m, centre_y, r.z_m);
    let body = world.bodies.insert(
        RigidBodyBuilder::dynamic()
            .pose(Pose::from_parts(
                hull_pose.transform_point(anchor),
                hull_pose.rotation,
            ))
            .additional_mass_properties(MassProperties::new(
                Vector::ZERO,
                r.mass_kg,
                Vector::new(
                    0.6 * r.inertia_axial_kg_m2,
                    r.inertia_axial_kg_m2,
                    0.6 * r.inertia_axial_kg_m2,
                ),
            ))
            .can_sleep(false),
    );
    crate::bodies::twin_wheel_colliders(world, body, r.radius_m, r.width_m, r.twin_gap_m);
    world.impulse_joints.insert(
        hull,
        body,
        RevoluteJointBuilder::new(Vector::Y)
            .local_anchor1(anchor)
            .local_anchor2(Vector::ZERO)
            .contacts_enabled(false),
        true,
    );
    RollerPart { body }
}
