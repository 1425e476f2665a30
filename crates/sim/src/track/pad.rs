//! The instrumented track pad (section 5 of the paper, Figure 6): one shoe of the loop fitted with a
//! weighing platform and a strain-gauge link between its two pins. Every step it reports
//!
//! - **platform up**: the force of the wheels (road wheels, idler, rollers) on its wheel path, the
//!   sum of the solver's contact forces on the steel pad from the tread balls, along the pad's
//!   normal (positive pressing the pad outwards, towards the ground on the bottom run);
//! - **platform down**: the force of the ground on its ground face and its mean pressure over the
//!   pad's footprint (`pad_length × width`), from a [`PadGroundSource`]: on the rigid halfspace the
//!   solver's contact forces ([`RigidGround`]); with soil patches the soil's node pressures under
//!   the pad plus any rigid part ([`SoilGround`], chosen by the simulation when the terrain has
//!   patches); another ground model plugs in its own ([`Simulation::set_pad_ground_source`]);
//! - **link tension**: the axial force of the link between its two pins, the mean of the two pin
//!   forces (from the bodies' Newton–Euler balances, [`super::sensors`]) along the shoe's pin line;
//! - where on the loop it is ([`TrackRun`]) and which wheel stands on it.

use rapier3d_f64::prelude::*;

use super::sensors::{self, ChainForces};
use super::shoe::pressing_force_n;
use super::side::TrackSide;
use crate::bodies::side_letter;
use crate::station::RoadStation;
use crate::terrain::{PadFootprint, PadGroundSource};

/// Which part of the loop a shoe is in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TrackRun {
    /// The bottom run, on the ground under the road wheels (the shoe's inside faces up).
    Bottom,
    /// The top run, back over the return rollers (the inside faces down).
    Top,
    /// Wrapped on the sprocket (both pins on its pin circle).
    Sprocket,
    /// Wrapped on the idler (both pins on the circle of a shoe tangent to it).
    Idler,
    /// An inclined strand ahead of the hull's middle (between the front road wheel and the front
    /// sprocket or idler).
    Front,
    /// An inclined strand behind the hull's middle.
    Rear,
}

impl TrackRun {
    /// `bottom`, `top`, `sprocket`, `idler`, `front`, `rear`.
    pub fn name(self) -> &'static str {
        match self {
            TrackRun::Bottom => "bottom",
            TrackRun::Top => "top",
            TrackRun::Sprocket => "sprocket",
            TrackRun::Idler => "idler",
            TrackRun::Front => "front",
            TrackRun::Rear => "rear",
        }
    }
}

/// One reading of the instrumented pad.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct PadReading {
    /// Simulated time, s.
    pub time_s: f64,
    /// Distance the vehicle has driven since the drive-over started (0 before), m.
    pub distance_m: f64,
    /// `left` or `right`.
    pub side: &'static str,
    /// Shoe number along the loop, 1-based.
    pub shoe: u32,
    /// Body name (`shoe_L12`).
    pub body: String,
    /// Wheels on the platform, along its normal, N.
    pub platform_up_n: f64,
    /// Ground on the pad, N.
    pub platform_down_n: f64,
    /// Mean pressure of the pad on the ground, Pa.
    pub pressure_pa: f64,
    /// Where the platform-down reading comes from (`rigid`, or `soil` with soil patches).
    pub ground_source: &'static str,
    /// Axial force of the link between the shoe's two pins, N (positive in tension).
    pub link_tension_n: f64,
    /// Part of the loop the pad is in.
    pub run: TrackRun,
    /// Bodies touching the platform (`wheel_L3`, `idler_L`, `roller_L2`), comma separated; empty
    /// when none.
    pub on_pad: String,
    /// The pad centre in hull coordinates (x forward, z up), m.
    pub hull_x_m: f64,
    /// See `hull_x_m`.
    pub hull_z_m: f64,
}

/// One road wheel standing on one shoe: the normal force of the wheel's treads on the shoe's wheel
/// path, and where the wheel stands on it.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct WheelOnShoe {
    /// Station label (`L3`).
    pub station: String,
    /// Shoe number along the loop, 1-based.
    pub shoe: u32,
    /// Normal force of the wheel on the shoe, N.
    pub force_n: f64,
    /// Wheel centre ahead of the shoe centre along the track, m (0: centred).
    pub offset_m: f64,
}

