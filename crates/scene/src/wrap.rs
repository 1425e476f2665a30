//! Geometric wrapping of a track loop in the plane of the track (hull x, z): the belt around the
//! running gear's circles (tangent runs and arcs, the convex hull of the circles), the shoe-by-shoe
//! placement of the pins at the true chord lengths, and the closure of the loop by the tensioner.
//!
//! Used by the scene checks (too few shoes, a tensioner that cannot reach) at the design pose, and by
//! the simulation to lay out the loop at its start pose.

use std::f64::consts::{PI, TAU};

/// What a circle of the belt belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    /// The drive sprocket.
    Sprocket,
    /// The idler.
    Idler,
    /// Road wheel, 0-based index from the front.
    RoadWheel(usize),
    /// Return roller, 0-based index in the scene's order.
    Roller(usize),
}

/// A circle the pin line wraps: centre (hull x, z) and the radius of the pin line around it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Circle {
    /// Hull x, m.
    pub x: f64,
    /// Hull z, m.
    pub z: f64,
    /// Pin-line radius, m.
    pub r: f64,
    /// Owner.
    pub part: Part,
}

#[derive(Clone, Debug)]
enum Seg {
    Line {
        a: [f64; 2],
        b: [f64; 2],
    },
    Arc {
        c: [f64; 2],
        r: f64,
        a0: f64,
        sweep: f64,
    },
    /// A polyline (the sagged top run) with the arc length at each of its points.
    Poly {
        pts: Vec<[f64; 2]>,
        cum: Vec<f64>,
    },
}

impl Seg {
    fn len(&self) -> f64 {
        match self {
            Seg::Line { a, b } => (b[0] - a[0]).hypot(b[1] - a[1]),
            Seg::Arc { r, sweep, .. } => r * sweep,
            Seg::Poly { cum, .. } => *cum.last().unwrap_or(&0.0),
        }
    }
    fn at(&self, s: f64) -> [f64; 2] {
        match self {
            Seg::Line { a, b } => {
                let l = self.len().max(1e-300);
                let f = s / l;
                [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])]
            }
            Seg::Arc { c, r, a0, .. } => {
                let a = a0 + s / r;
                [c[0] + r * a.cos(), c[1] + r * a.sin()]
            }
            Seg::Poly { pts, cum } => {
                let k = match cum.binary_search_by(|x| x.partial_cmp(&s).unwrap()) {
                    Ok(k) => k.min(pts.len() - 2),
                    Err(k) => k.saturating_sub(1).min(pts.len() - 2),
                };
                let (a, b) = (pts[k], pts[k + 1]);
                let f = (s - cum[k]) / (cum[k + 1] - cum[k]).max(1e-300);
                [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])]
            }
        }
    }
}

/// The weight and tension of a loop's top run, for its sag.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sag {
    /// Weight of the chain per length of pin line, N/m.
    pub weight_n_per_m: f64,
    /// Horizontal tension in the top run, N.
    pub tension_n: f64,
    /// Pin spacing of a shoe, m: a shoe lying on a road wheel's top has its pins on a circle of
    /// `hypot(r, spacing/2)` about the wheel (`r` the flat run's pin-line radius).
    pub shoe_pin_spacing_m: f64,
}

impl Sag {
    /// The sag of `track`'s top run: its links' weight over the pitch, and half the tensioner's
    /// preload as the tension (two strands leave the idler). `None` for a fixed tensioner, whose
    /// tension the geometry alone does not give.
    pub fn of(track: &crate::Track) -> Option<Sag> {
        match track.tensioner.kind {
            crate::TensionerKind::Spring { preload_n, .. } if preload_n > 0.0 => Some(Sag {
                weight_n_per_m: track.link_mass_kg() * tracksim_suspension::STANDARD_GRAVITY_MPS2
                    / track.pitch_m,
                tension_n: 0.5 * preload_n,
                shoe_pin_spacing_m: track.shoe_pin_spacing_m,
            }),
            _ => None,
        }
    }
}

/// The pin line of a loop: a closed counter-clockwise path in the (x, z) plane (bottom run
/// forwards, top run backwards), starting at the bottom of its lowest circle.
#[derive(Clone, Debug)]
pub struct Belt {
    segs: Vec<Seg>,
    starts: Vec<f64>,
    /// Length of the path, m.
    pub length_m: f64,
    /// Circles in the order the belt touches them (from the start), with the arc angle wrapped, rad.
    pub wrapped: Vec<(Circle, f64)>,
}

fn norm_angle(a: f64) -> f64 {
    a.rem_euclid(TAU)
}

