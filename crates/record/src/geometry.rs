//! The 3D part of a recording: the bodies' geometry as `foxglove.SceneUpdate` entities locked to
//! frames named after the bodies, and their poses as a `foxglove.FrameTransforms` tree.
//!
//! Frame tree: `world` (fixed, z up) → `hull` → `arm_L1` → `wheel_L1`, …; a body of any other kind
//! (future track shoes, sprockets, …) hangs directly off `world`.

use foxglove::messages::{
    Color, CubePrimitive, CylinderPrimitive, FrameTransform, FrameTransforms, Pose, Quaternion,
    SceneEntity, SceneUpdate, Timestamp, Vector3 as FgVector3,
};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use tracksim_sim::{BodyKind, BodyShape, Simulation};

/// The fixed root frame.
pub const WORLD_FRAME: &str = "world";

/// Size of the displayed ground plate (x, y), m, centred under the hull's start position.
const GROUND_SIZE_M: [f64; 2] = [30.0, 12.0];
/// Thickness of the displayed ground plate, m (its top face is z = 0).
const GROUND_THICKNESS_M: f64 = 0.02;

pub(crate) fn timestamp(ns: u64) -> Timestamp {
    Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

fn fg_vec(v: &Vector3<f64>) -> FgVector3 {
    FgVector3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

fn fg_quat(q: &UnitQuaternion<f64>) -> Quaternion {
    Quaternion {
        x: q.i,
        y: q.j,
        z: q.k,
        w: q.w,
    }
}

fn fg_pose(iso: &Isometry3<f64>) -> Pose {
    Pose {
        position: Some(fg_vec(&iso.translation.vector)),
        orientation: Some(fg_quat(&iso.rotation)),
    }
}

fn color(kind: Option<BodyKind>) -> Color {
    let (r, g, b, a) = match kind {
        Some(BodyKind::Hull) => (0.42, 0.47, 0.30, 0.55),
        Some(BodyKind::Arm) => (0.75, 0.55, 0.20, 1.0),
        Some(BodyKind::Wheel) => (0.15, 0.15, 0.17, 1.0),
        // Track parts and anything added later.
        #[allow(unreachable_patterns)]
        Some(_) => (0.30, 0.30, 0.32, 1.0),
        None => (0.55, 0.55, 0.55, 0.6),
    };
    Color { r, g, b, a }
}

/// The parent frame of a body in the transform tree.
pub(crate) fn parent_frame(name: &str, kind: BodyKind, names: &[String]) -> String {
    match kind {
        BodyKind::Hull => WORLD_FRAME.into(),
        BodyKind::Arm => names
            .iter()
            .find(|n| n.as_str() == "hull")
            .cloned()
            .unwrap_or_else(|| WORLD_FRAME.into()),
        BodyKind::Wheel => {
            let arm = format!("arm_{}", name.strip_prefix("wheel_").unwrap_or(name));
            if names.contains(&arm) {
                arm
            } else {
                WORLD_FRAME.into()
            }
        }
        // Track parts (shoes, connectors, sprockets, idlers, rollers) and anything added later.
        #[allow(unreachable_patterns)]
        _ => WORLD_FRAME.into(),
    }
}

fn shape_primitives(shape: &BodyShape, kind: BodyKind, entity: &mut SceneEntity) {
    shape_primitives_coloured(shape, kind, color(Some(kind)), entity)
}

fn shape_primitives_coloured(
    shape: &BodyShape,
    kind: BodyKind,
    body_color: Color,
    entity: &mut SceneEntity,
) {
    let color = |_: Option<BodyKind>| body_color;
    let _ = kind;
    match shape {
        BodyShape::Box { centre_m, size_m } => entity.cubes.push(CubePrimitive {
            pose: Some(fg_pose(&Isometry3::translation(
                centre_m.x, centre_m.y, centre_m.z,
            ))),
            size: Some(fg_vec(size_m)),
            color: Some(color(Some(kind))),
        }),
        BodyShape::Rod {
            from_m,
            to_m,
            radius_m,
        } => {
            let d = to_m - from_m;
            let len = d.norm();
            let rot = UnitQuaternion::rotation_between(&Vector3::z(), &d)
                .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 0.0));
            let mid = from_m + 0.5 * d;
            entity.cylinders.push(CylinderPrimitive {
                pose: Some(fg_pose(&Isometry3::from_parts(mid.into(), rot))),
                size: Some(FgVector3 {
                    x: 2.0 * radius_m,
                    y: 2.0 * radius_m,
                    z: len,
                }),
                bottom_scale: 1.0,
                top_scale: 1.0,
                color: Some(color(Some(kind))),
            });
        }
        BodyShape::Wheel { radius_m, width_m } => {
            // A foxglove cylinder's axis is its z; the wheel's axle is the body's y.
            let rot =
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2);
            entity.cylinders.push(CylinderPrimitive {
                pose: Some(fg_pose(&Isometry3::from_parts(
                    Vector3::zeros().into(),
                    rot,
                ))),
                size: Some(FgVector3 {
                    x: 2.0 * radius_m,
                    y: 2.0 * radius_m,
                    z: *width_m,
                }),
                bottom_scale: 1.0,
                top_scale: 1.0,
                color: Some(color(Some(kind))),
            });
            // A spoke, so that rotation shows.
            entity.cubes.push(CubePrimitive {
                pose: Some(fg_pose(&Isometry3::translation(0.5 * radius_m, 0.0, 0.0))),
                size: Some(FgVector3 {
                    x: radius_m * 0.9,
                    y: width_m * 1.02,
                    z: radius_m * 0.12,
                }),
                color: Some(Color {
                    r: 0.8,
                    g: 0.8,
                    b: 0.8,
                    a: 1.0,
                }),
            });
        }
        // Shapes added later are recorded without geometry (their frames still move).
        #[allow(unreachable_patterns)]
        _ => {}
    }
}

