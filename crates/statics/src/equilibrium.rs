use nalgebra::{Matrix3, Vector3};
use tracksim_scene::{Side, Station, Vehicle};
use tracksim_suspension::STANDARD_GRAVITY_MPS2 as G;

use crate::StaticsError;
use crate::pose::{HullPose, PoseFrame, contact_angle_in};
use crate::stiffness;

/// One station at equilibrium.
#[derive(Clone, Debug, PartialEq)]
pub struct StationLoad {
    /// Side.
    pub side: Side,
    /// 1 at the front.
    pub index: usize,
    /// Arm angle relative to the hull, rad.
    pub beta_rad: f64,
    /// The wheel's vertical load on the ground (spring share plus unsprung weight), N.
    pub load_n: f64,
    /// Elastic torque of the unit on the arm, N·m.
    pub spring_torque_nm: f64,
    /// World position of the ground contact point, m.
    pub contact_m: Vector3<f64>,
    /// World position of the arm pivot, m.
    pub pivot_world_m: Vector3<f64>,
    /// Tangent wheel rate `dQ/dw` at this arm angle (level hull), N/m.
    pub wheel_rate_n_per_m: f64,
    /// The paper's secant stiffness `c_s` (eq 4) for a torsion-bar station, N/m.
    pub secant_stiffness_n_per_m: Option<f64>,
    /// Strut travel of a hybrid unit, m.
    pub strut_travel_m: Option<f64>,
}

/// Relative residuals of the equilibrium: force over weight, moments over weight × the running
/// gear's track width and wheelbase ([`Vehicle::track_width_m`], [`Vehicle::wheelbase_m`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Residual {
    /// `(ΣQ − W)/W`.
    pub force_rel: f64,
    /// Roll moment about the vehicle's centre of gravity over `W·track width`.
    pub roll_moment_rel: f64,
    /// Pitch moment about the vehicle's centre of gravity over `W·wheelbase`.
    pub pitch_moment_rel: f64,
}

impl Residual {
    fn from_vector(v: &Vector3<f64>) -> Residual {
        Residual {
            force_rel: v[0],
            roll_moment_rel: v[1],
            pitch_moment_rel: v[2],
        }
    }

    /// Largest of the three.
    pub fn max_abs(&self) -> f64 {
        self.force_rel
            .abs()
            .max(self.roll_moment_rel.abs())
            .max(self.pitch_moment_rel.abs())
    }
}

/// The vehicle at rest on flat ground.
#[derive(Clone, Debug, PartialEq)]
pub struct Equilibrium {
    /// Hull pose.
    pub pose: HullPose,
    /// World position of the whole vehicle's centre of gravity, m.
    pub cg_world_m: Vector3<f64>,
    /// World height of the hull's centre of gravity, m.
    pub hull_cg_height_m: f64,
    /// Total weight (hull, arms, wheels), N.
    pub weight_n: f64,
    /// Hull weight, N.
    pub sprung_weight_n: f64,
    /// Per station, in the vehicle's order (left from the front, then right).
    pub stations: Vec<StationLoad>,
    /// Newton iterations used.
    pub iterations: usize,
    /// Residuals at the solution.
    pub residual: Residual,
}

impl Equilibrium {
    /// Sum of the wheel loads, N.
    pub fn total_load_n(&self) -> f64 {
        self.stations.iter().map(|s| s.load_n).sum()
    }
}

/// Unsprung weight carried at the wheel: wheel plus the arm's share, N.
fn unsprung_at_wheel_n(st: &Station) -> f64 {
    G * (st.wheel.mass_kg + st.arm.mass_kg * st.arm.cg_from_pivot_m / st.arm.length_m)
}

/// A station's state at a given hull pose: arm angle from the contact condition, load from the arm's
/// moment balance about its pivot (virtual work in `β`):
/// `T(β) + (Q − m_w·g)·∂z_w/∂β − m_a·g·∂z_a/∂β = 0`. On a level hull this is eq (7) plus the unsprung
/// weight: `Q = T/(b·cos β) + m_w·g + m_a·g·l_a/b`.
pub fn station_load(st: &Station, pose: &HullPose) -> Result<StationLoad, StaticsError> {
    station_load_at(st, pose, 0.0)
}