/// The instrumented shoe of a built simulation, and where its platform-down reading comes from.
pub(crate) struct PadChoice {
    /// Index into the simulation's tracks.
    pub(crate) track: usize,
    /// 0-based shoe index.
    pub(crate) shoe: usize,
    pub(crate) source: Box<dyn PadGroundSource>,
}

impl PadChoice {
    /// The pad's body name (`shoe_L12`).
    pub(crate) fn body_name(&self, side: &TrackSide) -> String {
        format!("shoe_{}{}", side_letter(side.side), self.shoe + 1)
    }
}

/// What a pad reading needs besides the world and the loop.
pub(crate) struct PadContext<'a> {
    pub(crate) hull: RigidBodyHandle,
    pub(crate) time_s: f64,
    /// Distance driven since the drive-over started (0 before), m.
    pub(crate) distance_m: f64,
    /// The soil's vertical force on the pad's shoe in the last step, N.
    pub(crate) soil_contact_n: f64,
    /// The soil's force and moment on each shoe of the pad's side (empty off soil), for the
    /// chain's force balance ([`sensors::chain_forces`]).
    pub(crate) soil_wrenches: Vec<([f64; 3], [f64; 3])>,
    /// The vehicle's body names, by handle.
    pub(crate) body_name: &'a dyn Fn(RigidBodyHandle) -> Option<&'a str>,
}

fn arr(v: Vector) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// The instrumented pad's reading from the last step.
pub(crate) fn read(
    world: &PhysicsWorld,
    side: &TrackSide,
    p: &PadChoice,
    cx: &PadContext<'_>,
) -> PadReading {
    let dt = world.integration_parameters.dt;
    let link = &side.links[p.shoe];
    let pose = *world.bodies[link.shoe].position();
    let ez = pose.rotation * Vector::Z;
    let ex = pose.rotation * Vector::X;
    let (up, on_pad) = platform_up(world, side, p.shoe, cx);

    // Platform down.
    let rigid = sensors::ground_force(world, link.ground_face, side.ground, dt);
    let t = &side.track;
    let face = pose.transform_point(Vector::new(
        0.0,
        0.0,
        0.5 * t.pad_thickness_m - t.thickness_m(),
    ));
    let down = p.source.platform_down(&PadFootprint {
        centre_m: arr(face),
        outward: arr(-ez),
        along: arr(ex),
        length_m: t.pad_length_m,
        width_m: t.width_m,
        rigid_contact_n: rigid,
        soil_contact_n: cx.soil_contact_n,
    });

    // Link tension: the mean of the two pin forces on the shoe along its pin line.
    let ChainForces { force_n, dirs, .. } =
        sensors::chain_forces(world, cx.hull, side, dt, &cx.soil_wrenches);
    let nb = side.chain.len();
    let j = 2 * p.shoe;
    let (rear, front) = (force_n[(j + nb - 1) % nb], force_n[j]);
    let u = dirs[j];
    let link_tension = -0.5 * ((rear[0] + front[0]) * u[0] + (rear[1] + front[1]) * u[1]);

    let hull = &world.bodies[cx.hull];
    let c = hull.position().inverse().transform_point(pose.translation);
    PadReading {
        time_s: cx.time_s,
        distance_m: cx.distance_m,
        side: side.side.name(),
        shoe: p.shoe as u32 + 1,
        body: p.body_name(side),
        platform_up_n: up,
        platform_down_n: down.force_n,
        pressure_pa: down.pressure_pa,
        ground_source: p.source.name(),
        link_tension_n: link_tension,
        run: track_run(world, cx.hull, side, p.shoe),
        on_pad: on_pad.join(","),
        hull_x_m: c.x,
        hull_z_m: c.z,
    }
}

