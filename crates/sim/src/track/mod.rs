//! The segmented double-pin track: one loop per side of shoes and end connectors on revolute impulse
//! joints, wrapped around the road wheels, the sprocket, the idler on its tensioner and the return
//! rollers. See `docs/track.md`.
//!
//! Parts, each its own module: [`shoe`] (shoe body and end connector, pins, bushings), [`sprocket`]
//! (teeth that take the connectors; brake and drive), [`idler`] (the tensioner slide and spring),
//! [`roller`] (return rollers), [`layout`] (the loop wrapped shoe by shoe at the start pose) and
//! [`sensors`] (pin tension from each body's Newton–Euler balance, ground forces, gaps).

pub(crate) mod idler;
pub(crate) mod layout;
pub(crate) mod pad;
pub(crate) mod roller;
pub(crate) mod sensors;
pub(crate) mod shoe;
pub(crate) mod sprocket;

use rapier3d_f64::prelude::*;
use tracksim_scene::{Side, Track};

pub use pad::{
    PadFootprint, PadGroundSource, PadReading, PlatformDown, RigidGround, SoilGround, TrackRun,
    WheelOnShoe,
};
pub use sensors::{TrackReport, TrackSideReport};

/// Collision groups of the track model (the no-track wheels and the ground use groups 3 and 4).
pub(crate) const GROUP_TREAD: Group = Group::GROUP_5;
pub(crate) const GROUP_PAD_IN: Group = Group::GROUP_6;
pub(crate) const GROUP_PAD_OUT: Group = Group::GROUP_7;
pub(crate) const GROUP_GUIDE: Group = Group::GROUP_8;
pub(crate) const GROUP_FLANK: Group = Group::GROUP_9;
pub(crate) const GROUP_CONNECTOR: Group = Group::GROUP_10;
pub(crate) const GROUP_TOOTH: Group = Group::GROUP_11;

pub(crate) fn groups(member: Group, filter: Group) -> InteractionGroups {
    InteractionGroups::new(member, filter, InteractionTestMode::And)
}

/// A massless collider on `body` (the track bodies carry explicit mass properties) at `offset` in
/// the body frame, its friction combined by `Min`.
pub(crate) fn attach_collider(
    world: &mut PhysicsWorld,
    body: RigidBodyHandle,
    shape: SharedShape,
    offset: Vector,
    friction: f64,
    collision_groups: InteractionGroups,
) -> ColliderHandle {
    let c = ColliderBuilder::new(shape)
        .translation(offset)
        .density(0.0)
        .friction(friction)
        .friction_combine_rule(CoefficientCombineRule::Min)
        .collision_groups(collision_groups);
    world
        .colliders
        .insert_with_parent(c, body, &mut world.bodies)
}

/// Wheel path contact: a ball per disc of a twin wheel (exact on the flat pad: the normal passes
/// through the axle, so no false rolling torque), plus a cylinder per disc whose flanks take the
/// centre guide. Returns (tread colliders, flank colliders).
pub(crate) fn twin_wheel_colliders(
    world: &mut PhysicsWorld,
    body: RigidBodyHandle,
    radius_m: f64,
    width_m: f64,
    gap_m: f64,
) -> (Vec<ColliderHandle>, Vec<ColliderHandle>) {
    let disc = 0.5 * (width_m - gap_m);
    let y = 0.5 * gap_m + 0.5 * disc;
    let mut treads = Vec::new();
    let mut flanks = Vec::new();
    for s in [-1.0, 1.0] {
        let at = Vector::new(0.0, s * y, 0.0);
        let tread = groups(GROUP_TREAD, GROUP_PAD_IN);
        treads.push(attach_collider(
            world,
            body,
            SharedShape::ball(radius_m),
            at,
            0.0,
            tread,
        ));
        let flank = groups(GROUP_FLANK, GROUP_GUIDE);
        let disc_shape = SharedShape::cylinder(0.5 * disc, radius_m);
        flanks.push(attach_collider(world, body, disc_shape, at, 0.0, flank));
    }
    (treads, flanks)
}

