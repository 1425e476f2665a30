//! The simulation: the rapier world composed of the subsystems — terrain, hull, road stations,
//! tracks — stepped together, with the vehicle's sensors and controls.

use rapier3d_f64::math::Vector;
use rapier3d_f64::prelude::*;
use tracksim_scene::{InitialPose, Scene, Side};
use tracksim_statics::Equilibrium;
use tracksim_suspension::STANDARD_GRAVITY_MPS2 as G;

use crate::bodies::{BodyRec, BodyView};
use crate::error::SimError;
use crate::hull::{Hull, HullState};
use crate::solver::SolverPlan;
use crate::start::Start;
use crate::station::{LIFT_OFF_LOAD_REL, RoadStation, StationStart, StationState};
use crate::terrain::soil::{ReportVehicle, SoilBody, SoilShoe};
use crate::terrain::{PadGroundSource, SoilContact, SoilReport, Terrain};
use crate::track::pad::{PadChoice, PadContext};
use crate::track::side::TrackSide;
use crate::track::{PadReading, TrackReport, TrackSideReport, TrackStart, sensors};
use crate::{SettlingAids, SimOptions};

/// A snapshot of every sensor.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Sensors {
    /// Simulated time, s.
    pub time_s: f64,
    /// Hull.
    pub hull: HullState,
    /// Per station, in the scene's order (left from the front, then right).
    pub stations: Vec<StationState>,
    /// Vertical force of the ground on the vehicle, N: the sum of the wheel loads without a track,
    /// of the shoes' ground forces with one.
    pub ground_reaction_n: f64,
    /// Weight of hull, arms, wheels and (with a track) shoes, connectors, sprockets, idlers and
    /// rollers, N.
    pub weight_n: f64,
    /// Track sensors per side (left, right), when the vehicle has a track.
    pub track: Option<[TrackSideReport; 2]>,
}

/// A vehicle (hull, arms, wheels, and the track when the scene has one) on its terrain, in rapier.
pub struct Simulation {
    pub(crate) world: PhysicsWorld,
    pub(crate) hull: Hull,
    pub(crate) stations: Vec<RoadStation>,
    /// Left then right track, when the vehicle runs on its track.
    pub(crate) tracks: Vec<TrackSide>,
    pub(crate) terrain: Terrain,
    /// The instrumented pad, when the scene has one and the track is simulated.
    pad: Option<PadChoice>,
    /// Every body, hull first, then arm and wheel of each station, then the tracks' bodies.
    bodies: Vec<BodyRec>,
    plan: SolverPlan,
    aids: SettlingAids,
    /// Whether the aids that drag on absolute velocities act ([`Simulation::set_drag_aids`]).
    pub(crate) drag_aids_on: bool,
    /// [`SimOptions::skip_verification`].
    pub(crate) skip_verification: bool,
    /// Whether the options asked for the settling aids (the drive keeps the arm and tensioner
    /// dampers then, after the verification switched every aid off).
    pub(crate) aids_requested: bool,
    pub(crate) scene: Scene,
    statics: Option<Equilibrium>,
    track_statics: Option<Equilibrium>,
    initial_pose: InitialPose,
    pub(crate) time_s: f64,
    pub(crate) steps: u64,
    weight_n: f64,
    /// Friction across the track at the road wheels' treads, with the track.
    tread_friction: Option<crate::track::tread_friction::TreadFriction>,
}