/// [`station_load`] with the wheel on a support at world height `support_z_m` (below 0 for a
/// wheel sunk into soil); the contact point is on that support.
pub fn station_load_at(
    st: &Station,
    pose: &HullPose,
    support_z_m: f64,
) -> Result<StationLoad, StaticsError> {
    let frame = PoseFrame::new(pose);
    Ok(station_state(st, &frame, support_z_m)?.load(st, &frame))
}

/// What one evaluation of the equilibrium needs of a station; [`StationState::load`] adds the
/// rest of a [`StationLoad`] once, at the solution.
struct StationState {
    beta_rad: f64,
    load_n: f64,
    spring_torque_nm: f64,
    /// World position of the wheel centre, m.
    wheel_centre_m: Vector3<f64>,
    contact_m: Vector3<f64>,
}

fn station_state(
    st: &Station,
    frame: &PoseFrame,
    support_z_m: f64,
) -> Result<StationState, StaticsError> {
    let (beta, torque, load) = arm_angle_and_load(st, frame, support_z_m)?;
    let wheel_centre = frame.to_world(&st.wheel_centre_m(beta));
    let mut contact = wheel_centre;
    contact.z -= st.wheel.radius_m;
    Ok(StationState {
        beta_rad: beta,
        load_n: load,
        spring_torque_nm: torque,
        wheel_centre_m: wheel_centre,
        contact_m: contact,
    })
}

/// The arm angle at which the wheel touches the support, the unit's torque there and the wheel
/// load, rad, N·m, N.
fn arm_angle_and_load(
    st: &Station,
    frame: &PoseFrame,
    support_z_m: f64,
) -> Result<(f64, f64, f64), StaticsError> {
    let beta = contact_angle_in(st, frame, support_z_m).ok_or_else(|| {
        let pose = &frame.pose;
        StaticsError::CannotReachGround {
            station: st.label(),
            key: st.key.clone(),
            detail: format!(
                "hull origin at {:.3} m, pitch {:.2}°, roll {:.2}°, support at {:.4} m",
                pose.clearance_m,
                pose.pitch_rad.to_degrees(),
                pose.roll_rad.to_degrees(),
                support_z_m
            ),
        }
    })?;
    let dz_dbeta = st.arm.length_m * (frame.rotation * st.arm_direction_slope(beta)).z;
    let torque = st.spring.torque_nm(beta);
    let load = unsprung_at_wheel_n(st) - torque / dz_dbeta;
    Ok((beta, torque, load))
}

impl StationState {
    fn load(&self, st: &Station, frame: &PoseFrame) -> StationLoad {
        let beta = self.beta_rad;
        StationLoad {
            side: st.side,
            index: st.index,
            beta_rad: beta,
            load_n: self.load_n,
            spring_torque_nm: self.spring_torque_nm,
            contact_m: self.contact_m,
            pivot_world_m: frame.to_world(&st.pivot_m),
            wheel_rate_n_per_m: stiffness::wheel_rate_n_per_m(st, beta),
            secant_stiffness_n_per_m: match st.spring {
                tracksim_suspension::SpringUnit::TorsionBar(_) => {
                    Some(stiffness::torsion_bar_stiffness_n_per_m(st, beta, 0.0))
                }
                _ => None,
            },
            strut_travel_m: st.spring.strut().map(|s| s.lever.travel_m(beta)),
        }
    }
}

/// Weight of the whole vehicle (hull, arms, wheels), N.
fn weight_n(v: &Vehicle) -> f64 {
    let mut w = G * v.hull.mass_kg;
    for st in &v.stations {
        w += G * st.arm.mass_kg + G * st.wheel.mass_kg;
    }
    w
}

/// World centre of gravity of the whole vehicle of weight `w` at a pose with the stations' states.
fn centre_of_gravity(
    v: &Vehicle,
    frame: &PoseFrame,
    states: &[StationState],
    w: f64,
) -> Vector3<f64> {
    let mut moment = frame.to_world(&v.hull.cg_m) * (G * v.hull.mass_kg);
    for (st, s) in v.stations.iter().zip(states) {
        let wa = G * st.arm.mass_kg;
        let ww = G * st.wheel.mass_kg;
        moment += frame.to_world(&st.arm_cg_m(s.beta_rad)) * wa + s.wheel_centre_m * ww;
    }
    moment / w
}

struct Evaluation {
    residual: Vector3<f64>,
    frame: PoseFrame,
    states: Vec<StationState>,
    weight_n: f64,
    cg: Vector3<f64>,
}

