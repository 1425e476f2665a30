//! The vehicle the start pose is solved for when it runs on its track: the road wheels stand on
//! the track's thickness and the hull carries the track's hull-borne weight (no tension effects).

use nalgebra::Vector3;
use tracksim_scene::{Side, Track, Vehicle};
use tracksim_statics::HullPose;

use super::layout;
use crate::error::SimError;

/// `vehicle` with each road wheel's radius grown by the track's thickness (it stands on a shoe),
/// and the hull carrying the sprockets, idlers and rollers of both sides plus the given off-ground
/// track masses `(kg, hull position)`.
pub(crate) fn augmented_vehicle(v: &Vehicle, t: &Track, extra: &[(f64, Vector3<f64>)]) -> Vehicle {
    let mut out = v.clone();
    for st in &mut out.stations {
        st.wheel.radius_m += t.thickness_m();
    }
    let mut masses: Vec<(f64, Vector3<f64>)> = extra.to_vec();
    for y in [t.centre_y_m, -t.centre_y_m] {
        masses.push((
            t.sprocket.mass_kg,
            Vector3::new(t.sprocket.x_m, y, t.sprocket.z_m),
        ));
        masses.push((t.idler.mass_kg, Vector3::new(t.idler.x_m, y, t.idler.z_m)));
        for r in &t.return_rollers {
            masses.push((r.mass_kg, Vector3::new(r.x_m, y, r.z_m)));
        }
    }
    let h = &mut out.hull;
    let mut m = h.mass_kg;
    let mut moment = h.cg_m * h.mass_kg;
    for (mi, p) in masses {
        m += mi;
        moment += p * mi;
    }
    h.cg_m = moment / m;
    h.mass_kg = m;
    out
}

/// Shoes and connectors of both loops, wrapped at `pose`/`betas`, that do not lie on the ground:
/// their masses and hull positions (their weight reaches the hull through the idler, sprocket and
/// rollers, in this estimate of the start pose).
pub(crate) fn offground_masses(
    t: &Track,
    v: &Vehicle,
    pose: &HullPose,
    betas: &[f64],
) -> Result<Vec<(f64, Vector3<f64>)>, SimError> {
    let mut out = Vec::new();
    let mut layouts = layout::LayoutCache::default();
    for (side, y) in [(Side::Left, t.centre_y_m), (Side::Right, -t.centre_y_m)] {
        let (sts, bs) = layout::side_stations(v, betas, side);
        let lay = layout::wrap_side(&mut layouts, t, &sts, &bs, side.name())?;
        for j in 0..2 * t.shoes_per_side as usize {
            let (c, _) = lay.body(j);
            let p = Vector3::new(c[0], y, c[1]);
            let zw = pose.to_world(&p).z;
            if zw > t.outer_depth_m() + 0.005 {
                let m = if j % 2 == 0 {
                    t.shoe_mass_kg
                } else {
                    t.connector_mass_kg
                };
                out.push((m, p));
            }
        }
    }
    Ok(out)
}
