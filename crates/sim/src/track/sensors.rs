//! Track sensors. Pin tension is a physical force: for every loop body the Newton–Euler balance in
//! the track plane (its mass times its acceleration over the last step, its weight, the contact
//! forces the solver applied to it with their points, the bushing torques) leaves the two pin
//! forces; walking the loop, each pin force is the first one plus the running sum of the bodies'
//! net external forces, and the moment balances of all bodies fix that first force (least squares,
//! 2 unknowns from 2·shoes equations). No joint impulse is read: rapier's joint rows are
//! per-substep and Gram–Schmidt orthogonalised (`joint_constraint_helper.rs`, `finalize_constraints`).

use rapier3d_f64::prelude::*;
use tracksim_suspension::STANDARD_GRAVITY_MPS2 as G;

use super::side::TrackSide;

/// One side's track sensors.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TrackSideReport {
    /// Tension at each pin along the loop (pin `2k`: shoe `k+1` to its connector; pin `2k+1`:
    /// connector `k+1` to shoe `k+2`), N, from the bodies' balances.
    pub tension_n: Vec<f64>,
    /// Ground normal force on each shoe, N.
    pub shoe_ground_force_n: Vec<f64>,
    /// Mean pressure of each shoe's pad on the ground (force over pad area), Pa.
    pub shoe_pressure_pa: Vec<f64>,
    /// Tensioner spring force (outwards), N.
    pub tensioner_force_n: f64,
    /// Tensioner extension from the nominal idler position (outwards), m.
    pub tensioner_travel_m: f64,
    /// Top-strand tension implied by the statics of the idler and the chain wrapped on it: along
    /// the slide the spring balances the two strands and the weight; about the idler centre
    /// (frictionless, its contacts act through the centre) the strands' moments, at the pins' true
    /// moment arms, balance the wrapped bodies' weight, N.
    pub idler_balance_tension_n: f64,
    /// Tension at the first pin of the top run past the idler (the strand leaving the idler
    /// towards the rollers or the sprocket), N.
    pub idler_top_strand_tension_n: f64,
    /// Index of that pin.
    pub idler_top_strand_pin: usize,
    /// Largest pin separation, m.
    pub max_pin_gap_m: f64,
    /// Residual of the loop's force balance (net external force minus mass times acceleration,
    /// summed over the loop), N: a check of the contact readings.
    pub loop_force_residual_n: f64,
    /// Sum of the shoes' ground normal forces, N.
    pub ground_force_n: f64,
}

/// Sum over the contact pairs of `collider` of the force the contacts put on it (world), N, and
/// the moment of those forces about `about` (world), N·m.
fn contact_wrench(
    world: &PhysicsWorld,
    collider: ColliderHandle,
    about: Vector,
    dt: f64,
    moment: bool,
) -> (Vector, Vector) {
    let mut f = Vector::ZERO;
    let mut m = Vector::ZERO;
    let substeps = world.integration_parameters.num_solver_iterations as f64;
    for pair in world.narrow_phase.contact_pairs_with(collider) {
        let sign = if pair.collider2 == collider {
            1.0
        } else {
            -1.0
        };
        for man in pair.solver_manifolds() {
            let n = man.data.normal;
            // Friction: rapier's simplified (twist) model solves one tangential impulse per
            // manifold, on body 1, at the manifold's centre, and stores the last substep's on every
            // point: counted once, times the substeps (checked: with it the loop's net external
            // force closes to ~1 N on a steel-padded track with ground friction, 1.2 kN without).
            let mut friction = None;
            let (mut centre, mut points) = (Vector::ZERO, 0.0);
            for sc in &man.data.solver_contacts {
                let idx = sc.contact_indices()[0] as usize;
                let Some(pt) = man.points.get(idx) else {
                    continue;
                };
                friction.get_or_insert(-pt.data.warmstart_tangent_world * substeps * sign / dt);
                let fi = n * (sign * pt.data.impulse / dt);
                f += fi;
                if moment {
                    let (p1, p2) = man.data.solver_contact_world_points(sc, &world.bodies);
                    let p = (p1 + p2) * 0.5;
                    m += (p - about).cross(fi);
                    centre += p;
                    points += 1.0;
                }
            }
            if let Some(ft) = friction {
                f += ft;
                if moment && points > 0.0 {
                    m += (centre / points - about).cross(ft);
                }
            }
        }
    }
    (f, m)
}

/// The world-z force the ground collider `ground` puts on `collider`, N.
pub(crate) fn ground_force(
    world: &PhysicsWorld,
    collider: ColliderHandle,
    ground: ColliderHandle,
    dt: f64,
) -> f64 {
    let mut fz = 0.0;
    for pair in world.narrow_phase.contact_pairs_with(collider) {
        if pair.collider1 != ground && pair.collider2 != ground {
            continue;
        }
        let sign = if pair.collider2 == collider {
            1.0
        } else {
            -1.0
        };
        fz += sign * pair.total_impulse().z / dt;
    }
    fz
}

