//! The bounds on everything a scene can size: counts, rates, time limits, grid cells. A scene past
//! one is refused while it is read, with the key and the bound, before anything is allocated for
//! it; each bound is far beyond any vehicle or study we know of (docs/reliability.md).

/// How far from the hull origin a position on the vehicle may lie (pivots, the hull's centre of
/// gravity, the sprocket, idler and rollers), m.
pub const MAX_POSITION_M: f64 = 100.0;
/// The largest size of a part — the hull box, an arm, a wheel, the track's pitch, width, pad and
/// guide, m: past it a part is no vehicle's, and the collision shapes lose their precision.
pub const MAX_SIZE_M: f64 = 100.0;
/// Road-wheel stations on one side.
pub const MAX_STATIONS_PER_SIDE: usize = 32;
/// Shoes in one side's loop (tanks have 70–110).
pub const MAX_SHOES_PER_SIDE: u32 = 1000;
/// Return rollers on one side.
pub const MAX_RETURN_ROLLERS: usize = 16;
/// Teeth on a sprocket.
pub const MAX_SPROCKET_TEETH: u32 = 100;
/// Solver worker threads.
pub const MAX_THREADS: u32 = 256;
/// Substeps in one step.
pub const MAX_SUBSTEPS: u32 = 1000;
/// Rapier's internal PGS iterations.
pub const MAX_PGS_ITERATIONS: u32 = 1000;
/// The shortest and the longest step, s.
pub const DT_RANGE_S: (f64, f64) = (1e-5, 0.1);
/// Substeps per simulated second (`substeps / dt_s`): above this a second of settle is hours.
pub const MAX_SUBSTEP_RATE_HZ: f64 = 1e5;
/// `settle.max_time_s`, s.
pub const MAX_SETTLE_TIME_S: f64 = 600.0;
/// `outputs.record_rate_hz`.
pub const MAX_RECORD_RATE_HZ: f64 = 1000.0;
/// `drive.distance_m`, m.
pub const MAX_DRIVE_DISTANCE_M: f64 = 1000.0;
/// The drive's time at its creep speed (`distance_m / speed`), s.
pub const MAX_DRIVE_TIME_S: f64 = 3600.0;
/// Soil patches.
pub const MAX_SOIL_PATCHES: usize = 16;
/// Soil grid nodes over all patches (about 100 bytes each).
pub const MAX_SOIL_NODES: f64 = 4.0e6;
