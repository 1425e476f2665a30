//! The segmented double-pin track: one loop per side of shoes and end connectors on revolute impulse
//! joints, wrapped around the road wheels, the sprocket, the idler on its tensioner and the return
//! rollers. See `docs/track.md`.
//!
//! Parts, each its own module: [`shoe`] (shoe body and end connector, pins, bushings), [`sprocket`]
//! (teeth that take the connectors; brake and drive), [`idler`] (the tensioner slide and spring),
//! [`roller`] (return rollers), [`layout`] (the loop wrapped shoe by shoe at the start pose),
//! [`sensors`] (pin tension from each body's Newton–Euler balance, ground forces, gaps), [`pad`]
//! (the instrumented pad) and [`start`] (the vehicle the start pose is solved for).

pub(crate) mod idler;
pub(crate) mod layout;
pub(crate) mod pad;
pub(crate) mod report;
pub(crate) mod roller;
pub(crate) mod sensors;
pub(crate) mod shoe;
pub(crate) mod side;
pub(crate) mod sprocket;
pub(crate) mod start;
pub(crate) mod tread_friction;

use nalgebra::Vector3;
use rapier3d_f64::math::{Pose, Vector};
use rapier3d_f64::prelude::*;
use tracksim_scene::{Side, Station, Track, Vehicle};

pub use pad::{PadReading, TrackRun, WheelOnShoe};
pub use report::TrackReport;
pub use sensors::TrackSideReport;

use side::TrackSide;

use crate::SettlingAids;
use crate::bodies::{BodyKind, BodyRec, BodyShape, side_letter};
use crate::error::SimError;

/// What both sides' loops are built from.
pub(crate) struct TrackStart<'a> {
    /// The hull body and its world pose at the start.
    pub(crate) hull: RigidBodyHandle,
    pub(crate) hull_pose: Pose,
    /// The track, with the settle settings of the run.
    pub(crate) track: &'a Track,
    /// The vehicle and its start arm angles (scene order).
    pub(crate) vehicle: &'a Vehicle,
    pub(crate) betas: &'a [f64],
    pub(crate) aids: &'a SettlingAids,
    /// The ground collider.
    pub(crate) ground: ColliderHandle,
}

/// Build both sides' loops (left, then right) at the start pose, and their bodies' records.
pub(crate) fn build(
    world: &mut PhysicsWorld,
    at: &TrackStart<'_>,
) -> Result<(Vec<TrackSide>, Vec<BodyRec>), SimError> {
    let mut records = Vec::new();
    let mut layouts = layout::LayoutCache::default();
    let mut sides = Vec::with_capacity(2);
    for side in [Side::Left, Side::Right] {
        let (sts, bs) = layout::side_stations(at.vehicle, at.betas, side);
        let y = match side {
            Side::Left => at.track.centre_y_m,
            Side::Right => -at.track.centre_y_m,
        };
        check_guides(at.track, &sts, y)?;
        let lay = layout::wrap_side(&mut layouts, at.track, &sts, &bs, side.name())?;
        let part = SidePart { at, side, y };
        sides.push(part.build(world, &lay, &mut records)?);
    }
    Ok((sides, records))
}

/// Every road wheel's twin discs must straddle the track's centre guide.
fn check_guides(track: &Track, stations: &[Station], y: f64) -> Result<(), SimError> {
    for st in stations {
        let off = (st.wheel_y_m - y).abs();
        let room = 0.5 * (st.wheel.twin_gap_m - track.guide_width_m);
        if off >= room {
            return Err(SimError::Scene(format!(
                "station {} ({}): the road wheel (y = {} m) does not straddle the track's guide (track centre y = {y} m): its discs would stand on the guide",
                st.label(),
                st.key,
                st.wheel_y_m
            )));
        }
    }
    Ok(())
}

/// One side being built.
struct SidePart<'a, 'b> {
    at: &'b TrackStart<'a>,
    side: Side,
    /// The loop's centre plane, hull y, m.
    y: f64,
}

impl SidePart<'_, '_> {
    /// Add the sprocket, idler, rollers, shoes, connectors and pins at the wrapped layout.
    fn build(
        &self,
        world: &mut PhysicsWorld,
        lay: &layout::Layout,
        records: &mut Vec<BodyRec>,
    ) -> Result<TrackSide, SimError> {
        let (t, letter, y) = (self.at.track, side_letter(self.side), self.y);
        let sprocket = self.add_sprocket(world, lay)?;
        records.push(wheel_record(
            format!("sprocket_{letter}"),
            BodyKind::Sprocket,
            sprocket.body,
            t.sprocket.pitch_radius_m,
            2.0 * t.connector_y_m,
        ));
        let idler = idler::add_idler(
            world,
            self.at.hull,
            &self.at.hull_pose,
            t,
            y,
            lay.extension_m,
        );
        records.push(wheel_record(
            format!("idler_{letter}"),
            BodyKind::Idler,
            idler.body,
            t.idler.radius_m,
            t.idler.width_m,
        ));
        for (i, r) in t.return_rollers.iter().enumerate() {
            let part = roller::add_roller(world, self.at.hull, &self.at.hull_pose, r, y);
            records.push(wheel_record(
                format!("roller_{letter}{}", i + 1),
                BodyKind::Roller,
                part.body,
                r.radius_m,
                r.width_m,
            ));
        }
        let (links, chain) = self.add_chain(world, lay, records);
        let pins = add_pins(world, t, &chain);
        let mut track = t.clone();
        track.centre_y_m = y;
        Ok(TrackSide {
            side: self.side,
            ground: self.at.ground,
            track,
            links,
            pins,
            sprocket,
            idler,
            prev_vel: vec![(Vector::ZERO, Vector::ZERO); chain.len()],
            bushing_torque: vec![0.0; chain.len()],
            chain,
        })
    }

