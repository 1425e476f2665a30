//! The hull: one rigid body with the scene's mass, centre of gravity and inertia, no collider; its
//! settling damping and settling inertia, its sensors and its divergence checks.

use nalgebra::Vector3;
use rapier3d_f64::math::{Pose, Vector};
use rapier3d_f64::prelude::*;
use tracksim_suspension::STANDARD_GRAVITY_MPS2 as G;

use crate::SettlingAids;
use crate::bodies::{BodyKind, BodyRec, BodyShape, to_unit_quaternion, v3};
use crate::error::SimError;

/// The hull is taken as diverged above this speed, m/s.
pub const MAX_HULL_SPEED_MPS: f64 = 20.0;
/// The hull is taken as diverged this far from its start position, m.
pub const MAX_HULL_EXCURSION_M: f64 = 10.0;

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

/// The hull body.
pub(crate) struct Hull {
    pub(crate) handle: RigidBodyHandle,
    spec: tracksim_scene::Hull,
    /// Its inertial mass over its real mass (`[track.settle] hull_inertial_mass_kg`; 1 once the
    /// settle settings end, or without it).
    pub(crate) inertia_scale: f64,
    /// World position of the hull origin at the start.
    start_origin: Vector,
    /// Extra distance the hull may travel from its start before it counts as diverged, m (a
    /// drive's distance).
    pub(crate) excursion_allowance_m: f64,
    /// Where a drive started: the hull origin and the unit horizontal heading of its x axis then.
    drive_origin: Option<(Vector, Vector)>,
}

/// The hull's mass properties with its inertial mass (and inertia tensor) times `scale`.
fn mass_properties(h: &tracksim_scene::Hull, scale: f64) -> MassProperties {
    MassProperties::new(v3(&h.cg_m), scale * h.mass_kg, scale * v3(&h.inertia_kg_m2))
}

/// The hull's linear and angular damping of the settling aids, 1/s (0 when they are off). They keep
/// their fraction of critical when its inertial mass is `scale` times the real one: the hull's
/// natural frequencies go as `1/√scale`.
fn aid_damping_per_s(aids: &SettlingAids, on: bool, scale: f64) -> (f64, f64) {
    if !on {
        return (0.0, 0.0);
    }
    let k = 1.0 / scale.sqrt();
    (
        k * aids.hull_linear_damping_per_s,
        k * aids.hull_angular_damping_per_s,
    )
}

impl Hull {
    /// Add the hull at `pose` with its inertial mass `inertia_scale` times the real one.
    pub(crate) fn build(
        world: &mut PhysicsWorld,
        spec: &tracksim_scene::Hull,
        pose: Pose,
        inertia_scale: f64,
        aids: &SettlingAids,
    ) -> Hull {
        let (lin_d, ang_d) = aid_damping_per_s(aids, aids.enabled, inertia_scale);
        let handle = world.bodies.insert(
            RigidBodyBuilder::dynamic()
                .pose(pose)
                .additional_mass_properties(mass_properties(spec, inertia_scale))
                .linear_damping(lin_d)
                .angular_damping(ang_d)
                .can_sleep(false),
        );
        Hull {
            handle,
            spec: spec.clone(),
            inertia_scale,
            start_origin: pose.translation,
            excursion_allowance_m: 0.0,
            drive_origin: None,
        }
    }

    /// The hull's body record.
    pub(crate) fn record(&self) -> BodyRec {
        BodyRec {
            name: "hull".into(),
            kind: BodyKind::Hull,
            handle: self.handle,
            shape: BodyShape::Box {
                centre_m: Vector3::new(0.0, 0.0, 0.5 * self.spec.size_m.z),
                size_m: self.spec.size_m,
            },
        }
    }

    /// The real mass back (and the weight pull dropped): returns whether it changed.
    pub(crate) fn end_settle(&mut self, world: &mut PhysicsWorld) -> bool {
        if self.inertia_scale == 1.0 {
            return false;
        }
        self.inertia_scale = 1.0;
        world.bodies[self.handle]
            .set_additional_mass_properties(mass_properties(&self.spec, 1.0), true);
        true
    }

    /// Set the settling aids' damping (`on`: the aids and the drag aids both on).
    pub(crate) fn set_aid_damping(&self, world: &mut PhysicsWorld, aids: &SettlingAids, on: bool) {
        let (l, a) = aid_damping_per_s(aids, on, self.inertia_scale);
        let b = &mut world.bodies[self.handle];
        b.set_linear_damping(l);
        b.set_angular_damping(a);
    }

    /// Reset the hull's forces, apply `torque` (the suspension's reaction) and, with a settling
    /// inertia, the rest of its weight (gravity pulls on the inertial mass only).
    pub(crate) fn apply(&self, world: &mut PhysicsWorld, torque: Vector) {
        let hull = &mut world.bodies[self.handle];
        hull.reset_torques(false);
        hull.reset_forces(false);
        hull.add_torque(torque, false);
        if self.inertia_scale != 1.0 {
            let m = self.spec.mass_kg;
            hull.add_force(
                Vector::new(0.0, 0.0, -(1.0 - self.inertia_scale) * m * G),
                false,
            );
        }
    }

    /// Start a drive of `distance_m` from here: the distance is measured along the hull's present
    /// heading, and the divergence check allows the distance.
    pub(crate) fn start_drive(&mut self, world: &PhysicsWorld, distance_m: f64) {
        let hb = &world.bodies[self.handle];
        let x = *hb.rotation() * Vector::X;
        let heading = Vector::new(x.x, x.y, 0.0).normalize();
        self.drive_origin = Some((hb.translation(), heading));
        self.excursion_allowance_m = distance_m + 1.0;
    }

    /// Distance driven since the drive started (0 before), m.
    pub(crate) fn drive_distance_m(&self, world: &PhysicsWorld) -> f64 {
        match self.drive_origin {
            None => 0.0,
            Some((origin, heading)) => {
                (world.bodies[self.handle].translation() - origin).dot(heading)
            }
        }
    }

    /// The hull's sensors.
    pub(crate) fn state(&self, world: &PhysicsWorld) -> HullState {
        let hb = &world.bodies[self.handle];
        let uq = to_unit_quaternion(hb.rotation());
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

    /// Diverged: too fast, or too far from the start.
    pub(crate) fn check(&self, world: &PhysicsWorld, time_s: f64) -> Result<(), SimError> {
        let hb = &world.bodies[self.handle];
        let speed = hb.linvel().length();
        if speed > MAX_HULL_SPEED_MPS {
            return Err(SimError::Diverged {
                what: format!("the hull moves at {speed:.1} m/s (limit {MAX_HULL_SPEED_MPS} m/s)"),
                time_s,
            });
        }
        let dist = (hb.translation() - self.start_origin).length();
        let limit = MAX_HULL_EXCURSION_M + self.excursion_allowance_m;
        if dist > limit {
            return Err(SimError::Diverged {
                what: format!("the hull is {dist:.1} m from where it started (limit {limit} m)"),
                time_s,
            });
        }
        Ok(())
    }
}
