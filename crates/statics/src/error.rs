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
