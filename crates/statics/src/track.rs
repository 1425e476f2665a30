//! The vehicle's statics on its double-pin track: system (6) with the track's weight and the strand
//! tensions as forces on the road wheels, the sprocket, the idler and the return rollers.
//!
//! The loop is a heavy inextensible string on frictionless supports (each road wheel, roller and
//! the idler; the braked sprocket may hold two tensions): its pin line is wrapped round the side's
//! circles as [`tracksim_scene::wrap`] lays it out, the ground run lies on the ground between the
//! end road wheels, and along every free stretch `T − w·z` is constant. The top run hangs between the
//! sprocket and the idler at its horizontal tension and rests on whichever rollers (or road wheels)
//! reach it. Derivation, checks and the comparison with the simulation: `docs/track-statics.md`.
//!
//! Reading order. `solve_impl` iterates the pose (`newton`, shared with the bare statics) and the
//! loops' closure (`SideSetup::closure`, `next_extensions`) to a fixed point. Each evaluation of
//! the pose (`Problem::evaluate`) weighs the vehicle, asks each side for its loop's forces
//! (`SideSetup::state`: `Layout` → `SideLoop` → `SideLoop::balance` → `SideLoop::state`), puts
//! them on the running gear (`running_gear_on_vehicle`) and on the wheels
//! (`Problem::wheels_on_track`, `ground_push`), and sums the residuals (`Balance::residual`). A
//! side's forces for one tension state are `SideLoop::forces`: the strands, the wrapped chain, the
//! ground run, the top run on its supports (`hang`), and the strands at the idler and sprocket.

use std::f64::consts::{FRAC_PI_2, TAU};

use nalgebra::{Vector2, Vector3};
use serde::Serialize;
use tracksim_scene::wrap::{self, Circle, Part};
use tracksim_scene::{Side, Station, TensionerKind, Track, Vehicle};
use tracksim_suspension::STANDARD_GRAVITY_MPS2 as G;

use crate::equilibrium::{PoseResidual, check_station, newton, pose_of};
use crate::pose::HullPose;
use crate::{Equilibrium, Residual, StaticsError, StationLoad, station_load};

/// The tensions of one side's two strands where they leave the sprocket, N.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct StrandTensions {
    /// The strand to the top run (and, round the free idler, on down to the ground run).
    pub top_n: f64,
    /// The strand from the sprocket down to the ground run.
    pub bottom_n: f64,
}

/// Strand tensions of both sides.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PerSideStrandTensions {
    /// Left side.
    pub left: StrandTensions,
    /// Right side.
    pub right: StrandTensions,
}

/// Where a side's tensions come from (serialised `"idler_balance"`, `"given"`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TensionSource {
    /// One tension (`T − w·z` constant round the loop), from the idler's balance on its tensioner.
    #[serde(rename = "idler_balance")]
    Tensioner,
    /// Given at the sprocket ([`solve_with_track_tensions`]); the idler's balance is then only
    /// reported.
    Given,
}

/// A part the track pushes on (serialised `{"kind": "road_wheel", "index": 3}`, `{"kind":
/// "sprocket"}`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind", content = "index")]
pub enum TrackPart {
    /// Road wheel of the station with this index (1 at the front).
    RoadWheel(usize),
    /// Return roller, 1-based in the scene's order.
    Roller(usize),
    /// The sprocket.
    Sprocket,
    /// The idler.
    Idler,
}

/// The force of the track on one part (serialised with the part's `kind` and `index` flattened in).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PartForce {
    /// Which part.
    #[serde(flatten)]
    pub part: TrackPart,
    /// Hull (x, z) components, N.
    pub force_n: [f64; 2],
    /// World vertical component (positive up), N.
    pub vertical_n: f64,
}

/// One station on the track.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TrackStationLoad {
    /// Side (serialised `"left"`, `"right"`).
    #[serde(serialize_with = "side_name")]
    pub side: Side,
    /// 1 at the front.
    pub index: usize,
    /// The wheel's vertical load on the track: the world-vertical sum of its contact forces on the
    /// shoes (what the simulation's `load_n` reads), N.
    pub load_with_track_n: f64,
    /// Of it, the push through the shoe under the wheel onto the ground, N.
    pub ground_push_n: f64,
    /// The strands' force on the wheel (wrap on an end wheel, a top run resting on it), hull (x, z),
    /// N.
    pub strand_force_n: [f64; 2],
    /// The whole force of the track on the wheel, hull (x, z), N.
    pub track_force_n: [f64; 2],
}

/// One side's track at rest.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TrackSideStatics {
    /// Side (serialised `"left"`, `"right"`).
    #[serde(serialize_with = "side_name")]
    pub side: Side,
    /// Whether the tensions were solved (tensioner) or given.
    pub tension_source: TensionSource,
    /// Tension of the top strand where it leaves the sprocket, N.
    pub top_strand_tension_n: f64,
    /// Tension of the bottom strand where it leaves the sprocket, N.
    pub bottom_strand_tension_n: f64,
    /// Tension of the two strands where they leave the idler: top run, then the strand to the
    /// ground, N.
    pub idler_strand_tension_n: [f64; 2],
    /// Their tangents there (sag included), away from the idler, hull (x, z): the strands pull the
    /// idler with `T·u`; the rest of the track's force on it is the wrapped chain's weight.
    pub idler_strand_dir: [[f64; 2]; 2],
    /// Horizontal tension of the top run, N.
    pub top_run_horizontal_tension_n: f64,
    /// Ground-run tension at its two ends (the end wheel of the top strand's side, then the
    /// sprocket's), N; they differ only by what the ground's friction holds.
    pub ground_run_tension_n: [f64; 2],
    /// Tensioner slide direction (outwards), hull (x, z).
    pub tensioner_dir: [f64; 2],
    /// Tensioner extension from the nominal idler position that closes the loop, m.
    pub tensioner_extension_m: f64,
    /// The sprung tensioner's force at that extension, `preload − k·x`, N (`None`: fixed).
    pub tensioner_force_n: Option<f64>,
    /// The force along the slide that holds the idler against the strands and its weight, N
    /// (equal to `tensioner_force_n` when the tension comes from the tensioner).
    pub idler_balance_force_n: f64,
    /// Force of the track on each road wheel of the side (strands and ground push), from the front.
    pub road_wheels: Vec<PartForce>,
    /// Force of the track on each return roller.
    pub rollers: Vec<PartForce>,
    /// Force of the track on the sprocket.
    pub sprocket: PartForce,
    /// Couple of the track on the sprocket about hull +y, N·m (held by its brake).
    pub sprocket_torque_nm: f64,
    /// Force of the track on the idler.
    pub idler: PartForce,
    /// Length of the ground run (between the end road wheels' bottoms), m.
    pub ground_run_length_m: f64,
    /// Weight of the ground run, carried by the ground directly, N.
    pub ground_run_weight_n: f64,
    /// Weight of the rest of the loop, carried by the wheels, rollers, sprocket and idler, N.
    pub supported_weight_n: f64,
    /// Length of the string model's pin line, m.
    pub path_length_m: f64,
    /// Stations (1-based) whose wheel the top run rests on.
    pub top_run_on_wheels: Vec<usize>,
    /// Rollers (1-based) the top run rests on.
    pub top_run_on_rollers: Vec<usize>,
    /// Net horizontal force of the track on the vehicle (along the ground), N: zero with one
    /// tension; with given unequal ones what the vehicle would need from elsewhere.
    pub unbalanced_horizontal_n: f64,
}

