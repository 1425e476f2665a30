//! A road station: the road arm on a revolute joint to the hull (joint angle = `β`, limits at the
//! stops) and the road wheel on a free revolute joint at the arm end; the suspension torques
//! applied on the arm each step (the laws of `tracksim-suspension`, never a joint motor), the
//! settling aid's arm damper, the station's sensors and its checks (arm on a stop, wheel off the
//! ground).

use nalgebra::Vector3;
use rapier3d_f64::math::{Pose, Rotation, Vector};
use rapier3d_f64::prelude::*;
use tracksim_scene::{Side, Station};

use crate::SettlingAids;
use crate::bodies::{
    BodyKind, BodyRec, BodyShape, GROUP_GROUND, GROUP_WHEEL, groups, twin_wheel_colliders, v3,
};
use crate::error::SimError;

/// An arm within this angle of a stop (or past it) is on the stop, rad (0.05°).
pub const STOP_MARGIN_RAD: f64 = 0.05 * std::f64::consts::PI / 180.0;
/// An arm on its stop for this long stops the run (unless the scene allows it), s.
pub const STOP_PERSIST_S: f64 = 0.2;
/// A wheel that touched the ground and then carries no load for this long stops the run, s.
pub const LIFT_OFF_PERSIST_S: f64 = 0.25;
/// A wheel carrying less than this fraction of the mean wheel load counts as off the ground.
pub const LIFT_OFF_LOAD_REL: f64 = 1e-4;
/// Display radius of an arm, m.
const ARM_DISPLAY_RADIUS_M: f64 = 0.05;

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

/// What a station is built from.
pub(crate) struct StationStart {
    /// The hull body and its world pose.
    pub(crate) hull: RigidBodyHandle,
    pub(crate) hull_pose: Pose,
    /// Start arm angle, rad.
    pub(crate) beta_rad: f64,
    /// The arm angle the aid damper is sized at (the statics' one), rad.
    pub(crate) reference_beta_rad: f64,
    /// The ground's friction coefficient (for a bare wheel's collider).
    pub(crate) friction: f64,
    /// Whether the wheel runs on a track (tread balls on the shoes) or on the ground.
    pub(crate) on_track: bool,
    /// The hull's mass and the station count: the hull share the aid damper is sized for.
    pub(crate) hull_mass_kg: f64,
    pub(crate) stations: usize,
    /// The hull's inertial mass over its real one while settling.
    pub(crate) hull_inertia_scale: f64,
}

