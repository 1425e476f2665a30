//! The soil grid of one patch: node state, the per-step contact query and the read-outs.

use std::ops::Range;

use nalgebra::{Point3, Vector2, Vector3};
use serde::Serialize;

use crate::shape::{ContactShape, RigidMotion, XyBounds};
use crate::soil::{Soil, SoilParamError};

/// A rectangle of soil in the ground plane (world x, y): what a [`SoilGrid`] covers.
#[derive(Clone, Debug)]
pub struct SoilPatch {
    /// The soil.
    pub soil: Soil,
    /// m.
    pub x_min_m: f64,
    /// m.
    pub x_max_m: f64,
    /// m.
    pub y_min_m: f64,
    /// m.
    pub y_max_m: f64,
    /// Grid spacing, m.
    pub node_spacing_m: f64,
}

/// Why a grid could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SoilError {
    /// The patch rectangle is empty or not finite.
    #[error("soil patch rectangle is empty: x {x_min}..{x_max} m, y {y_min}..{y_max} m")]
    EmptyPatch {
        /// m.
        x_min: f64,
        /// m.
        x_max: f64,
        /// m.
        y_min: f64,
        /// m.
        y_max: f64,
    },
    /// The node spacing is not a positive finite length.
    #[error("soil node spacing must be positive, got {0} m")]
    BadSpacing(f64),
    /// A soil parameter is out of range ([`Soil::check`]).
    #[error(transparent)]
    BadSoil(#[from] SoilParamError),
}

/// How the Bekker width `b` of a contact patch is found.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum BekkerWidth {
    /// The smaller side of the rectangle with the same area and second moments as the patch's cells:
    /// `b = √(12·λ_min/A)` with `λ_min` the smaller principal second moment. Exact for rectangles
    /// in any orientation (plates, shoes, a whole track's footprint); √3·r for a disc of radius r.
    SmallerSide,
    /// Chrono SCM's rule: `b = 2·A/P` with `A`, `P` the area and perimeter of the convex hull of the
    /// patch's node centres. Gives r for a disc and B·L/(B+L) for a B×L rectangle.
    ScmHull,
    /// A fixed width, m (for example the track width, given by the caller).
    Fixed(f64),
}

/// How the shear displacement is kept and what direction the shear stress takes.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum ShearRule {
    /// Chrono SCM: scalar `j += |v_t|·dt`; the stress opposes the current slip velocity (and
    /// vanishes when the slip velocity does).
    Scm,
    /// A vector `j⃗ += v_t·dt` whose length is capped at `cap_over_k·K`; the stress opposes `j⃗`.
    /// Under monotonic slip identical to [`ShearRule::Scm`]; at rest it keeps the stress the soil
    /// was sheared to (a soil spring of stiffness ≈ τ_max/K per unit area), which an explicit
    /// coupling integrates without chatter.
    Vector {
        /// Cap on `|j⃗|` in units of the Janosi modulus `K` (7 keeps τ within 0.1 % of τ_max).
        cap_over_k: f64,
    },
}

/// Grid options beyond the patch itself.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SoilGridOptions {
    /// World z of the undisturbed soil surface, m.
    pub surface_z_m: f64,
    /// Rule for the Bekker width `b`.
    pub bekker_width: BekkerWidth,
    /// Shear displacement rule.
    pub shear: ShearRule,
}

impl Default for SoilGridOptions {
    fn default() -> Self {
        SoilGridOptions {
            surface_z_m: 0.0,
            bekker_width: BekkerWidth::SmallerSide,
            shear: ShearRule::Vector { cap_over_k: 7.0 },
        }
    }
}

/// Relative margin below its memory's pressure at which a loaded node counts as unloading.
pub const BRANCH_TOL_REL: f64 = 1e-3;

/// The soil's load by branch ([`SoilGrid::branch_loads`]), N.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct BranchLoads {
    /// Vertical load carried by every loaded node, N.
    pub total_n: f64,
    /// The part carried by nodes on their unloading–reloading branch, N.
    pub unloading_n: f64,
    /// Over those nodes, the pressure their memory holds minus the pressure they carry, times
    /// the cell area, N: how much harder the soil was once pressed there.
    pub memory_excess_n: f64,
}