fn evaluate(v: &Vehicle, pose: &HullPose) -> Result<Evaluation, StaticsError> {
    let frame = PoseFrame::new(pose);
    let states = v
        .stations
        .iter()
        .map(|st| station_state(st, &frame, 0.0))
        .collect::<Result<Vec<_>, _>>()?;
    let w = weight_n(v);
    let cg = centre_of_gravity(v, &frame, &states, w);
    let (mut f, mut mx, mut my) = (-w, 0.0, 0.0);
    for l in &states {
        f += l.load_n;
        mx += l.load_n * (l.contact_m.y - cg.y);
        my += l.load_n * (l.contact_m.x - cg.x);
    }
    Ok(Evaluation {
        residual: Vector3::new(
            f / w,
            mx / (w * v.track_width_m()),
            my / (w * v.wheelbase_m()),
        ),
        frame,
        states,
        weight_n: w,
        cg,
    })
}

/// The force residual of [`evaluate`] alone, for the level start: the same sum, without the
/// moments.
fn force_residual(v: &Vehicle, pose: &HullPose) -> Result<f64, StaticsError> {
    let frame = PoseFrame::new(pose);
    let w = weight_n(v);
    let mut f = -w;
    for st in &v.stations {
        f += arm_angle_and_load(st, &frame, 0.0)?.2;
    }
    Ok(f / w)
}

/// The pose of Newton's unknowns (clearance, pitch, roll).
pub(crate) fn pose_of(x: &Vector3<f64>) -> HullPose {
    HullPose {
        clearance_m: x[0],
        pitch_rad: x[1],
        roll_rad: x[2],
    }
}

/// Convergence: every relative residual below this.
const TOLERANCE: f64 = 1e-13;
const MAX_ITERATIONS: usize = 60;

/// Solve the vehicle's static equilibrium on flat ground.
///
/// Unknowns: clearance, pitch, roll. Start: a level hull at the height where the loads carry the
/// weight (bisection), then Newton with a central-difference Jacobian and a backtracking line search
/// on the residual norm. At the solution every wheel must push on the ground, every arm lie between its
/// stops and every strut keep gas volume; otherwise the error names the station.
pub fn solve(v: &Vehicle) -> Result<Equilibrium, StaticsError> {
    let x = Vector3::new(initial_clearance(v)?, 0.0, 0.0);
    let (x, eval, iterations) = newton(
        x,
        TOLERANCE,
        "the equilibrium equations are singular (do both sides have wheels on the ground?)",
        |pose| evaluate(v, pose),
    )?;
    finish(v, x, eval, iterations)
}

/// An evaluation of the equilibrium equations at a pose: their relative residuals (force, roll
/// moment, pitch moment).
pub(crate) trait PoseResidual {
    fn residual(&self) -> Vector3<f64>;
}

impl PoseResidual for Evaluation {
    fn residual(&self) -> Vector3<f64> {
        self.residual
    }
}

