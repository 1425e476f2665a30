use tracksim_scene::InitialPose;

/// Run-time choices that are not part of the scene file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SimOptions {
    /// Start pose; `None` takes `scene.settle.initial_pose` (the CLI's `--from-statics` sets
    /// `Some(InitialPose::Statics)`).
    pub initial_pose: Option<InitialPose>,
    /// Worker threads; `None` takes `scene.solver.threads`.
    pub threads: Option<u32>,
    /// Damping that only speeds up settling.
    pub aids: SettlingAids,
    /// Report the state where the settle criteria first hold, under the settle's own settings,
    /// without the verification at the physical settings ([`crate::Simulation::verify`]): for
    /// studies of the settle itself. Default false. Over soil patches there is no verification
    /// yet (issue 21).
    pub skip_verification: bool,
}

/// Damping added to reach rest sooner. All of it is proportional to a velocity, so it vanishes at
/// rest and does not bias the statics. Later runs that drive the vehicle switch it off
/// ([`crate::Simulation::set_aids_enabled`]). Why each one, and what was measured with other
/// values: docs/simulation.md, "Settling aids".
///
/// - An explicit rotary damper on every arm, `−c·β̇`, with `c = ζ·2·√(k_w·m)·(b·cos β)²`: `k_w` is the
///   station's tangent wheel rate ([`tracksim_statics::stiffness::wheel_rate_n_per_m`]) at the static
///   arm angle, `m` the hull mass shared equally among the stations, `b·cos β` the lever from arm
///   rate to vertical wheel speed: `ζ` of critical for the heave of a hull share on that wheel.
/// - Hull linear and angular velocity damping (rapier's implicit body damping), 1/s.
/// - Frictionless ground while [`crate::Simulation::settle`] runs without a track (the scene's
///   friction is restored when it returns): the statics assume that a wheel at rest takes no
///   horizontal force, and with friction the contacts' slip while the hull settles locks lateral
///   forces in. [`crate::Simulation::hold`] checks that the vehicle then stays put with friction.
/// - Velocity damping of the track's shoes and connectors, and over soil of the road wheels' spin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SettlingAids {
    /// Master switch.
    pub enabled: bool,
    /// Fraction of critical damping of each arm damper. Default 0.6.
    pub arm_damping_ratio: f64,
    /// Hull linear damping, 1/s. Default 5.
    pub hull_linear_damping_per_s: f64,
    /// Hull angular damping, 1/s. Default 5.
    pub hull_angular_damping_per_s: f64,
    /// Settle on frictionless ground (restored afterwards). Default true.
    pub frictionless_settle: bool,
    /// Linear velocity damping of each track shoe and connector, 1/s. Default 20: it damps the top
    /// run's span vibration between idler and first roller.
    pub track_linear_damping_per_s: f64,
    /// Angular velocity damping of each track shoe and connector, 1/s. Default 20.
    pub track_angular_damping_per_s: f64,
    /// Angular velocity damping of each road wheel when it runs on the track over soil, 1/s.
    /// Default 20. A wheel's treads are frictionless balls whose normals pass through the axle, so
    /// nothing else acts on its spin, and on soil a spin left from the start kept the loads
    /// drifting. Not applied on rigid ground.
    pub wheel_spin_damping_per_s: f64,
    /// Linear and angular damping of each track shoe and connector when the terrain has soil
    /// patches, 1/s, in place of `track_linear_damping_per_s` and `track_angular_damping_per_s`
    /// (the soil's implicit damping of a loaded shoe comes on top). Default 80: on soil the light
    /// connectors kept flicking at 20.
    pub track_damping_over_soil_per_s: f64,
}

impl Default for SettlingAids {
    fn default() -> Self {
        SettlingAids {
            enabled: true,
            arm_damping_ratio: 0.6,
            hull_linear_damping_per_s: 5.0,
            hull_angular_damping_per_s: 5.0,
            frictionless_settle: true,
            track_linear_damping_per_s: 20.0,
            track_angular_damping_per_s: 20.0,
            wheel_spin_damping_per_s: 20.0,
            track_damping_over_soil_per_s: 80.0,
        }
    }
}

impl SettlingAids {
    /// No aids at all.
    pub fn off() -> SettlingAids {
        SettlingAids {
            enabled: false,
            ..SettlingAids::default()
        }
    }
}