/// State of one node, as last computed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct NodeState {
    /// Depth of the soil surface below the undisturbed level, m: the body's penetration while loaded,
    /// the plastic sinkage otherwise.
    pub sinkage_m: f64,
    /// Permanent (plastic) sinkage, the rut left when unloaded, m.
    pub plastic_sinkage_m: f64,
    /// Largest sinkage reached so far (the memory), m.
    pub memory_sinkage_m: f64,
    /// Pressure reached at the memory sinkage; loading beyond it is plastic again, Pa.
    pub yield_pressure_pa: f64,
    /// Shear displacement `j` (x, y) of the current contact episode, m.
    pub shear_displacement_m: [f64; 2],
    /// Normal pressure on the body, damping included, Pa.
    pub pressure_pa: f64,
    /// Shear stress magnitude on the body, Pa.
    pub shear_stress_pa: f64,
    /// Whether a body loads the node this step.
    pub in_contact: bool,
    /// Vertical load the node carries this step, N: its pressure on each body over the share of
    /// the cell that body covers.
    pub load_n: f64,
}

/// One body's request to the grid for a step.
#[derive(Clone, Copy)]
pub struct BodyQuery<'a> {
    /// Its underside at the current pose.
    pub shape: &'a dyn ContactShape,
    /// Its velocity field; `motion.point` is the moment's reference point.
    pub motion: RigidMotion,
}

/// The soil's action on one body for a step.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BodyForce {
    /// Total force on the body, world frame, N.
    pub force: Vector3<f64>,
    /// Total moment on the body about `BodyQuery::motion.point`, world frame, N·m.
    pub moment: Vector3<f64>,
    /// Loaded area under the body, m².
    pub contact_area_m2: f64,
    /// Number of loaded nodes.
    pub node_count: usize,
    /// Largest sinkage under the body, m.
    pub max_sinkage_m: f64,
    /// Mean sinkage under the body (over loaded nodes), m.
    pub mean_sinkage_m: f64,
    /// Largest normal pressure under the body, Pa.
    pub peak_pressure_pa: f64,
    /// This body's entries in [`SoilGrid::node_contacts`].
    pub contacts: Range<usize>,
}

impl BodyForce {
    /// Mean normal pressure over the loaded area (vertical force / area), Pa; 0 without contact.
    pub fn mean_pressure_pa(&self) -> f64 {
        if self.contact_area_m2 > 0.0 {
            self.force.z / self.contact_area_m2
        } else {
            0.0
        }
    }
}

/// One loaded node's contribution, to apply at `point` on body `body`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NodeContact {
    /// Index of the body in the step's query slice.
    pub body: usize,
    /// Node index (`iy·nx + ix`).
    pub node: usize,
    /// Point of application: the body's lowest point above the node, world frame, m.
    pub point: Point3<f64>,
    /// Force on the body, world frame, N.
    pub force: Vector3<f64>,
    /// Sinkage, m.
    pub sinkage_m: f64,
    /// Normal pressure, Pa.
    pub pressure_pa: f64,
    /// Shear stress, Pa.
    pub shear_stress_pa: f64,
    /// Mohr–Coulomb shear capacity `τ_max = c + p·tan φ` at this pressure, Pa.
    pub shear_capacity_pa: f64,
    /// The part of the node's cell the body bears on (its covered share of the cell), m².
    pub area_m2: f64,
}

/// A contiguous loaded region found in a step (4-connected nodes, over all bodies).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ContactPatch {
    /// Nodes.
    pub node_count: usize,
    /// m².
    pub area_m2: f64,
    /// Bekker width used for the patch, m.
    pub bekker_width_m: f64,
}

const NONE: u32 = u32::MAX;

/// A Bekker soil patch discretised as a grid of nodes at cell centres.
///
/// Node `(ix, iy)` sits at `(x_min + (ix + ½)·dx, y_min + (iy + ½)·dy)` and stands for a cell of area
/// `dx·dy`; node index `iy·nx + ix` (x fastest), the layout of a `foxglove.Grid` with the origin at
/// the patch's minimum corner.
#[derive(Clone, Debug)]
pub struct SoilGrid {
    soil: Soil,
    options: SoilGridOptions,
    tan_phi: f64,
    x_min: f64,
    y_min: f64,
    nx: usize,
    ny: usize,
    dx: f64,
    dy: f64,
    nodes: Vec<NodeState>,
    // Step scratch, sized to the grid and reset only where touched.
    hit_body: Vec<u32>,
    /// Per node, the body that sheared it last (`NONE`: none since its last release to another).
    shear_body: Vec<u32>,
    hit_pen: Vec<f64>,
    /// Per node, the share of its cell the deepest body covers.
    hit_share: Vec<f64>,
    /// Per node, the second deepest body that reaches it (`NONE`: none), its penetration and
    /// share: two neighbouring pads can each cover part of a cell.
    hit2_body: Vec<u32>,
    hit2_pen: Vec<f64>,
    hit2_share: Vec<f64>,
    label: Vec<u32>,
    hits: Vec<u32>,
    /// `(ix, iy)` of each of `hits`, so that no step divides a node index by the row length.
    hit_cells: Vec<(u32, u32)>,
    prev_hits: Vec<u32>,
    /// Breadth-first queue of the patch search: node and its `(ix, iy)`.
    queue: Vec<(u32, u32, u32)>,
    hull: Vec<(f64, f64)>,
    patches: Vec<ContactPatch>,
    contacts: Vec<NodeContact>,
    /// The step's loads, `(index into hits, second body)`, grouped by body, and each body's
    /// next slot in it.
    hits_by_body: Vec<(u32, bool)>,
    body_next: Vec<usize>,
    /// The patch of each of the last step's hits, in their order.
    prev_hit_labels: Vec<u32>,
    /// Steps that took the last step's patches (their hits were the same).
    patch_reuses: u64,
    bodies: Vec<BodyForce>,
    steps: u64,
}