impl Simulation {
    /// Build the world: the terrain, the hull, one arm and road wheel per station, and the track
    /// when the scene has one; solver settings from the scene (`[solver]`, `[track.solver]`,
    /// `[track.settle]`); start pose per the scene (or `options`).
    pub fn new(scene: &Scene, options: &SimOptions) -> Result<Simulation, SimError> {
        let v = &scene.vehicle;
        if v.stations.is_empty() {
            return Err(SimError::Scene("the vehicle has no stations".into()));
        }
        let start = Start::solve(scene, options)?;
        let plan = SolverPlan::new(scene, options);
        let mut world = plan.physics_world()?;
        let aids = options.aids;
        let mut terrain = Terrain::build(&mut world, scene.terrain.friction_coefficient);
        let hull_pose = start.hull_pose();
        let hull_inertia_scale = plan.hull_inertia_scale(v.hull.mass_kg);
        let hull = Hull::build(&mut world, &v.hull, hull_pose, hull_inertia_scale, &aids);
        let mut bodies = vec![hull.record()];
        let stations = build_stations(&mut world, scene, &start, &hull, &aids, &mut bodies);
        let mut weight_kg = v.mass_kg();
        let mut tracks = Vec::new();
        if let Some(t) = &scene.track {
            // The connectors take their settling inertia from the run's settle settings.
            let mut t = t.clone();
            t.settle = plan.track_settle;
            let (sides, records) = crate::track::build(
                &mut world,
                &TrackStart {
                    hull: hull.handle,
                    hull_pose,
                    track: &t,
                    vehicle: v,
                    betas: &start.betas,
                    aids: &aids,
                    ground: terrain.ground.collider,
                },
            )?;
            for _ in &sides {
                weight_kg += t.loop_mass_kg() + t.running_gear_mass_kg();
            }
            tracks = sides;
            bodies.extend(records);
        }
        terrain.soil = attach_soil(&mut world, scene, &terrain, &stations, &tracks)?;
        let pad = choose_pad(scene, &tracks, terrain.pad_source())?;
        let tread_friction = scene
            .track
            .as_ref()
            .filter(|_| !tracks.is_empty())
            .map(|t| t.tread_friction(terrain.soil.is_some()))
            .filter(|&mu| mu > 0.0)
            .map(|mu| crate::track::tread_friction::TreadFriction::new(mu, stations.len()));
        let mut sim = Simulation {
            world,
            hull,
            stations,
            tracks,
            pad,
            bodies,
            plan,
            aids,
            drag_aids_on: true,
            skip_verification: options.skip_verification,
            aids_requested: options.aids.enabled,
            scene: scene.clone(),
            statics: start.statics.ok(),
            track_statics: scene.track.as_ref().and(start.start_statics.ok()),
            initial_pose: start.initial_pose,
            time_s: 0.0,
            steps: 0,
            weight_n: G * weight_kg,
            tread_friction,
            terrain,
        };
        // The drag aids' rates depend on the soil just attached.
        sim.apply_drag_aids();
        sim.read_arms();
        Ok(sim)
    }

    /// Advance one step: apply the suspension and track forces, let the terrain act, step rapier,
    /// read the sensors and check for divergence, arms on their stops and wheels off the ground.
    pub fn step(&mut self) -> Result<(), SimError> {
        self.apply_forces();
        if let Some(tf) = &mut self.tread_friction {
            tf.apply(&mut self.world, &self.stations);
        }
        let track_damping = self.track_aid_damping_per_s();
        self.terrain
            .before_step(&mut self.world, self.time_s, track_damping)?;
        self.terrain.step(&mut self.world);
        self.steps += 1;
        self.time_s = self.steps as f64 * self.dt_s();
        self.check_finite()?;
        self.read_arms();
        for s in &self.stations {
            s.check_strut(self.time_s)?;
        }
        for (i, s) in self.stations.iter_mut().enumerate() {
            s.read_load(&self.world, self.terrain.wheel_force_z_n(i));
        }
        self.hull.check(&self.world, self.time_s)?;
        let lift_off_n = LIFT_OFF_LOAD_REL * self.weight_n / self.stations.len() as f64;
        let allow_stop = self.scene.settle.allow_arm_on_stop;
        for s in &mut self.stations {
            s.check(self.time_s, lift_off_n, allow_stop)?;
        }
        Ok(())
    }

    /// The explicit forces of the step: each station's suspension torque on its arm and, opposite,
    /// on the hull; the hull's; the tracks' (tensioner, bushings, drive).
    fn apply_forces(&mut self) {
        let hull_rot = *self.world.bodies[self.hull.handle].rotation();
        let aids_on = self.aids.enabled;
        // Over soil and on a track the wheel's support is not rigid ground (the soil's explicit
        // force; light shoes that can unload under it): there the explicit dampers are capped at
        // what stops the arm's own motion in one step (RoadStation::apply_torque).
        let soil_dt = (self.terrain.soil.is_some() || !self.tracks.is_empty())
            .then_some(self.world.integration_parameters.dt);
        let mut hull_torque = Vector::ZERO;
        for s in &mut self.stations {
            hull_torque -= s.apply_torque(&mut self.world, hull_rot, aids_on, soil_dt);
        }
        self.hull.apply(&mut self.world, hull_torque);
        for side in &mut self.tracks {
            side.apply_forces(&mut self.world, self.hull.handle, aids_on);
        }
    }

