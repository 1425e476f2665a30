//! tracksim parameter sweeps (`docs/sweeps.md`): the sweep file (a base scene, the keys to vary
//! by list, by range or by a seeded Latin hypercube, and what to run per case), the plan of cases
//! and their deterministic numbering, the edit of the scene file's own text for one case
//! ([`edit`], with `toml_edit`, comments kept), the shards (`k mod N = I`, from the command line or
//! from Slurm's and Kubernetes' variables), the results folder (one JSON per case, a manifest of
//! the plan) and the merged table of every case (CSV, a failure summary and the columns the
//! sensitivity figure plots).
//!
//! It knows nothing of the statics or the simulation: `tracksim-cli` loads each case's text
//! through `tracksim-scene` (so the scene's own validation runs) and runs it.
//!
//! ```
//! let text = r#"
//! scene = "base.toml"
//! run = "statics"
//! [[vary]]
//! key = "vehicle.hull.mass_kg"
//! values = [40000.0, 42000.0]
//! [[vary]]
//! key = "vehicle.left[0].free_angle_deg"
//! range = { from = 30.0, to = 34.0, step = 2.0 }
//! "#;
//! let file = tracksim_sweep::SweepFile::parse("study.toml", text)?;
//! let cases = tracksim_sweep::cases(&file, "study.toml")?;
//! assert_eq!(cases.len(), 6); // 2 masses × 3 angles, the last key fastest
//! assert_eq!(cases[1].values[1].to_string(), "32");
//! # Ok::<(), tracksim_sweep::SweepError>(())
//! ```

pub mod edit;
mod error;
pub mod file;
pub mod merge;
mod plan;
pub mod results;
mod shard;

pub use error::SweepError;
pub use file::{Goal, RunKind, SweepFile};
pub use plan::{Case, Param, cases, latin_hypercube};
pub use shard::{Shard, ShardSource};