impl SoilGrid {
    /// A grid over `patch`, default options. The spacing is adjusted so that a whole number of cells
    /// (at least one) spans each side: `nx = round((x_max − x_min)/spacing)`.
    pub fn new(patch: &SoilPatch) -> Result<SoilGrid, SoilError> {
        Self::with_options(patch, SoilGridOptions::default())
    }

    /// A grid over `patch` with `options`.
    pub fn with_options(
        patch: &SoilPatch,
        options: SoilGridOptions,
    ) -> Result<SoilGrid, SoilError> {
        let h = patch.node_spacing_m;
        if !(h.is_finite() && h > 0.0) {
            return Err(SoilError::BadSpacing(h));
        }
        let (lx, ly) = (patch.x_max_m - patch.x_min_m, patch.y_max_m - patch.y_min_m);
        if !(lx.is_finite() && ly.is_finite() && lx > 0.0 && ly > 0.0) {
            return Err(SoilError::EmptyPatch {
                x_min: patch.x_min_m,
                x_max: patch.x_max_m,
                y_min: patch.y_min_m,
                y_max: patch.y_max_m,
            });
        }
        let nx = ((lx / h).round() as usize).max(1);
        let ny = ((ly / h).round() as usize).max(1);
        Self::with_cells(patch, nx, ny, options)
    }

    /// A grid over `patch` with exactly `nx × ny` cells (the patch's spacing is ignored).
    pub fn with_cells(
        patch: &SoilPatch,
        nx: usize,
        ny: usize,
        options: SoilGridOptions,
    ) -> Result<SoilGrid, SoilError> {
        let (lx, ly) = (patch.x_max_m - patch.x_min_m, patch.y_max_m - patch.y_min_m);
        if !(lx.is_finite() && ly.is_finite() && lx > 0.0 && ly > 0.0) || nx == 0 || ny == 0 {
            return Err(SoilError::EmptyPatch {
                x_min: patch.x_min_m,
                x_max: patch.x_max_m,
                y_min: patch.y_min_m,
                y_max: patch.y_max_m,
            });
        }
        patch.soil.check()?;
        let n = nx * ny;
        Ok(SoilGrid {
            soil: patch.soil.clone(),
            options,
            tan_phi: patch.soil.friction_angle_rad.tan(),
            x_min: patch.x_min_m,
            y_min: patch.y_min_m,
            nx,
            ny,
            dx: lx / nx as f64,
            dy: ly / ny as f64,
            nodes: vec![NodeState::default(); n],
            hit_body: vec![NONE; n],
            shear_body: vec![NONE; n],
            hit_pen: vec![0.0; n],
            hit_share: vec![0.0; n],
            hit2_body: vec![NONE; n],
            hit2_pen: vec![0.0; n],
            hit2_share: vec![0.0; n],
            label: vec![NONE; n],
            hits: Vec::new(),
            hit_cells: Vec::new(),
            prev_hits: Vec::new(),
            queue: Vec::new(),
            hull: Vec::new(),
            patches: Vec::new(),
            contacts: Vec::new(),
            hits_by_body: Vec::new(),
            body_next: Vec::new(),
            prev_hit_labels: Vec::new(),
            patch_reuses: 0,
            bodies: Vec::new(),
            steps: 0,
        })
    }

