//! One side's loop in the world: its bodies, pins and hull-mounted parts, and the explicit forces
//! it applies each step (tensioner, bushings, drive).

use rapier3d_f64::math::Vector;
use rapier3d_f64::prelude::*;
use tracksim_scene::{Side, Track};

use super::{idler, shoe, sprocket};

/// One side's loop and its hull-mounted parts.
pub(crate) struct TrackSide {
    pub(crate) side: Side,
    /// The ground collider.
    pub(crate) ground: ColliderHandle,
    pub(crate) track: Track,
    pub(crate) links: Vec<shoe::Link>,
    pub(crate) pins: Vec<shoe::Pin>,
    pub(crate) sprocket: sprocket::SprocketPart,
    pub(crate) idler: idler::IdlerPart,
    /// Loop bodies in order (shoe 0, connector 0, shoe 1, …) with their velocities before the
    /// last step, for the momentum balance.
    pub(crate) chain: Vec<RigidBodyHandle>,
    pub(crate) prev_vel: Vec<(Vector, Vector)>,
    /// Bushing torque applied on each chain body about the hull y axis in the last step, N·m.
    pub(crate) bushing_torque: Vec<f64>,
}

impl TrackSide {
    /// Explicit forces: tensioner spring (and its settling damper), pin bushings, the sprocket's
    /// drive torque. Forces persist in rapier, so each part resets its own first.
    pub(crate) fn apply_forces(
        &mut self,
        world: &mut PhysicsWorld,
        hull: RigidBodyHandle,
        aids: bool,
    ) {
        for (k, h) in self.chain.iter().enumerate() {
            let b = &world.bodies[*h];
            self.prev_vel[k] = (b.linvel(), b.angvel());
        }
        self.idler.apply(world, hull, &self.track, aids);
        self.apply_bushings(world);
        self.sprocket.apply(world);
    }

    /// The mass whose weight chain body `j` carries (shoe 0, connector 0, shoe 1, …), kg: the
    /// real one, whatever inertial mass the connector has while settling.
    pub(crate) fn weight_mass_kg(&self, j: usize) -> f64 {
        if j.is_multiple_of(2) {
            self.track.shoe_mass_kg
        } else {
            shoe::connector_mass_kg(&self.track)
        }
    }

    /// Give every connector back its real inertial mass and drop its lift (once: the side's track
    /// settings then say the real mass).
    pub(crate) fn restore_connector_mass(&mut self, world: &mut PhysicsWorld) {
        if self
            .track
            .settle
            .connector_inertial_mass_kg
            .take()
            .is_none()
        {
            return;
        }
        for h in self.chain.iter().skip(1).step_by(2) {
            let b = &mut world.bodies[*h];
            b.set_additional_mass_properties(
                shoe::connector_mass_properties(&self.track, None),
                true,
            );
            b.reset_forces(false);
        }
    }

    /// Set the damping of every shoe and connector, (linear, angular) 1/s.
    pub(crate) fn set_chain_damping(&self, world: &mut PhysicsWorld, (lin, ang): (f64, f64)) {
        for h in &self.chain {
            let b = &mut world.bodies[*h];
            b.set_linear_damping(lin);
            b.set_angular_damping(ang);
        }
    }

    /// Largest speed of a shoe or connector, m/s.
    pub(crate) fn max_speed_mps(&self, world: &PhysicsWorld) -> f64 {
        self.chain
            .iter()
            .map(|h| world.bodies[*h].linvel().length())
            .fold(0.0, f64::max)
    }

    /// Rubber bushings: a torque `k·(bend)` about each pin that straightens the pair (rest: a
    /// straight track), applied on both bodies (reset every step).
    pub(crate) fn apply_bushings(&mut self, world: &mut PhysicsWorld) {
        let side = self;
        let Some(k) = side.track.bushing_stiffness_nm_per_rad else {
            return;
        };
        let hull = side.sprocket.hull;
        let yw = *world.bodies[hull].rotation() * Vector::Y;
        let n = side.chain.len();
        for t in side.bushing_torque.iter_mut() {
            *t = 0.0;
        }
        let angles: Vec<f64> = side
            .chain
            .iter()
            .map(|b| shoe::plane_angle(world, hull, *b))
            .collect();
        for j in 0..n {
            let j2 = (j + 1) % n;
            let mut bend = angles[j2] - angles[j];
            bend = (bend + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                - std::f64::consts::PI;
            // A positive torque about +y lowers the in-plane angle.
            let t = k * bend;
            side.bushing_torque[j2] += t;
            side.bushing_torque[j] -= t;
        }
        for (j, b) in side.chain.iter().enumerate() {
            let body = &mut world.bodies[*b];
            body.reset_torques(false);
            body.add_torque(yw * side.bushing_torque[j], false);
        }
    }
}