/// A side as `"left"` or `"right"` (the scene's `Side` has no serde).
fn side_name<S: serde::Serializer>(side: &Side, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(side.name())
}

/// The vehicle at rest on its tracks (not `Serialize`: the bare statics' `Equilibrium` in it is
/// not; its other fields are).
#[derive(Clone, Debug, PartialEq)]
pub struct TrackEquilibrium {
    /// Pose, arm angles and per-station loads (`load_n` = `load_with_track_n`; contact points on
    /// the ground under the track). `weight_n` is the whole weight with both loops and their
    /// running gear; `cg_world_m` that of the vehicle without the loops.
    pub equilibrium: Equilibrium,
    /// Per station, in the vehicle's order.
    pub stations: Vec<TrackStationLoad>,
    /// Left, then right.
    pub sides: Vec<TrackSideStatics>,
    /// Weight of the two loops, N.
    pub track_weight_n: f64,
    /// Outer iterations of the pose and the loop's closure.
    pub closure_iterations: usize,
}

/// The analytic answer of the model a run simulates: the equilibrium on the track
/// ([`solve_with_track`], whose `load_n` is the `load_with_track_n` of `statics --json`) when the
/// vehicle runs on it, else on its road wheels ([`crate::solve`]). What the settle JSON, the
/// recording's `statics_load_n` and the report compare the simulated loads with.
pub fn solve_model(vehicle: &Vehicle, track: Option<&Track>) -> Result<Equilibrium, StaticsError> {
    match track {
        Some(t) => solve_with_track(vehicle, t).map(|t| t.equilibrium),
        None => crate::solve(vehicle),
    }
}

/// The vehicle's equilibrium on its tracks, each side's tension from its idler's balance on the
/// tensioner. A fixed tensioner does not set the tension: use [`solve_with_track_tensions`].
pub fn solve_with_track(
    vehicle: &Vehicle,
    track: &Track,
) -> Result<TrackEquilibrium, StaticsError> {
    solve_impl(vehicle, track, None)
}

/// The vehicle's equilibrium on its tracks with the strand tensions at the sprockets given (a
/// braked sprocket can hold two); the idler's balance is reported, not imposed.
pub fn solve_with_track_tensions(
    vehicle: &Vehicle,
    track: &Track,
    tensions: PerSideStrandTensions,
) -> Result<TrackEquilibrium, StaticsError> {
    solve_impl(vehicle, track, Some(tensions))
}

/// The centre of a circle, hull (x, z).
fn centre(c: &Circle) -> Vector2<f64> {
    Vector2::new(c.x, c.z)
}

/// The point of circle `c` at `angle` (from hull +x towards +z).
fn on_circle(c: &Circle, angle: f64) -> Vector2<f64> {
    Vector2::new(c.x + c.r * angle.cos(), c.z + c.r * angle.sin())
}

/// The outer tangent from circle `a` to circle `b` of a belt that keeps both on its left: the two
/// tangent points and the angle of the run (both points lie at `angle − π/2` on their circles).
fn tangent(a: &Circle, b: &Circle) -> (Vector2<f64>, Vector2<f64>, f64) {
    let d = centre(b) - centre(a);
    let dl = d.norm();
    let phi = d.y.atan2(d.x) + ((a.r - b.r) / dl).asin();
    let at = phi - FRAC_PI_2;
    (on_circle(a, at), on_circle(b, at), phi)
}

/// The loop's tension state: `T = C + w·z_world` along each stretch.
#[derive(Clone, Copy, Debug)]
struct Constants {
    /// The stretch from the sprocket's top departure over the idler down to the ground.
    top: f64,
    /// The stretch from the sprocket's bottom departure down to the ground.
    bottom: f64,
}

impl Constants {
    /// One tension round the loop.
    fn one(c: f64) -> Constants {
        Constants { top: c, bottom: c }
    }
}

/// A side's loop at a pose: what the vehicle's balance needs from it.
struct SideState {
    /// Strand force on each road wheel of the side (hull x, z), N.
    wheel: Vec<Vector2<f64>>,
    /// Force on each return roller (hull x, z), N.
    roller: Vec<Vector2<f64>>,
    /// Force on the sprocket (hull x, z), N.
    sprocket: Vector2<f64>,
    /// Couple on the sprocket about hull +y, N·m.
    sprocket_torque: f64,
    /// Force on the idler (hull x, z), N.
    idler: Vector2<f64>,
    /// The idler's centre at the tensioner's extension (hull x, z), m.
    idler_centre: Vector2<f64>,
    report: TrackSideStatics,
}

/// One side, fixed through the solve.
struct SideSetup<'a> {
    track: &'a Track,
    side: Side,
    /// Hull y of the track's centre line.
    y: f64,
    /// The side's stations, from the front (wheel radii as in the scene).
    stations: Vec<Station>,
    /// Their indices in the vehicle.
    index: Vec<usize>,
}

/// The top run's forces: on its end at `a`, at `b`, on each support it rests on (candidate index,
/// force), and its arc length.
struct Hang {
    force_a: Vector2<f64>,
    force_b: Vector2<f64>,
    supports: Vec<(usize, Vector2<f64>)>,
    length: f64,
}

/// The hanging top run between ends `a` and `b` (plane coordinates: x along the ground, z up) at
/// horizontal tension `h`, weight `wt` per horizontal length, over point supports `cands`: the
/// least concave majorant of the supports above the free parabola.
fn hang(a: Vector2<f64>, b: Vector2<f64>, cands: &[Vector2<f64>], h: f64, wt: f64) -> Hang {
    let d = if b.x >= a.x { 1.0 } else { -1.0 };
    let l = (b.x - a.x) * d;
    let k = if h > 0.0 { wt / (2.0 * h) } else { 0.0 };
    let p = |t: f64| a.y + (b.y - a.y) * t / l - k * t * (l - t);
    let dp = |t: f64| (b.y - a.y) / l - k * (l - 2.0 * t);
    // The supports above the free parabola, by their distance t along the span and height u above it.
    let mut pts: Vec<(f64, f64, Option<usize>)> = cands
        .iter()
        .enumerate()
        .map(|(i, c)| ((c.x - a.x) * d, c.y, i))
        .filter(|(t, _, _)| *t > 1e-9 && *t < l - 1e-9)
        .map(|(t, z, i)| (t, z - p(t), Some(i)))
        .filter(|(_, u, _)| *u > 0.0)
        .collect();
    pts.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut hull: Vec<(f64, f64, Option<usize>)> = vec![(0.0, 0.0, None)];
    for q in pts.into_iter().chain([(l, 0.0, None)]) {
        while hull.len() >= 2 {
            let (t1, u1, _) = hull[hull.len() - 2];
            let (t2, u2, _) = hull[hull.len() - 1];
            if (u2 - u1) * (q.0 - t1) <= (q.1 - u1) * (t2 - t1) {
                hull.pop();
            } else {
                break;
            }
        }
        hull.push(q);
    }
    // Slope of the chain on piece j (from hull point j to j + 1) at t: p′ + the piece's u′.
    let du: Vec<f64> = hull
        .windows(2)
        .map(|w| (w[1].1 - w[0].1) / (w[1].0 - w[0].0))
        .collect();
    let slope = |j: usize, t: f64| dp(t) + du[j];
    let mut length = 0.0;
    for (j, w) in hull.windows(2).enumerate() {
        let (s0, s1) = (slope(j, w[0].0), slope(j, w[1].0));
        let f = |s: f64| 0.5 * (s * (1.0 + s * s).sqrt() + s.asinh());
        length += if (s1 - s0).abs() > 1e-12 {
            (f(s1) - f(s0)) * (w[1].0 - w[0].0) / (s1 - s0)
        } else {
            (1.0 + s0 * s0).sqrt() * (w[1].0 - w[0].0)
        };
    }
    let last = hull.len() - 2;
    let supports = (1..hull.len() - 1)
        .map(|j| {
            let t = hull[j].0;
            (
                hull[j].2.expect("an inner hull point is a support"),
                Vector2::new(0.0, h * (slope(j, t) - slope(j - 1, t))),
            )
        })
        .collect();
    Hang {
        force_a: Vector2::new(h * d, h * slope(0, 0.0)),
        force_b: Vector2::new(-h * d, -h * slope(last, l)),
        supports,
        length,
    }
}

