//! The loop wrapped at the start pose: the belt around the side's circles (hull x, z), closed by
//! the tensioner, and the pins placed shoe by shoe at the true chord lengths (shoe pins, connector
//! pins in turn), so that every pin starts exactly together.

use tracksim_scene::wrap;
use tracksim_scene::{Side, Station, Track, Vehicle};

use crate::SimError;

/// One side's loop at the start.
#[derive(Clone)]
pub(crate) struct Layout {
    /// `2·shoes + 1` pin points in hull (x, z); body `j` (shoe `j/2` for even `j`, connector for
    /// odd) runs from pin point `j` to `j + 1`; the last point closes on the first.
    pub(crate) points: Vec<[f64; 2]>,
    /// Tensioner extension that closes the loop, m.
    pub(crate) extension_m: f64,
}

impl Layout {
    /// Centre (hull x, z) and in-plane direction angle `atan2(t_z, t_x)` of body `j`.
    pub(crate) fn body(&self, j: usize) -> ([f64; 2], f64) {
        let (a, b) = (self.points[j], self.points[j + 1]);
        (
            [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])],
            (b[1] - a[1]).atan2(b[0] - a[0]),
        )
    }
}

/// Layouts already wrapped, by the circles they wrap at the nominal tensioner position (which,
/// with the track, fix the closure): the two sides of a symmetric vehicle wrap the same circles, and
/// the right side takes the left's layout instead of a second closure (half of a tracked world's
/// build time).
#[derive(Default)]
pub(crate) struct LayoutCache(Vec<(Vec<wrap::Circle>, Layout)>);

/// Wrap one side, or take the layout of a side already wrapped round the same circles. `stations`
/// are that side's, from the front, with their start arm angles.
pub(crate) fn wrap_side(
    cache: &mut LayoutCache,
    track: &Track,
    stations: &[Station],
    betas: &[f64],
    side: &str,
) -> Result<Layout, SimError> {
    let key = wrap::circles(track, stations, betas, 0.0);
    if let Some((_, lay)) = cache.0.iter().find(|(k, _)| *k == key) {
        return Ok(lay.clone());
    }
    let lay = wrap_uncached(track, stations, betas, side)?;
    cache.0.push((key, lay.clone()));
    Ok(lay)
}

fn wrap_uncached(
    track: &Track,
    stations: &[Station],
    betas: &[f64],
    side: &str,
) -> Result<Layout, SimError> {
    let half = 0.5 * track.tensioner.travel_m;
    let res = wrap::close_loop(
        |x| wrap::circles(track, stations, betas, x),
        track.shoes_per_side,
        track.shoe_pin_spacing_m,
        track.connector_pin_spacing_m,
        -half,
        half,
        wrap::Sag::of(track).as_ref(),
    )
    .map_err(|e| SimError::Scene(format!("the {side} track cannot be wrapped: {e}")))?;
    let closure = res.map_err(|e| {
        SimError::Scene(format!(
            "the {side} track at the start pose: {}",
            wrap::closure_message(track, &e)
        ))
    })?;
    let points: Vec<[f64; 2]> = closure
        .belt
        .place(
            &[track.shoe_pin_spacing_m, track.connector_pin_spacing_m],
            2 * track.shoes_per_side as usize,
        )
        .into_iter()
        .map(|(_, p)| p)
        .collect();
    Ok(Layout {
        points,
        extension_m: closure.extension_m,
    })
}

/// The stations of `side`, from the front, with their arm angles (`betas` in the scene's order).
pub(crate) fn side_stations(v: &Vehicle, betas: &[f64], side: Side) -> (Vec<Station>, Vec<f64>) {
    v.stations
        .iter()
        .zip(betas)
        .filter(|(st, _)| st.side == side)
        .map(|(st, b)| (st.clone(), *b))
        .unzip()
}