    /// The soil.
    pub fn soil(&self) -> &Soil {
        &self.soil
    }
    /// The options.
    pub fn options(&self) -> &SoilGridOptions {
        &self.options
    }
    /// Cells along x.
    pub fn nx(&self) -> usize {
        self.nx
    }
    /// Cells along y.
    pub fn ny(&self) -> usize {
        self.ny
    }
    /// Cell size along x, m.
    pub fn dx(&self) -> f64 {
        self.dx
    }
    /// Cell size along y, m.
    pub fn dy(&self) -> f64 {
        self.dy
    }
    /// Area one node stands for, m².
    pub fn cell_area_m2(&self) -> f64 {
        self.dx * self.dy
    }
    /// The patch rectangle.
    pub fn bounds(&self) -> XyBounds {
        XyBounds {
            x_min: self.x_min,
            x_max: self.x_min + self.nx as f64 * self.dx,
            y_min: self.y_min,
            y_max: self.y_min + self.ny as f64 * self.dy,
        }
    }
    /// Whether `(x, y)` lies over the patch (a coupling gives rigid contact elsewhere).
    pub fn covers(&self, x: f64, y: f64) -> bool {
        let b = self.bounds();
        x >= b.x_min && x < b.x_max && y >= b.y_min && y < b.y_max
    }
    /// World x–y of node `i`.
    pub fn node_xy(&self, i: usize) -> (f64, f64) {
        let (ix, iy) = (i % self.nx, i / self.nx);
        (
            self.x_min + (ix as f64 + 0.5) * self.dx,
            self.y_min + (iy as f64 + 0.5) * self.dy,
        )
    }
    /// Index of the node whose cell contains `(x, y)`, if over the patch.
    pub fn node_at(&self, x: f64, y: f64) -> Option<usize> {
        if !self.covers(x, y) {
            return None;
        }
        let ix = (((x - self.x_min) / self.dx) as usize).min(self.nx - 1);
        let iy = (((y - self.y_min) / self.dy) as usize).min(self.ny - 1);
        Some(iy * self.nx + ix)
    }
    /// Every node's state, index `iy·nx + ix`.
    pub fn nodes(&self) -> &[NodeState] {
        &self.nodes
    }
    /// The per-node contributions of the last step, grouped by body (see [`BodyForce::contacts`]).
    pub fn node_contacts(&self) -> &[NodeContact] {
        &self.contacts
    }
    /// The contact patches of the last step.
    pub fn patches(&self) -> &[ContactPatch] {
        &self.patches
    }
    /// The per-body results of the last step, in query order.
    pub fn body_forces(&self) -> &[BodyForce] {
        &self.bodies
    }
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Steps that took the last step's contact patches, their hit nodes being the same.
    pub fn patch_reuses(&self) -> u64 {
        self.patch_reuses
    }

    /// Current sinkage of every node (the depth of the soil surface below the undisturbed level),
    /// row-major, x fastest, m. For a `foxglove.Grid` cell field.
    pub fn sinkage_map(&self) -> Vec<f64> {
        self.nodes.iter().map(|n| n.sinkage_m).collect()
    }
    /// Plastic sinkage (the rut) of every node, same layout, m.
    pub fn rut_map(&self) -> Vec<f64> {
        self.nodes.iter().map(|n| n.plastic_sinkage_m).collect()
    }
    /// Normal pressure of every node in the last step, same layout, Pa.
    pub fn pressure_map(&self) -> Vec<f64> {
        self.nodes.iter().map(|n| n.pressure_pa).collect()
    }
    /// Largest current sinkage over the patch, m.
    pub fn max_sinkage_m(&self) -> f64 {
        self.nodes.iter().map(|n| n.sinkage_m).fold(0.0, f64::max)
    }
    /// Largest rut depth (plastic sinkage) over the patch, m.
    pub fn max_rut_depth_m(&self) -> f64 {
        self.nodes
            .iter()
            .map(|n| n.plastic_sinkage_m)
            .fold(0.0, f64::max)
    }
    /// Mean sinkage of the nodes loaded in the last step, m (0 if none).
    pub fn mean_loaded_sinkage_m(&self) -> f64 {
        let (s, c) = self
            .nodes
            .iter()
            .filter(|n| n.in_contact)
            .fold((0.0, 0usize), |(s, c), n| (s + n.sinkage_m, c + 1));
        if c == 0 { 0.0 } else { s / c as f64 }
    }
    /// Total vertical force the soil carried in the last step, N.
    pub fn total_normal_force_n(&self) -> f64 {
        self.nodes.iter().map(|n| n.load_n).sum::<f64>()
    }
    /// How the load the soil carried in the last step divides between the nodes on their virgin
    /// loading branch and the nodes on their elastic unloading–reloading branch (below their
    /// memory), and how far the latter stand below the pressure their memory holds.
    pub fn branch_loads(&self) -> BranchLoads {
        let area = self.cell_area_m2();
        let mut b = BranchLoads::default();
        for n in self.nodes.iter().filter(|n| n.in_contact) {
            let load = n.load_n;
            b.total_n += load;
            // A node at its memory is on the loading branch; one held below it carries less than
            // the pressure its memory holds (`BRANCH_TOL_REL` absorbs rounding at rest). The
            // excess counts over the share of the cell that is loaded.
            if n.pressure_pa < (1.0 - BRANCH_TOL_REL) * n.yield_pressure_pa {
                let share = if n.pressure_pa > 0.0 {
                    load / (n.pressure_pa * area)
                } else {
                    0.0
                };
                b.unloading_n += load;
                b.memory_excess_n += (n.yield_pressure_pa - n.pressure_pa) * area * share;
            }
        }
        b
    }
    /// Indices of the nodes whose centres lie in `region`.
    pub fn nodes_in(&self, region: &XyBounds) -> Vec<usize> {
        match self.index_range(region) {
            None => Vec::new(),
            Some((ix0, ix1, iy0, iy1)) => (iy0..=iy1)
                .flat_map(|iy| (ix0..=ix1).map(move |ix| (ix, iy)))
                .map(|(ix, iy)| iy * self.nx + ix)
                .collect(),
        }
    }
    /// Normal pressures of the nodes whose centres lie in `region`, Pa.
    pub fn pressures_in(&self, region: &XyBounds) -> Vec<f64> {
        self.nodes_in(region)
            .into_iter()
            .map(|i| self.nodes[i].pressure_pa)
            .collect()
    }