/// One side's loop and its hull-mounted parts.
pub(crate) struct TrackSide {
    pub(crate) side: Side,
    /// The ground collider.
    pub(crate) ground: ColliderHandle,
    pub(crate) track: Track,
    pub(crate) links: Vec<shoe::Link>,
    pub(crate) pins: Vec<shoe::Pin>,
    pub(crate) sprocket: sprocket::SprocketPart,
    pub(crate) idler: idler::IdlerPart,
    /// Loop bodies in order (shoe 0, connector 0, shoe 1, …) with their velocities before the
    /// last step, for the momentum balance.
    pub(crate) chain: Vec<RigidBodyHandle>,
    pub(crate) prev_vel: Vec<(Vector, Vector)>,
    /// Bushing torque applied on each chain body about the hull y axis in the last step, N·m.
    pub(crate) bushing_torque: Vec<f64>,
}

impl TrackSide {
    /// Explicit forces: tensioner spring (and its settling damper), pin bushings. Forces persist
    /// in rapier, so each part resets its own first.
    pub(crate) fn apply_forces(
        &mut self,
        world: &mut PhysicsWorld,
        hull: RigidBodyHandle,
        aids: bool,
    ) {
        for (k, h) in self.chain.iter().enumerate() {
            let b = &world.bodies[*h];
            self.prev_vel[k] = (b.linvel(), b.angvel());
        }
        self.idler.apply(world, hull, &self.track, aids);
        shoe::apply_bushings(self, world);
    }

    /// The mass whose weight chain body `j` carries (shoe 0, connector 0, shoe 1, …), kg: the
    /// real one, whatever inertial mass the connector has while settling.
    pub(crate) fn weight_mass_kg(&self, j: usize) -> f64 {
        if j.is_multiple_of(2) {
            self.track.shoe_mass_kg
        } else {
            shoe::connector_mass_kg(&self.track)
        }
    }

    /// Give every connector back its real inertial mass and drop its lift (once: the side's track
    /// settings then say the real mass).
    pub(crate) fn restore_connector_mass(&mut self, world: &mut PhysicsWorld) {
        if self
            .track
            .settle
            .connector_inertial_mass_kg
            .take()
            .is_none()
        {
            return;
        }
        for h in self.chain.iter().skip(1).step_by(2) {
            let b = &mut world.bodies[*h];
            b.set_additional_mass_properties(
                shoe::connector_mass_properties(&self.track, None),
                true,
            );
            b.reset_forces(false);
        }
    }
}

/// A body to record: name, kind, handle, display shape.
pub(crate) struct NamedBody {
    pub(crate) name: String,
    pub(crate) kind: crate::BodyKind,
    pub(crate) handle: RigidBodyHandle,
    pub(crate) shape: crate::BodyShape,
}

