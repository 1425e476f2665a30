use tracksim_statics::StaticsError;

/// Why a simulation could not be built or stopped before settling. Errors about one station name it
/// by label (`L3`) and by its place in the scene file (`vehicle.left[2]`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The analytic statics were needed (start pose, clearance) and have no solution.
    #[error("the analytic statics, needed for the start pose, failed: {0}")]
    Statics(#[from] StaticsError),
    /// The scene cannot be simulated as given.
    #[error("the scene cannot be simulated: {0}")]
    Scene(String),
    /// The worker thread pool could not be built.
    #[error("cannot build a thread pool of {threads} threads: {reason}")]
    ThreadPool {
        /// Threads asked for.
        threads: u32,
        /// Rayon's message.
        reason: String,
    },
    /// A body's position or velocity became NaN or infinite.
    #[error("the simulation diverged at t = {time_s:.3} s: body {body} has a non-finite {what}")]
    NonFinite {
        /// Body name (`hull`, `arm_L3`, `wheel_L3`).
        body: String,
        /// `position` or `velocity`.
        what: &'static str,
        /// Simulated time, s.
        time_s: f64,
    },
    /// The caller stopped the run (Ctrl-C).
    #[error("interrupted at t = {time_s:.3} s")]
    Interrupted {
        /// Simulated time, s.
        time_s: f64,
    },
    /// The hull flies off: too fast, or too far from where it started.
    #[error("the simulation diverged at t = {time_s:.3} s: {what}")]
    Diverged {
        /// What was seen.
        what: String,
        /// Simulated time, s.
        time_s: f64,
    },
    /// An arm rests on a stop and the scene does not allow it (`settle.allow_arm_on_stop`).
    #[error(
        "station {station} ({key}): the arm rests on its {stop} stop (β = {beta_deg:.3}°, stop at {stop_deg:.3}°) at t = {time_s:.3} s; the spring cannot hold the vehicle there (set settle.allow_arm_on_stop = true to accept it)"
    )]
    ArmOnStop {
        /// `L3`.
        station: String,
        /// `vehicle.left[2]`.
        key: String,
        /// `bump` or `rebound`.
        stop: &'static str,
        /// Arm angle, degrees.
        beta_deg: f64,
        /// The stop, degrees.
        stop_deg: f64,
        /// Simulated time, s.
        time_s: f64,
    },
    /// A hydrogas strut used up its gas volume ([`tracksim_suspension::HydrogasStrut::is_bottomed`]).
    #[error(
        "station {station} ({key}): the hydrogas strut bottoms out (travel {travel_m:.4} m of {max_travel_m:.4} m) at t = {time_s:.3} s"
    )]
    StrutBottomed {
        /// `L3`.
        station: String,
        /// `vehicle.left[2]`.
        key: String,
        /// Strut travel, m.
        travel_m: f64,
        /// The travel at which the gas volume vanishes, m.
        max_travel_m: f64,
        /// Simulated time, s.
        time_s: f64,
    },
    /// A wheel that had touched the ground carried no load for a sustained time.
    #[error(
        "station {station} ({key}): the wheel left the ground at t = {since_s:.3} s and stayed off for {duration_s:.3} s"
    )]
    WheelOffGround {
        /// `L3`.
        station: String,
        /// `vehicle.left[2]`.
        key: String,
        /// When it lost contact, s.
        since_s: f64,
        /// How long it has been off, s.
        duration_s: f64,
    },
}

impl SimError {
    /// The station label (`L3`) for errors about one station.
    pub fn station(&self) -> Option<&str> {
        match self {
            SimError::ArmOnStop { station, .. }
            | SimError::WheelOffGround { station, .. }
            | SimError::StrutBottomed { station, .. } => Some(station),
            _ => None,
        }
    }
}
