//! The rigid ground: a fixed halfspace `z ≥ 0` with the scene's friction, and the instrumented
//! pad's reading on it.

use rapier3d_f64::math::Vector;
use rapier3d_f64::prelude::*;

use super::pad_source::{PadFootprint, PadGroundSource, PlatformDown};
use crate::bodies::{GROUP_GROUND, GROUP_PAD_OUT, GROUP_WHEEL, groups};

/// The halfspace.
pub(crate) struct Halfspace {
    pub(crate) collider: ColliderHandle,
    /// Material changed: the next step must rebuild the contacts instead of recycling them.
    pub(crate) refresh_contacts: bool,
}

impl Halfspace {
    /// Add the fixed ground with friction coefficient `mu`.
    pub(crate) fn build(world: &mut PhysicsWorld, mu: f64) -> Halfspace {
        let ground = world.bodies.insert(RigidBodyBuilder::fixed());
        // Wheels carry the same coefficient; `Min` lets the ground alone switch friction off.
        let collider = world.colliders.insert_with_parent(
            ColliderBuilder::new(SharedShape::halfspace(Vector::Z))
                .friction(mu)
                .friction_combine_rule(CoefficientCombineRule::Min)
                .collision_groups(groups(GROUP_GROUND, GROUP_WHEEL | GROUP_PAD_OUT)),
            ground,
            &mut world.bodies,
        );
        Halfspace {
            collider,
            refresh_contacts: false,
        }
    }

    /// The friction coefficient now in force.
    pub(crate) fn friction(&self, world: &PhysicsWorld) -> f64 {
        world.colliders[self.collider].friction()
    }

    /// Set the friction coefficient; the next step rebuilds the contacts (recycled contact pairs
    /// keep the friction of their last full update).
    pub(crate) fn set_friction(&mut self, world: &mut PhysicsWorld, coefficient: f64) {
        if let Some(ground) = world.colliders.get_mut(self.collider) {
            ground.set_friction(coefficient);
        }
        self.refresh_contacts = true;
    }
}

/// The rigid halfspace as the pad's ground: the solver's ground contact force on the ground face,
/// over the footprint.
#[derive(Clone, Copy, Debug, Default)]
pub struct RigidGround;

impl PadGroundSource for RigidGround {
    fn name(&self) -> &'static str {
        "rigid"
    }
    fn platform_down(&self, pad: &PadFootprint) -> PlatformDown {
        PlatformDown::over_footprint(pad.rigid_contact_n, pad)
    }
}