/// The rigid ground's vertical force on each of a loop's shoes in the last step, N.
pub(crate) fn shoe_ground_forces_n<'a>(
    world: &'a PhysicsWorld,
    side: &'a TrackSide,
) -> impl Iterator<Item = f64> + 'a {
    let dt = world.integration_parameters.dt;
    side.links
        .iter()
        .map(move |l| ground_force(world, l.ground_face, side.ground, dt))
}

/// Largest pin separation of a side, m.
pub(crate) fn max_pin_gap(world: &PhysicsWorld, side: &TrackSide) -> f64 {
    widest_pin(world, side).map_or(0.0, |(_, gap)| gap)
}

/// The pin of a side whose two pin points stand farthest apart: its index along the loop and
/// the separation, m.
pub(crate) fn widest_pin(world: &PhysicsWorld, side: &TrackSide) -> Option<(usize, f64)> {
    side.pins
        .iter()
        .map(|p| {
            let a = world.bodies[p.body1].position().transform_point(p.anchor1);
            let b = world.bodies[p.body2].position().transform_point(p.anchor2);
            (a - b).length()
        })
        .enumerate()
        .fold(None, |best, (k, gap)| match best {
            Some((_, g)) if g >= gap => best,
            _ => Some((k, gap)),
        })
}

/// Deepest penetration over every active contact of the world, m (the separation of the two
/// solver contact points along the normal, resolved with the current poses).
pub(crate) fn max_penetration(world: &PhysicsWorld) -> f64 {
    let mut pen: f64 = 0.0;
    for pair in world.narrow_phase.contact_pairs() {
        for man in pair.solver_manifolds() {
            let n = man.data.normal;
            for sc in &man.data.solver_contacts {
                let (p1, p2) = man.data.solver_contact_world_points(sc, &world.bodies);
                pen = pen.max(-(p2 - p1).dot(n));
            }
        }
    }
    pen
}

/// The pin forces of one loop from the last step, in the track plane (hull x, z).
pub(crate) struct ChainForces {
    /// Force of pin j on chain body j+1 (from body j), N, `[x, z]` in the hull frame.
    pub(crate) force_n: Vec<[f64; 2]>,
    /// Unit direction of each chain body from its rear pin to its front pin, `[x, z]`.
    pub(crate) dirs: Vec<[f64; 2]>,
    /// Tension at each pin, N: `−F_j` along the mean direction of the two bodies it joins.
    pub(crate) tension_n: Vec<f64>,
    /// Norm of the sum of the bodies' net external forces, N.
    pub(crate) residual_n: f64,
}