    /// Forget all deformation: pristine soil.
    pub fn reset(&mut self) {
        self.nodes
            .iter_mut()
            .for_each(|n| *n = NodeState::default());
        self.hits.clear();
        self.prev_hits.clear();
        self.prev_hit_labels.clear();
        self.patches.clear();
        self.contacts.clear();
        self.bodies.clear();
    }

    /// Inclusive index ranges of the nodes whose centres lie in `b`, or `None` if none do.
    fn index_range(&self, b: &XyBounds) -> Option<(usize, usize, usize, usize)> {
        let lo = |v: f64, o: f64, d: f64| ((v - o) / d - 0.5).ceil();
        let hi = |v: f64, o: f64, d: f64| ((v - o) / d - 0.5).floor();
        let ix0 = lo(b.x_min, self.x_min, self.dx).max(0.0);
        let ix1 = hi(b.x_max, self.x_min, self.dx).min(self.nx as f64 - 1.0);
        let iy0 = lo(b.y_min, self.y_min, self.dy).max(0.0);
        let iy1 = hi(b.y_max, self.y_min, self.dy).min(self.ny as f64 - 1.0);
        if !(ix0 <= ix1 && iy0 <= iy1) {
            return None;
        }
        Some((ix0 as usize, ix1 as usize, iy0 as usize, iy1 as usize))
    }