/// The order in which a side's loop touches its circles, checked against the layout the string
/// model supports: road wheels at the bottom, one end, rollers only, the other end.
struct Layout {
    /// The side's circles as `wrap::circles` lists them (the forces are kept in this order).
    circles: Vec<Circle>,
    /// The end road wheel the loop climbs from to `tops[0]`.
    lead: Circle,
    /// The top run's supports in the loop's order: an end (sprocket or idler), the rollers, the
    /// other end.
    tops: Vec<Circle>,
    /// The end road wheel the loop comes down to from the last of `tops`.
    trail: Circle,
    /// Whether `tops[0]` is the sprocket (else it is the idler).
    sprocket_first: bool,
    /// Length of the belt round the circles with straight runs, m.
    belt_length_m: f64,
}

impl Layout {
    /// The layout of the side's circles with the road wheels at `betas` and the idler `ext` out.
    fn new(setup: &SideSetup, betas: &[f64], ext: f64) -> Result<Layout, StaticsError> {
        let circles = wrap::circles(setup.track, &setup.stations, betas, ext);
        let name = setup.side.name();
        let belt = wrap::Belt::around(&circles).map_err(|e| {
            StaticsError::NoEquilibrium(format!("the {name} track cannot be wrapped: {e}"))
        })?;
        let cyc: Vec<Circle> = belt.wrapped.iter().map(|(c, _)| *c).collect();
        let n = cyc.len();
        let road = |c: &Circle| matches!(c.part, Part::RoadWheel(_));
        let unsupported = || {
            StaticsError::NoEquilibrium(format!(
                "the {name} track's layout is not supported: the statics with the track need the loop to run from the road wheels over one end (sprocket or idler), the top run (rollers only) and the other end back to the road wheels"
            ))
        };
        let k0 = (0..n)
            .find(|&k| road(&cyc[k]) && !road(&cyc[(k + 1) % n]))
            .ok_or_else(unsupported)?;
        let tops: Vec<Circle> = (1..n)
            .map(|i| cyc[(k0 + i) % n])
            .take_while(|c| !road(c))
            .collect();
        let m = tops.len();
        if m < 2 || cyc.iter().filter(|c| !road(c)).count() != m {
            return Err(unsupported());
        }
        let sprocket_first = match (tops[0].part, tops[m - 1].part) {
            (Part::Sprocket, Part::Idler) => true,
            (Part::Idler, Part::Sprocket) => false,
            _ => return Err(unsupported()),
        };
        if tops[1..m - 1]
            .iter()
            .any(|c| !matches!(c.part, Part::Roller(_)))
        {
            return Err(unsupported());
        }
        Ok(Layout {
            lead: cyc[k0],
            trail: cyc[(k0 + m + 1) % n],
            circles,
            tops,
            sprocket_first,
            belt_length_m: belt.length_m,
        })
    }

    /// Where `part` is in `circles`.
    fn index(&self, part: Part) -> usize {
        self.circles.iter().position(|c| c.part == part).unwrap()
    }

    /// The top run's first end support (`s1`).
    fn first_end(&self) -> Circle {
        self.tops[0]
    }

    /// The top run's last end support (`sm`).
    fn last_end(&self) -> Circle {
        self.tops[self.tops.len() - 1]
    }
}

/// A side's hull x–z plane at a pose: world up projected into it, the ground's direction, and the
/// weight's direction (per newton of weight).
struct Plane {
    pose: HullPose,
    /// Hull y of the plane.
    y: f64,
    /// Length of world up's projection into the plane (1 on a level hull).
    gin: f64,
    /// World up in the plane, unit.
    up: Vector2<f64>,
    /// Along the ground in the plane, unit.
    along: Vector2<f64>,
    /// The weight of one newton, in the plane.
    weight_dir: Vector2<f64>,
}

impl Plane {
    fn new(pose: &HullPose, y: f64) -> Plane {
        let up3 = pose.rotation().transpose() * Vector3::z();
        let gin = up3.x.hypot(up3.z);
        let up = Vector2::new(up3.x / gin, up3.z / gin);
        Plane {
            pose: *pose,
            y,
            gin,
            up,
            along: Vector2::new(up.y, -up.x),
            weight_dir: Vector2::new(-up3.x, -up3.z),
        }
    }

    /// World height of a point (hull x, z) of the plane.
    fn z_world(&self, p: Vector2<f64>) -> f64 {
        self.pose.to_world(&Vector3::new(p.x, self.y, p.y)).z
    }

    /// A point (hull x, z) in ground coordinates (along, up).
    fn ground_coords(&self, p: Vector2<f64>) -> Vector2<f64> {
        Vector2::new(p.dot(&self.along), p.dot(&self.up))
    }

    /// A vector in ground coordinates (along, up) back in hull (x, z).
    fn hull_vector(&self, f: Vector2<f64>) -> Vector2<f64> {
        self.along * f.x + self.up * f.y
    }

    /// The world-vertical component of a force (hull x, z).
    fn vertical(&self, f: Vector2<f64>) -> f64 {
        -f.dot(&self.weight_dir)
    }
}

/// A straight strand between two circles: from `p` on `from` to `q` on `to`, unit `u` from `p`
/// to `q`.
struct Strand {
    from: Part,
    to: Part,
    p: Vector2<f64>,
    q: Vector2<f64>,
    u: Vector2<f64>,
    length: f64,
}

impl Strand {
    /// The strand along the tangent from `a` to `b`, and the angle of the run.
    fn between(a: &Circle, b: &Circle) -> (Strand, f64) {
        let (p, q, phi) = tangent(a, b);
        let length = (q - p).norm();
        let strand = Strand {
            from: a.part,
            to: b.part,
            p,
            q,
            u: (q - p) * (1.0 / length),
            length,
        };
        (strand, phi)
    }
}

/// The chain wrapped on `circle` from angle `start` through `sweep`.
#[derive(Clone, Copy)]
struct Arc {
    circle: Circle,
    start: f64,
    sweep: f64,
}

/// The forces of the track on a side's circles (in `Layout::circles`' order), and the couple of
/// those on the sprocket about its axle.
struct OnParts {
    on: Vec<Vector2<f64>>,
    sprocket_torque: f64,
}

impl OnParts {
    /// Add force `f` acting at `at` (hull x, z) on `part`.
    fn push(&mut self, layout: &Layout, part: Part, f: Vector2<f64>, at: Vector2<f64>) {
        let i = layout.index(part);
        self.on[i] += f;
        if part == Part::Sprocket {
            let sp = layout.circles[layout.index(Part::Sprocket)];
            self.sprocket_torque += f.perp(&(at - centre(&sp)));
        }
    }
}