/// Pin forces of one loop from every body's Newton–Euler balance over the last step. `soil` is
/// the soil's force and moment (about the centre of mass, world) on each shoe, indexed by shoe
/// (empty off soil): applied as external forces, they are not among the solver's contacts.
pub(crate) fn chain_forces(
    world: &PhysicsWorld,
    hull: RigidBodyHandle,
    side: &TrackSide,
    dt: f64,
    soil: &[([f64; 3], [f64; 3])],
) -> ChainForces {
    let hr = *world.bodies[hull].rotation();
    let (ex, ey, ez) = (hr * Vector::X, hr * Vector::Y, hr * Vector::Z);
    let p2 = |v: Vector| [v.dot(ex), v.dot(ez)];
    let cross = |r: [f64; 2], f: [f64; 2]| r[1] * f[0] - r[0] * f[1];
    let nb = side.chain.len();
    let gravity = Vector::new(0.0, 0.0, -G);

    // Per body: net external in-plane force minus m·a, and the moment terms.
    let mut e = Vec::with_capacity(nb);
    let mut q = Vec::with_capacity(nb);
    let mut r_back = Vec::with_capacity(nb);
    let mut r_front = Vec::with_capacity(nb);
    let mut dirs = Vec::with_capacity(nb);
    for (j, h) in side.chain.iter().enumerate() {
        let b = &world.bodies[*h];
        let com = b.center_of_mass();
        let m = b.mass();
        let (v0, w0) = side.prev_vel[j];
        let a = (b.linvel() - v0) / dt;
        let alpha = (b.angvel() - w0).dot(ey) / dt;
        let link = &side.links[j / 2];
        let cols = if j % 2 == 0 {
            &link.shoe_colliders
        } else {
            &link.connector_colliders
        };
        let (mut fc, mut mc) = (Vector::ZERO, Vector::ZERO);
        for c in cols {
            let (f, mm) = contact_wrench(world, *c, com, dt, true);
            fc += f;
            mc += mm;
        }
        if j % 2 == 0
            && let Some((f, mm)) = soil.get(j / 2)
        {
            fc += Vector::new(f[0], f[1], f[2]);
            mc += Vector::new(mm[0], mm[1], mm[2]);
        }
        // Weight from the real mass, inertia from rapier's (a settling connector's is larger).
        let net = fc + gravity * side.weight_mass_kg(j) - a * m;
        e.push(p2(net));
        let iy = {
            let ip = b.mass_properties().local_mprops.principal_inertia();
            ip.y
        };
        // I·α − M_contacts − M_bushing
        q.push(iy * alpha - mc.dot(ey) - side.bushing_torque[j]);
        let prev = &side.pins[(j + nb - 1) % nb];
        let next = &side.pins[j];
        let back = b.position().transform_point(prev.anchor2);
        let front = b.position().transform_point(next.anchor1);
        r_back.push(p2(back - com));
        r_front.push(p2(front - com));
        let d = p2(front - back);
        let l = d[0].hypot(d[1]).max(1e-12);
        dirs.push([d[0] / l, d[1] / l]);
    }
    // Running sums S_j = Σ_{i≤j} E_i; pin j force (on body j+1 from body j) F_j = X + S_j.
    let mut s = Vec::with_capacity(nb);
    let mut acc = [0.0, 0.0];
    for ej in &e {
        acc = [acc[0] + ej[0], acc[1] + ej[1]];
        s.push(acc);
    }
    let residual = acc[0].hypot(acc[1]);
    // Moment rows: (r_b − r_f) × X = Q_j − r_b × S_{j−1} + r_f × S_j.
    let (mut a11, mut a12, mut a22, mut b1, mut b2) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for j in 0..nb {
        let sp = if j == 0 { [0.0, 0.0] } else { s[j - 1] };
        let d = [r_back[j][0] - r_front[j][0], r_back[j][1] - r_front[j][1]];
        let row = [d[1], -d[0]];
        let rhs = q[j] - cross(r_back[j], sp) + cross(r_front[j], s[j]);
        a11 += row[0] * row[0];
        a12 += row[0] * row[1];
        a22 += row[1] * row[1];
        b1 += row[0] * rhs;
        b2 += row[1] * rhs;
    }
    let det = a11 * a22 - a12 * a12;
    let x = if det.abs() > 0.0 {
        [(a22 * b1 - a12 * b2) / det, (a11 * b2 - a12 * b1) / det]
    } else {
        [0.0, 0.0]
    };
    let force: Vec<[f64; 2]> = (0..nb).map(|j| [x[0] + s[j][0], x[1] + s[j][1]]).collect();
    let tension: Vec<f64> = (0..nb)
        .map(|j| {
            let f = force[j];
            let (t1, t2) = (dirs[j], dirs[(j + 1) % nb]);
            let t = [t1[0] + t2[0], t1[1] + t2[1]];
            let l = t[0].hypot(t[1]).max(1e-12);
            -(f[0] * t[0] + f[1] * t[1]) / l
        })
        .collect();
    ChainForces {
        force_n: force,
        dirs,
        tension_n: tension,
        residual_n: residual,
    }
}

