//! Recording tracksim runs to MCAP, for replay in Foxglove and any MCAP reader.
//!
//! One [`Recorder`] writes one file, through the `foxglove` SDK's MCAP writer on a context of its
//! own (not the SDK's global one, so that several recordings can be written at once, e.g. by the
//! tests or a sweep), with zstd chunks. Topics:
//!
//! | topic | encoding / schema | when |
//! |---|---|---|
//! | `/scene` | protobuf `foxglove.SceneUpdate` | once, at the first record: one entity per body, `frame_locked`, in the frame named after the body; a ground plate in `world` |
//! | `/bodies/<id>` | protobuf `foxglove.PointCloud` | once, at the first record: each `/scene` entity's outline as points in its frame, for Rerun ([`points`]) |
//! | `/tf` | protobuf `foxglove.FrameTransforms` | at [`RecorderOptions::rate_hz`] (a run on its track: [`RecorderOptions::tracked_rate_hz`], 5 Hz): `world` → `hull` → `arm_L1` → `wheel_L1`, … |
//! | `/stations` | protobuf `tracksim.Stations` | every step (a run on its track: 120 Hz): per station `load_n`, `beta_deg`, `spring_torque_nm`, …, and the caller's statics load `statics_load_n` ([`Recorder::set_statics_loads`]) |
//! | `/hull` | protobuf `tracksim.Hull` | every step: `clearance_m`, `height_m`, `pitch_deg`, `roll_deg`, `speed_mps`, … |
//! | `/ground` | protobuf `tracksim.Ground` | every step: `ground_reaction_n`, `weight_n`, `reaction_error_rel` |
//! | `/track` | protobuf `tracksim.Track` | at [`RecorderOptions::track_rate_hz`] (10 Hz), with a track: per side the pin tensions, shoe ground forces and pressures, tensioner force and travel |
//! | `/pad` | protobuf `tracksim.Pad` | every step, with an instrumented pad ([`pad`]): platform up/down, pressure, link tension, distance, run |
//! | `/result` | JSON, `tracksim.Result` | once, at the end: `status` and the run's summary |
//! | `/soil/grid`, `/soil/shoes` | `foxglove.Grid`, protobuf `tracksim.SoilShoes` | with soil patches: the sinkage map and per-shoe pressure ([`soil`]) |
//!
//! Log times are the simulated time in ns (never decreasing). Metadata records: `scene` (the scene
//! file's path and text), `solver` (solver settings), `tracksim` (version, status, rates, counts)
//! and `result` (status and summary JSON). The file is written to a temporary name beside its path
//! and renamed there by [`Recorder::finish`] / [`Recorder::finish_interrupted`]; a recorder
//! dropped unfinished removes its temporary file ([`atomic`], the workspace's one atomic writer,
//! which the report and the command line use too). Encoding and compression run on a writer thread
//! of the recorder; the caller's thread only samples the simulation. See `docs/recording.md`.

#![warn(missing_docs)]

pub mod atomic;
mod error;
pub mod geometry;
pub mod messages;
pub mod pad;
pub mod points;
mod recorder;
pub mod soil;

pub use error::RecordError;
pub use recorder::{
    METADATA_RESULT, METADATA_SCENE, METADATA_SOLVER, METADATA_TRACKSIM, Recorder, RecorderOptions,
    RunStatus, TRACK_SERIES_RATE_HZ, TRACKED_FRAME_RATE_HZ, TRACKED_SERIES_RATE_HZ,
    TRACKSIM_VERSION,
};