/// The track's forces on a side for one tension state and weight per length.
struct LoopForces {
    parts: OnParts,
    /// Length of the modelled pin line, m.
    length: f64,
    /// Horizontal tension of the top run, N.
    h: f64,
    /// The supports the top run rests on.
    top_on: Vec<Part>,
    /// Tension and direction (away from it) of the idler's strands: top run, then to the ground.
    idler_t: [f64; 2],
    idler_u: [Vector2<f64>; 2],
    /// Ground-run tension under `lead`, then under `trail`.
    ground_t: [f64; 2],
    /// Tension of the sprocket's strands: top, then bottom.
    sprocket_t: [f64; 2],
}

/// A side's loop at a pose with its arm angles and tensioner extension: the geometry, fixed while
/// the tension and the weight per length are solved.
struct SideLoop<'a> {
    setup: &'a SideSetup<'a>,
    layout: Layout,
    plane: Plane,
    /// The strand from `lead` up to the first end, and from the last end down to `trail`.
    strands: [Strand; 2],
    /// The chain wrapped on `lead`, the first end, the last end and `trail`.
    arcs: [Arc; 4],
    arc_length: f64,
    /// Where the top run leaves the first end and reaches the last (hull x, z).
    top_ends: [Vector2<f64>; 2],
    /// Top-run supports in ground coordinates, and their parts.
    supports: Vec<Vector2<f64>>,
    support_parts: Vec<Part>,
    /// The ground run's ends under `lead` and `trail` (hull x, z).
    ground_ends: [Vector2<f64>; 2],
    ground_length: f64,
    /// Along the ground run from `lead` to `trail`.
    u_ground: Vector2<f64>,
    /// Weight of the whole loop, N.
    loop_weight: f64,
}

