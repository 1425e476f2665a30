//! The ground under the vehicle, behind one interface: the rigid halfspace ([`rigid`]) and, where
//! the terrain has them, Bekker soil patches in it ([`soil`]). The terrain is built with the world,
//! acts before each step (the soil's explicit forces), steps the world (with the soil's contact
//! hook), and reports the ground's forces; it also says where the instrumented pad's
//! platform-down reading comes from ([`PadGroundSource`]).

pub(crate) mod pad_source;
pub(crate) mod rigid;
pub(crate) mod soil;
pub(crate) mod soil_reference;

use rapier3d_f64::prelude::*;
use tracksim_scene::Side;

pub use pad_source::{PadFootprint, PadGroundSource, PlatformDown};
pub use rigid::RigidGround;
pub use soil::{
    SOIL_MAX_OMEGA_DT, SOIL_MAX_SINKAGE_M, SoilBodyState, SoilContact, SoilGround, SoilReport,
    SoilStability,
};
pub use soil_reference::{SoilReference, SoilVsReference};

use crate::error::SimError;

/// The ground: the halfspace, and the soil patches in it when the terrain has them.
pub(crate) struct Terrain {
    pub(crate) ground: rigid::Halfspace,
    pub(crate) soil: Option<SoilContact>,
}

impl Terrain {
    /// The rigid ground with friction `mu` (the soil is attached once the bodies over it exist).
    pub(crate) fn build(world: &mut PhysicsWorld, mu: f64) -> Terrain {
        Terrain {
            ground: rigid::Halfspace::build(world, mu),
            soil: None,
        }
    }

    /// The pad's ground source for this terrain.
    pub(crate) fn pad_source(&self) -> Box<dyn PadGroundSource> {
        match self.soil {
            Some(_) => Box::new(SoilGround),
            None => Box::new(RigidGround),
        }
    }

    /// Before rapier steps: the soil's forces on the bodies over it, from their present poses.
    /// Shear follows the ground's friction (off during the frictionless settle aid).
    pub(crate) fn before_step(
        &mut self,
        world: &mut PhysicsWorld,
        time_s: f64,
        track_damping_per_s: (f64, f64),
    ) -> Result<(), SimError> {
        if let Some(soil) = &mut self.soil {
            let shear = self.ground.friction(world) > 0.0;
            let dt = world.integration_parameters.dt;
            soil.apply(world, dt, shear, time_s, track_damping_per_s)?;
        }
        Ok(())
    }

    /// Step the world (through the soil's contact hook over patches), rebuilding the contacts
    /// once after a change of material.
    pub(crate) fn step(&mut self, world: &mut PhysicsWorld) {
        let refresh = self.ground.refresh_contacts;
        let recycling = world.integration_parameters.contact_recycling;
        if refresh {
            world.integration_parameters.contact_recycling = false;
        }
        match &mut self.soil {
            Some(soil) => {
                world.step_with_events(&soil.hooks, &());
                soil.add_joint_forces(world);
            }
            None => world.step(),
        }
        if refresh {
            world.integration_parameters.contact_recycling = recycling;
            self.ground.refresh_contacts = false;
        }
    }

    /// The soil's vertical force on bare wheel `station` in the last step, N (`None` off soil).
    pub(crate) fn wheel_force_z_n(&self, station: usize) -> Option<f64> {
        let soil = self.soil.as_ref()?;
        soil.state_of(soil::SoilOwner::Wheel(station))
            .map(|s| s.force_n[2])
    }

    /// The soil's vertical force on shoe `k` of `side` in the last step, N (0 off soil).
    pub(crate) fn shoe_soil_force_z_n(&self, side: Side, k: usize) -> f64 {
        self.soil
            .as_ref()
            .and_then(|soil| soil.state_of(soil::SoilOwner::Shoe(side, k)))
            .map_or(0.0, |s| s.force_n[2])
    }

    /// The soil's total vertical force on the vehicle in the last step, N (0 without soil).
    pub(crate) fn soil_normal_force_n(&self) -> f64 {
        self.soil.as_ref().map_or(0.0, |s| s.total_normal_force_n())
    }
}