    fn read_arms(&mut self) {
        for s in &mut self.stations {
            s.read_arm(&self.world, self.hull.handle);
        }
    }

    fn check_finite(&self) -> Result<(), SimError> {
        for b in &self.bodies {
            let rb = &self.world.bodies[b.handle];
            let p = rb.position();
            let finite_pose = p.translation.is_finite() && p.rotation.is_finite();
            let finite_vel = rb.linvel().is_finite() && rb.angvel().is_finite();
            if !finite_pose || !finite_vel {
                return Err(SimError::NonFinite {
                    body: b.name.clone(),
                    what: if finite_pose { "velocity" } else { "position" },
                    time_s: self.time_s,
                });
            }
        }
        Ok(())
    }

    /// Simulated time since the start, s.
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Steps taken since the start.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The step, s.
    pub fn dt_s(&self) -> f64 {
        self.world.integration_parameters.dt
    }

    /// Dynamic bodies (the fixed ground not counted).
    pub fn body_count(&self) -> usize {
        self.bodies.len()
    }

    /// Joints.
    pub fn joint_count(&self) -> usize {
        self.world.impulse_joints.len()
    }

    /// Worker threads of the solver's pool.
    pub fn threads(&self) -> u32 {
        self.plan.threads
    }

    /// The start pose used.
    pub fn initial_pose(&self) -> InitialPose {
        self.initial_pose
    }

    /// The scene simulated.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The analytic equilibrium of the vehicle, when it has one.
    pub fn statics(&self) -> Option<&Equilibrium> {
        self.statics.as_ref()
    }

    /// The analytic statics of the vehicle on its track that gave the start pose (wheels on the
    /// track's thickness, hull-borne track weight on the hull; no tension effects), when there is a
    /// track and it has a solution.
    pub fn track_statics(&self) -> Option<&Equilibrium> {
        self.track_statics.as_ref()
    }

    /// Total weight (hull, arms, wheels, and the track parts when there is a track), N.
    pub fn weight_n(&self) -> f64 {
        self.weight_n
    }

    /// The rapier world, read-only (for recorders and diagnostics).
    pub fn world(&self) -> &PhysicsWorld {
        &self.world
    }

    /// Every body with its name, world pose and display shape, hull first, then arm and wheel of
    /// each station in the scene's order, then the tracks' bodies.
    pub fn bodies(&self) -> impl Iterator<Item = BodyView<'_>> + '_ {
        self.bodies.iter().map(|b| b.view(&self.world))
    }

    /// The settling aids in force.
    pub fn aids(&self) -> SettlingAids {
        self.aids
    }

    /// Per station, the settling-aid arm damper coefficient (N·m·s/rad), in the scene's order.
    pub fn aid_arm_damping_nm_s_per_rad(&self) -> Vec<f64> {
        self.stations.iter().map(|s| s.aid_damping).collect()
    }

    /// End `[track.settle]`'s settings that only serve the settle (and the parked check after
    /// it): back to `[track.solver]`'s PGS iterations, friction in the relax pass only (rapier's
    /// default), the hull and every connector back to their real inertial mass, and the arm
    /// dampers and hull damping of the settling aids back to their values for the real hull.
    /// Releasing a sprocket calls it ([`Simulation::set_sprocket_brake`], as [`Simulation::drive`]
    /// does); without a track, or once called, it changes nothing.
    pub fn end_settle_settings(&mut self) {
        self.plan.end_settle(&mut self.world.integration_parameters);
        for side in &mut self.tracks {
            side.restore_connector_mass(&mut self.world);
        }
        if self.hull.end_settle(&mut self.world) {
            for s in &mut self.stations {
                s.end_settle();
            }
            self.apply_drag_aids();
        }
    }

    /// Switch the settling aids (arm dampers and the drag aids) on or off.
    pub fn set_aids_enabled(&mut self, enabled: bool) {
        self.aids.enabled = enabled;
        self.apply_drag_aids();
    }