impl<'a> SideLoop<'a> {
    /// The strands, wraps, top-run ends and supports, and ground run of the layout at `pose`.
    fn new(setup: &'a SideSetup<'a>, layout: Layout, pose: &HullPose) -> SideLoop<'a> {
        let t = setup.track;
        let plane = Plane::new(pose, setup.y);
        let (lead, trail) = (layout.lead, layout.trail);
        let (s1, sm) = (layout.first_end(), layout.last_end());
        let m = layout.tops.len();
        let (lead_strand, lphi) = Strand::between(&lead, &s1);
        let (trail_strand, tphi) = Strand::between(&sm, &trail);
        let (a, _, a_phi) = tangent(&s1, &layout.tops[1]);
        let (_, b, b_phi) = tangent(&layout.tops[m - 2], &sm);
        let bottom = (-plane.up.y).atan2(-plane.up.x);
        let g_lead = on_circle(&lead, bottom);
        let g_trail = on_circle(&trail, bottom);
        let ground_length = (g_lead - g_trail).norm();
        let u_ground = (g_trail - g_lead) * (1.0 / ground_length.max(1e-300));
        let sweep = |from: f64, to: f64| (to - from).rem_euclid(TAU);
        let arc = |circle: Circle, start: f64, end: f64| Arc {
            circle,
            start,
            sweep: sweep(start, end),
        };
        let arcs = [
            arc(lead, bottom, lphi - FRAC_PI_2),
            arc(s1, lphi - FRAC_PI_2, a_phi - FRAC_PI_2),
            arc(sm, b_phi - FRAC_PI_2, tphi - FRAC_PI_2),
            arc(trail, tphi - FRAC_PI_2, bottom),
        ];
        let arc_length: f64 = arcs.iter().map(|a| a.circle.r * a.sweep).sum();
        // Top-run supports: every roller's top and every road wheel's (a shoe lying on it).
        let mut supports = Vec::new();
        let mut support_parts = Vec::new();
        for c in &layout.circles {
            let r = match c.part {
                Part::Roller(_) => c.r,
                Part::RoadWheel(_) => c.r.hypot(0.5 * t.shoe_pin_spacing_m),
                _ => continue,
            };
            supports.push(plane.ground_coords(centre(c) + plane.up * r));
            support_parts.push(c.part);
        }
        SideLoop {
            setup,
            layout,
            plane,
            strands: [lead_strand, trail_strand],
            arcs,
            arc_length,
            top_ends: [a, b],
            supports,
            support_parts,
            ground_ends: [g_lead, g_trail],
            ground_length,
            u_ground,
            loop_weight: t.shoes_per_side as f64 * t.link_mass_kg() * G,
        }
    }

    /// The track's forces on every part for stretch constants `c` and weight per length `w`.
    fn forces(&self, c: Constants, w: f64) -> LoopForces {
        let mut parts = OnParts {
            on: vec![Vector2::zeros(); self.layout.circles.len()],
            sprocket_torque: 0.0,
        };
        // The lead strand is the sprocket's bottom strand when the sprocket comes first, else it
        // runs round the idler from the top run.
        let (c_lead, c_trail) = if self.layout.sprocket_first {
            (c.bottom, c.top)
        } else {
            (c.top, c.bottom)
        };
        let ends = self.strand_forces([c_lead, c_trail], w, &mut parts);
        self.wrap_weights(w, &mut parts);
        let ground_t = self.ground_run(c_lead, c_trail, w, &mut parts);
        let (h, hg) = self.top_run(c.top, w);
        let top_on = self.top_run_forces(&hg, &mut parts);
        let (idler_t, idler_u, sprocket_t) = self.end_strands(&hg, ends);
        LoopForces {
            parts,
            length: self.ground_length
                + self.strands[0].length
                + self.strands[1].length
                + self.arc_length
                + hg.length,
            h,
            top_on,
            idler_t,
            idler_u,
            ground_t,
            sprocket_t,
        }
    }

    /// The two strands: tension at their mid-height along the run, half their weight at each end
    /// (a shallow parabola's pull at its ends). Returns the pull of each on its upper end (the
    /// first end for the lead strand, the last end for the trail strand).
    fn strand_forces(&self, consts: [f64; 2], w: f64, parts: &mut OnParts) -> [Vector2<f64>; 2] {
        let mut ends = [Vector2::zeros(); 2];
        for (k, (s, cst)) in self.strands.iter().zip(consts).enumerate() {
            let ts = cst + w * self.plane.z_world((s.p + s.q) * 0.5);
            let half = self.plane.weight_dir * (0.5 * w * s.length);
            let (at_p, at_q) = (s.u * ts + half, s.u * -ts + half);
            parts.push(&self.layout, s.from, at_p, s.p);
            parts.push(&self.layout, s.to, at_q, s.q);
            ends[k] = if k == 0 { at_q } else { at_p };
        }
        ends
    }

    /// The weight of the chain wrapped on each circle, at the arc's centroid (for the sprocket's
    /// couple).
    fn wrap_weights(&self, w: f64, parts: &mut OnParts) {
        for Arc {
            circle,
            start,
            sweep,
        } in self.arcs
        {
            let f = self.plane.weight_dir * (w * circle.r * sweep);
            let mid = start + 0.5 * sweep;
            let k = if sweep > 1e-12 {
                (0.5 * sweep).sin() / (0.5 * sweep)
            } else {
                1.0
            };
            let at = centre(&circle) + Vector2::new(mid.cos(), mid.sin()) * (circle.r * k);
            parts.push(&self.layout, circle.part, f, at);
        }
    }

    /// The ground run's pull on the end wheels, towards each other; returns its tension at its
    /// ends (under `lead`, under `trail`).
    fn ground_run(&self, c_lead: f64, c_trail: f64, w: f64, parts: &mut OnParts) -> [f64; 2] {
        let [g_lead, g_trail] = self.ground_ends;
        let zg = self.plane.z_world(g_lead);
        let ground_t = [c_lead + w * zg, c_trail + w * self.plane.z_world(g_trail)];
        let (lead, trail) = (self.layout.lead.part, self.layout.trail.part);
        parts.push(&self.layout, lead, self.u_ground * ground_t[0], g_lead);
        parts.push(&self.layout, trail, self.u_ground * -ground_t[1], g_trail);
        ground_t
    }

    /// The top run hanging between its ends: its horizontal tension `H` from the tension at the
    /// sprocket's end (`C_top + w·z` there, `H = T/√(1 + z′²)`) and its weight per horizontal
    /// length so that the span carries its whole arc length, to a fixed point.
    fn top_run(&self, c_top: f64, w: f64) -> (f64, Hang) {
        let [a, b] = self.top_ends;
        let (pa, pb) = (self.plane.ground_coords(a), self.plane.ground_coords(b));
        let sprocket_first = self.layout.sprocket_first;
        let wt0 = w * self.plane.gin;
        let t_end = c_top + w * self.plane.z_world(if sprocket_first { a } else { b });
        let (mut h, mut wt) = (t_end, wt0);
        let mut hg = hang(pa, pb, &self.supports, h, wt);
        for _ in 0..50 {
            let s0 = if sprocket_first {
                hg.force_a.y / h.max(1e-300)
            } else {
                -hg.force_b.y / h.max(1e-300)
            };
            let h_new = t_end / (1.0 + s0 * s0).sqrt();
            let wt_new = wt0 * hg.length / (pb.x - pa.x).abs();
            let done = (h_new - h).abs() <= 1e-14 * h.abs().max(1.0)
                && (wt_new - wt).abs() <= 1e-14 * wt.abs().max(1.0);
            h = h_new;
            wt = wt_new;
            hg = hang(pa, pb, &self.supports, h, wt);
            if done {
                break;
            }
        }
        (h, hg)
    }

    /// The hanging top run's pull on its two ends and its push on the supports it rests on;
    /// returns those supports.
    fn top_run_forces(&self, hg: &Hang, parts: &mut OnParts) -> Vec<Part> {
        let [a, b] = self.top_ends;
        let (s1, sm) = (self.layout.first_end().part, self.layout.last_end().part);
        parts.push(&self.layout, s1, self.plane.hull_vector(hg.force_a), a);
        parts.push(&self.layout, sm, self.plane.hull_vector(hg.force_b), b);
        let mut top_on = Vec::new();
        for (i, f) in &hg.supports {
            let c = self.support_parts[*i];
            let cc = self.layout.circles[self.layout.index(c)];
            parts.push(&self.layout, c, self.plane.hull_vector(*f), centre(&cc));
            top_on.push(c);
        }
        top_on
    }

    /// The idler's two strands (tension, direction away from it: top run, then to the ground) and
    /// the sprocket's two tensions (top, bottom), from the top run's end forces and the strands'
    /// pull on their upper ends.
    fn end_strands(
        &self,
        hg: &Hang,
        ends: [Vector2<f64>; 2],
    ) -> ([f64; 2], [Vector2<f64>; 2], [f64; 2]) {
        let unit = |f: Vector2<f64>| {
            let t = f.norm();
            (t, f * (1.0 / t.max(1e-300)))
        };
        let (t_a, u_a) = unit(self.plane.hull_vector(hg.force_a));
        let (t_b, u_b) = unit(self.plane.hull_vector(hg.force_b));
        let (t_l, u_l) = unit(ends[0]);
        let (t_t, u_t) = unit(ends[1]);
        if self.layout.sprocket_first {
            ([t_b, t_t], [u_b, u_t], [t_a, t_l])
        } else {
            ([t_a, t_l], [u_a, u_l], [t_b, t_t])
        }
    }

    /// The idler's centre (hull x, z).
    fn idler_centre(&self) -> Vector2<f64> {
        centre(&self.layout.circles[self.layout.index(Part::Idler)])
    }

    /// The tensioner's slide direction (outwards, hull x, z).
    fn slide(&self) -> Vector2<f64> {
        let d = self.setup.track.tensioner.direction_rad;
        Vector2::new(d.cos(), d.sin())
    }

    /// The sprung tensioner's force at extension `ext`, `preload − k·x` (`None`: fixed).
    fn spring(&self, ext: f64) -> Option<f64> {
        match self.setup.track.tensioner.kind {
            TensionerKind::Spring {
                preload_n,
                stiffness_n_per_m,
            } => Some(preload_n - stiffness_n_per_m * ext),
            TensionerKind::Fixed => None,
        }
    }

    /// The slide's force that holds the idler: −(track force + the idler's weight) along the slide.
    fn idler_hold(&self, f: &LoopForces) -> f64 {
        let idler_weight = self.plane.weight_dir * (self.setup.track.idler.mass_kg * G);
        -(f.parts.on[self.layout.index(Part::Idler)] + idler_weight).dot(&self.slide())
    }

    /// The one stretch constant at which the idler's balance on its slide holds against the
    /// tensioner's force `target`, by a secant.
    fn tensioner_constant(&self, target: f64, w: f64) -> f64 {
        let eval = |c: f64| self.idler_hold(&self.forces(Constants::one(c), w)) - target;
        let mut c0 = 0.5 * target - w * self.plane.z_world(self.idler_centre());
        let mut c1 = c0 + 0.01 * c0.abs() + 1.0;
        let (mut g0, mut g1) = (eval(c0), eval(c1));
        for _ in 0..40 {
            if g1 == g0 || g1.abs() <= 1e-12 * target.abs().max(1.0) {
                break;
            }
            let c2 = c1 - g1 * (c1 - c0) / (g1 - g0);
            (c0, g0) = (c1, g1);
            c1 = c2;
            g1 = eval(c1);
        }
        c1
    }

    /// The constants that give tensions `g` at the sprocket's departure points (`T = C + w·z`
    /// there), before the correction for the strands' sag.
    fn given_constants(&self, g: StrandTensions, w: f64) -> Constants {
        let [a, b] = self.top_ends;
        let (zt, zb) = if self.layout.sprocket_first {
            (self.plane.z_world(a), self.plane.z_world(self.strands[0].q))
        } else {
            (self.plane.z_world(b), self.plane.z_world(self.strands[1].p))
        };
        Constants {
            top: g.top_n - w * zt,
            bottom: g.bottom_n - w * zb,
        }
    }

    /// The tension state and weight per length: the tensions from the tensioner's balance at
    /// extension `ext` (or, given, corrected until the strands' pull at the sprocket is the given
    /// tension), the weight per length so that the modelled path carries the loop's weight.
    fn balance(
        &self,
        ext: f64,
        given: Option<StrandTensions>,
    ) -> Result<(LoopForces, f64), StaticsError> {
        let mut w = self.loop_weight / self.layout.belt_length_m;
        let mut consts = Constants::one(0.0);
        let mut last: Option<LoopForces> = None;
        for _ in 0..40 {
            consts = match (given, &last) {
                (Some(g), None) => self.given_constants(g, w),
                (Some(g), Some(f)) => Constants {
                    top: consts.top + g.top_n - f.sprocket_t[0],
                    bottom: consts.bottom + g.bottom_n - f.sprocket_t[1],
                },
                (None, _) => {
                    let target = self.spring(ext).ok_or_else(|| {
                        StaticsError::NoEquilibrium(format!(
                            "the {} track's tensioner is fixed: its tension is not set by the statics; give the strand tensions (solve_with_track_tensions)",
                            self.setup.side.name()
                        ))
                    })?;
                    Constants::one(self.tensioner_constant(target, w))
                }
            };
            let f = self.forces(consts, w);
            let w_new = self.loop_weight / f.length;
            let off = given.map_or(0.0, |g| {
                (g.top_n - f.sprocket_t[0])
                    .abs()
                    .max((g.bottom_n - f.sprocket_t[1]).abs())
                    / g.top_n.abs().max(g.bottom_n.abs()).max(1.0)
            });
            let done = (w_new - w).abs() <= 1e-14 * w && off <= 1e-13;
            w = w_new;
            last = Some(f);
            if done {
                break;
            }
        }
        Ok((last.expect("one pass at least"), w))
    }

    /// The side's report and the forces the vehicle's balance needs, from the solved forces `f`
    /// at weight per length `w`.
    fn state(&self, f: &LoopForces, w: f64, ext: f64, given: bool) -> SideState {
        let (setup, layout, plane) = (self.setup, &self.layout, &self.plane);
        let on = |part: Part| f.parts.on[layout.index(part)];
        let force = |part: TrackPart, v: Vector2<f64>| PartForce {
            part,
            force_n: v.into(),
            vertical_n: plane.vertical(v),
        };
        let rollers: Vec<Vector2<f64>> = (0..setup.track.return_rollers.len())
            .map(|i| on(Part::Roller(i)))
            .collect();
        let wheels: Vec<Vector2<f64>> = (0..setup.stations.len())
            .map(|i| on(Part::RoadWheel(i)))
            .collect();
        let total = f.parts.on.iter().fold(Vector2::zeros(), |s, v| s + v);
        let ground_length = self.ground_length;
        let report = TrackSideStatics {
            side: setup.side,
            tension_source: if given {
                TensionSource::Given
            } else {
                TensionSource::Tensioner
            },
            top_strand_tension_n: f.sprocket_t[0],
            bottom_strand_tension_n: f.sprocket_t[1],
            idler_strand_tension_n: f.idler_t,
            idler_strand_dir: f.idler_u.map(Into::into),
            top_run_horizontal_tension_n: f.h,
            ground_run_tension_n: if layout.sprocket_first {
                [f.ground_t[1], f.ground_t[0]]
            } else {
                f.ground_t
            },
            tensioner_dir: self.slide().into(),
            tensioner_extension_m: ext,
            tensioner_force_n: self.spring(ext),
            idler_balance_force_n: self.idler_hold(f),
            road_wheels: wheels
                .iter()
                .enumerate()
                .map(|(i, v)| force(TrackPart::RoadWheel(setup.stations[i].index), *v))
                .collect(),
            rollers: rollers
                .iter()
                .enumerate()
                .map(|(i, v)| force(TrackPart::Roller(i + 1), *v))
                .collect(),
            sprocket: force(TrackPart::Sprocket, on(Part::Sprocket)),
            sprocket_torque_nm: f.parts.sprocket_torque,
            idler: force(TrackPart::Idler, on(Part::Idler)),
            ground_run_length_m: ground_length,
            ground_run_weight_n: w * ground_length,
            supported_weight_n: w * (f.length - ground_length),
            path_length_m: f.length,
            top_run_on_wheels: f
                .top_on
                .iter()
                .filter_map(|p| match p {
                    Part::RoadWheel(i) => Some(setup.stations[*i].index),
                    _ => None,
                })
                .collect(),
            top_run_on_rollers: f
                .top_on
                .iter()
                .filter_map(|p| match p {
                    Part::Roller(i) => Some(i + 1),
                    _ => None,
                })
                .collect(),
            unbalanced_horizontal_n: total.dot(&plane.along),
        };
        SideState {
            wheel: wheels,
            roller: rollers,
            sprocket: on(Part::Sprocket),
            sprocket_torque: f.parts.sprocket_torque,
            idler: on(Part::Idler),
            idler_centre: self.idler_centre(),
            report,
        }
    }
}