/// Newton's method on the pose (clearance, pitch, roll) from the start `x`, with a
/// central-difference Jacobian and a backtracking line search on the residual norm, until every
/// relative residual is at most `tolerance`; `singular` says what a singular Jacobian means.
/// Returns the pose, its evaluation and the iterations. Shared by the bare statics and the statics
/// with the track.
pub(crate) fn newton<E: PoseResidual>(
    mut x: Vector3<f64>,
    tolerance: f64,
    singular: &str,
    evaluate: impl Fn(&HullPose) -> Result<E, StaticsError>,
) -> Result<(Vector3<f64>, E, usize), StaticsError> {
    let mut eval = evaluate(&pose_of(&x))?;
    let mut iterations = 0;
    let steps = [1e-6, 1e-7, 1e-7];
    // Converged only when every residual is finite and within the tolerance: a NaN never passes.
    let converged = |r: Vector3<f64>| r.iter().all(|v| v.abs() <= tolerance);
    while !converged(eval.residual()) {
        if !eval.residual().iter().all(|v| v.is_finite()) {
            return Err(StaticsError::NoEquilibrium(format!(
                "the equilibrium equations are not finite at clearance {:.4} m, pitch {:.3}°, roll {:.3}° (residual {:?})",
                x[0],
                x[1].to_degrees(),
                x[2].to_degrees(),
                eval.residual().as_slice()
            )));
        }
        if iterations == MAX_ITERATIONS {
            return Err(StaticsError::Diverged {
                iterations,
                residual: eval.residual().amax(),
            });
        }
        iterations += 1;
        let mut jac = Matrix3::zeros();
        for k in 0..3 {
            let mut xp = x;
            let mut xm = x;
            xp[k] += steps[k];
            xm[k] -= steps[k];
            let rp = evaluate(&pose_of(&xp))?.residual();
            let rm = evaluate(&pose_of(&xm))?.residual();
            jac.set_column(k, &((rp - rm) / (2.0 * steps[k])));
        }
        let dx = jac
            .lu()
            .solve(&(-eval.residual()))
            .ok_or_else(|| StaticsError::NoEquilibrium(singular.into()))?;
        let norm0 = eval.residual().norm();
        let mut alpha = 1.0;
        loop {
            let trial = x + alpha * dx;
            if let Ok(e) = evaluate(&pose_of(&trial))
                && e.residual().iter().all(|v| v.is_finite())
                && e.residual().norm() < (1.0 - 1e-4 * alpha) * norm0
            {
                x = trial;
                eval = e;
                break;
            }
            alpha *= 0.5;
            if alpha < 1e-8 {
                // No descent left: accept the point if it is converged to rounding, else fail.
                if norm0 < 1e3 * tolerance {
                    return Ok((x, eval, iterations));
                }
                return Err(StaticsError::Diverged {
                    iterations,
                    residual: eval.residual().amax(),
                });
            }
        }
    }
    Ok((x, eval, iterations))
}

fn finish(
    v: &Vehicle,
    x: Vector3<f64>,
    eval: Evaluation,
    iterations: usize,
) -> Result<Equilibrium, StaticsError> {
    let loads: Vec<StationLoad> = v
        .stations
        .iter()
        .zip(&eval.states)
        .map(|(st, s)| s.load(st, &eval.frame))
        .collect();
    for (st, l) in v.stations.iter().zip(&loads) {
        check_station(st, l)?;
    }
    let pose = pose_of(&x);
    Ok(Equilibrium {
        hull_cg_height_m: pose.to_world(&v.hull.cg_m).z,
        pose,
        cg_world_m: eval.cg,
        weight_n: eval.weight_n,
        sprung_weight_n: G * v.hull.mass_kg,
        residual: Residual::from_vector(&eval.residual),
        stations: loads,
        iterations,
    })
}

/// The checks that make an equilibrium physical, per station.
pub(crate) fn check_station(st: &Station, l: &StationLoad) -> Result<(), StaticsError> {
    if l.load_n <= 0.0 {
        return Err(StaticsError::WheelOffGround {
            station: st.label(),
            key: st.key.clone(),
            load_n: l.load_n,
        });
    }
    let stop = |stop, stop_rad: f64| StaticsError::ArmOnStop {
        station: st.label(),
        key: st.key.clone(),
        beta_deg: l.beta_rad.to_degrees(),
        stop,
        stop_deg: stop_rad.to_degrees(),
    };
    if l.beta_rad < st.arm.bump_stop_rad {
        return Err(stop("bump", st.arm.bump_stop_rad));
    }
    if l.beta_rad > st.arm.rebound_stop_rad {
        return Err(stop("rebound", st.arm.rebound_stop_rad));
    }
    if let (Some(strut), Some(travel)) = (st.spring.strut(), l.strut_travel_m)
        && strut.is_bottomed(travel)
    {
        return Err(StaticsError::StrutBottomed {
            station: st.label(),
            key: st.key.clone(),
            travel_m: travel,
            max_travel_m: strut.max_travel_m(),
        });
    }
    Ok(())
}