    /// The settling aid's damping of the track's shoes and connectors, (linear, angular) 1/s:
    /// [`SettlingAids::track_damping_over_soil_per_s`] with soil patches, the rigid-ground rates
    /// otherwise, nothing when the aids or the drag aids are off.
    fn track_aid_damping_per_s(&self) -> (f64, f64) {
        let a = &self.aids;
        if !(a.enabled && self.drag_aids_on) {
            (0.0, 0.0)
        } else if self.terrain.soil.is_some() {
            (
                a.track_damping_over_soil_per_s,
                a.track_damping_over_soil_per_s,
            )
        } else {
            (a.track_linear_damping_per_s, a.track_angular_damping_per_s)
        }
    }

    /// Set the bodies' damping of the aids that drag on absolute velocities from the switches
    /// (`aids.enabled`, [`Simulation::set_drag_aids`]): the hull's, the track bodies' and, with a
    /// track on soil, the road wheels' spin ([`SettlingAids::wheel_spin_damping_per_s`]). Over soil
    /// the coupling sets the shoes' damping again every step, the aid's plus its own.
    pub(crate) fn apply_drag_aids(&mut self) {
        let a = self.aids;
        let on = a.enabled && self.drag_aids_on;
        self.hull.set_aid_damping(&mut self.world, &a, on);
        let track_damping = self.track_aid_damping_per_s();
        for side in &self.tracks {
            side.set_chain_damping(&mut self.world, track_damping);
        }
        let spin = if on && self.has_track() && self.terrain.soil.is_some() {
            a.wheel_spin_damping_per_s
        } else {
            0.0
        };
        for st in &self.stations {
            self.world.bodies[st.wheel].set_angular_damping(spin);
        }
    }

    /// The ground's friction coefficient now in force.
    pub fn ground_friction(&self) -> f64 {
        self.terrain.ground.friction(&self.world)
    }

    /// Set the ground's friction coefficient (the scene's is `scene().terrain.friction_coefficient`).
    pub fn set_ground_friction(&mut self, coefficient: f64) {
        self.terrain
            .ground
            .set_friction(&mut self.world, coefficient);
    }

    /// The name of a body (`wheel_L3`), when it is one of the vehicle's.
    fn body_name(&self, handle: RigidBodyHandle) -> Option<&str> {
        self.bodies
            .iter()
            .find(|b| b.handle == handle)
            .map(|b| b.name.as_str())
    }

    /// Hull sensors.
    pub fn hull_state(&self) -> HullState {
        self.hull.state(&self.world)
    }

    /// Per-station sensors, in the scene's order.
    pub fn station_states(&self) -> Vec<StationState> {
        self.stations.iter().map(|s| s.state()).collect()
    }

    /// The wheel loads of the last step, N, in the scene's order.
    pub(crate) fn loads(&self) -> Vec<f64> {
        self.stations.iter().map(|s| s.load_n).collect()
    }

    /// Vertical force of the ground on the vehicle, N: the sum of the wheel loads without a track,
    /// the sum of the shoes' ground forces with one.
    pub fn ground_reaction_n(&self) -> f64 {
        if self.tracks.is_empty() {
            return self.stations.iter().map(|s| s.load_n).sum();
        }
        let rigid: f64 = self
            .tracks
            .iter()
            .flat_map(|t| sensors::shoe_ground_forces_n(&self.world, t))
            .sum();
        rigid + self.terrain.soil_normal_force_n()
    }

    /// Every sensor.
    pub fn sensors(&self) -> Sensors {
        Sensors {
            time_s: self.time_s,
            hull: self.hull_state(),
            stations: self.station_states(),
            ground_reaction_n: self.ground_reaction_n(),
            weight_n: self.weight_n,
            track: self.track_sides(),
        }
    }

    /// Largest relative difference between the elastic torque applied in the last step and the
    /// unit's law at the arm angle measured now (after the step).
    pub fn spring_law_error_rel(&self) -> f64 {
        self.stations
            .iter()
            .map(|s| s.spring_law_error_rel())
            .fold(0.0, f64::max)
    }

    /// Whether the vehicle runs on its track.
    pub fn has_track(&self) -> bool {
        !self.tracks.is_empty()
    }

