//! What a body looks like from below, and how its material moves.
//!
//! The grid asks one question of a body: *on the vertical through this node, where is the body's
//! lowest point?* ([`ContactShape::bottom_z`]). Any shape that can answer it can load the soil; the
//! common ones of a tracked vehicle are provided: a track shoe's [`OrientedBox`] or its pad's
//! [`BearingFace`], a bare road wheel's
//! [`Cylinder`], an axis-aligned [`FlatPlate`] for the experiments, and [`HeightField`] for anything
//! else (for example a parry shape answered by an upward ray cast).

use nalgebra::{Point3, UnitQuaternion, Vector3};

/// A rectangle in world x–y, m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct XyBounds {
    /// m.
    pub x_min: f64,
    /// m.
    pub x_max: f64,
    /// m.
    pub y_min: f64,
    /// m.
    pub y_max: f64,
}

impl XyBounds {
    /// Whether two rectangles overlap (touching counts).
    pub fn overlaps(&self, other: &XyBounds) -> bool {
        self.x_min <= other.x_max
            && other.x_min <= self.x_max
            && self.y_min <= other.y_max
            && other.y_min <= self.y_max
    }
}

/// The underside of a body, as the grid sees it.
pub trait ContactShape {
    /// World x–y rectangle that contains every point of the shape that can touch the soil.
    fn xy_bounds(&self) -> XyBounds;
    /// World z of the shape's lowest point on the vertical line through `(x, y)`, or `None` when the
    /// line misses the shape.
    fn bottom_z(&self, x: f64, y: f64) -> Option<f64>;
    /// World x–y rectangle that contains every point of the shape below height `z_m`: the only
    /// part that can load the nodes of a surface at `z_m`. An inverted rectangle (`x_min > x_max`)
    /// when no part is below. By default [`ContactShape::xy_bounds`].
    fn xy_bounds_below(&self, z_m: f64) -> XyBounds {
        let _ = z_m;
        self.xy_bounds()
    }
    /// For the node at `(x, y)` whose cell extends `half_cell` (x, y) either side: the world z of
    /// the shape's underside over the part of the cell it covers, and that part's share of the
    /// cell (in `(0, 1]`), or `None` when it covers none. The grid loads a node by that share, so
    /// that a shape's edge sweeping over a node moves its load smoothly. By default the whole cell
    /// at [`ContactShape::bottom_z`] (the share is 1 wherever the vertical through the node meets
    /// the shape).
    fn bottom_z_covered(&self, x: f64, y: f64, half_cell: (f64, f64)) -> Option<(f64, f64)> {
        let _ = half_cell;
        self.bottom_z(x, y).map(|z| (z, 1.0))
    }
}

/// A horizontal, axis-aligned rectangular plate whose bottom face is at world height `z_m`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlatPlate {
    /// Footprint.
    pub bounds: XyBounds,
    /// World z of the bottom face, m.
    pub z_m: f64,
}

impl ContactShape for FlatPlate {
    fn xy_bounds(&self) -> XyBounds {
        self.bounds
    }
    fn bottom_z(&self, x: f64, y: f64) -> Option<f64> {
        let b = &self.bounds;
        (x >= b.x_min && x <= b.x_max && y >= b.y_min && y <= b.y_max).then_some(self.z_m)
    }
}

/// A box in any orientation (a track shoe, a hull belly).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrientedBox {
    /// Centre, world frame, m.
    pub center: Point3<f64>,
    /// Orientation of the box's axes in the world frame.
    pub rotation: UnitQuaternion<f64>,
    /// Half extents along the box's own x, y, z axes, m.
    pub half_extents: Vector3<f64>,
}

impl ContactShape for OrientedBox {
    fn xy_bounds(&self) -> XyBounds {
        let r = self.rotation.to_rotation_matrix();
        let m = r.matrix().abs();
        let e = m * self.half_extents;
        XyBounds {
            x_min: self.center.x - e.x,
            x_max: self.center.x + e.x,
            y_min: self.center.y - e.y,
            y_max: self.center.y + e.y,
        }
    }

    fn bottom_z(&self, x: f64, y: f64) -> Option<f64> {
        // Vertical line p(t) = (x, y, t); in box coordinates o + t·d.
        let inv = self.rotation.inverse();
        let o = inv * (Point3::new(x, y, 0.0) - self.center);
        let d = inv * Vector3::z();
        let mut t_lo = f64::NEG_INFINITY;
        let mut t_hi = f64::INFINITY;
        for k in 0..3 {
            let h = self.half_extents[k];
            if d[k].abs() < 1e-12 {
                if o[k].abs() > h {
                    return None;
                }
            } else {
                let t1 = (-h - o[k]) / d[k];
                let t2 = (h - o[k]) / d[k];
                t_lo = t_lo.max(t1.min(t2));
                t_hi = t_hi.min(t1.max(t2));
            }
        }
        (t_lo <= t_hi).then_some(t_lo)
    }
}

