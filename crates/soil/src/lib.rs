//! Bekker soil patches for tracksim, in the spirit of Chrono's SCM (Soil Contact Model, Krenn &
//! Hirzinger), independent of any rigid-body engine.
//!
//! A [`Soil`] holds the parameters (SI; [`named_soil`] reads Wong's table), Bekker's law
//! ([`Soil::bekker_pressure_pa`]) and their check ([`Soil::check`]). A [`SoilGrid`] covers one
//! [`SoilPatch`] with nodes at cell centres. Each step the caller passes every body over the patch
//! as a [`BodyQuery`] — its underside as a [`ContactShape`] (an [`OrientedBox`] shoe, a
//! [`Cylinder`] wheel, a [`FlatPlate`], any [`HeightField`]) and its velocity field as a
//! [`RigidMotion`] — and gets back, per body, the force and moment the soil puts on it
//! ([`BodyForce`]), with the per-node contributions ([`NodeContact`]) for applying them at points.
//! Per node the grid keeps:
//!
//! - the sinkage `z`, the plastic sinkage `z_p` (the rut) and the memory: the largest sinkage
//!   `z_m` and the pressure `p_m` reached there;
//! - Bekker–Wong loading beyond the memory, `p = (k_c/b + k_φ)·zⁿ`, with `b` from the contiguous
//!   loaded region ([`BekkerWidth`]);
//! - elastic unloading and reloading below it, `p = p_m − K_e·(z_m − z)` clipped at 0 (as SCM:
//!   `z_p = z_m − p_m/K_e`);
//! - vertical damping `R·v_z`;
//! - Mohr–Coulomb and Janosi–Hanamoto shear `τ = (c + p·tan φ)(1 − e^(−j/K))`, with the shear
//!   displacement `j` of the node's current contact ([`ShearRule`]).
//!
//! [`closed_form`] holds the textbook results the grid is checked against and [`experiments`] the
//! checks themselves: the bevameter plate test, the uniformly loaded track plate (sinkage and
//! Janosi thrust) and repeated passes. `docs/soil.md` describes the model, the choices and the
//! measured numbers.
//!
//! ```
//! use nalgebra::{Point3, Vector3};
//! use tracksim_soil::{BodyQuery, FlatPlate, RigidMotion, SoilGrid, SoilPatch, XyBounds, named_soil};
//!
//! let patch = SoilPatch {
//!     soil: named_soil("sandy_loam_lll_15").unwrap(),
//!     x_min_m: -0.5, x_max_m: 0.5, y_min_m: -0.5, y_max_m: 0.5, node_spacing_m: 0.05,
//! };
//! let mut grid = SoilGrid::new(&patch).unwrap();
//! let plate = FlatPlate {
//!     bounds: XyBounds { x_min: -0.2, x_max: 0.2, y_min: -0.2, y_max: 0.2 },
//!     z_m: -0.01, // 1 cm into the soil
//! };
//! let motion = RigidMotion::at_rest(Point3::new(0.0, 0.0, 0.0));
//! let forces = grid.step(1e-3, &[BodyQuery { shape: &plate, motion }]);
//! assert!(forces[0].force.z > 0.0);
//! assert_eq!(forces[0].node_count, 64);
//! ```

pub mod closed_form;
pub mod experiments;
mod grid;
mod shape;
pub mod soil;

pub use grid::{
    BRANCH_TOL_REL, BekkerWidth, BodyForce, BodyQuery, BranchLoads, ContactPatch, NodeContact,
    NodeState, ShearRule, SoilError, SoilGrid, SoilGridOptions, SoilPatch,
};
pub use shape::{
    BearingFace, ContactShape, Cylinder, FlatPlate, HeightField, OrientedBox, RigidMotion, XyBounds,
};
pub use soil::{
    DEFAULT_DAMPING_PA_S_PER_M, DEFAULT_UNLOADING_STIFFNESS_PA_PER_M, Soil, SoilParam,
    SoilParamError, SoilProblem, named_soil, soil_table,
};