/// The level-hull clearance at which the wheel loads add up to the weight, by bisection over the
/// range where every wheel can touch the ground.
fn initial_clearance(v: &Vehicle) -> Result<f64, StaticsError> {
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for st in &v.stations {
        // Level hull: the wheel centre is at pivot height − b·sin β, and must be at the wheel radius.
        let base = st.wheel.radius_m - st.pivot_m.z;
        lo = lo.max(base - st.arm.length_m * 0.999);
        hi = hi.min(base + st.arm.length_m * 0.999);
    }
    if lo >= hi {
        let st = v
            .stations
            .iter()
            .max_by(|a, b| a.pivot_m.z.total_cmp(&b.pivot_m.z))
            .expect("stations");
        return Err(StaticsError::CannotReachGround {
            station: st.label(),
            key: st.key.clone(),
            detail: "no hull height lets every wheel touch level ground: pivot heights and arm lengths do not overlap".into(),
        });
    }
    // Past a strut's gas volume its force is infinite (the hull is too low): the bracket then
    // moves up, so it stays where every unit's law holds. A NaN would steer it blindly: an error.
    let force = |c: f64| -> Result<f64, StaticsError> {
        let f = force_residual(v, &HullPose::level(c))?;
        if f.is_nan() {
            return Err(StaticsError::NoEquilibrium(format!(
                "the wheel loads are not finite with the hull level at clearance {c:.4} m"
            )));
        }
        Ok(f)
    };
    // Inside the reach, the range where every arm lies between its stops (level hull: the wheel
    // centre at `pivot_z − b·sin β` stands at the wheel radius): the physical domain, when the
    // stops leave one in common. The springs must carry the weight inside it, or an arm rests on
    // a stop; the station named is the one that reaches that stop first.
    let at_stop =
        |st: &Station, beta: f64| st.wheel.radius_m - st.pivot_m.z + st.arm.length_m * beta.sin();
    let first_bump = v
        .stations
        .iter()
        .max_by(|a, b| at_stop(a, a.arm.bump_stop_rad).total_cmp(&at_stop(b, b.arm.bump_stop_rad)))
        .expect("stations");
    let first_rebound = v
        .stations
        .iter()
        .min_by(|a, b| {
            at_stop(a, a.arm.rebound_stop_rad).total_cmp(&at_stop(b, b.arm.rebound_stop_rad))
        })
        .expect("stations");
    let stop_lo = lo.max(at_stop(first_bump, first_bump.arm.bump_stop_rad));
    let stop_hi = hi.min(at_stop(first_rebound, first_rebound.arm.rebound_stop_rad));
    if stop_lo < stop_hi {
        let on_stop = |st: &Station, stop, f: f64| StaticsError::SpringsOnStops {
            station: st.label(),
            key: st.key.clone(),
            stop,
            carried_rel: 1.0 + f,
        };
        let f_lo = force(stop_lo)?;
        if f_lo < 0.0 {
            return Err(on_stop(first_bump, "bump", f_lo));
        }
        let f_hi = force(stop_hi)?;
        if f_hi > 0.0 {
            return Err(on_stop(first_rebound, "rebound", f_hi));
        }
        (lo, hi) = (stop_lo, stop_hi);
    }
    let (f_lo, f_hi) = (force(lo)?, force(hi)?);
    if f_lo < 0.0 {
        return Err(StaticsError::NoEquilibrium(format!(
            "the springs cannot carry the weight: even with the hull as low as every arm allows, the wheels carry only {:.1} % of it",
            100.0 * (1.0 + f_lo)
        )));
    }
    if f_hi > 0.0 {
        return Err(StaticsError::NoEquilibrium(format!(
            "the springs lift the vehicle clear: with the hull as high as every arm allows, the wheels still push {:.1} % of the weight",
            100.0 * (1.0 + f_hi)
        )));
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if force(mid)? > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-12 {
            break;
        }
    }
    Ok(0.5 * (lo + hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Fixed(Vector3<f64>);

    impl PoseResidual for Fixed {
        fn residual(&self) -> Vector3<f64> {
            self.0
        }
    }

    #[test]
    fn a_nan_residual_never_counts_as_converged() {
        // `NaN > tolerance` is false: the old loop test took a NaN residual for a solution.
        for r in [
            Vector3::new(f64::NAN, 0.0, 0.0),
            Vector3::new(0.0, f64::NAN, 0.0),
            Vector3::new(0.0, 0.0, f64::INFINITY),
        ] {
            let out = newton(Vector3::new(0.5, 0.0, 0.0), 1e-13, "singular", |_| {
                Ok(Fixed(r))
            });
            assert!(out.is_err(), "residual {r:?} was accepted");
        }
        // A zero residual is converged at once, with no iteration.
        let out = newton(Vector3::new(0.5, 0.0, 0.0), 1e-13, "singular", |_| {
            Ok(Fixed(Vector3::zeros()))
        });
        assert_eq!(out.map(|(_, _, it)| it).ok(), Some(0));
    }
}