impl SideSetup<'_> {
    /// The loop at `pose` with the road wheels at `betas` (the side's), the idler `ext` out, and
    /// the given tensions (or, `None`, the one tension of the tensioner's balance).
    fn state(
        &self,
        pose: &HullPose,
        betas: &[f64],
        ext: f64,
        given: Option<StrandTensions>,
    ) -> Result<SideState, StaticsError> {
        let layout = Layout::new(self, betas, ext)?;
        let side = SideLoop::new(self, layout, pose);
        let (forces, w) = side.balance(ext, given)?;
        Ok(side.state(&forces, w, ext, given.is_some()))
    }

    /// The tensioner extension that closes the loop at these arm angles, the top run hanging at
    /// horizontal tension `h` (straight when `h` is not positive).
    fn closure(&self, betas: &[f64], h: f64) -> Result<f64, StaticsError> {
        let t = self.track;
        let half = 0.5 * t.tensioner.travel_m;
        let sag = (h > 0.0 && t.link_mass_kg() > 0.0).then(|| wrap::Sag {
            weight_n_per_m: t.link_mass_kg() * G / t.pitch_m,
            tension_n: h,
            shoe_pin_spacing_m: t.shoe_pin_spacing_m,
        });
        let name = self.side.name();
        let res = wrap::close_loop(
            |x| wrap::circles(t, &self.stations, betas, x),
            t.shoes_per_side,
            t.shoe_pin_spacing_m,
            t.connector_pin_spacing_m,
            -half,
            half,
            sag.as_ref(),
        )
        .map_err(|e| {
            StaticsError::NoEquilibrium(format!("the {name} track cannot be wrapped: {e}"))
        })?;
        res.map(|c| c.extension_m).map_err(|e| {
            StaticsError::NoEquilibrium(format!(
                "the {name} track at the equilibrium pose: {}",
                wrap::closure_message(t, &e)
            ))
        })
    }
}

/// The solver's fixed data.
struct Problem<'a> {
    vehicle: &'a Vehicle,
    /// The stations with the wheel radius grown by the track's thickness (the contact condition).
    on_track: Vec<Station>,
    sides: Vec<SideSetup<'a>>,
    given: Option<PerSideStrandTensions>,
}

struct Evaluation {
    residual: Vector3<f64>,
    stations: Vec<StationLoad>,
    track_stations: Vec<TrackStationLoad>,
    sides: Vec<SideState>,
    weight_n: f64,
    cg: Vector3<f64>,
}

impl PoseResidual for Evaluation {
    fn residual(&self) -> Vector3<f64> {
        self.residual
    }
}

/// The forces on the vehicle (world) with their points of action, the couples, and the weight
/// with its moment for the centre of gravity.
struct Balance {
    forces: Vec<(Vector3<f64>, Vector3<f64>)>,
    couples: Vector3<f64>,
    weight: f64,
    weight_moment: Vector3<f64>,
}

impl Balance {
    /// The weight of mass `m` at world point `p`.
    fn weigh(&mut self, m: f64, p: Vector3<f64>) {
        self.forces.push((Vector3::new(0.0, 0.0, -m * G), p));
        self.weight += m * G;
        self.weight_moment += p * (m * G);
    }

    /// The relative residuals of the vertical force and of the moments about the centre of
    /// gravity (roll over the hull's width, pitch over its length), and that centre.
    fn residual(&self, v: &Vehicle) -> (Vector3<f64>, Vector3<f64>) {
        let weight = self.weight;
        let cg = self.weight_moment / weight;
        let (mut fz, mut m) = (0.0, self.couples);
        for (f, p) in &self.forces {
            fz += f.z;
            m += (p - cg).cross(f);
        }
        let residual = Vector3::new(
            fz / weight,
            m.x / (weight * v.track_width_m()),
            m.y / (weight * v.wheelbase_m()),
        );
        (residual, cg)
    }
}