    /// Track sensors of both sides (left, right), when there is a track.
    pub fn track_sides(&self) -> Option<[TrackSideReport; 2]> {
        if self.tracks.len() != 2 {
            return None;
        }
        let (w, h, dt) = (&self.world, self.hull.handle, self.dt_s());
        let wrenches = |t: &TrackSide| {
            self.terrain
                .soil
                .as_ref()
                .map(|s| s.shoe_wrenches(t.side, t.links.len()))
                .unwrap_or_default()
        };
        let mut sides = [
            sensors::read_side(w, h, &self.tracks[0], dt, &wrenches(&self.tracks[0])),
            sensors::read_side(w, h, &self.tracks[1], dt, &wrenches(&self.tracks[1])),
        ];
        if let Some(soil) = &self.terrain.soil {
            let area = self.tracks[0].track.pad_area_m2();
            for (side, k, fz) in soil.shoe_forces_z_n() {
                sides[usize::from(side == Side::Right)].add_soil_force(k, fz, area);
            }
        }
        Some(sides)
    }

    /// The track report of the settle JSON, when there is a track.
    pub fn track_report(&self) -> Option<TrackReport> {
        let sides = self.track_sides()?;
        Some(TrackReport::new(
            &self.world,
            self.hull.handle,
            &self.tracks,
            sides,
            &self.stations,
        ))
    }

    /// Largest pin separation over both loops, m (`None` without a track).
    pub fn max_pin_gap_m(&self) -> Option<f64> {
        if self.tracks.is_empty() {
            return None;
        }
        Some(
            self.tracks
                .iter()
                .map(|t| sensors::max_pin_gap(&self.world, t))
                .fold(0.0, f64::max),
        )
    }

    /// Where the pins stand widest apart, in words (`left pin 37, shoe 19 to its connector`;
    /// `None` without a track).
    pub fn widest_pin(&self) -> Option<String> {
        self.tracks
            .iter()
            .filter_map(|t| {
                let n = t.track.shoes_per_side as usize;
                sensors::widest_pin(&self.world, t).map(|w| (t.side, n, w))
            })
            .max_by(|a, b| a.2.1.total_cmp(&b.2.1))
            .map(|(side, n, (pin, _)): (Side, usize, (usize, f64))| {
                let shoe = pin / 2 + 1;
                let what = if pin % 2 == 0 {
                    format!("shoe {shoe} to its connector")
                } else {
                    format!("connector {shoe} to shoe {}", shoe % n + 1)
                };
                format!("{} pin {pin}, {what}", side.name())
            })
    }

    /// Deepest contact penetration in the world, m.
    pub fn max_penetration_m(&self) -> f64 {
        sensors::max_penetration(&self.world)
    }

    /// World positions of every shoe's centre, left loop then right.
    pub fn shoe_positions_m(&self) -> Vec<[f64; 3]> {
        self.tracks
            .iter()
            .flat_map(|t| t.links.iter())
            .map(|l| {
                let p = self.world.bodies[l.shoe].translation();
                [p.x, p.y, p.z]
            })
            .collect()
    }

    /// Largest speed of a shoe or connector, m/s (0 without a track).
    pub fn max_track_speed_mps(&self) -> f64 {
        self.tracks
            .iter()
            .map(|t| t.max_speed_mps(&self.world))
            .fold(0.0, f64::max)
    }

    /// Brake (lock) or release a sprocket. Sprockets start braked, and a braked one cannot turn
    /// whatever drive acts on it, so the release is where the track starts to move: it ends
    /// `[track.settle]`'s settling settings ([`Simulation::end_settle_settings`]), for the real
    /// masses and iterations.
    pub fn set_sprocket_brake(&mut self, side: Side, braked: bool) {
        if !braked {
            self.end_settle_settings();
        }
        if let Some(t) = self.tracks.iter_mut().find(|t| t.side == side) {
            t.sprocket.set_brake(&mut self.world, braked);
        }
    }

    /// Explicit drive torque on a (released) sprocket about the hull's +y axis, N·m (reacted on the
    /// hull). A positive torque turns the sprocket so that its top moves backwards (−x) relative to
    /// the hull, i.e. the bottom run moves forwards under the hull and the vehicle is driven
    /// backwards; use a negative torque to drive forwards. Applied each step until changed.
    pub fn set_sprocket_drive_torque(&mut self, side: Side, torque_nm: f64) {
        if let Some(t) = self.tracks.iter_mut().find(|t| t.side == side) {
            t.sprocket.drive_torque_nm = torque_nm;
        }
    }

    /// A velocity motor on a (released) sprocket: target rate about hull +y (rad/s) with a torque
    /// limit (N·m); `None` removes it.
    pub fn set_sprocket_speed(&mut self, side: Side, target: Option<(f64, f64)>) {
        if let Some(t) = self.tracks.iter_mut().find(|t| t.side == side) {
            t.sprocket.set_speed(&mut self.world, target);
        }
    }