impl Belt {
    /// The convex hull of the circles (gift wrapping), as a belt that keeps them all on its left.
    pub fn around(circles: &[Circle]) -> Result<Belt, String> {
        if circles.len() < 2 {
            return Err("a loop needs at least two wheels to wrap".into());
        }
        // The lowest point of the hull starts the bottom run (ties: the rear-most circle, so that the
        // others follow as the belt runs forwards).
        let lowest = circles
            .iter()
            .map(|c| c.z - c.r)
            .fold(f64::INFINITY, f64::min);
        let start = (0..circles.len())
            .filter(|&i| circles[i].z - circles[i].r - lowest < 1e-9)
            .min_by(|&a, &b| circles[a].x.partial_cmp(&circles[b].x).unwrap())
            .unwrap();

        let mut order = vec![start];
        let mut dirs = vec![];
        let mut cur = start;
        let mut theta = 0.0; // travel direction at the start: +x
        for _ in 0..=circles.len() {
            let ci = circles[cur];
            let mut best: Option<(usize, f64, f64, f64)> = None; // (j, turn, phi, tangent length)
            for (j, cj) in circles.iter().enumerate() {
                if j == cur {
                    continue;
                }
                let d = [cj.x - ci.x, cj.z - ci.z];
                let dl = d[0].hypot(d[1]);
                if dl <= (ci.r - cj.r).abs() + 1e-12 {
                    continue; // one inside the other
                }
                let psi = d[1].atan2(d[0]);
                let phi = psi + ((ci.r - cj.r) / dl).asin();
                let mut turn = norm_angle(phi - theta);
                if turn > TAU - 1e-9 {
                    turn = 0.0;
                }
                let tl = (dl * dl - (ci.r - cj.r).powi(2)).max(0.0).sqrt();
                let better = match best {
                    None => true,
                    Some((_, bt, _, bl)) => turn < bt - 1e-9 || (turn < bt + 1e-9 && tl < bl),
                };
                if better {
                    best = Some((j, turn, phi, tl));
                }
            }
            let (j, _, phi, _) = best.ok_or("cannot wrap the wheels")?;
            dirs.push(phi);
            theta = phi;
            cur = j;
            if j == start {
                break;
            }
            order.push(j);
        }
        if cur != start {
            return Err("the belt around the wheels does not close".into());
        }
        // Segments: start at the bottom of circle `start` (angle −π/2), arc to the first exit, line,
        // arc, … and the last arc back to −π/2 on the start circle.
        let n = order.len();
        let mut segs = Vec::new();
        let mut wrapped = Vec::new();
        let mut entry = -PI / 2.0;
        for k in 0..n {
            let c = circles[order[k]];
            let exit = dirs[k] - PI / 2.0;
            let sweep = if k == 0 {
                norm_angle(exit - entry)
            } else {
                let s = norm_angle(exit - entry);
                if s > TAU - 1e-9 { 0.0 } else { s }
            };
            let sweep = if sweep > TAU - 1e-9 { 0.0 } else { sweep };
            segs.push(Seg::Arc {
                c: [c.x, c.z],
                r: c.r,
                a0: entry,
                sweep,
            });
            wrapped.push((c, sweep));
            let next = circles[order[(k + 1) % n]];
            let a = [c.x + c.r * exit.cos(), c.z + c.r * exit.sin()];
            let b = [next.x + next.r * exit.cos(), next.z + next.r * exit.sin()];
            segs.push(Seg::Line { a, b });
            entry = exit;
        }
        // Back on the start circle: arc from the last entry to the bottom.
        let c = circles[start];
        let sweep = norm_angle(-PI / 2.0 - entry);
        let sweep = if sweep > TAU - 1e-9 { 0.0 } else { sweep };
        segs.push(Seg::Arc {
            c: [c.x, c.z],
            r: c.r,
            a0: entry,
            sweep,
        });
        wrapped[0].1 += sweep;
        Ok(Belt::from_segs(segs, wrapped))
    }

    /// The belt of `segs` in order, with each segment's start and the total length.
    fn from_segs(segs: Vec<Seg>, wrapped: Vec<(Circle, f64)>) -> Belt {
        let mut starts = Vec::with_capacity(segs.len());
        let mut total = 0.0;
        for s in &segs {
            starts.push(total);
            total += s.len();
        }
        Belt {
            segs,
            starts,
            length_m: total,
            wrapped,
        }
    }