/// The ground push under a wheel from its arm's virtual work in β with the strands' force
/// `strand` (hull x, z) on the wheel:
/// `T(β) + F_s·∂p_w/∂β + (Q_g − m_w·g)·∂z_w/∂β − m_a·g·∂z_a/∂β = 0`.
pub(crate) fn ground_push(st: &Station, beta: f64, strand: Vector2<f64>, pose: &HullPose) -> f64 {
    let slope = st.arm_direction_slope(beta);
    let b = st.arm.length_m;
    let dz_dbeta = b * (pose.rotation() * slope).z;
    let torque = st.spring.torque_nm(beta);
    let unsprung = G * (st.wheel.mass_kg + st.arm.mass_kg * st.arm.cg_from_pivot_m / b);
    let work = b * (strand.x * slope.x + strand.y * slope.z);
    unsprung - (torque + work) / dz_dbeta
}

impl Problem<'_> {
    fn given(&self, side: Side) -> Option<StrandTensions> {
        self.given.map(|g| match side {
            Side::Left => g.left,
            Side::Right => g.right,
        })
    }

    /// Each station on its track at `pose` (arm angle from the ground under the track, and the
    /// bare statics' load, replaced by the caller).
    fn on_track_loads(&self, pose: &HullPose) -> Result<Vec<StationLoad>, StaticsError> {
        self.on_track
            .iter()
            .map(|st| station_load(st, pose))
            .collect()
    }

    /// The side and the place in it of station `i`.
    fn side_of(&self, i: usize) -> (usize, usize) {
        self.sides
            .iter()
            .enumerate()
            .find_map(|(k, s)| s.index.iter().position(|&x| x == i).map(|j| (k, j)))
            .expect("every station is on a side")
    }

    /// Each side's tensioner extension that closes its loop at the arm angles `betas` (all
    /// stations), the top run hanging at `h(k)` on side `k`.
    fn close_loops(
        &self,
        betas: &[f64],
        h: impl Fn(usize) -> f64,
    ) -> Result<Vec<f64>, StaticsError> {
        self.sides
            .iter()
            .enumerate()
            .map(|(k, s)| {
                let bs: Vec<f64> = s.index.iter().map(|&i| betas[i]).collect();
                s.closure(&bs, h(k))
            })
            .collect()
    }

    /// The equations of the vehicle with its track at `pose`, the idlers at `ext`.
    fn evaluate(&self, pose: &HullPose, ext: &[f64]) -> Result<Evaluation, StaticsError> {
        let v = self.vehicle;
        let mut stations = self.on_track_loads(pose)?;
        let betas: Vec<f64> = stations.iter().map(|s| s.beta_rad).collect();
        let mut balance = Balance {
            forces: Vec::new(),
            couples: Vector3::zeros(),
            weight: 0.0,
            weight_moment: Vector3::zeros(),
        };
        balance.weigh(v.hull.mass_kg, pose.to_world(&v.hull.cg_m));
        for (st, &b) in v.stations.iter().zip(&betas) {
            balance.weigh(st.arm.mass_kg, pose.to_world(&st.arm_cg_m(b)));
            balance.weigh(st.wheel.mass_kg, pose.to_world(&st.wheel_centre_m(b)));
        }
        let mut sides = Vec::new();
        for (k, s) in self.sides.iter().enumerate() {
            let bs: Vec<f64> = s.index.iter().map(|&i| betas[i]).collect();
            let state = s.state(pose, &bs, ext[k], self.given(s.side))?;
            running_gear_on_vehicle(s, &state, pose, &mut balance);
            sides.push(state);
        }
        let track_stations =
            self.wheels_on_track(pose, &betas, &mut sides, &mut stations, &mut balance);
        let (residual, cg) = balance.residual(v);
        Ok(Evaluation {
            residual,
            stations,
            track_stations,
            sides,
            weight_n: balance.weight,
            cg,
        })
    }

    /// Each wheel: the strands' force, and the ground push the arm's balance leaves; the wheel's
    /// load on the track into `stations` and the side's report.
    fn wheels_on_track(
        &self,
        pose: &HullPose,
        betas: &[f64],
        sides: &mut [SideState],
        stations: &mut [StationLoad],
        balance: &mut Balance,
    ) -> Vec<TrackStationLoad> {
        let rot = pose.rotation();
        let mut track_stations = Vec::with_capacity(stations.len());
        for (i, (st, &beta)) in self.vehicle.stations.iter().zip(betas).enumerate() {
            let (k, j) = self.side_of(i);
            let strand = sides[k].wheel[j];
            let push = ground_push(st, beta, strand, pose);
            let strand_w = rot * Vector3::new(strand.x, 0.0, strand.y);
            let load = push + strand_w.z;
            let centre = pose.to_world(&st.wheel_centre_m(beta));
            balance
                .forces
                .push((strand_w + Vector3::new(0.0, 0.0, push), centre));
            // The ground push in the hull plane, for the whole force on the wheel.
            let push_h = rot.transpose() * Vector3::new(0.0, 0.0, push);
            let whole = [strand.x + push_h.x, strand.y + push_h.z];
            let part = &mut sides[k].report.road_wheels[j];
            part.force_n = whole;
            part.vertical_n = load;
            track_stations.push(TrackStationLoad {
                side: st.side,
                index: st.index,
                load_with_track_n: load,
                ground_push_n: push,
                strand_force_n: strand.into(),
                track_force_n: whole,
            });
            stations[i].load_n = load;
        }
        track_stations
    }
}

/// A side's sprocket, idler and rollers on the vehicle: their weights, and the track's forces on
/// them and its couple on the braked sprocket.
fn running_gear_on_vehicle(
    s: &SideSetup,
    state: &SideState,
    pose: &HullPose,
    balance: &mut Balance,
) {
    let t = s.track;
    let rot = pose.rotation();
    let at = |c: Vector2<f64>| pose.to_world(&Vector3::new(c.x, s.y, c.y));
    let plane = |f: Vector2<f64>| rot * Vector3::new(f.x, 0.0, f.y);
    let sprocket = Vector2::new(t.sprocket.x_m, t.sprocket.z_m);
    let roller = |r: &tracksim_scene::TrackWheel| Vector2::new(r.x_m, r.z_m);
    balance.weigh(t.sprocket.mass_kg, at(sprocket));
    balance.weigh(t.idler.mass_kg, at(state.idler_centre));
    for r in &t.return_rollers {
        balance.weigh(r.mass_kg, at(roller(r)));
    }
    balance.forces.push((plane(state.sprocket), at(sprocket)));
    balance.couples += rot * Vector3::new(0.0, state.sprocket_torque, 0.0);
    balance
        .forces
        .push((plane(state.idler), at(state.idler_centre)));
    for (r, f) in t.return_rollers.iter().zip(&state.roller) {
        balance.forces.push((plane(*f), at(roller(r))));
    }
}

/// Convergence of the pose: every relative residual below this (the loop's inner solves are
/// converged to ~1e-14, so the bare statics' 1e-13 is not always reachable).
const TOLERANCE: f64 = 1e-12;
/// Convergence of the tensioner extension between closures, m.
const CLOSURE_TOLERANCE_M: f64 = 1e-9;
const MAX_CLOSURES: usize = 30;

