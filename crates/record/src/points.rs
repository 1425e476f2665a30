//! The bodies as point clouds (`foxglove.PointCloud`), for viewers that do not draw
//! `foxglove.SceneUpdate`: Rerun's MCAP importer (0.47) keeps `/scene` as an opaque struct but maps
//! `foxglove.PointCloud` to `Points3D` in the message's frame, which the `/tf` tree moves.
//!
//! One topic per `/scene` entity, `/bodies/<id>` (`/bodies/hull`, `/bodies/wheel_L1`, …,
//! `/bodies/ground`), one message each at the first record: the edges of every box and the rims and
//! four generator lines of every cylinder, sampled every [`POINT_SPACING_M`], in the entity's frame
//! (the body's), coloured like the entity (x, y, z `FLOAT32`, red, green, blue, alpha `UINT8`; 16
//! bytes a point). A topic per body, because a viewer keeps one latest message per topic and time.

use foxglove::messages::{
    Color, CubePrimitive, CylinderPrimitive, PackedElementField, PointCloud, Pose, SceneUpdate,
    packed_element_field::NumericType,
};
use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};

/// Topic prefix of the body point clouds.
pub const TOPIC_BODIES_PREFIX: &str = "/bodies/";
/// Distance between two points along an edge, m.
pub const POINT_SPACING_M: f64 = 0.05;
/// Points around a cylinder's rim.
const RIM_POINTS: usize = 24;
/// Bytes per point: x, y, z as f32, then r, g, b, a as u8.
const POINT_STRIDE: u32 = 16;

/// The topic of an entity's point cloud.
pub fn topic(entity_id: &str) -> String {
    format!("{TOPIC_BODIES_PREFIX}{entity_id}")
}

fn iso(pose: &Option<Pose>) -> Isometry3<f64> {
    let Some(p) = pose else {
        return Isometry3::identity();
    };
    let t = p
        .position
        .map_or(Vector3::zeros(), |v| Vector3::new(v.x, v.y, v.z));
    let q = p.orientation.map_or(UnitQuaternion::identity(), |q| {
        UnitQuaternion::from_quaternion(Quaternion::new(q.w, q.x, q.y, q.z))
    });
    Isometry3::from_parts(Translation3::from(t), q)
}

/// Points from `a` to `b` (both included), at most [`POINT_SPACING_M`] apart.
fn segment(a: Point3<f64>, b: Point3<f64>, out: &mut Vec<Point3<f64>>) {
    let n = ((b - a).norm() / POINT_SPACING_M).ceil().max(1.0) as usize;
    out.extend((0..=n).map(|i| a + (b - a) * (i as f64 / n as f64)));
}

fn cube_points(c: &CubePrimitive, out: &mut Vec<Point3<f64>>) {
    let pose = iso(&c.pose);
    let h = c
        .size
        .map_or(Vector3::zeros(), |s| Vector3::new(s.x, s.y, s.z) * 0.5);
    let corner = |i: usize| {
        let s = |bit: usize| if i & bit == 0 { -1.0 } else { 1.0 };
        pose * Point3::new(s(1) * h.x, s(2) * h.y, s(4) * h.z)
    };
    // The 12 edges join corners that differ in one bit.
    for i in 0..8 {
        for bit in [1, 2, 4] {
            if i & bit == 0 {
                segment(corner(i), corner(i | bit), out);
            }
        }
    }
}

fn cylinder_points(c: &CylinderPrimitive, out: &mut Vec<Point3<f64>>) {
    let pose = iso(&c.pose);
    let s = c
        .size
        .map_or(Vector3::zeros(), |s| Vector3::new(s.x, s.y, s.z));
    let rim = |k: usize, z: f64, scale: f64| {
        let a = std::f64::consts::TAU * k as f64 / RIM_POINTS as f64;
        pose * Point3::new(0.5 * s.x * scale * a.cos(), 0.5 * s.y * scale * a.sin(), z)
    };
    let (bottom, top) = (-0.5 * s.z, 0.5 * s.z);
    for k in 0..RIM_POINTS {
        out.push(rim(k, bottom, c.bottom_scale));
        out.push(rim(k, top, c.top_scale));
    }
    for k in (0..RIM_POINTS).step_by(RIM_POINTS / 4) {
        segment(
            rim(k, bottom, c.bottom_scale),
            rim(k, top, c.top_scale),
            out,
        );
    }
}