/// Compute one side's sensors from the last step.
pub(crate) fn read_side(
    world: &PhysicsWorld,
    hull: RigidBodyHandle,
    side: &TrackSide,
    dt: f64,
    soil: &[([f64; 3], [f64; 3])],
) -> TrackSideReport {
    let ChainForces {
        dirs,
        tension_n: tension,
        residual_n: residual,
        ..
    } = chain_forces(world, hull, side, dt, soil);
    let nb = side.chain.len();

    let shoe_ground: Vec<f64> = side
        .links
        .iter()
        .map(|l| ground_force(world, l.ground_face, side.ground, dt))
        .collect();
    let area = side.track.pad_area_m2();
    let pressure = shoe_ground.iter().map(|f| f / area).collect();

    // The idler's balance: chain bodies touching its treads, the strands leaving them.
    let mut touching = vec![false; nb];
    for tr in &side.idler.treads {
        for pair in world.narrow_phase.contact_pairs_with(*tr) {
            if !pair.has_any_active_contact() {
                continue;
            }
            let other = if pair.collider1 == *tr {
                pair.collider2
            } else {
                pair.collider1
            };
            if let Some(parent) = world.colliders[other].parent()
                && let Some(k) = side.chain.iter().position(|h| *h == parent)
            {
                touching[k] = true;
            }
        }
    }
    // Connectors between two touching shoes are on the arc too (they do not touch the idler).
    let shoes_touching = touching.clone();
    for k in (1..nb).step_by(2) {
        if shoes_touching[k - 1] && shoes_touching[(k + 1) % nb] {
            touching[k] = true;
        }
    }
    let (mut balance_t, mut top_t, mut top_pin) = (f64::NAN, f64::NAN, 0usize);
    if let Some(first) = (0..nb).find(|&k| touching[k] && !touching[(k + nb - 1) % nb]) {
        let mut last = first;
        while touching[(last + 1) % nb] && (last + 1) % nb != first {
            last = (last + 1) % nb;
        }
        // Strands: the bodies two beyond the contact range (clear of the arc), pointing away.
        let before = (first + nb - 2) % nb;
        let after = (last + 2) % nb;
        let u_in = [-dirs[before][0], -dirs[before][1]];
        let u_out = dirs[after];
        let d = side.idler.dir_hull;
        let dw = [d.x, d.z]; // the hull frame is the plane's frame
        let (pin_in, pin_out) = ((before + nb - 1) % nb, after);
        // The top strand: whichever leaves the idler higher.
        let out_is_top = u_out[1] >= u_in[1];
        let top = if out_is_top { pin_out } else { pin_in };
        // The statics of the idler with the chain wrapped on it, cut at the two strand pins, two
        // unknowns (the strand tensions, along the strands): (1) along the slide the spring (and
        // its settling damper) balances the strands' pull and the weight; (2) about the idler
        // centre the strands' moments balance the wrapped bodies' weight, because every idler
        // contact (a ball per disc on a flat shoe face) acts through the centre. The moment arms
        // are the pins' true distances: on a polygon they are not the belt's radius (chordal
        // action makes the two strands' tensions differ by a few per cent on a small idler).
        let hr = *world.bodies[hull].rotation();
        let (ex, ez) = (hr * Vector::X, hr * Vector::Z);
        let p2 = |v: Vector| [v.dot(ex), v.dot(ez)];
        let cross = |r: [f64; 2], f: [f64; 2]| r[1] * f[0] - r[0] * f[1];
        let sub = |a: [f64; 2], b: [f64; 2]| [a[0] - b[0], a[1] - b[1]];
        let pin_at = |j: usize| {
            let p = &side.pins[j];
            p2(world.bodies[p.body1].position().transform_point(p.anchor1))
        };
        let idler = &world.bodies[side.idler.body];
        let centre = p2(idler.center_of_mass());
        let g = p2(Vector::new(0.0, 0.0, -G));
        // The wrapped bodies: from the one after pin_in to the one ending at pin_out.
        let (mut weight, mut weight_moment) = ([g[0] * idler.mass(), g[1] * idler.mass()], 0.0);
        let mut k = (pin_in + 1) % nb;
        loop {
            let b = &world.bodies[side.chain[k]];
            let mk = side.weight_mass_kg(k);
            let wk = [g[0] * mk, g[1] * mk];
            weight = [weight[0] + wk[0], weight[1] + wk[1]];
            weight_moment += cross(sub(p2(b.center_of_mass()), centre), wk);
            if k == pin_out {
                break;
            }
            k = (k + 1) % nb;
        }
        let along = |u: [f64; 2]| u[0] * dw[0] + u[1] * dw[1];
        let spring = side.idler.spring_force_n + side.idler.aid_force_n;
        // a·T_in + b·T_out = −(F + W·d);  m_in·T_in + m_out·T_out = −M_w.
        let (a, b, r1) = (along(u_in), along(u_out), -(spring + along(weight)));
        let (m_in, m_out, r2) = (
            cross(sub(pin_at(pin_in), centre), u_in),
            cross(sub(pin_at(pin_out), centre), u_out),
            -weight_moment,
        );
        let det = a * m_out - b * m_in;
        if det.abs() > 1e-9 {
            let t_in = (r1 * m_out - b * r2) / det;
            let t_out = (a * r2 - r1 * m_in) / det;
            balance_t = if out_is_top { t_out } else { t_in };
        }
        top_pin = top;
        top_t = tension[top];
    }
    TrackSideReport {
        tension_n: tension,
        ground_force_n: shoe_ground.iter().sum(),
        shoe_pressure_pa: pressure,
        shoe_ground_force_n: shoe_ground,
        tensioner_force_n: side.idler.spring_force_n,
        tensioner_travel_m: side.idler.extension_m,
        idler_balance_tension_n: balance_t,
        idler_top_strand_tension_n: top_t,
        idler_top_strand_pin: top_pin,
        max_pin_gap_m: max_pin_gap(world, side),
        loop_force_residual_n: residual,
    }
}

impl TrackSideReport {
    /// Add the soil's vertical force on shoe `k` to its ground force, pressure and the side's sum
    /// (the rigid readings see the solver's contacts only).
    pub(crate) fn add_soil_force(&mut self, k: usize, force_z_n: f64, pad_area_m2: f64) {
        if let Some(f) = self.shoe_ground_force_n.get_mut(k) {
            *f += force_z_n;
            self.shoe_pressure_pa[k] += force_z_n / pad_area_m2;
            self.ground_force_n += force_z_n;
        }
    }
}