    /// The belt with its top run hanging under its weight: from the top of the first circle the
    /// belt passes over (heading rearwards) to the top of the last, the pin line is the shape of
    /// least potential energy at the given horizontal tension that stays above every circle
    /// (`H·z″ = w` between supports; it rests on return rollers and, without rollers, on the road
    /// wheels, and leaves the end circles tangentially). The convex belt's straight top run is
    /// what an infinite tension would give; a real chain sags, and a start without the sag makes
    /// the loop settle it in (docs/track.md, "Wrapping"). Solved exactly on a 1 cm grid in x
    /// (the parabola plus the least concave majorant of the supports above it). Unchanged when no
    /// arc passes a circle's top.
    pub fn sagged(self, circles: &[Circle], sag: &Sag) -> Belt {
        // Arc-length positions where the belt passes over a circle's top heading −x (angle π/2),
        // or, for an arc that starts just past (ends just before) the top because the run leaves
        // it downwards, its start (end).
        let mut tops = Vec::new();
        for (k, seg) in self.segs.iter().enumerate() {
            if let Seg::Arc { r, a0, sweep, .. } = seg {
                let d = norm_angle(PI / 2.0 - a0);
                let off = if d <= *sweep + 1e-12 {
                    Some(d.min(*sweep))
                } else if d - sweep < PI / 4.0 {
                    Some(*sweep)
                } else if TAU - d < PI / 4.0 {
                    Some(0.0)
                } else {
                    None
                };
                if let Some(off) = off {
                    tops.push((k, off * r));
                }
            }
        }
        if tops.len() < 2 {
            return self;
        }
        let ((ka, sa), (kb, sb)) = (tops[0], tops[tops.len() - 1]);
        let (a, b) = (self.segs[ka].at(sa), self.segs[kb].at(sb));
        // A bottom run longer than a kilometre is no vehicle's (validation refuses one): no sag.
        if kb <= ka || a[0] - b[0] < 1e-3 || a[0] - b[0] >= 1000.0 || (a[0] - b[0]).is_nan() {
            return self;
        }
        let n = (((a[0] - b[0]) / 0.01).ceil() as usize).max(8);
        let dx = (a[0] - b[0]) / n as f64;
        let xs: Vec<f64> = (0..=n).map(|i| a[0] - i as f64 * dx).collect();
        let floor: Vec<f64> = xs
            .iter()
            .map(|&x| {
                circles
                    .iter()
                    .map(|c| match c.part {
                        Part::RoadWheel(_) => (c, c.r.hypot(0.5 * sag.shoe_pin_spacing_m)),
                        _ => (c, c.r),
                    })
                    .filter(|(c, r)| (x - c.x).abs() < *r)
                    .map(|(c, r)| c.z + (r * r - (x - c.x).powi(2)).sqrt())
                    .fold(f64::NEG_INFINITY, f64::max)
            })
            .collect();
        // With z = p + u, p the free hanging parabola between the ends (p″ = w/H), the
        // obstacle problem becomes u″ = 0 off the supports, u ≥ floor − p, u = 0 at the ends:
        // its solution is the least concave majorant, the upper hull of the points.
        let l = a[0] - b[0];
        let k = sag.weight_n_per_m / (2.0 * sag.tension_n);
        // A free sag deeper than 100 m (a preload of next to nothing) has no meaning here, and
        // its arithmetic overflows: leave the run straight, as a fixed tensioner's.
        let depth = k * l * l / 4.0;
        if depth.is_nan() || depth >= 100.0 {
            return self;
        }
        let p: Vec<f64> = xs
            .iter()
            .map(|&x| {
                let t = a[0] - x;
                a[1] + (b[1] - a[1]) * t / l - k * t * (l - t)
            })
            .collect();
        let mut hull: Vec<(f64, f64)> = Vec::new(); // (t, u), t increasing
        for i in 0..=n {
            let t = a[0] - xs[i];
            let u = if i == 0 || i == n {
                0.0
            } else if floor[i].is_finite() {
                floor[i] - p[i]
            } else {
                continue;
            };
            while hull.len() >= 2 {
                let (t1, u1) = hull[hull.len() - 2];
                let (t2, u2) = hull[hull.len() - 1];
                // Drop the middle point if it lies on or below the segment from 1 to the new one.
                if (u2 - u1) * (t - t1) <= (u - u1) * (t2 - t1) {
                    hull.pop();
                } else {
                    break;
                }
            }
            hull.push((t, u));
        }
        let mut z = vec![0.0; n + 1];
        let mut j = 0;
        for i in 0..=n {
            let t = a[0] - xs[i];
            while j + 2 < hull.len() && hull[j + 1].0 < t {
                j += 1;
            }
            let ((t1, u1), (t2, u2)) = (hull[j], hull[(j + 1).min(hull.len() - 1)]);
            let u = if t2 > t1 {
                u1 + (u2 - u1) * (t - t1) / (t2 - t1)
            } else {
                u1
            };
            z[i] = p[i] + u;
        }
        let pts: Vec<[f64; 2]> = xs.iter().zip(&z).map(|(&x, &z)| [x, z]).collect();
        let mut cum = vec![0.0];
        for w in pts.windows(2) {
            let l = cum.last().unwrap() + (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
            cum.push(l);
        }
        let mut segs = Vec::with_capacity(self.segs.len());
        segs.extend(self.segs[..ka].iter().cloned());
        if let Seg::Arc { c, r, a0, .. } = self.segs[ka] {
            segs.push(Seg::Arc {
                c,
                r,
                a0,
                sweep: sa / r,
            });
        }
        segs.push(Seg::Poly { pts, cum });
        if let Seg::Arc { c, r, a0, sweep } = self.segs[kb] {
            segs.push(Seg::Arc {
                c,
                r,
                a0: a0 + sb / r,
                sweep: sweep - sb / r,
            });
        }
        segs.extend(self.segs[kb + 1..].iter().cloned());
        Belt::from_segs(segs, self.wrapped)
    }

    /// The point at arc length `s` from the start (taken modulo the length).
    pub fn at(&self, s: f64) -> [f64; 2] {
        let s = s.rem_euclid(self.length_m);
        let k = match self.starts.binary_search_by(|x| x.total_cmp(&s)) {
            Ok(k) => k,
            Err(k) => k.saturating_sub(1),
        };
        self.segs[k].at(s - self.starts[k])
    }

    /// Pins placed from the start at the given chord lengths in turn (`count` chords): their arc
    /// positions and points. The last pin ends the last chord.
    pub fn place(&self, chords: &[f64], count: usize) -> Vec<(f64, [f64; 2])> {
        let mut out = Vec::with_capacity(count + 1);
        let mut s = 0.0;
        let mut p = self.at(0.0);
        out.push((s, p));
        for k in 0..count {
            let c = chords[k % chords.len()];
            // |P(s') − P(s)| grows with s' over less than half a loop; the chord never exceeds the
            // arc, so the root lies in [s + c, s + 2c] for any sensible wheel radius.
            let (lo, hi) = (s + c * (1.0 - 1e-12), s + 2.0 * c);
            let overrun = |t: f64| {
                let q = self.at(t);
                (q[0] - p[0]).hypot(q[1] - p[1]) - c
            };
            s = bisection(overrun, |v| v < 0.0, lo, hi);
            p = self.at(s);
            out.push((s, p));
        }
        out
    }

    /// Arc length by which `count` chords overrun the loop (positive: the chain is longer than the
    /// path, the loop needs the idler further out).
    pub fn closure_m(&self, chords: &[f64], count: usize) -> f64 {
        let pins = self.place(chords, count);
        pins.last().unwrap().0 - self.length_m
    }
}

/// Bisection of `[lo, hi]` in 60 halvings, keeping the half whose left end `left` accepts (`left`
/// takes `f`'s value: true on `lo`'s side of the root, false beyond it; `f` monotone). The result
/// is that of plain bisection, bit for bit, which the drives depend on (docs/simulation.md,
/// "Building the world"), but `f` is evaluated only where the answer is not already known: a
/// regula falsi first brackets the root to 1e-13 of `hi − lo`, and every midpoint more than 1e-11
/// of `hi − lo` outside that bracket falls on its known side.
fn bisection(mut f: impl FnMut(f64) -> f64, left: impl Fn(f64) -> bool, lo: f64, hi: f64) -> f64 {
    // `f` is monotone only down to its rounding: the loop's overrun, summed over 160 chained pin
    // positions, flips sign within ~1e-14 m of its root. Midpoints that close to the root are
    // evaluated, as plain bisection evaluated them.
    let (p, q) = bracket(&mut f, &left, lo, hi);
    let margin = 1e-11 * (hi - lo);
    let (p, q) = (p - margin, q + margin);
    let (mut a, mut b) = (lo, hi);
    for _ in 0..60 {
        let m = 0.5 * (a + b);
        let is_left = if m <= p {
            true
        } else if m >= q {
            false
        } else {
            left(f(m))
        };
        if is_left {
            if m == a {
                break;
            }
            a = m;
        } else {
            if m == b {
                break;
            }
            b = m;
        }
    }
    0.5 * (a + b)
}

/// `(p, q)` with `p` on `lo`'s side of the root and `q` beyond it, `q − p` within 1e-13 of
/// `hi − lo` (Illinois regula falsi); `(lo, hi)` itself when `f` does not change side in it.
fn bracket(
    f: &mut impl FnMut(f64) -> f64,
    left: &impl Fn(f64) -> bool,
    lo: f64,
    hi: f64,
) -> (f64, f64) {
    let (mut a, mut b) = (lo, hi);
    let (mut fa, mut fb) = (f(a), f(b));
    if !left(fa) || left(fb) {
        return (lo, hi);
    }
    let tol = 1e-13 * (hi - lo);
    // The end kept twice in a row has its value halved (Illinois), so the bracket closes from both.
    let mut kept = 0i8;
    for _ in 0..100 {
        if b - a <= tol {
            break;
        }
        let mut x = b - fb * (b - a) / (fb - fa);
        if !(x > a && x < b) {
            x = 0.5 * (a + b);
        }
        let fx = f(x);
        if left(fx) {
            a = x;
            fa = fx;
            if kept == 1 {
                fb *= 0.5;
            }
            kept = 1;
        } else {
            b = x;
            fb = fx;
            if kept == -1 {
                fa *= 0.5;
            }
            kept = -1;
        }
    }
    (a, b)
}

/// The pin-line radius of a shoe wrapped on a wheel whose running surface has `radius_m`: the shoe's
/// inner face lies `inner_m` above its pin line and its pins are `shoe_pins_m` apart, so a shoe
/// tangent to the wheel has its pins on this circle.
pub fn wrapped_pin_radius(radius_m: f64, inner_m: f64, shoe_pins_m: f64) -> f64 {
    (radius_m + inner_m).hypot(0.5 * shoe_pins_m)
}

/// The radius of the pin circle of a sprocket with `teeth` teeth that takes one shoe (pins `ls` apart)
/// and one connector (pins `lc` apart) per tooth: `2·asin(ls/2R) + 2·asin(lc/2R) = 2π/teeth`.
pub fn sprocket_pitch_radius(teeth: u32, ls: f64, lc: f64) -> f64 {
    let target = TAU / teeth as f64;
    let f = |r: f64| 2.0 * (ls / (2.0 * r)).asin() + 2.0 * (lc / (2.0 * r)).asin() - target;
    let (mut lo, mut hi) = (0.5 * ls.max(lc) + 1e-12, 100.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Result of closing a loop with the tensioner.
#[derive(Clone, Debug)]
pub struct Closure {
    /// Tensioner extension from its nominal position that closes the loop, m (positive outwards).
    pub extension_m: f64,
    /// The belt at that extension.
    pub belt: Belt,
}

/// Why a loop does not close.
#[derive(Clone, Debug, PartialEq)]
pub struct ClosureError {
    /// Shoes that would close the loop with the idler at its nominal position (fractional).
    pub shoes_nominal: f64,
    /// Shoes that close the loop at the innermost and outermost tensioner positions (fractional).
    pub shoes_range: [f64; 2],
}

/// Find the tensioner extension in `[lo, hi]` at which `shoes` shoes (pins `ls` and `lc` apart in
/// turn) close the belt around `circles(extension)`, its top run hanging as `sag` says ([`Belt::sagged`]).
pub fn close_loop(
    circles: impl Fn(f64) -> Vec<Circle>,
    shoes: u32,
    ls: f64,
    lc: f64,
    lo: f64,
    hi: f64,
    sag: Option<&Sag>,
) -> Result<Result<Closure, ClosureError>, String> {
    let chords = [ls, lc];
    let count = 2 * shoes as usize;
    let pitch = ls + lc;
    let err = |x: f64| -> Result<(f64, Belt), String> {
        let cs = circles(x);
        let mut belt = Belt::around(&cs)?;
        if let Some(sag) = sag {
            belt = belt.sagged(&cs, sag);
        }
        Ok((belt.closure_m(&chords, count), belt))
    };
    let (e_lo, _) = err(lo)?;
    let (e_hi, _) = err(hi)?;
    if e_lo.signum() == e_hi.signum() && e_lo != 0.0 && e_hi != 0.0 {
        let (e0, _) = err(0.0)?;
        let n = shoes as f64;
        return Ok(Err(ClosureError {
            shoes_nominal: n - e0 / pitch,
            shoes_range: [n - e_lo / pitch, n - e_hi / pitch],
        }));
    }
    // The overrun falls as the idler moves out (the path grows). A failure of `err` at any point
    // evaluated is returned, as the plain bisection's `?` returned it.
    let mut failed = None;
    let x = bisection(
        |x| {
            err(x).map(|(e, _)| e).unwrap_or_else(|e| {
                failed = Some(e);
                0.0
            })
        },
        |v| v.signum() == e_lo.signum(),
        lo,
        hi,
    );
    if let Some(e) = failed {
        return Err(e);
    }
    let (_, belt) = err(x)?;
    Ok(Ok(Closure {
        extension_m: x,
        belt,
    }))
}

/// The circles one side's pin line wraps, in hull (x, z): road wheels at the arm angles `betas` (one per
/// station of `stations`, from the front), the idler moved `extension_m` along the tensioner, the
/// sprocket and the return rollers.
///
/// Radii: a road wheel's is its radius plus the pad's inner height (the pin line of a flat run under
/// it); the idler's and the rollers' that of a shoe wrapped on them ([`wrapped_pin_radius`]); the
/// sprocket's is its pin circle.
pub fn circles(
    track: &crate::Track,
    stations: &[crate::Station],
    betas: &[f64],
    extension_m: f64,
) -> Vec<Circle> {
    let hin = track.inner_height_m();
    let ls = track.shoe_pin_spacing_m;
    let mut out = Vec::new();
    for (i, (st, b)) in stations.iter().zip(betas).enumerate() {
        let c = st.wheel_centre_m(*b);
        out.push(Circle {
            x: c.x,
            z: c.z,
            r: st.wheel.radius_m + hin,
            part: Part::RoadWheel(i),
        });
    }
    let d = track.tensioner.direction_rad;
    let id = &track.idler;
    out.push(Circle {
        x: id.x_m + extension_m * d.cos(),
        z: id.z_m + extension_m * d.sin(),
        r: wrapped_pin_radius(id.radius_m, hin, ls),
        part: Part::Idler,
    });
    let sp = &track.sprocket;
    out.push(Circle {
        x: sp.x_m,
        z: sp.z_m,
        r: sp.pitch_radius_m,
        part: Part::Sprocket,
    });
    for (i, r) in track.return_rollers.iter().enumerate() {
        out.push(Circle {
            x: r.x_m,
            z: r.z_m,
            r: wrapped_pin_radius(r.radius_m, hin, ls),
            part: Part::Roller(i),
        });
    }
    out
}

/// The loop closed at the design pose: level hull at the design clearance, every left road wheel
/// on the track on flat ground. `None` when the pose is unknown (no design clearance) or a wheel
/// cannot reach the ground there.
pub fn design_closure(
    track: &crate::Track,
    vehicle: &crate::Vehicle,
) -> Option<Result<Result<Closure, ClosureError>, String>> {
    let clearance = vehicle.hull.design_clearance_m?;
    let stations: Vec<_> = vehicle.side(crate::Side::Left).cloned().collect();
    let mut betas = Vec::new();
    for st in &stations {
        let z = st.wheel.radius_m + track.thickness_m() - clearance;
        let s = (st.pivot_m.z - z) / st.arm.length_m;
        if !(-1.0..=1.0).contains(&s) {
            return None;
        }
        betas.push(s.asin());
    }
    let half = 0.5 * track.tensioner.travel_m;
    Some(close_loop(
        |x| circles(track, &stations, &betas, x),
        track.shoes_per_side,
        track.shoe_pin_spacing_m,
        track.connector_pin_spacing_m,
        -half,
        half,
        Sag::of(track).as_ref(),
    ))
}

/// The message for a loop that does not close: how many shoes would.
pub fn closure_message(track: &crate::Track, e: &ClosureError) -> String {
    let n = track.shoes_per_side;
    let half = 0.5 * track.tensioner.travel_m;
    let [a, b] = e.shoes_range;
    let (lo, hi) = (a.min(b), a.max(b));
    let fits = if lo.ceil() <= hi.floor() {
        if lo.ceil() == hi.floor() {
            format!("use {} shoes", lo.ceil())
        } else {
            format!("use {} to {} shoes", lo.ceil(), hi.floor())
        }
    } else {
        "no whole number of shoes fits that travel: move the idler or give the tensioner more travel"
            .to_string()
    };
    format!(
        "{n} shoes of pitch {p} m cannot close the loop: with the idler at its nominal position the loop takes {n0:.2} shoes, and the tensioner's travel (±{half} m) covers {lo:.2} to {hi:.2} shoes; {fits}",
        p = track.pitch_m,
        n0 = e.shoes_nominal,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(x: f64, z: f64, r: f64, part: Part) -> Circle {
        Circle { x, z, r, part }
    }

    /// 1 kN/m at 10 kN: a free mid-span sag of 0.2 m over 4 m.
    fn test_sag() -> Sag {
        Sag {
            weight_n_per_m: 1000.0,
            tension_n: 10e3,
            shoe_pin_spacing_m: 0.1,
        }
    }

    /// The top run between two small circles (a wheel far below) hangs as the free parabola:
    /// mid-span sag `w·L²/(8H)` and extra length `8d²/(3L)` (the closed forms of `H·z″ = w` with both
    /// ends fixed; the ends' 1 cm circles shorten the free span by a few mm).
    #[test]
    fn a_free_top_run_sags_as_the_parabola() {
        let cs = [
            c(0.0, 0.49, 0.01, Part::Sprocket),
            c(4.0, 0.49, 0.01, Part::Idler),
            c(2.0, -2.0, 0.3, Part::RoadWheel(0)),
        ];
        let belt = Belt::around(&cs).unwrap();
        let sag = test_sag();
        let hung = belt.clone().sagged(&cs, &sag);
        let d = 1000.0 * 16.0 / (8.0 * 10e3);
        let lowest = (0..=20000)
            .map(|i| hung.at(i as f64 * hung.length_m / 20000.0))
            .filter(|p| (p[0] - 2.0).abs() < 0.005 && p[1] > 0.0)
            .map(|p| p[1])
            .fold(f64::INFINITY, f64::min);
        assert!(
            (0.5 - lowest - d).abs() < 2e-3,
            "sag {} vs {d}",
            0.5 - lowest
        );
        let extra = hung.length_m - belt.length_m;
        let expected = 8.0 * d * d / (3.0 * 4.0);
        assert!(
            (extra / expected - 1.0).abs() < 0.02,
            "{extra} vs {expected}"
        );
    }

    /// Without rollers the sagging top run rests on a road wheel whose top lies above the free
    /// parabola, and never passes through it.
    #[test]
    fn a_sagging_top_run_rests_on_a_wheel_below_it() {
        let cs = [
            c(0.0, 0.49, 0.01, Part::Sprocket),
            c(4.0, 0.49, 0.01, Part::Idler),
            c(2.0, -0.2, 0.5, Part::RoadWheel(0)),
        ];
        let sag = test_sag();
        let hung = Belt::around(&cs).unwrap().sagged(&cs, &sag);
        let r = 0.5_f64.hypot(0.05);
        let mut touch = f64::INFINITY;
        for i in 0..=4000 {
            let p = hung.at(i as f64 * hung.length_m / 4000.0);
            if p[1] > 0.0 && (p[0] - 2.0).abs() < r {
                let top = -0.2 + (r * r - (p[0] - 2.0).powi(2)).sqrt();
                assert!(p[1] >= top - 1e-9, "through the wheel at x {}", p[0]);
                touch = touch.min(p[1] - top);
            }
        }
        // Free, the parabola would sag 0.2 m to z = 0.3; the pins of a shoe on the wheel top are
        // at 0.3025.
        assert!(touch < 1e-6, "does not rest on the wheel: {touch}");
    }

    #[test]
    fn two_equal_circles_make_a_stadium() {
        let belt = Belt::around(&[
            c(0.0, 0.0, 0.5, Part::RoadWheel(0)),
            c(2.0, 0.0, 0.5, Part::Idler),
        ])
        .unwrap();
        assert!(
            (belt.length_m - (4.0 + PI)).abs() < 1e-12,
            "{}",
            belt.length_m
        );
        let p = belt.at(1.0);
        assert!((p[0] - 1.0).abs() < 1e-12 && (p[1] + 0.5).abs() < 1e-12);
    }

    #[test]
    fn colinear_bottom_wheels_are_all_on_the_belt() {
        let circles: Vec<_> = (0..5)
            .map(|i| c(i as f64, 0.0, 0.3, Part::RoadWheel(i)))
            .chain([c(2.0, 1.0, 0.3, Part::Roller(0))])
            .collect();
        let belt = Belt::around(&circles).unwrap();
        assert_eq!(belt.wrapped.len(), 6);
    }

    #[test]
    #[ignore]
    fn print_scene_closures() {
        for name in [
            "paper-7wheel-torsion",
            "heavy-6wheel-hybrid",
            "m113-double-pin",
        ] {
            let path = format!("{}/../../scenes/{name}.toml", env!("CARGO_MANIFEST_DIR"));
            let text = std::fs::read_to_string(&path).unwrap();
            let mut file = crate::parse_file(&path, &text).unwrap();
            let Some(t) = file.track.as_mut() else {
                continue;
            };
            t.tensioner.travel_m = 10.0;
            let n = t.shoes_per_side;
            let Ok(scene) = crate::resolve::Resolver {
                file: &path,
                base_dir: None,
            }
            .scene(name, &text, file) else {
                println!("{name}: does not resolve");
                continue;
            };
            let track = scene.track.unwrap();
            let c = design_closure(&track, &scene.vehicle).unwrap().unwrap();
            match c {
                Ok(c) => println!(
                    "{name}: {n} shoes close at extension {:+.4} m, belt {:.4} m = {:.3} pitches; wrapped {:?}",
                    c.extension_m,
                    c.belt.length_m,
                    c.belt.length_m / track.pitch_m,
                    c.belt
                        .wrapped
                        .iter()
                        .map(|(c, a)| (c.part, a.to_degrees()))
                        .collect::<Vec<_>>()
                ),
                Err(e) => println!("{name}: {e:?}"),
            }
        }
    }

    /// Plain bisection, as `place` and `close_loop` did it before `bisection`.
    fn plain(f: impl Fn(f64) -> f64, left: impl Fn(f64) -> bool, lo: f64, hi: f64) -> f64 {
        let (mut a, mut b) = (lo, hi);
        for _ in 0..60 {
            let m = 0.5 * (a + b);
            if left(f(m)) {
                a = m;
            } else {
                b = m;
            }
        }
        0.5 * (a + b)
    }

    #[test]
    fn the_reference_loops_pins_are_plain_bisections_bit_for_bit() {
        for name in [
            "paper-7wheel-torsion",
            "heavy-6wheel-hybrid",
            "m113-double-pin",
        ] {
            let path = format!("{}/../../scenes/{name}.toml", env!("CARGO_MANIFEST_DIR"));
            let scene = crate::load(&path).unwrap();
            let track = scene.track.unwrap();
            let c = design_closure(&track, &scene.vehicle)
                .unwrap()
                .unwrap()
                .unwrap();
            let chords = [track.shoe_pin_spacing_m, track.connector_pin_spacing_m];
            let n = 2 * track.shoes_per_side as usize;
            let fast = c.belt.place(&chords, n);
            // `place` as it was, with plain bisection.
            let (mut s, mut p) = (0.0, c.belt.at(0.0));
            for (k, (sf, pf)) in fast.iter().enumerate().skip(1) {
                let ch = chords[(k - 1) % 2];
                let dist = |t: f64| {
                    let q = c.belt.at(t);
                    (q[0] - p[0]).hypot(q[1] - p[1]) - ch
                };
                s = plain(dist, |v| v < 0.0, s + ch * (1.0 - 1e-12), s + 2.0 * ch);
                p = c.belt.at(s);
                assert_eq!(
                    (sf.to_bits(), pf[0].to_bits(), pf[1].to_bits()),
                    (s.to_bits(), p[0].to_bits(), p[1].to_bits()),
                    "{name}: pin {k}"
                );
            }
        }
    }

    #[test]
    fn closures_off_the_design_pose_are_plain_bisections_bit_for_bit() {
        let path = format!(
            "{}/../../scenes/heavy-6wheel-hybrid.toml",
            env!("CARGO_MANIFEST_DIR")
        );
        let scene = crate::load(&path).unwrap();
        let track = scene.track.unwrap();
        let stations: Vec<_> = scene.vehicle.side(crate::Side::Left).cloned().collect();
        let chords = [track.shoe_pin_spacing_m, track.connector_pin_spacing_m];
        let n = 2 * track.shoes_per_side as usize;
        let sag = Sag::of(&track);
        let half = 0.5 * track.tensioner.travel_m;
        let mut bad = Vec::new();
        // Start poses about the design's: every arm angle its own, in steps of 1e-4 rad.
        for k in 0..30 {
            let betas: Vec<f64> = (0..stations.len())
                .map(|i| 0.35 + 1e-4 * ((k * (i + 3)) % 17) as f64)
                .collect();
            let err = |x: f64| {
                let cs = circles(&track, &stations, &betas, x);
                let mut belt = Belt::around(&cs).unwrap();
                if let Some(sag) = &sag {
                    belt = belt.sagged(&cs, sag);
                }
                belt.closure_m(&chords, n)
            };
            let e_lo = err(-half);
            let slow = plain(err, |v| v.signum() == e_lo.signum(), -half, half);
            let fast = close_loop(
                |x| circles(&track, &stations, &betas, x),
                track.shoes_per_side,
                chords[0],
                chords[1],
                -half,
                half,
                sag.as_ref(),
            )
            .unwrap()
            .unwrap()
            .extension_m;
            if fast.to_bits() != slow.to_bits() {
                bad.push((k, fast, slow));
            }
        }
        assert!(bad.is_empty(), "{bad:?}");
    }

    #[test]
    fn the_fast_bisection_gives_plain_bisections_result_bit_for_bit() {
        // Smooth, kinked (a belt's joins between runs and arcs are C1 at best), decreasing (the
        // loop closure falls as the idler moves out), and roots near the ends and far from zero.
        type Case = (Box<dyn Fn(f64) -> f64>, f64, f64);
        let cases: Vec<Case> = vec![
            (Box::new(|x| x * x * x - 2.0), 0.0, 2.0),
            (
                Box::new(|x| {
                    if x < 0.3 {
                        x - 0.5
                    } else {
                        -0.2 + 100.0 * (x - 0.3)
                    }
                }),
                0.0,
                1.0,
            ),
            (Box::new(|x| 1.0 - x), -3.0, 5.0),
            (Box::new(|x| (x - 14.123_456_789).sin()), 14.0, 14.2),
            (Box::new(|x| x - 1e-9), 0.0, 0.1),
        ];
        for (k, (f, lo, hi)) in cases.iter().enumerate() {
            let f0 = f(*lo);
            let left = |v: f64| v.signum() == f0.signum();
            let fast = bisection(f, left, *lo, *hi);
            let slow = plain(f, left, *lo, *hi);
            assert_eq!(fast.to_bits(), slow.to_bits(), "case {k}: {fast} vs {slow}");
        }
    }

    #[test]
    fn sprocket_radius_fits_the_chords() {
        // Chrono's M113 sprocket: 10 teeth, 0.0984 + 0.054 m: 0.2438 m (its "assembly radius" is 0.242).
        let r = sprocket_pitch_radius(10, 0.0984, 0.054);
        assert!((r - 0.24381).abs() < 1e-5, "{r}");
        let total = 10.0 * (2.0 * (0.0984 / (2.0 * r)).asin() + 2.0 * (0.054 / (2.0 * r)).asin());
        assert!((total - TAU).abs() < 1e-12);
    }

    #[test]
    fn pins_on_a_stadium_close_at_the_chord_length() {
        // Two equal circles of radius r, centres 2 m apart; 2·n chords of length c alternate. On
        // the straight runs chords equal arcs; the belt is closed by the walk when the chord
        // count times c matches the polygon's perimeter, which the walk must reproduce exactly.
        let belt = Belt::around(&[
            c(0.0, 0.0, 0.5, Part::RoadWheel(0)),
            c(2.0, 0.0, 0.5, Part::Idler),
        ])
        .unwrap();
        let pins = belt.place(&[0.1, 0.05], 40);
        for w in pins.windows(2) {
            let d = (w[1].1[0] - w[0].1[0]).hypot(w[1].1[1] - w[0].1[1]);
            assert!((d - 0.1).abs() < 1e-9 || (d - 0.05).abs() < 1e-9, "{d}");
        }
        // 40 chords totalling 3 m lie on the bottom run and the first arc: arc positions advance.
        assert!(pins.windows(2).all(|w| w[1].0 > w[0].0));
    }
}