    /// Sprocket rate about hull +y relative to the hull, rad/s.
    pub fn sprocket_rate_rad_s(&self, side: Side) -> Option<f64> {
        self.tracks
            .iter()
            .find(|t| t.side == side)
            .map(|t| t.sprocket.rate(&self.world))
    }

    /// The soil coupling, when the terrain has patches.
    pub fn soil(&self) -> Option<&SoilContact> {
        self.terrain.soil.as_ref()
    }

    /// The soil results of the last step, when the terrain has patches.
    pub fn soil_report(&self) -> Option<SoilReport> {
        let soil = self.terrain.soil.as_ref()?;
        let left: Vec<&RoadStation> = self
            .stations
            .iter()
            .filter(|s| s.st.side == Side::Left)
            .collect();
        Some(soil.report(&ReportVehicle {
            weight_n: self.weight_n,
            station_sides: self.stations.iter().map(|s| s.st.side).collect(),
            track: self.tracks.first().map(|t| &t.track),
            left_stations: left.len(),
            wheel_diameter_m: 2.0 * left.first().map_or(0.0, |s| s.st.wheel.radius_m),
            road_wheel_span_m: self.road_wheel_span_m(),
        }))
    }

    /// [`Simulation::soil_report`] with, for a tracked vehicle, the independent 2D reference
    /// and the comparison with it (two solves of `tracksim_statics::bekker_track`, a fraction of
    /// a second): what a settle report carries.
    pub fn soil_report_with_reference(&self) -> Option<SoilReport> {
        let mut report = self.soil_report()?;
        if self.tracks.is_empty() {
            return Some(report);
        }
        let hull = self.hull_state();
        let shoes = [Side::Left, Side::Right].map(|side| {
            let lists = match side {
                Side::Left => (&report.shoe_sinkage_m.left, &report.shoe_pressure_pa.left),
                Side::Right => (&report.shoe_sinkage_m.right, &report.shoe_pressure_pa.right),
            };
            let x_m = self
                .tracks
                .iter()
                .filter(|t| t.side == side)
                .flat_map(|t| t.links.iter())
                .map(|l| self.world.bodies[l.shoe].translation().x - hull.origin_m[0])
                .collect();
            crate::terrain::soil_reference::SimShoes {
                x_m,
                sinkage_m: lists.0.clone(),
                pressure_pa: lists.1.clone(),
            }
        });
        let state = crate::terrain::soil_reference::SimState {
            shoes,
            clearance_m: hull.clearance_m,
            pitch_deg: hull.pitch_deg,
        };
        match crate::terrain::soil_reference::compare(&self.scene, &state) {
            Ok((r, v)) => {
                report.reference = Some(r);
                report.vs_reference = Some(v);
            }
            Err(e) => report.reference_error = Some(e),
        }
        Some(report)
    }

    /// Mean over the sides of the x distance between the first and last road wheel centres
    /// (world), m.
    fn road_wheel_span_m(&self) -> f64 {
        let mut spans = Vec::new();
        for side in [Side::Left, Side::Right] {
            let xs: Vec<f64> = self
                .stations
                .iter()
                .filter(|s| s.st.side == side)
                .map(|s| self.world.bodies[s.wheel].translation().x)
                .collect();
            if let (Some(lo), Some(hi)) = (
                xs.iter().copied().reduce(f64::min),
                xs.iter().copied().reduce(f64::max),
            ) {
                spans.push(hi - lo);
            }
        }
        spans.iter().sum::<f64>() / spans.len().max(1) as f64
    }

    /// The instrumented pad's body name (`shoe_L12`), when the scene has one and the track is
    /// simulated.
    pub fn instrumented_pad_body(&self) -> Option<String> {
        let p = self.pad.as_ref()?;
        Some(p.body_name(&self.tracks[p.track]))
    }

    /// Replace the platform-down source (the terrain's own by default), e.g. by another ground
    /// model's node pressures.
    pub fn set_pad_ground_source(&mut self, source: Box<dyn PadGroundSource>) {
        if let Some(p) = self.pad.as_mut() {
            p.source = source;
        }
    }