fn push_points(points: &[Point3<f64>], color: Option<Color>, data: &mut Vec<u8>) {
    let c = color.unwrap_or(Color {
        r: 0.5,
        g: 0.5,
        b: 0.5,
        a: 1.0,
    });
    let byte = |v: f64| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    for p in points {
        for v in [p.x, p.y, p.z] {
            data.extend_from_slice(&(v as f32).to_le_bytes());
        }
        data.extend_from_slice(&[byte(c.r), byte(c.g), byte(c.b), byte(c.a)]);
    }
}

/// One point cloud per entity of `scene` (entity id, message), in the entity's frame.
pub fn body_point_clouds(scene: &SceneUpdate) -> Vec<(String, PointCloud)> {
    let field = |name: &str, offset: u32, t: NumericType| PackedElementField {
        name: name.into(),
        offset,
        r#type: t as i32,
    };
    let fields = vec![
        field("x", 0, NumericType::Float32),
        field("y", 4, NumericType::Float32),
        field("z", 8, NumericType::Float32),
        field("red", 12, NumericType::Uint8),
        field("green", 13, NumericType::Uint8),
        field("blue", 14, NumericType::Uint8),
        field("alpha", 15, NumericType::Uint8),
    ];
    scene
        .entities
        .iter()
        .map(|e| {
            let mut data = Vec::new();
            let mut pts = Vec::new();
            for c in &e.cubes {
                pts.clear();
                cube_points(c, &mut pts);
                push_points(&pts, c.color, &mut data);
            }
            for c in &e.cylinders {
                pts.clear();
                cylinder_points(c, &mut pts);
                push_points(&pts, c.color, &mut data);
            }
            let cloud = PointCloud {
                timestamp: e.timestamp,
                frame_id: e.frame_id.clone(),
                pose: None,
                point_stride: POINT_STRIDE,
                fields: fields.clone(),
                data: data.into(),
            };
            (e.id.clone(), cloud)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use foxglove::messages::{SceneEntity, Vector3 as FgVector3};

    fn positions(cloud: &PointCloud) -> Vec<[f32; 3]> {
        cloud
            .data
            .chunks(POINT_STRIDE as usize)
            .map(|p| {
                let f = |o: usize| f32::from_le_bytes([p[o], p[o + 1], p[o + 2], p[o + 3]]);
                [f(0), f(4), f(8)]
            })
            .collect()
    }

    #[test]
    fn a_box_and_a_cylinder_become_points_on_their_outline() {
        let scene = SceneUpdate {
            deletions: Vec::new(),
            entities: vec![SceneEntity {
                frame_id: "hull".into(),
                id: "hull".into(),
                cubes: vec![CubePrimitive {
                    pose: None,
                    size: Some(FgVector3 {
                        x: 2.0,
                        y: 1.0,
                        z: 0.5,
                    }),
                    color: None,
                }],
                cylinders: vec![CylinderPrimitive {
                    pose: None,
                    size: Some(FgVector3 {
                        x: 0.6,
                        y: 0.6,
                        z: 0.2,
                    }),
                    bottom_scale: 1.0,
                    top_scale: 1.0,
                    color: None,
                }],
                ..SceneEntity::default()
            }],
        };
        let clouds = body_point_clouds(&scene);
        assert_eq!(clouds.len(), 1);
        let (id, cloud) = &clouds[0];
        assert_eq!((id.as_str(), cloud.frame_id.as_str()), ("hull", "hull"));
        let pts = positions(cloud);
        // The box: 4 edges of each length, 2 m / 5 cm = 40 steps, 1 m 20, 0.5 m 10 (41, 21, 11
        // points); the cylinder: 2 rims of 24 and 4 lines of 0.2 m (5 points each).
        assert_eq!(pts.len(), 4 * (41 + 21 + 11) + 2 * 24 + 4 * 5);
        let (boxed, cyl) = pts.split_at(4 * (41 + 21 + 11));
        // Every box point is on its surface, within its extent.
        for p in boxed {
            let on_face = (p[0].abs() - 1.0).abs() < 1e-6
                || (p[1].abs() - 0.5).abs() < 1e-6
                || (p[2].abs() - 0.25).abs() < 1e-6;
            assert!(on_face && p[0].abs() <= 1.0 + 1e-6, "{p:?}");
        }
        // Every cylinder point is on its mantle (radius 0.3 m), within its height.
        for p in cyl {
            let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
            assert!((r - 0.3).abs() < 1e-6 && p[2].abs() <= 0.1 + 1e-6, "{p:?}");
        }
    }
}
