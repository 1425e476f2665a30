use std::fmt;

/// Why there is no static equilibrium (or no design). Each names the station by side and number and
/// by its place in the scene file.
#[derive(Debug, Clone, PartialEq)]
pub enum StaticsError {
    /// No arm angle puts the wheel on the ground.
    CannotReachGround {
        /// `L3`.
        station: String,
        /// `vehicle.left[2]`.
        key: String,
        /// Context.
        detail: String,
    },
    /// The wheel would have to pull on the ground.
    WheelOffGround {
        /// `L3`.
        station: String,
        /// `vehicle.left[2]`.
        key: String,
        /// The (negative) load it would carry, N.
        load_n: f64,
    },
    /// The arm rests on a stop: the spring law alone cannot hold it.
    ArmOnStop {
        /// `L3`.
        station: String,
        /// `vehicle.left[2]`.
        key: String,
        /// Arm angle, degrees.
        beta_deg: f64,
        /// `bump` or `rebound`.
        stop: &'static str,
        /// The stop, degrees.
        stop_deg: f64,
    },
    /// The hydrogas strut has no gas volume left.
    StrutBottomed {
        /// `L3`.
        station: String,
        /// `vehicle.left[2]`.
        key: String,
        /// Travel, m.
        travel_m: f64,
        /// Available, m.
        max_travel_m: f64,
    },
    /// The springs cannot hold the level hull between the arms' stops: even with the arms on
    /// their bump stops they carry less than the weight (`stop = "bump"`), or with the arms on
    /// their rebound stops they still push more (`stop = "rebound"`). The station named is the
    /// first to reach that stop.
    SpringsOnStops {
        /// `L3`.
        station: String,
        /// `vehicle.left[2]`.
        key: String,
        /// `bump` or `rebound`.
        stop: &'static str,
        /// The wheel loads' sum over the weight there.
        carried_rel: f64,
    },
    /// The suspension as a whole cannot carry the vehicle.
    NoEquilibrium(String),
    /// Newton's method did not converge.
    Diverged {
        /// Iterations made.
        iterations: usize,
        /// Residual norm (relative) reached.
        residual: f64,
    },
    /// Design mode input that cannot be met.
    Design(String),
}

impl fmt::Display for StaticsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StaticsError::CannotReachGround {
                station,
                key,
                detail,
            } => {
                write!(
                    f,
                    "station {station} ({key}): the wheel cannot reach the ground ({detail})"
                )
            }
            StaticsError::WheelOffGround {
                station,
                key,
                load_n,
            } => write!(
                f,
                "station {station} ({key}): the wheel leaves the ground (it would need a load of {load_n:.0} N); no equilibrium with every wheel down"
            ),
            StaticsError::ArmOnStop {
                station,
                key,
                beta_deg,
                stop,
                stop_deg,
            } => write!(
                f,
                "station {station} ({key}): the arm is past its {stop} stop at equilibrium (β = {beta_deg:.2}°, stop at {stop_deg:.2}°)"
            ),
            StaticsError::StrutBottomed {
                station,
                key,
                travel_m,
                max_travel_m,
            } => write!(
                f,
                "station {station} ({key}): the hydrogas strut bottoms out (travel {travel_m:.4} m of {max_travel_m:.4} m)"
            ),
            StaticsError::SpringsOnStops {
                station,
                key,
                stop: "bump",
                carried_rel,
            } => write!(
                f,
                "station {station} ({key}): the arm rests on its bump stop: the springs cannot carry the weight (with the hull as low as the bump stops allow, the wheels carry only {:.1} % of it)",
                100.0 * carried_rel
            ),
            StaticsError::SpringsOnStops {
                station,
                key,
                stop,
                carried_rel,
            } => write!(
                f,
                "station {station} ({key}): the arm rests on its {stop} stop: the springs lift the vehicle (with the hull as high as the {stop} stops allow, the wheels still push {:.1} % of the weight)",
                100.0 * carried_rel
            ),
            StaticsError::NoEquilibrium(why) => write!(f, "no static equilibrium: {why}"),
            StaticsError::Diverged {
                iterations,
                residual,
            } => write!(
                f,
                "the equilibrium solve diverged after {iterations} iterations (residual {residual:.3e})"
            ),
            StaticsError::Design(why) => write!(f, "design: {why}"),
        }
    }
}

impl std::error::Error for StaticsError {}
