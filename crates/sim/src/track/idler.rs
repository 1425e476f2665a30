//! The idler on its tensioner: a twin-disc wheel on a generic joint to the hull that leaves it free
//! to spin and to slide along the tensioner direction (limits at the travel); a sprung tensioner
//! pushes it out with `preload − k·x` applied explicitly each step (never a joint motor), a fixed one
//! locks the slide where the loop closed.

use rapier3d_f64::math::Pose;
use rapier3d_f64::prelude::*;
use tracksim_scene::{TensionerKind, Track};

use super::shoe::plane_rotation;

/// The idler of one side.
pub(crate) struct IdlerPart {
    pub(crate) body: RigidBodyHandle,
    pub(crate) treads: Vec<ColliderHandle>,
    /// Nominal idler centre in hull coordinates.
    pub(crate) anchor_hull: Vector,
    /// Outward travel direction in hull coordinates.
    pub(crate) dir_hull: Vector,
    /// Latest extension from the nominal position (outwards), m, and its rate, m/s.
    pub(crate) extension_m: f64,
    pub(crate) rate_mps: f64,
    /// Spring force applied in the last step (outwards), N.
    pub(crate) spring_force_n: f64,
    /// Settling-aid damper force applied in the last step, N.
    pub(crate) aid_force_n: f64,
    /// Settling-aid damper, N·s/m.
    pub(crate) aid_damping: f64,
}

/// Build the idler at extension `x0` (the loop's closure).
pub(crate) fn add_idler(
    world: &mut PhysicsWorld,
    hull: RigidBodyHandle,
    hull_pose: &Pose,
    t: &Track,
    centre_y: f64,
    x0: f64,
) -> IdlerPart {
    let id = &t.idler;
    let d = t.tensioner.direction_rad;
    let dir = Vector::new(d.cos(), 0.0, d.sin());
    let anchor = Vector::new(id.x_m, centre_y, id.z_m);
    let start = anchor + dir * x0;
    let body = world.bodies.insert(
        RigidBodyBuilder::dynamic()
            .pose(Pose::from_parts(
                hull_pose.transform_point(start),
                hull_pose.rotation,
            ))
            .additional_mass_properties(MassProperties::new(
                Vector::ZERO,
                id.mass_kg,
                Vector::new(
                    0.6 * id.inertia_axial_kg_m2,
                    id.inertia_axial_kg_m2,
                    0.6 * id.inertia_axial_kg_m2,
                ),
            ))
            .can_sleep(false),
    );
    let (treads, _flanks) =
        crate::bodies::twin_wheel_colliders(world, body, id.radius_m, id.width_m, id.twin_gap_m);
    // Frame x along the travel, y the axle: free LinX (slide) and AngY (spin).
    let rot = plane_rotation(d);
    let half = 0.5 * t.tensioner.travel_m;
    let mut locked =
        JointAxesMask::LIN_Y | JointAxesMask::LIN_Z | JointAxesMask::ANG_X | JointAxesMask::ANG_Z;
    let mut frame1 = Pose::from_parts(anchor, rot);
    if t.tensioner.kind == TensionerKind::Fixed {
        locked |= JointAxesMask::LIN_X;
        frame1 = Pose::from_parts(start, rot);
    }
    let joint = GenericJointBuilder::new(locked)
        .local_frame1(frame1)
        .local_frame2(Pose::from_parts(Vector::ZERO, rot))
        .limits(JointAxis::LinX, [-half, half])
        .contacts_enabled(false)
        .build();
    world.impulse_joints.insert(hull, body, joint, true);
    let aid_damping = match t.tensioner.kind {
        TensionerKind::Spring {
            stiffness_n_per_m, ..
        } => 2.0 * (stiffness_n_per_m * (id.mass_kg + 0.25 * t.loop_mass_kg())).sqrt(),
        TensionerKind::Fixed => 0.0,
    };
    IdlerPart {
        body,
        treads,
        anchor_hull: anchor,
        dir_hull: dir,
        extension_m: x0,
        rate_mps: 0.0,
        spring_force_n: 0.0,
        aid_force_n: 0.0,
        aid_damping,
    }
}

impl IdlerPart {
    /// Read the slide, apply the spring (and the settling damper) on the idler and, opposite, on
    /// the hull at the anchor.
    pub(crate) fn apply(
        &mut self,
        world: &mut PhysicsWorld,
        hull: RigidBodyHandle,
        t: &Track,
        aids: bool,
    ) {
        let (x, rate, dir_w, anchor_w) = {
            let h = &world.bodies[hull];
            let b = &world.bodies[self.body];
            let dir_w = *h.rotation() * self.dir_hull;
            let anchor_w = h.position().transform_point(self.anchor_hull);
            let x = (b.translation() - anchor_w).dot(dir_w);
            let v_anchor = h.velocity_at_point(anchor_w);
            (x, (b.linvel() - v_anchor).dot(dir_w), dir_w, anchor_w)
        };
        self.extension_m = x;
        self.rate_mps = rate;
        self.spring_force_n = match t.tensioner.kind {
            TensionerKind::Spring {
                preload_n,
                stiffness_n_per_m,
            } => preload_n - stiffness_n_per_m * x,
            TensionerKind::Fixed => 0.0,
        };
        // The damper is explicit: keep it within the step's stability (c·dt/m ≤ 0.5).
        let dt = world.integration_parameters.dt;
        let c = self
            .aid_damping
            .min(0.5 * world.bodies[self.body].mass() / dt);
        self.aid_force_n = if aids { -c * rate } else { 0.0 };
        let f = dir_w * (self.spring_force_n + self.aid_force_n);
        let b = &mut world.bodies[self.body];
        b.reset_forces(false);
        b.add_force(f, false);
        world.bodies[hull].add_force_at_point(-f, anchor_w, false);
    }
}
