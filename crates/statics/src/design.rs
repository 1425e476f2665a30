use nalgebra::{DMatrix, DVector};
use tracksim_scene::{Side, Vehicle};
use tracksim_suspension::STANDARD_GRAVITY_MPS2 as G;

use crate::equilibrium::{check_station, solve, station_load};
use crate::pose::HullPose;
use crate::{Equilibrium, StaticsError};

/// What the design should achieve besides a level hull at the clearance.
#[derive(Clone, Debug, PartialEq)]
pub enum DesignTarget {
    /// The smallest change of the free angles from the scene's (least squares, in radians).
    Automatic,
    /// These wheel loads, N: one per station of one side (both sides get them) or one per station
    /// of the vehicle (left from the front, then right). Loads that do not balance the vehicle are
    /// corrected by the smallest change (least squares) that does; the correction is reported.
    Loads(Vec<f64>),
}

/// A designed vehicle.
#[derive(Clone, Debug)]
pub struct DesignResult {
    /// The vehicle with its new free angles.
    pub vehicle: Vehicle,
    /// Target clearance, m.
    pub clearance_m: f64,
    /// Per station (vehicle order): free angle before and after, rad.
    pub free_angles_rad: Vec<(f64, f64)>,
    /// Per station: the loads aimed at after balancing, N.
    pub design_loads_n: Vec<f64>,
    /// Per station: the change made to the requested loads so that they balance, N (zero for
    /// automatic design).
    pub load_correction_n: Vec<f64>,
    /// For target loads: the hull's centre of gravity x at which they would balance unchanged, m.
    pub implied_hull_cg_x_m: Option<f64>,
    /// The equilibrium of the designed vehicle, solved afresh as a check.
    pub equilibrium: Equilibrium,
}