    /// Advance the soil by one step of `dt` seconds under `bodies` (every body over this patch, at
    /// its pose at the start of the step) and return the soil's action on each, in query order.
    ///
    /// A node is loaded by the body whose underside reaches deepest above it, if that is below the
    /// node's rut (plastic sinkage). Loaded nodes are grouped into 4-connected patches across all
    /// bodies; each patch gets one Bekker width `b`. Per loaded node at penetration `z`:
    ///
    /// - beyond the memory (`z > z_m`): plastic, `p = (k_c/b + k_φ)·zⁿ`; then `z_m = z`, `p_m = p`,
    ///   `z_p = max(0, z − p/K_e)`;
    /// - otherwise elastic on the line through `(z_p, 0)` and `(z_m, p_m)`:
    ///   `p = p_m − K_e·(z_m − z)` (the line's slope is `K_e` unless `z_p` was clamped at 0);
    /// - damping `p ← max(0, p − R·v_z)`, `v_z` the body's vertical velocity at the node;
    /// - shear: `j` from the slip velocity (see [`ShearRule`]), `τ = (c + p·tan φ)(1 − e^(−|j|/K))`
    ///   opposing the slip.
    ///
    /// A node whose cell a body's edge covers in part ([`ContactShape::bottom_z_covered`]) loads
    /// that body by its share; a second body may bear on the part of the cell the deepest does
    /// not cover (two neighbouring pads). Nodes no longer loaded spring back to their rut; a node
    /// keeps its `j` for the body that sheared it, and starts from `j = 0` under another.
    pub fn step(&mut self, dt: f64, bodies: &[BodyQuery<'_>]) -> &[BodyForce] {
        self.steps += 1;

        // 1. Which body loads which node.
        self.hits.clear();
        self.hit_cells.clear();
        let surface = self.options.surface_z_m;
        let half_cell = (0.5 * self.dx, 0.5 * self.dy);
        for (bi, q) in bodies.iter().enumerate() {
            // Half a cell beyond the shape: a node its edge covers in part.
            let mut range = q.shape.xy_bounds_below(surface);
            range.x_min -= half_cell.0;
            range.x_max += half_cell.0;
            range.y_min -= half_cell.1;
            range.y_max += half_cell.1;
            let Some((ix0, ix1, iy0, iy1)) = self.index_range(&range) else {
                continue;
            };
            for iy in iy0..=iy1 {
                let y = self.y_min + (iy as f64 + 0.5) * self.dy;
                for ix in ix0..=ix1 {
                    let x = self.x_min + (ix as f64 + 0.5) * self.dx;
                    let Some((zb, share)) = q.shape.bottom_z_covered(x, y, half_cell) else {
                        continue;
                    };
                    let pen = surface - zb;
                    let i = iy * self.nx + ix;
                    if pen <= self.nodes[i].plastic_sinkage_m || share <= 0.0 {
                        continue;
                    }
                    let bi = bi as u32;
                    if self.hit_body[i] == NONE {
                        self.hits.push(i as u32);
                        self.hit_cells.push((ix as u32, iy as u32));
                        self.hit_body[i] = bi;
                        self.hit_pen[i] = pen;
                        self.hit_share[i] = share;
                    } else if pen > self.hit_pen[i] {
                        self.hit2_body[i] = self.hit_body[i];
                        self.hit2_pen[i] = self.hit_pen[i];
                        self.hit2_share[i] = self.hit_share[i];
                        self.hit_body[i] = bi;
                        self.hit_pen[i] = pen;
                        self.hit_share[i] = share;
                    } else if self.hit2_body[i] == NONE || pen > self.hit2_pen[i] {
                        self.hit2_body[i] = bi;
                        self.hit2_pen[i] = pen;
                        self.hit2_share[i] = share;
                    }
                }
            }
        }

        // 2. Contact patches and their Bekker widths.
        // The same nodes, found in the same order as in the last step, make the same patches:
        // a vehicle at rest keeps its footprint for many steps. (With no hits `find_patches`
        // clears the patches.)
        if !self.hits.is_empty() && self.hits == self.prev_hits {
            for (&i, &l) in self.hits.iter().zip(&self.prev_hit_labels) {
                self.label[i as usize] = l;
            }
            self.patch_reuses += 1;
        } else {
            self.find_patches();
        }

        // 3. Pressures, shear, forces, body by body (the hits in a stable counting sort by body,
        // so that each body's sums run in the order its nodes were found and its contacts come
        // out together without a second copy of them).
        self.bodies.clear();
        self.bodies.resize(bodies.len(), BodyForce::default());
        for &hi in &self.hits {
            let i = hi as usize;
            self.bodies[self.hit_body[i] as usize].node_count += 1;
            // Where the two overlap in plan the deeper bears; the other, its part outside.
            if self.hit2_body[i] != NONE {
                self.hit2_share[i] = self.hit2_share[i].min(1.0 - self.hit_share[i]);
                if self.hit2_share[i] > 0.0 {
                    self.bodies[self.hit2_body[i] as usize].node_count += 1;
                } else {
                    self.hit2_body[i] = NONE;
                }
            }
        }
        self.body_next.clear();
        let mut start = 0;
        for bf in &mut self.bodies {
            self.body_next.push(start);
            bf.contacts = start..start + bf.node_count;
            start += bf.node_count;
        }
        self.hits_by_body.clear();
        self.hits_by_body.resize(start, (0, false));
        for (k, &hi) in self.hits.iter().enumerate() {
            let i = hi as usize;
            let slot = &mut self.body_next[self.hit_body[i] as usize];
            self.hits_by_body[*slot] = (k as u32, false);
            *slot += 1;
            if self.hit2_body[i] != NONE {
                let slot = &mut self.body_next[self.hit2_body[i] as usize];
                self.hits_by_body[*slot] = (k as u32, true);
                *slot += 1;
            }
        }
        self.contacts.clear();
        let s = &self.soil;
        let ke = s.unloading_stiffness_pa_per_m;
        let cell = self.dx * self.dy;
        // The memory follows the deepest body at each node (plastic loading beyond it).
        for &hi in &self.hits {
            let i = hi as usize;
            let z = self.hit_pen[i];
            let n = &mut self.nodes[i];
            if z > n.memory_sinkage_m {
                let b = self.patches[self.label[i] as usize].bekker_width_m;
                let p = s.bekker_pressure_pa(b, z);
                n.memory_sinkage_m = z;
                n.yield_pressure_pa = p;
                n.plastic_sinkage_m = (z - p / ke).max(0.0);
            }
            n.load_n = 0.0;
        }
        for &(k, second) in &self.hits_by_body {
            let i = self.hits[k as usize] as usize;
            let (ix, iy) = self.hit_cells[k as usize];
            let (bi, z) = if second {
                (self.hit2_body[i] as usize, self.hit2_pen[i])
            } else {
                (self.hit_body[i] as usize, self.hit_pen[i])
            };
            let share = if second {
                self.hit2_share[i]
            } else {
                self.hit_share[i]
            };
            let n = &mut self.nodes[i];
            // On the line through (z_p, 0) and (z_m, p_m): at the memory, its pressure.
            let span = n.memory_sinkage_m - n.plastic_sinkage_m;
            let mut p = if z >= n.memory_sinkage_m {
                n.yield_pressure_pa
            } else if span > 0.0 {
                n.yield_pressure_pa * (z - n.plastic_sinkage_m) / span
            } else {
                ke * (z - n.plastic_sinkage_m)
            }
            .max(0.0);
            let x = self.x_min + (ix as f64 + 0.5) * self.dx;
            let y = self.y_min + (iy as f64 + 0.5) * self.dy;
            let point = Point3::new(x, y, surface - z);
            let q = &bodies[bi];
            let v = q.motion.velocity_at(&point);
            p = (p - s.damping_pa_s_per_m * v.z).max(0.0);

            // Shear: the deepest body's slip moves the node's `j`; a node the body left and comes
            // back to keeps the shear it had from that body.
            let vt = Vector2::new(v.x, v.y);
            let tau_max = s.cohesion_pa + p * self.tan_phi;
            if !second {
                if !n.in_contact && self.shear_body[i] != bi as u32 {
                    n.shear_displacement_m = [0.0, 0.0];
                }
                self.shear_body[i] = bi as u32;
            }
            let (jm, dir) = match self.options.shear {
                ShearRule::Scm => {
                    let speed = vt.norm();
                    if !second {
                        n.shear_displacement_m[0] += speed * dt;
                    }
                    let dir = if speed > 0.0 {
                        -vt / speed
                    } else {
                        Vector2::zeros()
                    };
                    (n.shear_displacement_m[0], dir)
                }
                ShearRule::Vector { cap_over_k } => {
                    let mut j = Vector2::from(n.shear_displacement_m);
                    if !second {
                        j += vt * dt;
                        let cap = cap_over_k * s.janosi_k_m;
                        let len = j.norm();
                        if len > cap && cap > 0.0 {
                            j *= cap / len;
                        }
                        n.shear_displacement_m = [j.x, j.y];
                    }
                    let len = j.norm();
                    let dir = if len > 0.0 {
                        -j / len
                    } else {
                        Vector2::zeros()
                    };
                    (len, dir)
                }
            };
            let tau = if s.janosi_k_m > 0.0 {
                -tau_max * (-jm / s.janosi_k_m).exp_m1()
            } else if jm > 0.0 {
                tau_max
            } else {
                0.0
            };
            if !second {
                n.sinkage_m = z;
                n.pressure_pa = p;
                n.shear_stress_pa = tau;
                n.in_contact = true;
            }

            let force = Vector3::new(tau * dir.x, tau * dir.y, p) * (cell * share);
            n.load_n += force.z;
            let bf = &mut self.bodies[bi];
            bf.force += force;
            bf.moment += (point - q.motion.point).cross(&force);
            bf.max_sinkage_m = bf.max_sinkage_m.max(z);
            bf.mean_sinkage_m += z * share;
            bf.contact_area_m2 += cell * share;
            bf.peak_pressure_pa = bf.peak_pressure_pa.max(p);
            self.contacts.push(NodeContact {
                body: bi,
                node: i,
                point,
                force,
                sinkage_m: z,
                pressure_pa: p,
                shear_stress_pa: tau,
                shear_capacity_pa: tau_max,
                area_m2: cell * share,
            });
        }

        for bf in &mut self.bodies {
            if bf.contact_area_m2 > 0.0 {
                bf.mean_sinkage_m *= cell / bf.contact_area_m2;
            }
        }

        // 4. Nodes released this step carry no load, spring back to their rut and forget their
        // shear (the nodes loaded again had their pressure and shear set above).
        for &i in &self.prev_hits {
            let i = i as usize;
            if self.hit_body[i] == NONE {
                let n = &mut self.nodes[i];
                n.pressure_pa = 0.0;
                n.shear_stress_pa = 0.0;
                n.in_contact = false;
                n.sinkage_m = n.plastic_sinkage_m;
                n.load_n = 0.0;
            }
        }
        self.prev_hit_labels.clear();
        for &i in &self.hits {
            self.hit_body[i as usize] = NONE;
            self.hit2_body[i as usize] = NONE;
            self.prev_hit_labels.push(self.label[i as usize]);
            self.label[i as usize] = NONE;
        }
        std::mem::swap(&mut self.hits, &mut self.prev_hits);
        &self.bodies
    }

    /// Label the hit nodes into 4-connected patches and compute each patch's Bekker width.
    fn find_patches(&mut self) {
        self.patches.clear();
        let (nx, ny) = (self.nx, self.ny);
        for k in 0..self.hits.len() {
            let seed = self.hits[k] as usize;
            if self.label[seed] != NONE {
                continue;
            }
            let id = self.patches.len() as u32;
            self.label[seed] = id;
            let (cx, cy) = self.hit_cells[k];
            self.queue.clear();
            self.queue.push((seed as u32, cx, cy));
            self.hull.clear();
            // Moments in cell units about the seed (integer offsets: no cancellation).
            let (sx0, sy0) = (cx as f64, cy as f64);
            let (mut c, mut sx, mut sy, mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
            let mut head = 0;
            while head < self.queue.len() {
                let (i, ix, iy) = self.queue[head];
                let (i, ix, iy) = (i as usize, ix as usize, iy as usize);
                head += 1;
                let (u, w) = ((ix as f64 - sx0) * self.dx, (iy as f64 - sy0) * self.dy);
                c += 1.0;
                sx += u;
                sy += w;
                sxx += u * u;
                syy += w * w;
                sxy += u * w;
                if matches!(self.options.bekker_width, BekkerWidth::ScmHull) {
                    self.hull.push((u, w));
                }
                let mut visit = |j: usize, jx: usize, jy: usize| {
                    if self.hit_body[j] != NONE && self.label[j] == NONE {
                        self.label[j] = id;
                        self.queue.push((j as u32, jx as u32, jy as u32));
                    }
                };
                if ix > 0 {
                    visit(i - 1, ix - 1, iy);
                }
                if ix + 1 < nx {
                    visit(i + 1, ix + 1, iy);
                }
                if iy > 0 {
                    visit(i - nx, ix, iy - 1);
                }
                if iy + 1 < ny {
                    visit(i + nx, ix, iy + 1);
                }
            }
            let area = c * self.dx * self.dy;
            let smaller_side = || {
                let (mx, my) = (sx / c, sy / c);
                let a = sxx / c - mx * mx + self.dx * self.dx / 12.0;
                let d = syy / c - my * my + self.dy * self.dy / 12.0;
                let b = sxy / c - mx * my;
                let lmin = 0.5 * (a + d) - (0.25 * (a - d) * (a - d) + b * b).sqrt();
                (12.0 * lmin.max(0.0)).sqrt().max(self.dx.min(self.dy))
            };
            let width = match self.options.bekker_width {
                BekkerWidth::SmallerSide => smaller_side(),
                BekkerWidth::Fixed(b) => b,
                BekkerWidth::ScmHull => {
                    let (ha, hp) = convex_hull_area_perimeter(&mut self.hull);
                    if ha > 1e-12 {
                        2.0 * ha / hp
                    } else {
                        smaller_side()
                    }
                }
            };
            self.patches.push(ContactPatch {
                node_count: c as usize,
                area_m2: area,
                bekker_width_m: width,
            });
        }
    }
}

/// Area and perimeter of the convex hull of `pts` (Andrew's monotone chain). Sorts `pts`.
fn convex_hull_area_perimeter(pts: &mut [(f64, f64)]) -> (f64, f64) {
    if pts.len() < 3 {
        return (0.0, 0.0);
    }
    pts.sort_by(|a, b| a.partial_cmp(b).expect("finite node coordinates"));
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut hull: Vec<(f64, f64)> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &(f64, f64)>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    let (mut area, mut perim) = (0.0, 0.0);
    for k in 0..hull.len() {
        let (a, b) = (hull[k], hull[(k + 1) % hull.len()]);
        area += a.0 * b.1 - b.0 * a.1;
        perim += ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
    }
    (0.5 * area.abs(), perim)
}
