//! Friction across the track at the road wheels' treads (`[track] tread_friction_coefficient`):
//! a rubber tyre on a shoe holds the wheel sideways, but the treads are frictionless balls (the
//! statics' wheel path), so without it a vehicle rolled on soil slid across its tracks
//! (docs/soil.md, "At the solver's defaults").
//! Each road wheel on a track gets a joint to the shoe that carries most of its load: a velocity
//! motor across the shoe (its local y) with target 0 and `max_force` = µ × the wheel's load of the
//! last step, which is Coulomb friction across the track and none along it.

use rapier3d_f64::math::Vector;
use rapier3d_f64::prelude::*;

use crate::station::RoadStation;

/// The motor's damping, N·s/m: stiff enough that the friction acts as a velocity lock.
const LOCK_DAMPING_N_S_PER_M: f64 = 1e8;

/// One joint per road wheel, to the shoe under it.
pub(crate) struct TreadFriction {
    mu: f64,
    joints: Vec<Option<(RigidBodyHandle, ImpulseJointHandle)>>,
}

impl TreadFriction {
    pub(crate) fn new(mu: f64, stations: usize) -> TreadFriction {
        TreadFriction {
            mu,
            joints: vec![None; stations],
        }
    }

    /// Before the step: move each wheel's joint to the shoe that carried most of its load in the
    /// last step, anchored below the wheel centre, and cap its force at µ × the wheel's load.
    pub(crate) fn apply(&mut self, world: &mut PhysicsWorld, stations: &[RoadStation]) {
        for (k, s) in stations.iter().enumerate() {
            let mut best: Option<(RigidBodyHandle, f64)> = None;
            for c in &s.wheel_colliders {
                for pair in world.narrow_phase.contact_pairs_with(*c) {
                    let other = if pair.collider1 == *c {
                        pair.collider2
                    } else {
                        pair.collider1
                    };
                    let Some(shoe) = world.colliders[other].parent() else {
                        continue;
                    };
                    if !world.bodies[shoe].is_dynamic() {
                        continue;
                    }
                    let f = pair.total_impulse().length();
                    if f > 0.0 && best.is_none_or(|(_, b)| f > b) {
                        best = Some((shoe, f));
                    }
                }
            }
            let Some((shoe, _)) = best else {
                if let Some((_, j)) = self.joints[k].take() {
                    world.impulse_joints.remove(j, false);
                }
                continue;
            };
            if self.joints[k].is_some_and(|(b, _)| b != shoe) {
                let (_, j) = self.joints[k].take().expect("a joint");
                world.impulse_joints.remove(j, false);
            }
            let wheel_pose = *world.bodies[s.wheel].position();
            let shoe_pose = *world.bodies[shoe].position();
            let p = wheel_pose.translation - Vector::new(0.0, 0.0, s.st.wheel.radius_m);
            let frame1 = Pose::from_translation(shoe_pose.inverse_transform_point(p));
            let frame2 = Pose::from_parts(
                wheel_pose.inverse_transform_point(p),
                wheel_pose.rotation.inverse() * shoe_pose.rotation,
            );
            let max_force = self.mu * s.load_n.max(0.0);
            match self.joints[k] {
                Some((_, j)) => {
                    let data = &mut world
                        .impulse_joints
                        .get_mut(j, false)
                        .expect("the tread joint")
                        .data;
                    data.set_local_frame1(frame1).set_local_frame2(frame2);
                    data.set_motor_max_force(JointAxis::LinY, max_force);
                }
                None => {
                    let mut joint = GenericJointBuilder::new(JointAxesMask::empty())
                        .contacts_enabled(true)
                        .local_frame1(frame1)
                        .local_frame2(frame2)
                        .build();
                    joint.set_motor_model(JointAxis::LinY, MotorModel::ForceBased);
                    joint.set_motor_velocity(JointAxis::LinY, 0.0, LOCK_DAMPING_N_S_PER_M);
                    joint.set_motor_max_force(JointAxis::LinY, max_force);
                    let j = world.impulse_joints.insert(shoe, s.wheel, joint, false);
                    self.joints[k] = Some((shoe, j));
                }
            }
        }
    }
}