    /// The instrumented pad's reading from the last step (`None` without one).
    pub fn instrumented_pad(&self) -> Option<PadReading> {
        let p = self.pad.as_ref()?;
        let side = &self.tracks[p.track];
        let body_name = |h| self.body_name(h);
        let cx = PadContext {
            hull: self.hull.handle,
            time_s: self.time_s,
            distance_m: self.drive_distance_m(),
            soil_contact_n: self.terrain.shoe_soil_force_z_n(side.side, p.shoe),
            soil_wrenches: self
                .terrain
                .soil
                .as_ref()
                .map(|s| s.shoe_wrenches(side.side, side.links.len()))
                .unwrap_or_default(),
            body_name: &body_name,
        };
        Some(crate::track::pad::read(&self.world, side, p, &cx))
    }
}

/// One road station per scene station, at the start, and their bodies' records.
fn build_stations(
    world: &mut PhysicsWorld,
    scene: &Scene,
    start: &Start,
    hull: &Hull,
    aids: &SettlingAids,
    bodies: &mut Vec<BodyRec>,
) -> Vec<RoadStation> {
    let v = &scene.vehicle;
    let hull_pose = start.hull_pose();
    let mut stations = Vec::with_capacity(v.stations.len());
    for (i, st) in v.stations.iter().enumerate() {
        let at = StationStart {
            hull: hull.handle,
            hull_pose,
            beta_rad: start.betas[i],
            reference_beta_rad: start.reference_beta_rad(i),
            friction: scene.terrain.friction_coefficient,
            on_track: scene.track.is_some(),
            hull_mass_kg: v.hull.mass_kg,
            stations: v.stations.len(),
            hull_inertia_scale: hull.inertia_scale,
        };
        let s = RoadStation::build(world, st, &at, aids);
        bodies.extend(s.records());
        stations.push(s);
    }
    stations
}

/// The instrumented pad of the scene, when it has one and the track is simulated.
fn choose_pad(
    scene: &Scene,
    tracks: &[TrackSide],
    source: Box<dyn PadGroundSource>,
) -> Result<Option<PadChoice>, SimError> {
    let Some(p) = scene.track.as_ref().and_then(|t| t.instrumented_pad) else {
        return Ok(None);
    };
    let track = tracks
        .iter()
        .position(|t| t.side == p.side)
        .ok_or_else(|| SimError::Scene("the instrumented pad's side has no track".into()))?;
    Ok(Some(PadChoice {
        track,
        shoe: p.shoe as usize - 1,
        source,
    }))
}

/// The soil coupling of the built vehicle, when the terrain has patches: the shoes with a track,
/// the bare wheels without one.
fn attach_soil(
    world: &mut PhysicsWorld,
    scene: &Scene,
    terrain: &Terrain,
    stations: &[RoadStation],
    tracks: &[TrackSide],
) -> Result<Option<SoilContact>, SimError> {
    let patches = &scene.terrain.soil_patches;
    if patches.is_empty() {
        return Ok(None);
    }
    let mut bodies = Vec::new();
    if tracks.is_empty() {
        for (i, s) in stations.iter().enumerate() {
            let w = &s.st.wheel;
            let name = format!("wheel_{}", s.label);
            bodies.push(SoilBody::wheel(
                i, name, s.wheel, w.radius_m, w.width_m, w.mass_kg,
            ));
        }
    }
    let mut connectors = Vec::new();
    for side in tracks {
        let letter = crate::bodies::side_letter(side.side);
        let bushings = side.track.bushing_stiffness_nm_per_rad.is_some();
        let offset = bodies.len();
        let n = side.links.len();
        for (k, l) in side.links.iter().enumerate() {
            let shoe = SoilShoe {
                side: side.side,
                index: k,
                name: format!("shoe_{letter}{}", k + 1),
                handle: l.shoe,
                collider: l.ground_face,
                mass_kg: side.track.shoe_mass_kg,
                torques_reset_elsewhere: bushings,
            };
            bodies.push(SoilBody::shoe(world, shoe)?);
            // chain = [shoe 0, connector 0, shoe 1, …]: connector k sits between shoes k and k+1.
            connectors.push((side.chain[2 * k + 1], offset + k, offset + (k + 1) % n));
        }
    }
    let dt_key = if tracks.is_empty() {
        "solver.dt_s"
    } else {
        "track.solver.dt_s"
    };
    let soil = SoilContact::attach(
        world,
        patches,
        bodies,
        connectors,
        terrain.ground.collider,
        dt_key,
    )?;
    Ok(Some(soil))
}