/// Build one side's loop at the start pose: wrap it, then add the sprocket, idler, rollers, shoes,
/// connectors and pins. `stations` and `betas` are that side's, from the front.
#[allow(clippy::too_many_arguments)]
pub(crate) fn build_side(
    world: &mut PhysicsWorld,
    hull: RigidBodyHandle,
    hull_pose: &rapier3d_f64::math::Pose,
    track: &Track,
    side: Side,
    stations: &[tracksim_scene::Station],
    betas: &[f64],
    aids: &crate::SettlingAids,
    ground: ColliderHandle,
    names: &mut Vec<NamedBody>,
    layouts: &mut layout::LayoutCache,
) -> Result<TrackSide, crate::SimError> {
    use crate::{BodyKind, BodyShape};
    use nalgebra::Vector3;
    use rapier3d_f64::math::Pose;

    let letter = match side {
        Side::Left => 'L',
        Side::Right => 'R',
    };
    let y = match side {
        Side::Left => track.centre_y_m,
        Side::Right => -track.centre_y_m,
    };
    for st in stations {
        let off = (st.wheel_y_m - y).abs();
        let room = 0.5 * (st.wheel.twin_gap_m - track.guide_width_m);
        if off >= room {
            return Err(crate::SimError::Scene(format!(
                "station {} ({}): the road wheel (y = {} m) does not straddle the track's guide (track centre y = {y} m): its discs would stand on the guide",
                st.label(),
                st.key,
                st.wheel_y_m
            )));
        }
    }
    let layout = layout::wrap_side(layouts, track, stations, betas, side.name())?;
    let to_world = |c: [f64; 2], angle: f64| -> Pose {
        let local = Pose::from_parts(Vector::new(c[0], y, c[1]), shoe::plane_rotation(angle));
        *hull_pose * local
    };

    // Sprocket: find a connector seated on it (both pins on the pitch circle) for the teeth.
    let sp = &track.sprocket;
    let n = track.shoes_per_side as usize;
    let mut seat = None;
    for k in 0..n {
        let (a, b) = (layout.points[2 * k + 1], layout.points[2 * k + 2]);
        let on =
            |p: [f64; 2]| ((p[0] - sp.x_m).hypot(p[1] - sp.z_m) - sp.pitch_radius_m).abs() < 1e-6;
        if on(a) && on(b) {
            let c = [0.5 * (a[0] + b[0]) - sp.x_m, 0.5 * (a[1] + b[1]) - sp.z_m];
            seat = Some(c[1].atan2(c[0]));
            break;
        }
    }
    let seat = seat.ok_or_else(|| {
        crate::SimError::Scene(format!(
            "the {} track does not wrap the sprocket (no connector seats on it)",
            side.name()
        ))
    })?;
    let sp_anchor = Vector::new(sp.x_m, y, sp.z_m);
    let sp_pose = Pose::from_parts(hull_pose.transform_point(sp_anchor), hull_pose.rotation);
    let sprocket = sprocket::add_sprocket(world, hull, track, sp_anchor, sp_pose, seat);
    names.push(NamedBody {
        name: format!("sprocket_{letter}"),
        kind: BodyKind::Sprocket,
        handle: sprocket.body,
        shape: BodyShape::Wheel {
            radius_m: sp.pitch_radius_m,
            width_m: 2.0 * track.connector_y_m,
        },
    });

    let idler = idler::add_idler(world, hull, hull_pose, track, y, layout.extension_m);
    names.push(NamedBody {
        name: format!("idler_{letter}"),
        kind: BodyKind::Idler,
        handle: idler.body,
        shape: BodyShape::Wheel {
            radius_m: track.idler.radius_m,
            width_m: track.idler.width_m,
        },
    });
    for (i, r) in track.return_rollers.iter().enumerate() {
        let part = roller::add_roller(world, hull, hull_pose, r, y);
        names.push(NamedBody {
            name: format!("roller_{letter}{}", i + 1),
            kind: BodyKind::Roller,
            handle: part.body,
            shape: BodyShape::Wheel {
                radius_m: r.radius_m,
                width_m: r.width_m,
            },
        });
    }

    let (lin_d, ang_d) = if aids.enabled {
        (
            aids.track_linear_damping_per_s,
            aids.track_angular_damping_per_s,
        )
    } else {
        (0.0, 0.0)
    };
    let mut links = Vec::with_capacity(n);
    let mut chain = Vec::with_capacity(2 * n);
    for k in 0..n {
        let (c, a) = layout.body(2 * k);
        let (shoe_h, ground_face, shoe_cols) =
            shoe::add_shoe(world, track, to_world(c, a), lin_d, ang_d);
        let (c, a) = layout.body(2 * k + 1);
        let (conn_h, conn_cols) = shoe::add_connector(world, track, to_world(c, a), lin_d, ang_d);
        names.push(NamedBody {
            name: format!("shoe_{letter}{}", k + 1),
            kind: BodyKind::Shoe,
            handle: shoe_h,
            shape: BodyShape::Box {
                centre_m: Vector3::new(0.0, 0.0, -0.5 * track.rubber_pad_thickness_m),
                size_m: Vector3::new(track.pad_length_m, track.width_m, track.thickness_m()),
            },
        });
        names.push(NamedBody {
            name: format!("connector_{letter}{}", k + 1),
            kind: BodyKind::Connector,
            handle: conn_h,
            shape: BodyShape::Rod {
                from_m: Vector3::new(0.0, -track.connector_y_m, 0.0),
                to_m: Vector3::new(0.0, track.connector_y_m, 0.0),
                radius_m: track.connector_radius_m,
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
    let (hs, hc) = (
        0.5 * track.shoe_pin_spacing_m,
        0.5 * track.connector_pin_spacing_m,
    );
    let mut pins = Vec::with_capacity(2 * n);
    for j in 0..2 * n {
        let (b1, b2) = (chain[j], chain[(j + 1) % (2 * n)]);
        let (a1, a2) = if j % 2 == 0 { (hs, hc) } else { (hc, hs) };
        pins.push(shoe::add_pin(
            world,
            b1,
            Vector::new(a1, 0.0, 0.0),
            b2,
            Vector::new(-a2, 0.0, 0.0),
        ));
    }
    let prev_vel = vec![(Vector::ZERO, Vector::ZERO); chain.len()];
    let bushing_torque = vec![0.0; chain.len()];
    let mut t = track.clone();
    t.centre_y_m = y;
    Ok(TrackSide {
        side,
        ground,
        track: t,
        links,
        pins,
        sprocket,
        idler,
        chain,
        prev_vel,
        bushing_torque,
    })
}

/// The vehicle the start pose is solved for when it runs on a track: each road wheel's radius grown
/// by the track's thickness (it stands on a shoe), and the hull carrying the sprockets, idlers and
/// rollers of both sides plus the given off-ground track masses `(kg, hull position)`.
pub(crate) fn augmented_vehicle(
    v: &tracksim_scene::Vehicle,
    t: &Track,
    extra: &[(f64, nalgebra::Vector3<f64>)],
) -> tracksim_scene::Vehicle {
    use nalgebra::Vector3;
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
    v: &tracksim_scene::Vehicle,
    pose: &tracksim_statics::HullPose,
    betas: &[f64],
) -> Result<Vec<(f64, nalgebra::Vector3<f64>)>, crate::SimError> {
    use nalgebra::Vector3;
    let mut out = Vec::new();
    let mut layouts = layout::LayoutCache::default();
    for (side, y) in [(Side::Left, t.centre_y_m), (Side::Right, -t.centre_y_m)] {
        let idx: Vec<usize> = (0..v.stations.len())
            .filter(|&i| v.stations[i].side == side)
            .collect();
        let sts: Vec<_> = idx.iter().map(|&i| v.stations[i].clone()).collect();
        let bs: Vec<f64> = idx.iter().map(|&i| betas[i]).collect();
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

impl crate::Simulation {
    /// Whether the vehicle runs on its track.
    pub fn has_track(&self) -> bool {
        !self.tracks.is_empty()
    }

    /// The analytic statics of the vehicle on its track that gave the start pose (wheels on the
    /// track's thickness, hull-borne track weight on the hull; no tension effects), when there is a
    /// track and it has a solution.
    pub fn track_statics(&self) -> Option<&tracksim_statics::Equilibrium> {
        self.track_statics.as_ref()
    }

    /// Track sensors of both sides (left, right), when there is a track.
    pub fn track_sides(&self) -> Option<[TrackSideReport; 2]> {
        if self.tracks.len() != 2 {
            return None;
        }
        let dt = self.dt_s();
        let mut sides = [
            sensors::read_side(&self.world, self.hull, &self.tracks[0], dt),
            sensors::read_side(&self.world, self.hull, &self.tracks[1], dt),
        ];
        if let Some(soil) = &self.soil {
            soil.add_to_track_sides(&mut sides, self.tracks[0].track.pad_area_m2());
        }
        Some(sides)
    }

    /// Largest pin separation over both loops, m (`None` without a track).
    pub fn max_pin_gap_m(&self) -> Option<f64> {
        if self.tracks.is_empty() {
            return None;
        }
        Some(
            self.tracks
                .iter()
                .map(|t| sensors::max_pin_gap(&self.world, t))
                .fold(0.0, f64::max),
        )
    }

    /// Deepest contact penetration in the world, m.
    pub fn max_penetration_m(&self) -> f64 {
        sensors::max_penetration(&self.world)
    }

    /// The track report of the settle JSON, when there is a track.
    pub fn track_report(&self) -> Option<TrackReport> {
        let [l, r] = self.track_sides()?;
        let t = &self.tracks[0].track;
        let n = t.shoes_per_side as usize;
        Some(TrackReport {
            shoes_per_side: t.shoes_per_side,
            max_pin_gap_m: l.max_pin_gap_m.max(r.max_pin_gap_m),
            max_penetration_m: self.max_penetration_m(),
            tensioner_force_n: sensors::PerSide {
                left: l.tensioner_force_n,
                right: r.tensioner_force_n,
            },
            tensioner_travel_m: sensors::PerSide {
                left: l.tensioner_travel_m,
                right: r.tensioner_travel_m,
            },
            idler_balance_tension_n: sensors::PerSide {
                left: l.idler_balance_tension_n,
                right: r.idler_balance_tension_n,
            },
            idler_top_strand_tension_n: sensors::PerSide {
                left: l.idler_top_strand_tension_n,
                right: r.idler_top_strand_tension_n,
            },
            loop_force_residual_n: sensors::PerSide {
                left: l.loop_force_residual_n,
                right: r.loop_force_residual_n,
            },
            tension_n: sensors::PerSide {
                left: l.tension_n,
                right: r.tension_n,
            },
            shoe_ground_force_n: sensors::PerSide {
                left: l.shoe_ground_force_n,
                right: r.shoe_ground_force_n,
            },
            shoe_pressure_pa: sensors::PerSide {
                left: l.shoe_pressure_pa,
                right: r.shoe_pressure_pa,
            },
            shoe_run: sensors::PerSide {
                left: (0..n).map(|k| self.track_run(0, k)).collect(),
                right: (0..n).map(|k| self.track_run(1, k)).collect(),
            },
            wheel_on_shoe: sensors::PerSide {
                left: self.wheels_on_shoes(0),
                right: self.wheels_on_shoes(1),
            },
        })
    }

    /// World positions of every shoe's centre, left loop then right.
    pub fn shoe_positions_m(&self) -> Vec<[f64; 3]> {
        self.tracks
            .iter()
            .flat_map(|t| t.links.iter())
            .map(|l| {
                let p = self.world.bodies[l.shoe].translation();
                [p.x, p.y, p.z]
            })
            .collect()
    }

    /// Largest speed of a shoe or connector, m/s (0 without a track).
    pub fn max_track_speed_mps(&self) -> f64 {
        self.tracks
            .iter()
            .flat_map(|t| t.chain.iter())
            .map(|h| self.world.bodies[*h].linvel().length())
            .fold(0.0, f64::max)
    }

    /// Brake (lock) or release a sprocket. Sprockets start braked, and a braked one cannot turn
    /// whatever drive acts on it, so the release is where the track starts to move: it ends
    /// `[track.settle]`'s settling settings ([`crate::Simulation::end_settle_settings`]), for the
    /// real masses and iterations.
    pub fn set_sprocket_brake(&mut self, side: Side, braked: bool) {
        if !braked {
            self.end_settle_settings();
        }
        let (world, tracks) = (&mut self.world, &mut self.tracks);
        if let Some(t) = tracks.iter_mut().find(|t| t.side == side) {
            t.sprocket.set_brake(world, braked);
        }
    }

    /// Explicit drive torque on a (released) sprocket about the hull's +y axis, N·m (reacted on the
    /// hull). A positive torque turns the sprocket so that its top moves backwards (−x) relative to
    /// the hull, i.e. the bottom run moves forwards under the hull and the vehicle is driven
    /// backwards; use a negative torque to drive forwards. Applied each step until changed.
    pub fn set_sprocket_drive_torque(&mut self, side: Side, torque_nm: f64) {
        if let Some(t) = self.tracks.iter_mut().find(|t| t.side == side) {
            t.sprocket.drive_torque_nm = torque_nm;
        }
    }

    /// A velocity motor on a (released) sprocket: target rate about hull +y (rad/s) with a torque
    /// limit (N·m); `None` removes it.
    pub fn set_sprocket_speed(&mut self, side: Side, target: Option<(f64, f64)>) {
        let (world, tracks) = (&mut self.world, &mut self.tracks);
        if let Some(t) = tracks.iter_mut().find(|t| t.side == side) {
            t.sprocket.set_speed(world, target);
        }
    }

    /// Sprocket rate about hull +y relative to the hull, rad/s.
    pub fn sprocket_rate_rad_s(&self, side: Side) -> Option<f64> {
        self.tracks
            .iter()
            .find(|t| t.side == side)
            .map(|t| t.sprocket.rate(&self.world))
    }
}

impl crate::Simulation {
    /// Diagnostic text: the fastest loop bodies and the widest pins (body index along the loop).
    #[doc(hidden)]
    pub fn debug_track_extremes(&self) -> String {
        let mut out = String::new();
        for t in &self.tracks {
            let mut v: Vec<(f64, usize)> = t
                .chain
                .iter()
                .enumerate()
                .map(|(j, h)| (self.world.bodies[*h].linvel().length(), j))
                .collect();
            v.sort_by(|a, b| b.0.partial_cmp(&a.0).unwrap());
            let mut g: Vec<(f64, usize)> = t
                .pins
                .iter()
                .enumerate()
                .map(|(j, p)| {
                    let a = self.world.bodies[p.body1]
                        .position()
                        .transform_point(p.anchor1);
                    let b = self.world.bodies[p.body2]
                        .position()
                        .transform_point(p.anchor2);
                    ((a - b).length(), j)
                })
                .collect();
            g.sort_by(|a, b| b.0.partial_cmp(&a.0).unwrap());
            out += &format!(
                "{:?}: fastest {:?}; widest pins {:?}\n",
                t.side,
                &v[..4],
                &g[..4]
            );
        }
        out
    }
}