/// The downward face of an [`OrientedBox`]: a track pad's bearing face. Only this face loads the
/// soil; the box's end and side faces do not (pushing soil sideways is bulldozing, which the grid
/// does not model). Where two tilted neighbours' boxes overlap in plan, their end faces would
/// otherwise take a node in turn with the smallest change of tilt, and its whole load with it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BearingFace {
    /// The face's centre, world frame, m.
    center: Point3<f64>,
    /// Its unit normal, pointing down.
    normal: Vector3<f64>,
    /// Its half axes in its plane (the box's x and y half extents), m.
    half_u: Vector3<f64>,
    half_v: Vector3<f64>,
}

impl BearingFace {
    /// The downward face of `boxed`: of its two faces normal to its own z axis, the lower.
    pub fn of(boxed: &OrientedBox) -> BearingFace {
        let r = boxed.rotation.to_rotation_matrix();
        let z = r * Vector3::z();
        let normal = if z.z <= 0.0 { z } else { -z };
        BearingFace {
            center: boxed.center + normal * boxed.half_extents.z,
            normal,
            half_u: r * Vector3::x() * boxed.half_extents.x,
            half_v: r * Vector3::y() * boxed.half_extents.y,
        }
    }

    fn face(&self) -> (Point3<f64>, Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        (self.center, self.normal, self.half_u, self.half_v)
    }
}

impl ContactShape for BearingFace {
    fn xy_bounds(&self) -> XyBounds {
        let (c, _, u, v) = self.face();
        let ex = u.x.abs() + v.x.abs();
        let ey = u.y.abs() + v.y.abs();
        XyBounds {
            x_min: c.x - ex,
            x_max: c.x + ex,
            y_min: c.y - ey,
            y_max: c.y + ey,
        }
    }

    fn bottom_z(&self, x: f64, y: f64) -> Option<f64> {
        // A point's cell has no extent: it is either on the face or not.
        self.bottom_z_covered(x, y, (0.0, 0.0)).map(|(z, _)| z)
    }

    fn bottom_z_covered(&self, x: f64, y: f64, half_cell: (f64, f64)) -> Option<(f64, f64)> {
        let (c, n, u, v) = self.face();
        // The face's plane n·(p − c) = 0 on the vertical through (x, y); a face standing
        // (nearly) on edge bears nothing.
        if n.z.abs() < 1e-6 {
            return None;
        }
        let on_plane = |x: f64, y: f64| c.z - (n.x * (x - c.x) + n.y * (y - c.y)) / n.z;
        let d = Point3::new(x, y, on_plane(x, y)) - c;
        // Face coordinates (in half axes) of the node, and the cell's half extent in them.
        let (uu, vv) = (u.norm_squared(), v.norm_squared());
        let (a, b) = (d.dot(&u) / uu, d.dot(&v) / vv);
        let slope = |w: &Vector3<f64>, ww: f64| {
            let gx = (w.x - w.z * n.x / n.z) / ww;
            let gy = (w.y - w.z * n.y / n.z) / ww;
            half_cell.0 * gx.abs() + half_cell.1 * gy.abs()
        };
        // The covered share along one face axis and the middle of the covered part.
        let cover = |t: f64, w: f64| -> Option<(f64, f64)> {
            if w <= 0.0 {
                return (t.abs() <= 1.0).then_some((1.0, t));
            }
            let (lo, hi) = ((t - w).max(-1.0), (t + w).min(1.0));
            (hi > lo).then(|| ((hi - lo) / (2.0 * w), 0.5 * (lo + hi)))
        };
        let (ca, am) = cover(a, slope(&u, uu))?;
        let (cb, bm) = cover(b, slope(&v, vv))?;
        let z = c.z + am * u.z + bm * v.z;
        Some((z, ca * cb))
    }
}

/// A finite solid cylinder in any orientation (a road wheel without track).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cylinder {
    /// Centre, world frame, m.
    pub center: Point3<f64>,
    /// Unit axis, world frame (a wheel's axle direction). It must be of unit length: the grid asks
    /// `bottom_z` at every node under the wheel each step, so the shape does not normalise it there.
    pub axis: Vector3<f64>,
    /// m.
    pub radius_m: f64,
    /// Half the width along the axis, m.
    pub half_width_m: f64,
}

impl ContactShape for Cylinder {
    fn xy_bounds(&self) -> XyBounds {
        let a = self.axis;
        let ext = |ak: f64| {
            self.half_width_m * ak.abs() + self.radius_m * (1.0 - ak * ak).max(0.0).sqrt()
        };
        let (ex, ey) = (ext(a.x), ext(a.y));
        XyBounds {
            x_min: self.center.x - ex,
            x_max: self.center.x + ex,
            y_min: self.center.y - ey,
            y_max: self.center.y + ey,
        }
    }