/// The paper's design iteration, in closed form: on a level hull at `clearance_m` every arm angle is
/// fixed by the ground, every load is linear in its free angle (`Q = a + s·β₀` with
/// `s = k_t/(b·cos β)`), and the three equilibrium equations (force, roll and pitch moment) are linear
/// in the loads. Target loads are balanced by a least-squares correction, then inverted; automatic
/// design takes the minimum-norm change of the free angles. The result is solved again with
/// [`solve`] as a check.
pub fn design(
    vehicle: &Vehicle,
    clearance_m: f64,
    target: &DesignTarget,
) -> Result<DesignResult, StaticsError> {
    let n = vehicle.stations.len();
    let pose = HullPose::level(clearance_m);
    // At the level pose: arm angles, contacts, loads as a + s·β₀.
    let mut a = DVector::zeros(n);
    let mut s = DVector::zeros(n);
    let mut xs = DVector::zeros(n);
    let mut ys = DVector::zeros(n);
    let mut betas = Vec::with_capacity(n);
    for (i, st) in vehicle.stations.iter().enumerate() {
        let load = station_load(st, &pose)?;
        let beta = load.beta_rad;
        if beta < st.arm.bump_stop_rad || beta > st.arm.rebound_stop_rad {
            return Err(StaticsError::Design(format!(
                "at a clearance of {clearance_m} m the arm of station {} ({}) would stand at β = {:.2}°, outside its stops [{:.1}°, {:.1}°]",
                st.label(),
                st.key,
                beta.to_degrees(),
                st.arm.bump_stop_rad.to_degrees(),
                st.arm.rebound_stop_rad.to_degrees()
            )));
        }
        let k = st.spring.bar().rate_nm_per_rad();
        let lever = st.arm.length_m * beta.cos();
        s[i] = k / lever;
        // load = unsprung + (T_bar + T_gas)/lever, with T_bar = k·(β₀ − β): a = load − s·β₀.
        a[i] = load.load_n - s[i] * st.spring.bar().free_angle_rad;
        xs[i] = load.contact_m.x;
        ys[i] = load.contact_m.y;
        betas.push(beta);
    }
    // Weight and its moments about the world origin at this pose.
    let mut w = G * vehicle.hull.mass_kg;
    let hull_cg = pose.to_world(&vehicle.hull.cg_m);
    let (mut wx, mut wy) = (w * hull_cg.x, w * hull_cg.y);
    let mut unsprung_wx = 0.0;
    for (st, &beta) in vehicle.stations.iter().zip(&betas) {
        for (mass, p) in [
            (st.arm.mass_kg, st.arm_cg_m(beta)),
            (st.wheel.mass_kg, st.wheel_centre_m(beta)),
        ] {
            let p = pose.to_world(&p);
            w += G * mass;
            wx += G * mass * p.x;
            wy += G * mass * p.y;
            unsprung_wx += G * mass * p.x;
        }
    }
    // Equilibrium in the loads: E·Q = e.
    let mut e_mat = DMatrix::zeros(3, n);
    for i in 0..n {
        e_mat[(0, i)] = 1.0;
        e_mat[(1, i)] = ys[i];
        e_mat[(2, i)] = xs[i];
    }
    let e_rhs = DVector::from_vec(vec![w, wy, wx]);
    let solve_min_norm = |m: &DMatrix<f64>,
                          r: &DVector<f64>|
     -> Result<DVector<f64>, StaticsError> {
        let mmt = m * m.transpose();
        let y = mmt.lu().solve(r).ok_or_else(|| {
            StaticsError::Design("the equilibrium equations are singular: the wheels must span both sides and a length".into())
        })?;
        Ok(m.transpose() * y)
    };

    let old: Vec<f64> = vehicle
        .stations
        .iter()
        .map(|st| st.spring.bar().free_angle_rad)
        .collect();
    let (loads, correction, implied_cg) = match target {
        DesignTarget::Automatic => {
            let b0 = DVector::from_vec(old.clone());
            let m = &e_mat * DMatrix::from_diagonal(&s);
            let r = &e_rhs - &e_mat * (&a + s.component_mul(&b0));
            let db0 = solve_min_norm(&m, &r)?;
            let loads = &a + s.component_mul(&(b0 + db0));
            (loads, DVector::zeros(n), None)
        }
        DesignTarget::Loads(q) => {
            let Some(q) = vehicle.per_station(q) else {
                let per_side = vehicle.side(Side::Left).count();
                return Err(StaticsError::Design(format!(
                    "{} target loads given; the vehicle has {per_side} stations per side ({n} in all): give one per station of a side, or one per station",
                    q.len()
                )));
            };
            if let Some((i, v)) = q
                .iter()
                .enumerate()
                .find(|(_, v)| !(v.is_finite() && **v > 0.0))
            {
                return Err(StaticsError::Design(format!(
                    "target load {} is {v}: loads must be positive",
                    i + 1
                )));
            }
            let qt = DVector::from_vec(q);
            let correction = solve_min_norm(&e_mat, &(&e_rhs - &e_mat * &qt))?;
            // Level hull over the world origin: the hull-frame x is the world x.
            let implied = (qt.dot(&xs) - unsprung_wx) / (G * vehicle.hull.mass_kg);
            (&qt + &correction, correction, Some(implied))
        }
    };
    let mut designed = vehicle.clone();
    let mut free_angles = Vec::with_capacity(n);
    for (i, st) in designed.stations.iter_mut().enumerate() {
        let b0 = (loads[i] - a[i]) / s[i];
        free_angles.push((old[i], b0));
        st.spring.bar_mut().free_angle_rad = b0;
    }
    for st in &designed.stations {
        check_station(st, &station_load(st, &pose)?)?;
    }
    let equilibrium = solve(&designed)?;
    Ok(DesignResult {
        vehicle: designed,
        clearance_m,
        free_angles_rad: free_angles,
        design_loads_n: loads.iter().copied().collect(),
        load_correction_n: correction.iter().copied().collect(),
        implied_hull_cg_x_m: implied_cg,
        equilibrium,
    })
}
