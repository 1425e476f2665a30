//! The vehicle's statics on its double-pin track: system (6) with the track's weight and the strand
//! tensions as forces on the road wheels, the sprocket, the idler and the return rollers.
//!
//! The loop is a heavy inextensible string on frictionless supports (each road wheel, roller and
//! the idler; the braked sprocket may hold two tensions): its pin line is wrapped round the side's
//! circles as [`tracksim_scene::wrap`] lays it out, the ground run lies on the ground between the
//! end road wheels, and along every free stretch `T − w·z` is constant. The top run hangs between the
//! sprocket and the idler at its horizontal tension and rests on whichever rollers (or road wheels)
//! reach it. Derivation, checks and the comparison with the simulation: `docs/track-statics.md`.

use std::f64::consts::{FRAC_PI_2, TAU};

use nalgebra::{Matrix3, Vector3};
use tracksim_scene::wrap::{self, Circle, Part};
use tracksim_scene::{Side, Station, TensionerKind, Track, Vehicle};
use tracksim_suspension::STANDARD_GRAVITY_MPS2 as G;

use crate::equilibrium::check_station;
use crate::pose::HullPose;
use crate::{Equilibrium, Residual, StaticsError, StationLoad, station_load};

/// The tensions of one side's two strands where they leave the sprocket, N.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StrandTensions {
    /// The strand to the top run (and, round the free idler, on down to the ground run).
    pub top_n: f64,
    /// The strand from the sprocket down to the ground run.
    pub bottom_n: f64,
}

/// Strand tensions of both sides.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PerSideStrandTensions {
    /// Left side.
    pub left: StrandTensions,
    /// Right side.
    pub right: StrandTensions,
}

/// Where a side's tensions come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TensionSource {
    /// One tension (`T − w·z` constant round the loop), from the idler's balance on its tensioner.
    Tensioner,
    /// Given at the sprocket ([`solve_with_track_tensions`]); the idler's balance is then only
    /// reported.
    Given,
}

/// A part the track pushes on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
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

/// The force of the track on one part.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PartForce {
    /// Which part.
    pub part: TrackPart,
    /// Hull (x, z) components, N.
    pub force_n: [f64; 2],
    /// World vertical component (positive up), N.
    pub vertical_n: f64,
}

/// One station on the track.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackStationLoad {
    /// Side.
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
#[derive(Clone, Debug, PartialEq)]
pub struct TrackSideStatics {
    /// Side.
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

/// The vehicle at rest on its tracks.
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

type V2 = [f64; 2];

fn add(a: V2, b: V2) -> V2 {
    [a[0] + b[0], a[1] + b[1]]
}
fn sub(a: V2, b: V2) -> V2 {
    [a[0] - b[0], a[1] - b[1]]
}
fn scale(a: V2, s: f64) -> V2 {
    [a[0] * s, a[1] * s]
}
fn dot(a: V2, b: V2) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}
fn norm(a: V2) -> f64 {
    a[0].hypot(a[1])
}
/// Moment about hull +y of force `f` at lever `r` (hull x, z).
fn moment_y(r: V2, f: V2) -> f64 {
    r[1] * f[0] - r[0] * f[1]
}
fn on_circle(c: &Circle, angle: f64) -> V2 {
    [c.x + c.r * angle.cos(), c.z + c.r * angle.sin()]
}