    /// The sprocket, its teeth phased on a connector seated on it (both pins on the pitch circle).
    fn add_sprocket(
        &self,
        world: &mut PhysicsWorld,
        lay: &layout::Layout,
    ) -> Result<sprocket::SprocketPart, SimError> {
        let t = self.at.track;
        let sp = &t.sprocket;
        let mut seat = None;
        for k in 0..t.shoes_per_side as usize {
            let (a, b) = (lay.points[2 * k + 1], lay.points[2 * k + 2]);
            let on = |p: [f64; 2]| {
                ((p[0] - sp.x_m).hypot(p[1] - sp.z_m) - sp.pitch_radius_m).abs() < 1e-6
            };
            if on(a) && on(b) {
                let c = [0.5 * (a[0] + b[0]) - sp.x_m, 0.5 * (a[1] + b[1]) - sp.z_m];
                seat = Some(c[1].atan2(c[0]));
                break;
            }
        }
        let seat = seat.ok_or_else(|| {
            SimError::Scene(format!(
                "the {} track does not wrap the sprocket (no connector seats on it)",
                self.side.name()
            ))
        })?;
        let hull_pose = &self.at.hull_pose;
        let anchor = Vector::new(sp.x_m, self.y, sp.z_m);
        let pose = Pose::from_parts(hull_pose.transform_point(anchor), hull_pose.rotation);
        Ok(sprocket::add_sprocket(
            world,
            self.at.hull,
            t,
            anchor,
            pose,
            seat,
        ))
    }

    /// Shoes and connectors at the layout's places, with the settling aid's damping.
    fn add_chain(
        &self,
        world: &mut PhysicsWorld,
        lay: &layout::Layout,
        records: &mut Vec<BodyRec>,
    ) -> (Vec<shoe::Link>, Vec<RigidBodyHandle>) {
        let (t, letter) = (self.at.track, side_letter(self.side));
        let aids = self.at.aids;
        let damping = if aids.enabled {
            (
                aids.track_linear_damping_per_s,
                aids.track_angular_damping_per_s,
            )
        } else {
            (0.0, 0.0)
        };
        let to_world = |(c, angle): ([f64; 2], f64)| -> Pose {
            let local =
                Pose::from_parts(Vector::new(c[0], self.y, c[1]), shoe::plane_rotation(angle));
            self.at.hull_pose * local
        };
        let n = t.shoes_per_side as usize;
        let mut links = Vec::with_capacity(n);
        let mut chain = Vec::with_capacity(2 * n);
        for k in 0..n {
            let (shoe_h, ground_face, shoe_cols) =
                shoe::add_shoe(world, t, to_world(lay.body(2 * k)), damping);
            let (conn_h, conn_cols) =
                shoe::add_connector(world, t, to_world(lay.body(2 * k + 1)), damping);
            records.push(BodyRec {
                name: format!("shoe_{letter}{}", k + 1),
                kind: BodyKind::Shoe,
                handle: shoe_h,
                shape: BodyShape::Box {
                    centre_m: Vector3::new(0.0, 0.0, -0.5 * t.rubber_pad_thickness_m),
                    size_m: Vector3::new(t.pad_length_m, t.width_m, t.thickness_m()),
                },
            });
            records.push(BodyRec {
                name: format!("connector_{letter}{}", k + 1),
                kind: BodyKind::Connector,
                handle: conn_h,
                shape: BodyShape::Rod {
                    from_m: Vector3::new(0.0, -t.connector_y_m, 0.0),
                    to_m: Vector3::new(0.0, t.connector_y_m, 0.0),
                    radius_m: t.connector_radius_m,
                },
            });
            chain.push(shoe_h);
            chain.push(conn_h);
            links.push(shoe::Link {
                shoe: shoe_h,
                ground_face,
                shoe_colliders: shoe_cols,
                connector_colliders: conn_cols,
            });
        }
        (links, chain)
    }
}

/// The pins along the loop: body `j`'s front pin on body `j+1`'s rear pin, the last closing on the
/// first.
fn add_pins(world: &mut PhysicsWorld, t: &Track, chain: &[RigidBodyHandle]) -> Vec<shoe::Pin> {
    let (hs, hc) = (0.5 * t.shoe_pin_spacing_m, 0.5 * t.connector_pin_spacing_m);
    let nb = chain.len();
    (0..nb)
        .map(|j| {
            let (b1, b2) = (chain[j], chain[(j + 1) % nb]);
            let (a1, a2) = if j % 2 == 0 { (hs, hc) } else { (hc, hs) };
            shoe::add_pin(
                world,
                b1,
                Vector::new(a1, 0.0, 0.0),
                b2,
                Vector::new(-a2, 0.0, 0.0),
            )
        })
        .collect()
}

/// A wheel-shaped body's record.
fn wheel_record(
    name: String,
    kind: BodyKind,
    handle: RigidBodyHandle,
    radius_m: f64,
    width_m: f64,
) -> BodyRec {
    BodyRec {
        name,
        kind,
        handle,
        shape: BodyShape::Wheel { radius_m, width_m },
    }
}