/// One station in the world.
pub(crate) struct RoadStation {
    pub(crate) st: Station,
    pub(crate) label: String,
    arm: RigidBodyHandle,
    pub(crate) wheel: RigidBodyHandle,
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
    aid_damping_after_settle: f64,
    /// Inertia of the arm and wheel about the pivot, kg·m²: what an arm damper acts on when
    /// nothing implicit holds the wheel (see [`RoadStation::apply_torque`]).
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

impl RoadStation {
    /// Add the arm, the wheel, their colliders and joints.
    pub(crate) fn build(
        world: &mut PhysicsWorld,
        st: &Station,
        at: &StationStart,
        aids: &SettlingAids,
    ) -> RoadStation {
        let d = st.arm.direction.sign();
        let b = st.arm.length_m;
        let dy = st.wheel_y_m - st.pivot_m.y;
        let axis_hull = Vector::Y * d;
        let beta = at.beta_rad;
        let arm_rot = at.hull_pose.rotation * Rotation::from_axis_angle(axis_hull, beta);
        let arm_pose = Pose::from_parts(at.hull_pose.transform_point(v3(&st.pivot_m)), arm_rot);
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
        let wheel_colliders = if at.on_track {
            twin_wheel_colliders(world, wheel, w.radius_m, w.width_m, w.twin_gap_m).0
        } else {
            vec![
                world.colliders.insert_with_parent(
                    ColliderBuilder::new(SharedShape::ball(w.radius_m))
                        .density(0.0)
                        .friction(at.friction)
                        .collision_groups(groups(GROUP_WHEEL, GROUP_GROUND)),
                    wheel,
                    &mut world.bodies,
                ),
            ]
        };
        let joint = world.impulse_joints.insert(
            at.hull,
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
        let inertia_about_pivot = st.arm.inertia_kg_m2
            + st.arm.mass_kg * st.arm.cg_from_pivot_m.powi(2)
            + w.mass_kg * b * b;
        let dt = world.integration_parameters.dt;
        let aid = |scale| aid_damper(st, at, aids, scale, inertia_about_pivot, dt);
        RoadStation {
            st: st.clone(),
            label: st.label(),
            arm,
            wheel,
            wheel_colliders,
            joint,
            axis_hull,
            aid_damping: aid(at.hull_inertia_scale),
            aid_damping_after_settle: aid(1.0),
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
        }
    }

    /// The arm's and the wheel's body records.
    pub(crate) fn records(&self) -> [BodyRec; 2] {
        let d = self.st.arm.direction.sign();
        let dy = self.st.wheel_y_m - self.st.pivot_m.y;
        let w = &self.st.wheel;
        [
            BodyRec {
                name: format!("arm_{}", self.label),
                kind: BodyKind::Arm,
                handle: self.arm,
                shape: BodyShape::Rod {
                    from_m: Vector3::zeros(),
                    to_m: Vector3::new(d * self.st.arm.length_m, dy, 0.0),
                    radius_m: ARM_DISPLAY_RADIUS_M,
                },
            },
            BodyRec {
                name: format!("wheel_{}", self.label),
                kind: BodyKind::Wheel,
                handle: self.wheel,
                shape: BodyShape::Wheel {
                    radius_m: w.radius_m,
                    width_m: w.width_m,
                },
            },
        ]
    }

    /// The aid damper for the hull's real mass, once the settle settings end.
    pub(crate) fn end_settle(&mut self) {
        self.aid_damping = self.aid_damping_after_settle;
    }

    /// Read the arm angle (from the joint) and its rate relative to the hull.
    pub(crate) fn read_arm(&mut self, world: &PhysicsWorld, hull: RigidBodyHandle) {
        let hb = &world.bodies[hull];
        let ab = &world.bodies[self.arm];
        let joint = world.impulse_joints.get(self.joint).expect("arm joint");
        self.beta = joint
            .data
            .as_revolute()
            .expect("revolute arm joint")
            .angle(hb.rotation(), ab.rotation());
        let axis = *hb.rotation() * self.axis_hull;
        self.beta_rate = (ab.angvel() - hb.angvel()).dot(axis);
    }

    /// Spring, unit damping, damper and aid torques from the arm state, applied on the arm (its
    /// torques reset first: they persist in rapier). Returns the torque for the hull to take,
    /// opposite. `soil_dt`: the step when the wheels' support is not rigid ground (the soil's
    /// explicit force, or the track's shoes).
    ///
    /// The torques are explicit, once a step. An explicit damper `c` on an inertia `I` overshoots
    /// for `c·dt/I > 1` and blows up for `c·dt/I > 2`. On rigid ground the wheel's support is one
    /// of rapier's implicit contacts and the inertia the damper meets is large. Over soil, and on
    /// a track whose shoe unloads under the wheel, it meets little more than the arm and wheel's
    /// own inertia `I_a`, so there the dampers' total secant coefficient is capped at `I_a/dt`
    /// (docs/simulation.md, "Dampers over soil and on the track").
    pub(crate) fn apply_torque(
        &mut self,
        world: &mut PhysicsWorld,
        hull_rot: Rotation,
        aids_on: bool,
        soil_dt: Option<f64>,
    ) -> Vector {
        let (beta, rate) = (self.beta, self.beta_rate);
        self.spring_torque = self.st.spring.torque_nm(beta);
        self.damping_torque = self.st.spring.damping_torque_nm(beta, rate)
            + self.st.damper.map_or(0.0, |d| d.torque_nm(beta, rate));
        self.aid_torque = if aids_on {
            -self.aid_damping * rate
        } else {
            0.0
        };
        if let Some(dt) = soil_dt {
            // The secant coefficient of the damping torques, capped at I_a/dt.
            let c = if rate.abs() > 1e-12 {
                (-(self.damping_torque + self.aid_torque) / rate).max(0.0)
            } else {
                0.0
            };
            let cap = self.arm_inertia_kg_m2 / dt;
            if c > cap {
                self.damping_torque *= cap / c;
                self.aid_torque *= cap / c;
            }
        }
        let t = (hull_rot * self.axis_hull)
            * (self.spring_torque + self.damping_torque + self.aid_torque);
        let arm = &mut world.bodies[self.arm];
        arm.reset_torques(false);
        arm.add_torque(t, false);
        t
    }

    /// Read the wheel load from the last step: the world-z contact forces on the wheel's
    /// colliders, plus `extra_z_n` (a bare wheel's soil force).
    pub(crate) fn read_load(&mut self, world: &PhysicsWorld, extra_z_n: Option<f64>) {
        let dt = world.integration_parameters.dt;
        let mut fz = 0.0;
        for c in &self.wheel_colliders {
            for pair in world.narrow_phase.contact_pairs_with(*c) {
                // The impulse acts on collider2 along the manifold normal.
                let sign = if pair.collider2 == *c { 1.0 } else { -1.0 };
                fz += sign * pair.total_impulse().z / dt;
            }
        }
        if let Some(f) = extra_z_n {
            fz += f;
        }
        self.load_n = fz;
    }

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

    /// A hydrogas strut that has used up its gas stops the run at once: past it the gas law has no
    /// value, and close to it the explicit torque would throw the vehicle.
    pub(crate) fn check_strut(&self, t: f64) -> Result<(), SimError> {
        if let Some(strut) = self.st.spring.strut() {
            let travel = strut.lever.travel_m(self.beta);
            if strut.is_bottomed(travel) {
                return Err(SimError::StrutBottomed {
                    station: self.label.clone(),
                    key: self.st.key.clone(),
                    travel_m: travel,
                    max_travel_m: strut.max_travel_m(),
                    time_s: t,
                });
            }
        }
        Ok(())
    }

    /// A wheel off the ground or an arm on a stop for too long stops the run. `lift_off_n`: the
    /// load below which the wheel counts as off.
    pub(crate) fn check(
        &mut self,
        t: f64,
        lift_off_n: f64,
        allow_stop: bool,
    ) -> Result<(), SimError> {
        if self.load_n > lift_off_n {
            self.touched = true;
            self.off_since = None;
        } else if self.touched {
            let since = *self.off_since.get_or_insert(t);
            if t - since >= LIFT_OFF_PERSIST_S {
                return Err(SimError::WheelOffGround {
                    station: self.label.clone(),
                    key: self.st.key.clone(),
                    since_s: since,
                    duration_s: t - since,
                });
            }
        }
        match self.on_stop() {
            Some((stop, stop_rad)) if !allow_stop => {
                let since = *self.stop_since.get_or_insert(t);
                if t - since >= STOP_PERSIST_S {
                    return Err(SimError::ArmOnStop {
                        station: self.label.clone(),
                        key: self.st.key.clone(),
                        stop,
                        beta_deg: self.beta.to_degrees(),
                        stop_deg: stop_rad.to_degrees(),
                        time_s: t,
                    });
                }
            }
            _ => self.stop_since = None,
        }
        Ok(())
    }

    /// The station's sensors.
    pub(crate) fn state(&self) -> StationState {
        StationState {
            side: match self.st.side {
                Side::Left => "left",
                Side::Right => "right",
            },
            index: self.st.index,
            label: self.label.clone(),
            key: self.st.key.clone(),
            beta_rad: self.beta,
            beta_rate_rad_s: self.beta_rate,
            load_n: self.load_n,
            spring_torque_nm: self.spring_torque,
            damping_torque_nm: self.damping_torque,
            aid_torque_nm: self.aid_torque,
            on_stop: self.on_stop().map(|(n, _)| n),
        }
    }

    /// `|T_applied − T(β)| / max(|T(β)|, 1)`: the torque applied in the last step against the
    /// unit's law at the arm angle measured after it.
    pub(crate) fn spring_law_error_rel(&self) -> f64 {
        let law = self.st.spring.torque_nm(self.beta);
        (self.spring_torque - law).abs() / law.abs().max(1.0)
    }
}

/// The settling aid's arm damper, N·m·s/rad: `ζ` of critical for a hull share `m = M/N` (times the
/// hull's inertia `scale`) on the wheel rate `k_w`, turned into a rotary coefficient through the
/// lever `b·cos β`. It is explicit, so it is capped with the scene's own rotary damper at
/// `c·dt/I ≤ 1` on the arm and wheel's inertia about the pivot: with the wheel off the ground it
/// acts on them alone, and above 2 it would blow up (a light M113 arm hanging from a drop did).
fn aid_damper(
    st: &Station,
    at: &StationStart,
    aids: &SettlingAids,
    scale: f64,
    inertia_about_pivot: f64,
    dt: f64,
) -> f64 {
    let beta_ref = at.reference_beta_rad;
    let k_w = tracksim_statics::stiffness::wheel_rate_n_per_m(st, beta_ref).max(0.0);
    let lever = st.arm.length_m * beta_ref.cos();
    let n = at.stations as f64;
    let wanted =
        aids.arm_damping_ratio * 2.0 * (k_w * scale * at.hull_mass_kg / n).sqrt() * lever * lever;
    let scene_rotary = match st.damper {
        Some(tracksim_suspension::Damper::Rotary(tracksim_suspension::DamperLaw::Linear {
            coefficient,
        })) => coefficient,
        _ => 0.0,
    };
    let cap = (inertia_about_pivot / dt - scene_rotary).max(0.0);
    wanted.min(cap)
}