/// The outer tangent from circle `a` to circle `b` of a belt that keeps both on its left: the two
/// tangent points and the angle of the run (both points lie at `angle − π/2` on their circles).
fn tangent(a: &Circle, b: &Circle) -> (V2, V2, f64) {
    let d = [b.x - a.x, b.z - a.z];
    let dl = norm(d);
    let phi = d[1].atan2(d[0]) + ((a.r - b.r) / dl).asin();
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

/// A side's loop at a pose.
struct SideState {
    /// Strand force on each road wheel of the side (hull x, z), N.
    wheel: Vec<V2>,
    roller: Vec<V2>,
    sprocket: V2,
    sprocket_torque: f64,
    idler: V2,
    idler_centre: V2,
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
    force_a: V2,
    force_b: V2,
    supports: Vec<(usize, V2)>,
    length: f64,
}

/// The hanging top run between ends `a` and `b` (plane coordinates: x along the ground, z up) at
/// horizontal tension `h`, weight `wt` per horizontal length, over point supports `cands`: the
/// least concave majorant of the supports above the free parabola.
fn hang(a: V2, b: V2, cands: &[V2], h: f64, wt: f64) -> Hang {
    let d = if b[0] >= a[0] { 1.0 } else { -1.0 };
    let l = (b[0] - a[0]) * d;
    let k = if h > 0.0 { wt / (2.0 * h) } else { 0.0 };
    let p = |t: f64| a[1] + (b[1] - a[1]) * t / l - k * t * (l - t);
    let dp = |t: f64| (b[1] - a[1]) / l - k * (l - 2.0 * t);
    let mut pts: Vec<(f64, f64, Option<usize>)> = cands
        .iter()
        .enumerate()
        .map(|(i, c)| ((c[0] - a[0]) * d, c[1], i))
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
                [0.0, h * (slope(j, t) - slope(j - 1, t))],
            )
        })
        .collect();
    Hang {
        force_a: [h * d, h * slope(0, 0.0)],
        force_b: [-h * d, -h * slope(last, l)],
        supports,
        length,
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
        let t = self.track;
        let circles = wrap::circles(t, &self.stations, betas, ext);
        let name = self.side.name();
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
        let (lead, trail) = (cyc[k0], cyc[(k0 + m + 1) % n]);
        let (s1, sm) = (tops[0], tops[m - 1]);
        let sprocket_first = match (s1.part, sm.part) {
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

        // The plane: world up projected on the hull x–z plane, and along the ground.
        let up3 = pose.rotation().transpose() * Vector3::z();
        let gin = up3.x.hypot(up3.z);
        let up = [up3.x / gin, up3.z / gin];
        let along = [up[1], -up[0]];
        let weight_dir = [-up3.x, -up3.z]; // weight per newton of weight, in the plane
        let zw = |p: V2| pose.to_world(&Vector3::new(p[0], self.y, p[1])).z;
        let to_plane = |p: V2| [dot(p, along), dot(p, up)];
        let from_plane = |f: V2| add(scale(along, f[0]), scale(up, f[1]));

        // Fixed geometry: the two strands, the ends of the top run, the ground run.
        let (lp, lq, lphi) = tangent(&lead, &s1);
        let (tp, tq, tphi) = tangent(&sm, &trail);
        let (a, _, a_phi) = tangent(&s1, &tops[1]);
        let (_, b, b_phi) = tangent(&tops[m - 2], &sm);
        let bottom = (-up[1]).atan2(-up[0]);
        let g_lead = on_circle(&lead, bottom);
        let g_trail = on_circle(&trail, bottom);
        let ground_len = norm(sub(g_lead, g_trail));
        let u_ground = scale(sub(g_trail, g_lead), 1.0 / ground_len.max(1e-300));
        let sweep = |from: f64, to: f64| (to - from).rem_euclid(TAU);
        let arcs = [
            (lead, bottom, sweep(bottom, lphi - FRAC_PI_2)),
            (
                s1,
                lphi - FRAC_PI_2,
                sweep(lphi - FRAC_PI_2, a_phi - FRAC_PI_2),
            ),
            (
                sm,
                b_phi - FRAC_PI_2,
                sweep(b_phi - FRAC_PI_2, tphi - FRAC_PI_2),
            ),
            (trail, tphi - FRAC_PI_2, sweep(tphi - FRAC_PI_2, bottom)),
        ];
        let arc_len: f64 = arcs.iter().map(|(c, _, s)| c.r * s).sum();
        let (l_lead, l_trail) = (norm(sub(lq, lp)), norm(sub(tq, tp)));
        let (u_lead, u_trail) = (
            scale(sub(lq, lp), 1.0 / l_lead),
            scale(sub(tq, tp), 1.0 / l_trail),
        );
        // Top-run supports: every roller's top and every road wheel's (a shoe lying on it).
        let mut cands = Vec::new();
        let mut cand_part = Vec::new();
        for c in &circles {
            let r = match c.part {
                Part::Roller(_) => c.r,
                Part::RoadWheel(_) => c.r.hypot(0.5 * t.shoe_pin_spacing_m),
                _ => continue,
            };
            cands.push(to_plane(add([c.x, c.z], scale(up, r))));
            cand_part.push(c.part);
        }
        let (pa, pb) = (to_plane(a), to_plane(b));
        let loop_weight = t.shoes_per_side as f64 * t.link_mass_kg() * G;

        // Forces for a tension state and a weight per length `w`.
        struct Forces {
            on: Vec<V2>, // per circle of `circles`
            sprocket_torque: f64,
            length: f64,
            h: f64,
            top_on: Vec<Part>,
            idler_t: [f64; 2],
            idler_u: [V2; 2],
            ground_t: [f64; 2],
            sprocket_t: [f64; 2],
        }
        let idx = |part: Part| circles.iter().position(|c| c.part == part).unwrap();
        let forces = |c: Constants, w: f64| -> Forces {
            let mut on = vec![[0.0; 2]; circles.len()];
            let mut torque = 0.0;
            let sp = circles[idx(Part::Sprocket)];
            let mut push = |part: Part, f: V2, at: V2, on: &mut Vec<V2>| {
                on[idx(part)] = add(on[idx(part)], f);
                if part == Part::Sprocket {
                    torque += moment_y(sub(at, [sp.x, sp.z]), f);
                }
            };
            // Stretch constants: the lead strand is the sprocket's bottom strand when the sprocket
            // comes first, else it runs round the idler from the top run.
            let (c_lead, c_trail) = if sprocket_first {
                (c.bottom, c.top)
            } else {
                (c.top, c.bottom)
            };
            // Strands: tension at the mid-height along the run, half the weight at each end.
            // The pull of each strand on its upper end (s1 for the lead strand, sm for the trail
            // strand): the tension and tangent there of the strand's parabola.
            let mut ends = [[0.0; 2]; 2];
            for (k, (p, q, u, l, cst, from, to)) in [
                (lp, lq, u_lead, l_lead, c_lead, lead.part, s1.part),
                (tp, tq, u_trail, l_trail, c_trail, sm.part, trail.part),
            ]
            .into_iter()
            .enumerate()
            {
                let ts = cst + w * zw(scale(add(p, q), 0.5));
                let half = scale(weight_dir, 0.5 * w * l);
                let (at_p, at_q) = (add(scale(u, ts), half), add(scale(u, -ts), half));
                push(from, at_p, p, &mut on);
                push(to, at_q, q, &mut on);
                ends[k] = if k == 0 { at_q } else { at_p };
            }
            // Arcs: their weight on their circle (at the arc's centroid, for the sprocket's couple).
            for (circle, a0, s) in arcs {
                let f = scale(weight_dir, w * circle.r * s);
                let mid = a0 + 0.5 * s;
                let k = if s > 1e-12 {
                    (0.5 * s).sin() / (0.5 * s)
                } else {
                    1.0
                };
                let at = add(
                    [circle.x, circle.z],
                    scale([mid.cos(), mid.sin()], circle.r * k),
                );
                push(circle.part, f, at, &mut on);
            }
            // Ground run: its ends pull the end wheels towards each other.
            let zg = zw(g_lead);
            let ground_t = [c_lead + w * zg, c_trail + w * zw(g_trail)];
            push(lead.part, scale(u_ground, ground_t[0]), g_lead, &mut on);
            push(trail.part, scale(u_ground, -ground_t[1]), g_trail, &mut on);
            // Top run: the stretch constant of the top run gives the tension at its end on s1.
            // Its horizontal tension from the tension at the sprocket's end, `C + w·z` there.
            let wt0 = w * gin;
            let t_end = c.top + w * zw(if sprocket_first { a } else { b });
            let (mut h, mut wt) = (t_end, wt0);
            let mut hg = hang(pa, pb, &cands, h, wt);
            for _ in 0..50 {
                let s0 = if sprocket_first {
                    hg.force_a[1] / h.max(1e-300)
                } else {
                    -hg.force_b[1] / h.max(1e-300)
                };
                let h_new = t_end / (1.0 + s0 * s0).sqrt();
                let wt_new = wt0 * hg.length / (pb[0] - pa[0]).abs();
                let done = (h_new - h).abs() <= 1e-14 * h.abs().max(1.0)
                    && (wt_new - wt).abs() <= 1e-14 * wt.abs().max(1.0);
                h = h_new;
                wt = wt_new;
                hg = hang(pa, pb, &cands, h, wt);
                if done {
                    break;
                }
            }
            push(s1.part, from_plane(hg.force_a), a, &mut on);
            push(sm.part, from_plane(hg.force_b), b, &mut on);
            let mut top_on = Vec::new();
            for (i, f) in &hg.supports {
                let c = cand_part[*i];
                let cc = circles[idx(c)];
                push(c, from_plane(*f), [cc.x, cc.z], &mut on);
                top_on.push(c);
            }
            // The idler's strands and the sprocket's, tension and direction away from it.
            let unit = |f: V2| {
                let t = norm(f);
                (t, scale(f, 1.0 / t.max(1e-300)))
            };
            let (t_a, u_a) = unit(from_plane(hg.force_a));
            let (t_b, u_b) = unit(from_plane(hg.force_b));
            let (t_l, u_l) = unit(ends[0]);
            let (t_t, u_t) = unit(ends[1]);
            let (idler_t, idler_u, sprocket_t) = if sprocket_first {
                ([t_b, t_t], [u_b, u_t], [t_a, t_l])
            } else {
                ([t_a, t_l], [u_a, u_l], [t_b, t_t])
            };
            Forces {
                on,
                sprocket_torque: torque,
                length: ground_len + l_lead + l_trail + arc_len + hg.length,
                h,
                top_on,
                idler_t,
                idler_u,
                ground_t,
                sprocket_t,
            }
        };

        let id_i = idx(Part::Idler);
        let idler_centre = [circles[id_i].x, circles[id_i].z];
        let dir = [
            t.tensioner.direction_rad.cos(),
            t.tensioner.direction_rad.sin(),
        ];
        let idler_weight = scale(weight_dir, t.idler.mass_kg * G);
        let spring = match t.tensioner.kind {
            TensionerKind::Spring {
                preload_n,
                stiffness_n_per_m,
            } => Some(preload_n - stiffness_n_per_m * ext),
            TensionerKind::Fixed => None,
        };
        // The slide's force that holds the idler: −(track force + weight) along the slide.
        let needed = |f: &Forces| -dot(add(f.on[id_i], idler_weight), dir);

        // The weight per length makes the modelled path carry the loop's weight exactly.
        let mut w = loop_weight / belt.length_m;
        let mut consts = Constants {
            top: 0.0,
            bottom: 0.0,
        };
        let mut f = forces(consts, w);
        let mut first = true;
        for _ in 0..40 {
            consts = match given {
                // At the sprocket's departure points `T = C + w·z`; then corrected until the
                // strands' pull there is the given tension.
                Some(g) if first => {
                    let (zt, zb) = if sprocket_first {
                        (zw(a), zw(lq))
                    } else {
                        (zw(b), zw(tp))
                    };
                    Constants {
                        top: g.top_n - w * zt,
                        bottom: g.bottom_n - w * zb,
                    }
                }
                Some(g) => Constants {
                    top: consts.top + g.top_n - f.sprocket_t[0],
                    bottom: consts.bottom + g.bottom_n - f.sprocket_t[1],
                },
                None => {
                    let target = spring.ok_or_else(|| {
                        StaticsError::NoEquilibrium(format!(
                            "the {name} track's tensioner is fixed: its tension is not set by the statics; give the strand tensions (solve_with_track_tensions)"
                        ))
                    })?;
                    // Secant on the one constant: the idler's balance along its slide.
                    let eval =
                        |c: f64| needed(&forces(Constants { top: c, bottom: c }, w)) - target;
                    let mut c0 = 0.5 * target - w * zw(idler_centre);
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
                    Constants {
                        top: c1,
                        bottom: c1,
                    }
                }
            };
            f = forces(consts, w);
            first = false;
            let w_new = loop_weight / f.length;
            let off = given.map_or(0.0, |g| {
                (g.top_n - f.sprocket_t[0])
                    .abs()
                    .max((g.bottom_n - f.sprocket_t[1]).abs())
                    / g.top_n.abs().max(g.bottom_n.abs()).max(1.0)
            });
            let done = (w_new - w).abs() <= 1e-14 * w && off <= 1e-13;
            w = w_new;
            if done {
                break;
            }
        }

        let vertical = |v: V2| -dot(v, weight_dir);
        let rollers: Vec<V2> = (0..t.return_rollers.len())
            .map(|i| f.on[idx(Part::Roller(i))])
            .collect();
        let wheels: Vec<V2> = (0..self.stations.len())
            .map(|i| f.on[idx(Part::RoadWheel(i))])
            .collect();
        let total = f.on.iter().fold([0.0, 0.0], |s, v| add(s, *v));
        let report = TrackSideStatics {
            side: self.side,
            tension_source: if given.is_some() {
                TensionSource::Given
            } else {
                TensionSource::Tensioner
            },
            top_strand_tension_n: f.sprocket_t[0],
            bottom_strand_tension_n: f.sprocket_t[1],
            idler_strand_tension_n: f.idler_t,
            idler_strand_dir: f.idler_u,
            top_run_horizontal_tension_n: f.h,
            ground_run_tension_n: if sprocket_first {
                [f.ground_t[1], f.ground_t[0]]
            } else {
                f.ground_t
            },
            tensioner_dir: dir,
            tensioner_extension_m: ext,
            tensioner_force_n: spring,
            idler_balance_force_n: needed(&f),
            road_wheels: wheels
                .iter()
                .enumerate()
                .map(|(i, v)| PartForce {
                    part: TrackPart::RoadWheel(self.stations[i].index),
                    force_n: *v,
                    vertical_n: vertical(*v),
                })
                .collect(),
            rollers: rollers
                .iter()
                .enumerate()
                .map(|(i, v)| PartForce {
                    part: TrackPart::Roller(i + 1),
                    force_n: *v,
                    vertical_n: vertical(*v),
                })
                .collect(),
            sprocket: PartForce {
                part: TrackPart::Sprocket,
                force_n: f.on[idx(Part::Sprocket)],
                vertical_n: vertical(f.on[idx(Part::Sprocket)]),
            },
            sprocket_torque_nm: f.sprocket_torque,
            idler: PartForce {
                part: TrackPart::Idler,
                force_n: f.on[id_i],
                vertical_n: vertical(f.on[id_i]),
            },
            ground_run_length_m: ground_len,
            ground_run_weight_n: w * ground_len,
            supported_weight_n: w * (f.length - ground_len),
            path_length_m: f.length,
            top_run_on_wheels: f
                .top_on
                .iter()
                .filter_map(|p| match p {
                    Part::RoadWheel(i) => Some(self.stations[*i].index),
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
            unbalanced_horizontal_n: dot(total, along),
        };
        Ok(SideState {
            wheel: wheels,
            roller: rollers,
            sprocket: f.on[idx(Part::Sprocket)],
            sprocket_torque: f.sprocket_torque,
            idler: f.on[id_i],
            idler_centre,
            report,
        })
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

    fn evaluate(&self, pose: &HullPose, ext: &[f64]) -> Result<Evaluation, StaticsError> {
        let v = self.vehicle;
        let mut stations = self.on_track_loads(pose)?;
        let betas: Vec<f64> = stations.iter().map(|s| s.beta_rad).collect();
        let rot = pose.rotation();
        let world = |p: Vector3<f64>| pose.to_world(&p);
        let plane = |f: V2| rot * Vector3::new(f[0], 0.0, f[1]);
        // Forces (world) and where they act.
        let mut forces: Vec<(Vector3<f64>, Vector3<f64>)> = Vec::new();
        let mut couples = Vector3::zeros();
        let mut weight = 0.0;
        let mut cg = Vector3::zeros();
        let mut grav = |m: f64, p: Vector3<f64>, forces: &mut Vec<(Vector3<f64>, Vector3<f64>)>| {
            let wp = world(p);
            forces.push((Vector3::new(0.0, 0.0, -m * G), wp));
            weight += m * G;
            cg += wp * (m * G);
        };
        grav(v.hull.mass_kg, v.hull.cg_m, &mut forces);
        for (st, &b) in v.stations.iter().zip(&betas) {
            grav(st.arm.mass_kg, st.arm_cg_m(b), &mut forces);
            grav(st.wheel.mass_kg, st.wheel_centre_m(b), &mut forces);
        }
        let mut sides = Vec::new();
        for (k, s) in self.sides.iter().enumerate() {
            let bs: Vec<f64> = s.index.iter().map(|&i| betas[i]).collect();
            let state = s.state(pose, &bs, ext[k], self.given(s.side))?;
            let t = s.track;
            let at = |c: V2| Vector3::new(c[0], s.y, c[1]);
            grav(
                t.sprocket.mass_kg,
                at([t.sprocket.x_m, t.sprocket.z_m]),
                &mut forces,
            );
            grav(t.idler.mass_kg, at(state.idler_centre), &mut forces);
            for r in &t.return_rollers {
                grav(r.mass_kg, at([r.x_m, r.z_m]), &mut forces);
            }
            forces.push((
                plane(state.sprocket),
                world(at([t.sprocket.x_m, t.sprocket.z_m])),
            ));
            couples += rot * Vector3::new(0.0, state.sprocket_torque, 0.0);
            forces.push((plane(state.idler), world(at(state.idler_centre))));
            for (r, f) in t.return_rollers.iter().zip(&state.roller) {
                forces.push((plane(*f), world(at([r.x_m, r.z_m]))));
            }
            sides.push(state);
        }
        // Each wheel: the strands' force, and the ground push the arm's balance leaves.
        let mut track_stations = Vec::with_capacity(v.stations.len());
        for (i, (st, &beta)) in v.stations.iter().zip(&betas).enumerate() {
            let (k, j) = self
                .sides
                .iter()
                .enumerate()
                .find_map(|(k, s)| s.index.iter().position(|&x| x == i).map(|j| (k, j)))
                .expect("every station is on a side");
            let strand = sides[k].wheel[j];
            let slope = st.arm_direction_slope(beta);
            let b = st.arm.length_m;
            let dz_dbeta = b * (rot * slope).z;
            let torque = st.spring.torque_nm(beta);
            let unsprung = G * (st.wheel.mass_kg + st.arm.mass_kg * st.arm.cg_from_pivot_m / b);
            // T(β) + F_s·∂p_w/∂β + (Q_g − m_w·g)·∂z_w/∂β − m_a·g·∂z_a/∂β = 0.
            let work = b * (strand[0] * slope.x + strand[1] * slope.z);
            let push = unsprung - (torque + work) / dz_dbeta;
            let strand_w = plane(strand);
            let load = push + strand_w.z;
            let centre = world(st.wheel_centre_m(beta));
            forces.push((strand_w + Vector3::new(0.0, 0.0, push), centre));
            // The ground push in the hull plane, for the whole force on the wheel.
            let push_h = rot.transpose() * Vector3::new(0.0, 0.0, push);
            let whole = [strand[0] + push_h.x, strand[1] + push_h.z];
            let part = &mut sides[k].report.road_wheels[j];
            part.force_n = whole;
            part.vertical_n = load;
            track_stations.push(TrackStationLoad {
                side: st.side,
                index: st.index,
                load_with_track_n: load,
                ground_push_n: push,
                strand_force_n: strand,
                track_force_n: whole,
            });
            stations[i].load_n = load;
        }
        let cg = cg / weight;
        let (mut fz, mut m) = (0.0, couples);
        for (f, p) in &forces {
            fz += f.z;
            m += (p - cg).cross(f);
        }
        Ok(Evaluation {
            residual: Vector3::new(
                fz / weight,
                m.x / (weight * v.hull.size_m.y),
                m.y / (weight * v.hull.size_m.x),
            ),
            stations,
            track_stations,
            sides,
            weight_n: weight,
            cg,
        })
    }

    /// Newton on the pose (clearance, pitch, roll) at fixed tensioner extensions.
    fn newton(
        &self,
        mut x: Vector3<f64>,
        ext: &[f64],
    ) -> Result<(Vector3<f64>, Evaluation, usize), StaticsError> {
        let mut eval = self.evaluate(&pose_of(&x), ext)?;
        let steps = [1e-6, 1e-7, 1e-7];
        let mut iterations = 0;
        while eval.residual.amax() > TOLERANCE {
            if iterations == MAX_ITERATIONS {
                return Err(StaticsError::Diverged {
                    iterations,
                    residual: eval.residual.amax(),
                });
            }
            iterations += 1;
            let mut jac = Matrix3::zeros();
            for k in 0..3 {
                let (mut xp, mut xm) = (x, x);
                xp[k] += steps[k];
                xm[k] -= steps[k];
                let rp = self.evaluate(&pose_of(&xp), ext)?.residual;
                let rm = self.evaluate(&pose_of(&xm), ext)?.residual;
                jac.set_column(k, &((rp - rm) / (2.0 * steps[k])));
            }
            let dx = jac.lu().solve(&(-eval.residual)).ok_or_else(|| {
                StaticsError::NoEquilibrium(
                    "the equilibrium equations with the track are singular".into(),
                )
            })?;
            let norm0 = eval.residual.norm();
            let mut alpha = 1.0;
            loop {
                let trial = x + alpha * dx;
                if let Ok(e) = self.evaluate(&pose_of(&trial), ext)
                    && e.residual.norm() < (1.0 - 1e-4 * alpha) * norm0
                {
                    x = trial;
                    eval = e;
                    break;
                }
                alpha *= 0.5;
                if alpha < 1e-8 {
                    if norm0 < 1e3 * TOLERANCE {
                        return Ok((x, eval, iterations));
                    }
                    return Err(StaticsError::Diverged {
                        iterations,
                        residual: eval.residual.amax(),
                    });
                }
            }
        }
        Ok((x, eval, iterations))
    }
}

fn pose_of(x: &Vector3<f64>) -> HullPose {
    HullPose {
        clearance_m: x[0],
        pitch_rad: x[1],
        roll_rad: x[2],
    }
}

/// Convergence of the pose: every relative residual below this (the loop's inner solves are
/// converged to ~1e-14, so the bare statics' 1e-13 is not always reachable).
const TOLERANCE: f64 = 1e-12;
const MAX_ITERATIONS: usize = 60;
/// Convergence of the tensioner extension between closures, m.
const CLOSURE_TOLERANCE_M: f64 = 1e-9;
const MAX_CLOSURES: usize = 30;

fn solve_impl(
    vehicle: &Vehicle,
    track: &Track,
    given: Option<PerSideStrandTensions>,
) -> Result<TrackEquilibrium, StaticsError> {
    let mut on_track = vehicle.stations.clone();
    for st in &mut on_track {
        st.wheel.radius_m += track.thickness_m();
    }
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
    let problem = Problem {
        vehicle,
        on_track,
        sides,
        given,
    };
    // Start: the bare statics of the vehicle standing on its track with the running gear on the
    // hull; the loop closed there with the tensioner's half preload as the top run's tension.
    let start = crate::solve(&augmented(vehicle, track))?;
    let mut x = Vector3::new(
        start.pose.clearance_m,
        start.pose.pitch_rad,
        start.pose.roll_rad,
    );
    let h0 = |s: Side| match (given, track.tensioner.kind) {
        (Some(g), _) => {
            let t = match s {
                Side::Left => g.left,
                Side::Right => g.right,
            };
            t.top_n
        }
        (None, TensionerKind::Spring { preload_n, .. }) => 0.5 * preload_n,
        (None, TensionerKind::Fixed) => 0.0,
    };
    let betas: Vec<f64> = problem
        .on_track_loads(&pose_of(&x))?
        .iter()
        .map(|s| s.beta_rad)
        .collect();
    let mut ext: Vec<f64> = problem
        .sides
        .iter()
        .map(|s| {
            let bs: Vec<f64> = s.index.iter().map(|&i| betas[i]).collect();
            s.closure(&bs, h0(s.side))
        })
        .collect::<Result<_, _>>()?;
    let mut closures = 0;
    let mut iterations = 0;
    let mut prev: Option<(Vec<f64>, Vec<f64>)> = None;
    loop {
        let (xn, eval, its) = problem.newton(x, &ext)?;
        x = xn;
        iterations += its;
        closures += 1;
        let betas: Vec<f64> = eval.stations.iter().map(|s| s.beta_rad).collect();
        let new_ext: Vec<f64> = problem
            .sides
            .iter()
            .zip(&eval.sides)
            .map(|(s, st)| {
                let bs: Vec<f64> = s.index.iter().map(|&i| betas[i]).collect();
                s.closure(&bs, st.report.top_run_horizontal_tension_n)
            })
            .collect::<Result<_, _>>()?;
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
        // Secant on each side's closure residual `r = closure(x) − x` (the plain iteration
        // contracts by only ~0.5–0.8 a pass), kept within ten plain steps.
        let half = 0.5 * track.tensioner.travel_m;
        let next: Vec<f64> = (0..ext.len())
            .map(|k| {
                let r = new_ext[k] - ext[k];
                let step = match prev {
                    Some((ref e0, ref r0)) if (r - r0[k]).abs() > 1e-15 => {
                        let s: f64 = -r * (ext[k] - e0[k]) / (r - r0[k]);
                        s.clamp(-10.0 * r.abs(), 10.0 * r.abs())
                    }
                    _ => r,
                };
                (ext[k] + step).clamp(-half, half)
            })
            .collect();
        prev = Some((
            ext.clone(),
            new_ext.iter().zip(&ext).map(|(a, b)| a - b).collect(),
        ));
        ext = next;
    }
}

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
