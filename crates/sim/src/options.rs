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
}

/// Damping added to reach rest sooner. All of it is proportional to a velocity, so it vanishes at
/// rest and does not bias the statics (measured: no change of the loads beyond 1e-5 relative). Later
/// runs that drive the vehicle switch it off ([`crate::Simulation::set_aids_enabled`]).
///
/// - An explicit rotary damper on every arm, `−c·β̇`, with `c = ζ·2·√(k_w·m)·(b·cos β)²`: `k_w` is the
///   station's tangent wheel rate ([`tracksim_statics::stiffness::wheel_rate_n_per_m`]) at the static
///   arm angle (the start angle when the statics have no solution), `m` the hull mass shared equally
///   among the stations, `b·cos β` the lever from arm rate to vertical wheel speed. This is `ζ` of
///   critical for the heave of a hull share on that wheel.
/// - Hull linear and angular velocity damping (rapier's implicit body damping), 1/s.
/// - Frictionless ground while [`crate::Simulation::settle`] runs (the scene's friction is restored
///   when it returns). The statics assume that a wheel at rest takes no horizontal force; with
///   friction, the lateral slip of the contacts while the hull rolls and sinks locks lateral forces
///   in (statically indeterminate), and a rolled hull settles off the analytic pose (measured on
///   `mixed-5wheel-asymmetric`: roll 0.02° off and loads 0.09 % off with friction, 0.0002° and
///   0.003 % without). At the frictionless rest every contact force is vertical, so turning
///   friction back on changes nothing, and [`crate::Simulation::hold`] checks that the vehicle
///   then stays put with friction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SettlingAids {
    /// Master switch.
    pub enabled: bool,
    /// Fraction of critical damping of each arm damper. Default 0.6 (the prototype's 6000 N·m·s/rad
    /// on its 40 t vehicle is 0.62 of critical by this rule).
    pub arm_damping_ratio: f64,
    /// Hull linear damping, 1/s. Default 5.
    pub hull_linear_damping_per_s: f64,
    /// Hull angular damping, 1/s. Default 5.
    pub hull_angular_damping_per_s: f64,
    /// Settle on frictionless ground (restored afterwards). Default true.
    pub frictionless_settle: bool,
    /// Linear velocity damping of each track shoe and connector, 1/s (rapier's implicit body
    /// damping: no bias at rest). Default 20: it damps the top run's ~13 Hz span vibration between
    /// idler and first roller (measured: at 5 1/s the shoes there kept 1e-2 m/s after 3 s, at 20
    /// 1/s with the track contacts' ζ = 1 they settle; docs/track.md, "Settling").
    pub track_linear_damping_per_s: f64,
    /// Angular velocity damping of each track shoe and connector, 1/s. Default 20.
    pub track_angular_damping_per_s: f64,
    /// Angular velocity damping of each road wheel when it runs on the track over soil, 1/s
    /// (rapier's body damping, no bias at rest). Default 20. On the shoes a wheel's treads are
    /// frictionless balls whose contact normals pass through the axle, so nothing acts on its spin
    /// and a spin left from the start never decays; on soil, with the wheels turning at 0.1–0.2
    /// rad/s, the loads kept drifting by 14 % and the vehicle never rested (docs/soil.md). The
    /// statics do not depend on the spin, so damping it changes nothing at rest. Not applied on
    /// rigid ground, where the tracked vehicles settle without it: there it left the settles as
    /// they were but made the hybrid's 7 m drive-over diverge (at 7 s with the damping switched off
    /// for the drive, at 45 s with it kept), which says how sensitive that drive is to its start.
    pub wheel_spin_damping_per_s: f64,
    /// Linear and angular damping of each track shoe and connector when the terrain has soil
    /// patches, 1/s, in place of `track_linear_damping_per_s` and `track_angular_damping_per_s`
    /// (the soil's implicit damping of a loaded shoe comes on top). Default 80. On soil the shoes
    /// and light connectors kept flicking (bursts of 0.1–1 m/s) and the loads drifting long after
    /// the hull was at rest: at 20 1/s, 12 of the 18 settles of the three tracked reference
    /// vehicles on three soils from the drop and from the analytic pose reached the criteria
    /// within 10 s (the M113 on sandy loam from neither start); at 80 1/s, 15, and every
    /// vehicle on every soil from the analytic pose (docs/soil.md, "With the track").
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