    /// For an axis within about 6° of horizontal, the chord of the wheel below `z_m` instead of its
    /// whole footprint (a wheel sunk by a third of its radius covers 75 % of its length): the grid
    /// asks `bottom_z` at every node of these bounds.
    fn xy_bounds_below(&self, z_m: f64) -> XyBounds {
        let a = self.axis;
        debug_assert!(
            (a.norm_squared() - 1.0).abs() < 1e-9,
            "a cylinder's axis must be a unit vector, got {a:?}"
        );
        let horizontal = (1.0 - a.z * a.z).max(0.0).sqrt();
        if a.z.abs() > 0.1 {
            return self.xy_bounds();
        }
        // Height of the lowest end centre above z, measured in the cross-section's plane.
        let h = (self.center.z - self.half_width_m * a.z.abs() - z_m) / horizontal;
        if h >= self.radius_m {
            return XyBounds {
                x_min: self.center.x + 1.0,
                x_max: self.center.x - 1.0,
                y_min: self.center.y + 1.0,
                y_max: self.center.y - 1.0,
            };
        }
        let chord = if h > 0.0 {
            (self.radius_m * self.radius_m - h * h).sqrt()
        } else {
            self.radius_m
        };
        // e_h: horizontal, across the axis; the tilt moves the section's points by at most
        // r·|a_z|/|a_xy| horizontally.
        let (hx, hy) = (a.y / horizontal, -a.x / horizontal);
        let margin = self.radius_m * a.z.abs() / horizontal;
        let ex = self.half_width_m * a.x.abs() + chord * hx.abs() + margin;
        let ey = self.half_width_m * a.y.abs() + chord * hy.abs() + margin;
        XyBounds {
            x_min: self.center.x - ex,
            x_max: self.center.x + ex,
            y_min: self.center.y - ey,
            y_max: self.center.y + ey,
        }
    }

    fn bottom_z(&self, x: f64, y: f64) -> Option<f64> {
        let a = self.axis;
        // w(t) = w0 + t·ez, s(t) = w·a, radial² = |w|² − s².
        let w0 = Vector3::new(x - self.center.x, y - self.center.y, -self.center.z);
        let s0 = w0.dot(&a);
        let az = a.z;
        let mut t_lo = f64::NEG_INFINITY;
        let mut t_hi = f64::INFINITY;
        // Caps: |s0 + t·az| ≤ half width.
        if az.abs() < 1e-12 {
            if s0.abs() > self.half_width_m {
                return None;
            }
        } else {
            let t1 = (-self.half_width_m - s0) / az;
            let t2 = (self.half_width_m - s0) / az;
            t_lo = t1.min(t2);
            t_hi = t1.max(t2);
        }
        // Mantle: qa·t² + 2·qb·t + qc ≤ 0.
        let qa = 1.0 - az * az;
        let qb = w0.z - s0 * az;
        let qc = w0.norm_squared() - s0 * s0 - self.radius_m * self.radius_m;
        if qa < 1e-12 {
            // Vertical axis: the radial distance does not depend on t.
            if qc > 0.0 {
                return None;
            }
        } else {
            let disc = qb * qb - qa * qc;
            if disc < 0.0 {
                return None;
            }
            let r = disc.sqrt();
            t_lo = t_lo.max((-qb - r) / qa);
            t_hi = t_hi.min((-qb + r) / qa);
        }
        (t_lo <= t_hi && t_lo.is_finite()).then_some(t_lo)
    }
}

/// Any underside given as a function: `bottom(x, y)` is the world z of the lowest point on the
/// vertical through `(x, y)`, or `None` outside the shape.
pub struct HeightField<F: Fn(f64, f64) -> Option<f64>> {
    /// World x–y rectangle that contains the footprint.
    pub bounds: XyBounds,
    /// The underside.
    pub bottom: F,
}

impl<F: Fn(f64, f64) -> Option<f64>> ContactShape for HeightField<F> {
    fn xy_bounds(&self) -> XyBounds {
        self.bounds
    }
    fn bottom_z(&self, x: f64, y: f64) -> Option<f64> {
        (self.bottom)(x, y)
    }
}

/// The velocity field of the body's material: `v(p) = linvel + angvel × (p − point)`.
///
/// `point` is also the point about which the grid reports the moment on the body (use the centre of
/// mass to feed a rigid-body integrator directly).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidMotion {
    /// Reference point, world frame, m.
    pub point: Point3<f64>,
    /// Velocity of the reference point, world frame, m/s.
    pub linvel: Vector3<f64>,
    /// Angular velocity, world frame, rad/s.
    pub angvel: Vector3<f64>,
}

impl RigidMotion {
    /// A body at rest with reference point `point`.
    pub fn at_rest(point: Point3<f64>) -> RigidMotion {
        RigidMotion {
            point,
            linvel: Vector3::zeros(),
            angvel: Vector3::zeros(),
        }
    }

    /// Velocity of the material point at `p`, m/s.
    pub fn velocity_at(&self, p: &Point3<f64>) -> Vector3<f64> {
        self.linvel + self.angvel.cross(&(p - self.point))
    }
}