/// Platform up: the contacts on shoe `k`'s steel pad from anything but the ground, along the pad's
/// normal, and the names of the bodies pressing on it.
fn platform_up<'a>(
    world: &PhysicsWorld,
    side: &TrackSide,
    k: usize,
    cx: &PadContext<'a>,
) -> (f64, Vec<&'a str>) {
    let dt = world.integration_parameters.dt;
    let link = &side.links[k];
    let ez = world.bodies[link.shoe].position().rotation * Vector::Z;
    let steel = link.shoe_colliders[0];
    let mut up = 0.0;
    let mut on_pad: Vec<&str> = Vec::new();
    for pair in world.narrow_phase.contact_pairs_with(steel) {
        let other = if pair.collider1 == steel {
            pair.collider2
        } else {
            pair.collider1
        };
        if other == side.ground {
            continue;
        }
        let sign = if pair.collider2 == steel { 1.0 } else { -1.0 };
        let mut f = Vector::ZERO;
        for man in pair.solver_manifolds() {
            let n = man.data.normal;
            for sc in &man.data.solver_contacts {
                let idx = sc.contact_indices()[0] as usize;
                if let Some(pt) = man.points.get(idx) {
                    f += n * (sign * pt.data.impulse / dt);
                }
            }
        }
        let fn_ = -f.dot(ez);
        if fn_ > 0.0 {
            up += fn_;
            if let Some(name) = world.colliders[other]
                .parent()
                .and_then(|b| (cx.body_name)(b))
                && !on_pad.contains(&name)
            {
                on_pad.push(name);
            }
        }
    }
    (up, on_pad)
}

/// Every road wheel of `stations` on the loop's side: its normal force on every shoe it stands on,
/// from the last step.
pub(crate) fn wheels_on_shoes(
    world: &PhysicsWorld,
    side: &TrackSide,
    stations: &[RoadStation],
) -> Vec<WheelOnShoe> {
    let dt = world.integration_parameters.dt;
    let mut out = Vec::new();
    for st in stations.iter().filter(|s| s.st.side == side.side) {
        let Some(wheel) = st
            .wheel_colliders
            .first()
            .and_then(|c| world.colliders[*c].parent())
        else {
            continue;
        };
        let wc = world.bodies[wheel].translation();
        for (k, link) in side.links.iter().enumerate() {
            let steel = link.shoe_colliders[0];
            let pose = *world.bodies[link.shoe].position();
            let ez = pose.rotation * Vector::Z;
            let fn_: f64 = st
                .wheel_colliders
                .iter()
                .filter_map(|c| world.narrow_phase.contact_pair(steel, *c))
                .map(|pair| pressing_force_n(pair, steel, ez, dt))
                .sum();
            if fn_ > 0.0 {
                let ex = pose.rotation * Vector::X;
                out.push(WheelOnShoe {
                    station: st.label.clone(),
                    shoe: k as u32 + 1,
                    force_n: fn_,
                    offset_m: (wc - pose.translation).dot(ex),
                });
            }
        }
    }
    out
}

/// Which part of its loop shoe `k` (0-based) is in now.
pub(crate) fn track_run(
    world: &PhysicsWorld,
    hull: RigidBodyHandle,
    side: &TrackSide,
    k: usize,
) -> TrackRun {
    let hull = &world.bodies[hull];
    let inv = hull.position().inverse();
    let t = &side.track;
    let nb = side.chain.len();
    let rear_pin = &side.pins[(2 * k + nb - 1) % nb];
    let front_pin = &side.pins[2 * k];
    let pr = inv.transform_point(
        world.bodies[rear_pin.body2]
            .position()
            .transform_point(rear_pin.anchor2),
    );
    let pf = inv.transform_point(
        world.bodies[front_pin.body1]
            .position()
            .transform_point(front_pin.anchor1),
    );
    let tol = 0.005 + 0.02 * t.pitch_m;
    let on_circle = |centre: Vector, r: f64| {
        let d = |p: Vector| ((p.x - centre.x).hypot(p.z - centre.z) - r).abs();
        d(pr) < tol && d(pf) < tol
    };
    let sp = inv.transform_point(world.bodies[side.sprocket.body].translation());
    if on_circle(sp, t.sprocket.pitch_radius_m) {
        return TrackRun::Sprocket;
    }
    let id = inv.transform_point(world.bodies[side.idler.body].translation());
    let r_idler = (t.idler.radius_m + 0.5 * t.pad_thickness_m).hypot(0.5 * t.shoe_pin_spacing_m);
    if on_circle(id, r_idler) {
        return TrackRun::Idler;
    }
    let shoe = &world.bodies[side.links[k].shoe];
    let inside = hull.rotation().inverse() * (*shoe.rotation() * Vector::Z);
    if inside.z > 0.5 {
        TrackRun::Bottom
    } else if inside.z < -0.5 {
        TrackRun::Top
    } else if 0.5 * (pr.x + pf.x) > 0.0 {
        TrackRun::Front
    } else {
        TrackRun::Rear
    }
}