/// The geometry of every body (one entity per body, `frame_locked`, in its own frame) and the
/// ground plate in `world`, as one scene update at `ns`.
pub(crate) fn scene_update(sim: &Simulation, ns: u64) -> SceneUpdate {
    let ts = timestamp(ns);
    // The instrumented pad's shoe in a colour of its own.
    let pad = sim.instrumented_pad_body();
    let mut entities: Vec<SceneEntity> = sim
        .bodies()
        .map(|b| {
            let mut e = SceneEntity {
                timestamp: Some(ts),
                frame_id: b.name.to_string(),
                id: b.name.to_string(),
                lifetime: None,
                frame_locked: true,
                ..SceneEntity::default()
            };
            if pad.as_deref() == Some(b.name) {
                let [r, g, bl, a] = crate::pad::PAD_COLOR_RGBA;
                let c = Color { r, g, b: bl, a };
                shape_primitives_coloured(b.shape, b.kind, c, &mut e);
            } else {
                shape_primitives(b.shape, b.kind, &mut e);
            }
            e
        })
        .collect();
    let start = sim
        .bodies()
        .find(|b| b.kind == BodyKind::Hull)
        .map(|b| b.pose.translation.vector)
        .unwrap_or_else(Vector3::zeros);
    entities.push(SceneEntity {
        timestamp: Some(ts),
        frame_id: WORLD_FRAME.into(),
        id: "ground".into(),
        lifetime: None,
        frame_locked: true,
        cubes: vec![CubePrimitive {
            pose: Some(fg_pose(&Isometry3::translation(
                start.x,
                start.y,
                -0.5 * GROUND_THICKNESS_M,
            ))),
            size: Some(FgVector3 {
                x: GROUND_SIZE_M[0],
                y: GROUND_SIZE_M[1],
                z: GROUND_THICKNESS_M,
            }),
            color: Some(color(None)),
        }],
        ..SceneEntity::default()
    });
    SceneUpdate {
        deletions: Vec::new(),
        entities,
    }
}

/// Every body's pose relative to its parent frame, at `ns`, from the bodies' world poses (in the
/// order of `sim.bodies()`). `parents[i]` is the parent of the i-th body, as an index into the
/// bodies (`None`: `world`).
pub(crate) fn frame_transforms(
    poses: &[Isometry3<f64>],
    parents: &[Option<usize>],
    names: &[String],
    ns: u64,
) -> FrameTransforms {
    let ts = timestamp(ns);
    let transforms = poses
        .iter()
        .enumerate()
        .map(|(i, pose)| {
            let (parent, local) = match parents.get(i).copied().flatten() {
                Some(p) => (names[p].clone(), poses[p].inverse() * pose),
                None => (WORLD_FRAME.to_string(), *pose),
            };
            FrameTransform {
                timestamp: Some(ts),
                parent_frame_id: parent,
                child_frame_id: names[i].clone(),
                translation: Some(fg_vec(&local.translation.vector)),
                rotation: Some(fg_quat(&local.rotation)),
            }
        })
        .collect();
    FrameTransforms { transforms }
}
