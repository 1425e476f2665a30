//! Friction across the track at the road wheels' treads (`[track] tread_friction_coefficient`):
//! a rubber tyre on a shoe holds the wheel sideways, but the treads are frictionless balls (the
//! statics' wheel path), so without it a vehicle rolled on soil slid across its tracks
//! (docs/soil.md, "At the solver's defaults").
//! Each road wheel gets a joint to the shoe its treads press on hardest: a velocity motor along
//! the wheel's axle with target 0 and `max_force` = µ × the treads' normal force on the shoes in
//! the last step, which is Coulomb friction against side slip and none in the wheel's plane, as a
//! tyre has. (Across the shoe instead, a wheel sliding along a shoe yawed by θ met a side force of
//! its speed × θ: up to 35 kN in all on the hybrid's rigid-ground drive.) The motor is a velocity
//! lock, as contact friction is: regularised at 1 cm/s, per wheel or per shoe under it, it left
//! the M113 on dry sand unsettled (docs/track.md, "Friction across the treads").

use rapier3d_f64::math::Vector;
use rapier3d_f64::prelude::*;

use crate::station::RoadStation;
use crate::track::shoe::pressing_force_n;

/// The motor's damping, N·s/m: stiff enough that the friction acts as a velocity lock. Friction
/// regularised at 1 cm/s (damping µ·N / 0.01 m/s) let the M113 on dry sand creep sideways and not
/// settle; at rest the lock holds a wheel's side force of a few newtons against µ·N ≈ 10 kN.
const LOCK_DAMPING_N_S_PER_M: f64 = 1e8;

/// Each road wheel's joint and the shoe it holds to.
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

    /// Before the step: for each wheel, the normal force of its treads on each shoe in the last
    /// step; its joint moved to the shoe that carries most, anchored below the wheel centre, along
    /// the axle and capped at µ × the treads' whole normal force (removed when they carry none).
    pub(crate) fn apply(&mut self, world: &mut PhysicsWorld, stations: &[RoadStation]) {
        let dt = world.integration_parameters.dt;
        for (k, s) in stations.iter().enumerate() {
            let mut loads: Vec<(RigidBodyHandle, f64)> = Vec::new();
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
                    let body = &world.bodies[shoe];
                    if !body.is_dynamic() || !pair.has_any_active_contact() {
                        continue;
                    }
                    // The force on the shoe, along its normal (the treads, not the guides).
                    let n = pressing_force_n(pair, other, body.rotation() * Vector::Z, dt);
                    if n > 0.0 {
                        match loads.iter_mut().find(|(b, _)| *b == shoe) {
                            Some((_, f)) => *f += n,
                            None => loads.push((shoe, n)),
                        }
                    }
                }
            }
            let total: f64 = loads.iter().map(|(_, n)| n).sum();
            let best = loads
                .iter()
                .copied()
                .reduce(|a, b| if b.1 > a.1 { b } else { a });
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
            // Body 1 is the wheel, so that the joint's axes are the wheel's (y the axle).
            let wheel_pose = *world.bodies[s.wheel].position();
            let p = wheel_pose.translation - Vector::new(0.0, 0.0, s.st.wheel.radius_m);
            let shoe_pose = *world.bodies[shoe].position();
            let frame1 = Pose::from_translation(wheel_pose.inverse_transform_point(p));
            let frame2 = Pose::from_parts(
                shoe_pose.inverse_transform_point(p),
                shoe_pose.rotation.inverse() * wheel_pose.rotation,
            );
            let max_force = self.mu * total;
            match self.joints[k] {
                Some((_, j)) => {
                    let data = &mut world
                        .impulse_joints
                        .get_mut(j, false)
                        .expect("the tread joint")
                        .data;
                    data.set_local_frame1(frame1).set_local_frame2(frame2);
                    data.set_motor_velocity(JointAxis::LinY, 0.0, LOCK_DAMPING_N_S_PER_M);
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
                    let j = world.impulse_joints.insert(s.wheel, shoe, joint, false);
                    self.joints[k] = Some((shoe, j));
                }
            }
        }
    }
}