/// The two sides' fixed data, each with its stations.
fn side_setups<'a>(
    vehicle: &Vehicle,
    track: &'a Track,
) -> Result<Vec<SideSetup<'a>>, StaticsError> {
    let sides: Vec<SideSetup> = [
        (Side::Left, track.centre_y_m),
        (Side::Right, -track.centre_y_m),
    ]
    .into_iter()
    .map(|(side, y)| {
        let index: Vec<usize> = (0..vehicle.stations.len())
            .filter(|&i| vehicle.stations[i].side == side)
            .collect();
        SideSetup {
            track,
            side,
            y,
            stations: index.iter().map(|&i| vehicle.stations[i].clone()).collect(),
            index,
        }
    })
    .collect();
    if sides.iter().any(|s| s.stations.is_empty()) {
        return Err(StaticsError::NoEquilibrium(
            "the statics with the track need road wheels on both sides".into(),
        ));
    }
    Ok(sides)
}

/// The start: the bare statics of the vehicle standing on its track with the running gear on the
/// hull; the loop closed there with the given top tension or the tensioner's half preload as the
/// top run's tension. Returns the pose and the tensioner extensions.
fn start(problem: &Problem, track: &Track) -> Result<(Vector3<f64>, Vec<f64>), StaticsError> {
    let start = crate::solve(&augmented(problem.vehicle, track))?;
    let x = Vector3::new(
        start.pose.clearance_m,
        start.pose.pitch_rad,
        start.pose.roll_rad,
    );
    let h0 = |s: Side| match (problem.given(s), track.tensioner.kind) {
        (Some(g), _) => g.top_n,
        (None, TensionerKind::Spring { preload_n, .. }) => 0.5 * preload_n,
        (None, TensionerKind::Fixed) => 0.0,
    };
    let betas: Vec<f64> = problem
        .on_track_loads(&pose_of(&x))?
        .iter()
        .map(|s| s.beta_rad)
        .collect();
    let ext = problem.close_loops(&betas, |k| h0(problem.sides[k].side))?;
    Ok((x, ext))
}

/// The next tensioner extensions: a secant on each side's closure residual `r = closure(x) − x`
/// (the plain iteration contracts by only ~0.5–0.8 a pass), kept within ten plain steps and the
/// slide's travel. `prev` holds the previous pass's extensions and residuals.
fn next_extensions(
    ext: &[f64],
    new_ext: &[f64],
    prev: &Option<(Vec<f64>, Vec<f64>)>,
    travel: f64,
) -> Vec<f64> {
    let half = 0.5 * travel;
    (0..ext.len())
        .map(|k| {
            let r = new_ext[k] - ext[k];
            let step = match prev {
                Some((e0, r0)) if (r - r0[k]).abs() > 1e-15 => {
                    let s: f64 = -r * (ext[k] - e0[k]) / (r - r0[k]);
                    s.clamp(-10.0 * r.abs(), 10.0 * r.abs())
                }
                _ => r,
            };
            (ext[k] + step).clamp(-half, half)
        })
        .collect()
}

/// The pose and the loops' closure to a fixed point: Newton on the pose at fixed tensioner
/// extensions, then each loop closed again at the new arm angles and top-run tension.
fn solve_impl(
    vehicle: &Vehicle,
    track: &Track,
    given: Option<PerSideStrandTensions>,
) -> Result<TrackEquilibrium, StaticsError> {
    let mut on_track = vehicle.stations.clone();
    for st in &mut on_track {
        st.wheel.radius_m += track.thickness_m();
    }
    let problem = Problem {
        vehicle,
        on_track,
        sides: side_setups(vehicle, track)?,
        given,
    };
    let (mut x, mut ext) = start(&problem, track)?;
    let mut closures = 0;
    let mut iterations = 0;
    let mut prev: Option<(Vec<f64>, Vec<f64>)> = None;
    loop {
        let (xn, eval, its) = newton(
            x,
            TOLERANCE,
            "the equilibrium equations with the track are singular",
            |pose| problem.evaluate(pose, &ext),
        )?;
        x = xn;
        iterations += its;
        closures += 1;
        let betas: Vec<f64> = eval.stations.iter().map(|s| s.beta_rad).collect();
        let new_ext = problem.close_loops(&betas, |k| {
            eval.sides[k].report.top_run_horizontal_tension_n
        })?;
        let change = new_ext
            .iter()
            .zip(&ext)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        if change <= CLOSURE_TOLERANCE_M || closures == MAX_CLOSURES {
            if change > CLOSURE_TOLERANCE_M {
                return Err(StaticsError::NoEquilibrium(format!(
                    "the loop's closure and the pose did not converge ({change:.2e} m of tensioner travel after {closures} passes)"
                )));
            }
            return finish(&problem, x, eval, iterations, closures);
        }
        let next = next_extensions(&ext, &new_ext, &prev, track.tensioner.travel_m);
        prev = Some((
            ext.clone(),
            new_ext.iter().zip(&ext).map(|(a, b)| a - b).collect(),
        ));
        ext = next;
    }
}

/// The equilibrium with the track from the converged pose and closure, once every wheel pushes on
/// the ground and every station passes the bare statics' checks.
fn finish(
    problem: &Problem,
    x: Vector3<f64>,
    eval: Evaluation,
    iterations: usize,
    closures: usize,
) -> Result<TrackEquilibrium, StaticsError> {
    let v = problem.vehicle;
    for ((st, l), t) in v
        .stations
        .iter()
        .zip(&eval.stations)
        .zip(&eval.track_stations)
    {
        if t.ground_push_n <= 0.0 {
            return Err(StaticsError::WheelOffGround {
                station: st.label(),
                key: st.key.clone(),
                load_n: t.ground_push_n,
            });
        }
        check_station(st, l)?;
    }
    let track = problem.sides[0].track;
    let track_weight_n = 2.0 * track.loop_mass_kg() * G;
    let pose = pose_of(&x);
    Ok(TrackEquilibrium {
        equilibrium: Equilibrium {
            hull_cg_height_m: pose.to_world(&v.hull.cg_m).z,
            pose,
            cg_world_m: eval.cg,
            weight_n: eval.weight_n + track_weight_n,
            sprung_weight_n: G * v.hull.mass_kg,
            stations: eval.stations,
            iterations,
            residual: Residual {
                force_rel: eval.residual[0],
                roll_moment_rel: eval.residual[1],
                pitch_moment_rel: eval.residual[2],
            },
        },
        stations: eval.track_stations,
        sides: eval.sides.into_iter().map(|s| s.report).collect(),
        track_weight_n,
        closure_iterations: closures,
    })
}

/// The vehicle standing on its track for the start: wheel radii grown by the track's thickness,
/// both sides' sprockets, idlers and rollers on the hull (no loop weight, no tension).
fn augmented(v: &Vehicle, t: &Track) -> Vehicle {
    let mut out = v.clone();
    for st in &mut out.stations {
        st.wheel.radius_m += t.thickness_m();
    }
    let h = &mut out.hull;
    let mut m = h.mass_kg;
    let mut moment = h.cg_m * h.mass_kg;
    for y in [t.centre_y_m, -t.centre_y_m] {
        let parts = [
            (t.sprocket.mass_kg, t.sprocket.x_m, t.sprocket.z_m),
            (t.idler.mass_kg, t.idler.x_m, t.idler.z_m),
        ];
        for (mi, x, z) in parts
            .into_iter()
            .chain(t.return_rollers.iter().map(|r| (r.mass_kg, r.x_m, r.z_m)))
        {
            m += mi;
            moment += Vector3::new(x, y, z) * mi;
        }
    }
    h.cg_m = moment / m;
    h.mass_kg = m;
    out
}
