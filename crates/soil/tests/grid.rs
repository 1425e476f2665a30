//! The grid's contact query: geometry of the shapes, bookkeeping of forces and moments, the Bekker
//! width of a patch, shear bookkeeping, and a track's footprint at rest.

use nalgebra::{Point3, UnitQuaternion, Vector3};
use tracksim_soil::named_soil;
use tracksim_soil::{
    BekkerWidth, BodyQuery, ContactShape, Cylinder, FlatPlate, OrientedBox, RigidMotion, ShearRule,
    SoilGrid, SoilGridOptions, SoilPatch, XyBounds, closed_form,
};

fn patch(name: &str, half_x: f64, half_y: f64, spacing: f64) -> SoilPatch {
    SoilPatch {
        soil: named_soil(name).unwrap(),
        x_min_m: -half_x,
        x_max_m: half_x,
        y_min_m: -half_y,
        y_max_m: half_y,
        node_spacing_m: spacing,
    }
}

#[test]
fn shapes_report_their_lowest_point() {
    // A box rotated 90° about x: its local y becomes world z.
    let b = OrientedBox {
        center: Point3::new(1.0, 2.0, 0.5),
        rotation: UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2),
        half_extents: Vector3::new(0.3, 0.2, 0.1),
    };
    assert!((b.bottom_z(1.0, 2.0).unwrap() - 0.3).abs() < 1e-12);
    assert!(b.bottom_z(1.0, 2.15).is_none()); // local z half extent 0.1 now spans world y
    let bb = b.xy_bounds();
    assert!((bb.y_max - 2.1).abs() < 1e-12 && (bb.x_max - 1.3).abs() < 1e-12);
    // A box pitched by 10°: the lowest point over its centre is on the tilted bottom face.
    let pitch = 10f64.to_radians();
    let t = OrientedBox {
        center: Point3::origin(),
        rotation: UnitQuaternion::from_axis_angle(&Vector3::y_axis(), pitch),
        half_extents: Vector3::new(0.5, 0.5, 0.05),
    };
    assert!((t.bottom_z(0.0, 0.0).unwrap() + 0.05 / pitch.cos()).abs() < 1e-12);
    // A wheel: axle along y, radius 0.3, centre 0.25 m up: 5 cm into the ground at the bottom.
    let w = Cylinder {
        center: Point3::new(0.0, 0.0, 0.25),
        axis: Vector3::y(),
        radius_m: 0.3,
        half_width_m: 0.1,
    };
    assert!((w.bottom_z(0.0, 0.05).unwrap() + 0.05).abs() < 1e-12);
    let x = 0.1;
    assert!((w.bottom_z(x, 0.0).unwrap() - (0.25 - (0.09f64 - x * x).sqrt())).abs() < 1e-12);
    assert!(w.bottom_z(0.0, 0.11).is_none() && w.bottom_z(0.31, 0.0).is_none());
    let wb = w.xy_bounds();
    assert!((wb.x_max - 0.3).abs() < 1e-12 && (wb.y_max - 0.1).abs() < 1e-12);
}

#[test]
fn node_contributions_add_up_to_the_body_force_and_moment() {
    let mut grid = SoilGrid::new(&patch("sandy_loam_lll_15", 1.0, 1.0, 0.02)).unwrap();
    let wheel = Cylinder {
        center: Point3::new(0.1, 0.05, 0.27),
        axis: Vector3::y(),
        radius_m: 0.3,
        half_width_m: 0.15,
    };
    let motion = RigidMotion {
        point: wheel.center,
        linvel: Vector3::new(0.5, 0.0, -0.01),
        angvel: Vector3::new(0.0, 1.0, 0.0),
    };
    let f = grid.step(
        1e-3,
        &[BodyQuery {
            shape: &wheel,
            motion,
        }],
    )[0]
    .clone();
    assert!(f.node_count > 0 && f.force.z > 0.0);
    let (mut sf, mut sm) = (Vector3::zeros(), Vector3::zeros());
    for c in &grid.node_contacts()[f.contacts.clone()] {
        sf += c.force;
        sm += (c.point - motion.point).cross(&c.force);
        assert_eq!(c.body, 0);
    }
    assert!((sf - f.force).norm() < 1e-9 * f.force.norm());
    assert!((sm - f.moment).norm() < 1e-9 * f.moment.norm().max(1.0));
    // The vertical soil force on a wheel passes (nearly) through its axle: small pitch moment from
    // pressure, the rest from shear at the rim.
    assert!((grid.total_normal_force_n() - f.force.z).abs() < 1e-9 * f.force.z);
    // Wheel slip velocity at the bottom: v + ω×r = 0.5 + 1·(−0.3)… forward: the shear pushes back.
    assert!(f.force.x < 0.0);
}

#[test]
fn bekker_width_is_the_smaller_side_in_any_orientation() {
    let soil_patch = patch("clayey_soil_thai_38", 1.5, 1.5, 0.01);
    for deg in [0.0, 30.0, 45.0] {
        let mut grid = SoilGrid::new(&soil_patch).unwrap();
        let shoe = OrientedBox {
            center: Point3::new(0.0, 0.0, 0.04),
            rotation: UnitQuaternion::from_axis_angle(&Vector3::z_axis(), f64::to_radians(deg)),
            half_extents: Vector3::new(1.0, 0.2, 0.05),
        };
        let motion = RigidMotion::at_rest(shoe.center);
        grid.step(
            1e-3,
            &[BodyQuery {
                shape: &shoe,
                motion,
            }],
        );
        assert_eq!(grid.patches().len(), 1);
        let b = grid.patches()[0].bekker_width_m;
        println!("box 2.0 × 0.4 m at {deg}°: b = {b:.4} m");
        assert!((b - 0.4).abs() < 0.02, "{deg}: {b}");
    }
    // SCM's rule: 2·A/P of the hull of node centres, B·L/(B+L) for a rectangle.
    let opts = SoilGridOptions {
        bekker_width: BekkerWidth::ScmHull,
        ..SoilGridOptions::default()
    };
    let mut grid = SoilGrid::with_options(&soil_patch, opts).unwrap();
    let plate = FlatPlate {
        bounds: XyBounds {
            x_min: -1.0,
            x_max: 1.0,
            y_min: -0.2,
            y_max: 0.2,
        },
        z_m: -0.01,
    };
    grid.step(
        1e-3,
        &[BodyQuery {
            shape: &plate,
            motion: RigidMotion::at_rest(Point3::origin()),
        }],
    );
    let b = grid.patches()[0].bekker_width_m;
    println!(
        "SCM rule, 2.0 × 0.4 m: b = {b:.4} m (B·L/(B+L) = {:.4})",
        0.8 / 2.4
    );
    assert!((b - 0.8 / 2.4).abs() < 0.01);
}

#[test]
fn adjacent_shoes_form_one_patch_and_the_deepest_body_wins() {
    let mut grid = SoilGrid::new(&patch("sandy_loam_lll_15", 1.0, 1.0, 0.02)).unwrap();
    // Two shoes 0.64 × 0.2 m edge to edge: one patch 0.4 m long, b = 0.4 (not 0.2).
    let shoe = |x: f64, z: f64| FlatPlate {
        bounds: XyBounds {
            x_min: x,
            x_max: x + 0.2,
            y_min: -0.32,
            y_max: 0.32,
        },
        z_m: z,
    };
    let (a, b) = (shoe(-0.2, -0.01), shoe(0.0, -0.01));
    let m = RigidMotion::at_rest(Point3::origin());
    grid.step(
        1e-3,
        &[
            BodyQuery {
                shape: &a,
                motion: m,
            },
            BodyQuery {
                shape: &b,
                motion: m,
            },
        ],
    );
    assert_eq!(grid.patches().len(), 1);
    assert!((grid.patches()[0].bekker_width_m - 0.4).abs() < 1e-9);
    // Overlapping bodies: the node goes to the deeper one.
    let mut grid = SoilGrid::new(&patch("sandy_loam_lll_15", 1.0, 1.0, 0.02)).unwrap();
    let (hi, lo) = (shoe(0.0, -0.01), shoe(0.0, -0.02));
    let f = grid
        .step(
            1e-3,
            &[
                BodyQuery {
                    shape: &hi,
                    motion: m,
                },
                BodyQuery {
                    shape: &lo,
                    motion: m,
                },
            ],
        )
        .to_vec();
    assert_eq!(f[0].node_count, 0);
    assert_eq!(f[1].node_count, 10 * 32);
    let p = closed_form::bekker_pressure_pa(grid.soil(), 0.2, 0.02);
    assert!((f[1].force.z - p * 0.2 * 0.64).abs() < 1e-6 * f[1].force.z);
}

#[test]
fn shear_displacement_is_kept_for_its_body_and_forgotten_under_another() {
    for rule in [ShearRule::Scm, ShearRule::Vector { cap_over_k: 7.0 }] {
        let opts = SoilGridOptions {
            shear: rule,
            ..SoilGridOptions::default()
        };
        let mut grid =
            SoilGrid::with_options(&patch("clayey_soil_thai_38", 0.5, 0.5, 0.05), opts).unwrap();
        let soil = grid.soil().clone();
        let plate = FlatPlate {
            bounds: XyBounds {
                x_min: -0.2,
                x_max: 0.2,
                y_min: -0.2,
                y_max: 0.2,
            },
            z_m: -0.005,
        };
        let sliding = RigidMotion {
            point: Point3::origin(),
            linvel: Vector3::new(-0.01, 0.0, 0.0),
            angvel: Vector3::zeros(),
        };
        let q = [BodyQuery {
            shape: &plate,
            motion: sliding,
        }];
        // 0.1 s of slip at 1 cm/s: j = 1 mm everywhere.
        let mut f = Vector3::zeros();
        for _ in 0..100 {
            f = grid.step(1e-3, &q)[0].force;
        }
        let j = 1e-3;
        let tau = (soil.cohesion_pa + f.z / 0.16 * soil.friction_angle_rad.tan())
            * (1.0 - (-j / soil.janosi_k_m).exp());
        assert!(
            (f.x - tau * 0.16).abs() < 1e-6 * f.x,
            "{rule:?}: {} vs {}",
            f.x,
            tau * 0.16
        );
        // Stopping: SCM loses the shear stress, the vector rule keeps it.
        let at_rest = [BodyQuery {
            shape: &plate,
            motion: RigidMotion::at_rest(Point3::origin()),
        }];
        let f_rest = grid.step(1e-3, &at_rest)[0].force;
        match rule {
            ShearRule::Scm => assert_eq!(f_rest.x, 0.0),
            ShearRule::Vector { .. } => assert!((f_rest.x - f.x).abs() < 1e-9 * f.x),
        }
        // Lifting off leaves the rut.
        grid.step(1e-3, &[]);
        assert!(grid.nodes().iter().all(|n| !n.in_contact));
        assert!(grid.max_rut_depth_m() > 0.0);
        assert_eq!(grid.max_sinkage_m(), grid.max_rut_depth_m());
        // The same body (query index 0) back on its nodes finds its shear; another body (index
        // 1) at rest there starts from j = 0 and feels none.
        let back = grid.step(1e-3, &at_rest)[0].force;
        match rule {
            ShearRule::Scm => assert_eq!(back.x, 0.0),
            ShearRule::Vector { .. } => assert!((back.x - f.x).abs() < 1e-9 * f.x),
        }
        grid.step(1e-3, &[]);
        let far = FlatPlate {
            bounds: XyBounds {
                x_min: 10.0,
                x_max: 10.1,
                y_min: 10.0,
                y_max: 10.1,
            },
            z_m: 0.0,
        };
        let other = [
            BodyQuery {
                shape: &far,
                motion: RigidMotion::at_rest(Point3::origin()),
            },
            at_rest[0],
        ];
        assert_eq!(grid.step(1e-3, &other)[1].force.x, 0.0);
    }
}

fn at_rest(shoes: &[OrientedBox]) -> Vec<BodyQuery<'_>> {
    shoes
        .iter()
        .map(|s| BodyQuery {
            shape: s,
            motion: RigidMotion::at_rest(s.center),
        })
        .collect()
}

/// Two tracks of 80 shoes (0.635 × 0.184 m, 40 on the ground each side) over 8 × 4 m at 5 cm, at
/// rest: each ground run is one contact patch, Bekker's pressure at the shoes' 20 mm acts on every
/// loaded node, and the steps after the first take its patches without searching them again, with
/// the same forces bit for bit. (The step's cost is `cargo bench --bench soil_step`.)
#[test]
fn a_track_footprint_at_rest_keeps_its_patches_and_its_forces() {
    let soil = named_soil("sandy_loam_lll_15").unwrap();
    let mut grid = SoilGrid::new(&patch("sandy_loam_lll_15", 4.0, 2.0, 0.05)).unwrap();
    let mut shoes = Vec::new();
    for side in [-1.0, 1.0] {
        for k in 0..80 {
            let on_ground = k < 40;
            let x = -3.6 + 0.184 * (k % 40) as f64;
            let z = if on_ground { 0.09 - 0.02 } else { 1.0 };
            shoes.push(OrientedBox {
                center: Point3::new(x, side * 1.2, z),
                rotation: UnitQuaternion::identity(),
                half_extents: Vector3::new(0.092, 0.3175, 0.09),
            });
        }
    }
    let queries = at_rest(&shoes);
    let first = grid.step(1e-3, &queries).to_vec();
    let patches = grid.patches().to_vec();
    assert_eq!(patches.len(), 2);
    assert_eq!(grid.patch_reuses(), 0);
    for _ in 0..20 {
        assert_eq!(grid.step(1e-3, &queries), &first[..]);
    }
    assert_eq!(grid.patch_reuses(), 20);
    assert_eq!(grid.patches(), &patches[..]);
    // Every loaded node at 20 mm (elastic reloading returns to the memory's pressure), at the
    // patch's own Bekker width.
    let total: f64 = first.iter().map(|f| f.force.z).sum();
    let area: f64 = patches.iter().map(|p| p.area_m2).sum();
    let p = closed_form::bekker_pressure_pa(&soil, patches[0].bekker_width_m, 0.02);
    assert!(
        (total / (p * area) - 1.0).abs() < 1e-9,
        "{total} N against {} N",
        p * area
    );
    // A shoe lifted off changes the hit nodes: the patches are searched again, one shoe shorter.
    shoes[0].center.z = 1.0;
    let queries = at_rest(&shoes);
    let forces = grid.step(1e-3, &queries);
    assert_eq!(forces[0].force.z, 0.0, "the lifted shoe");
    assert!(forces[1].force.z > 0.0, "its neighbour");
    assert_eq!(grid.patch_reuses(), 20);
    assert!(grid.patches()[0].area_m2 < patches[0].area_m2 - 0.05);
}

/// A wheel's bounds below the surface (the grid visits only their nodes) hold every point where
/// the wheel reaches below it, for level and tilted axles and several sinkages: checked on a 2 mm
/// lattice over the whole footprint against `bottom_z`. Above the surface the bounds are empty.
#[test]
fn a_wheels_bounds_below_the_surface_hold_all_of_it_below() {
    for (axis, cz) in [
        (Vector3::y(), 0.25),
        (Vector3::y(), 0.10),
        (Vector3::new(0.0, 1.0, 0.05).normalize(), 0.28),
        (Vector3::new(0.3, 1.0, -0.08).normalize(), 0.2),
    ] {
        let w = Cylinder {
            center: Point3::new(0.4, -0.2, cz),
            axis,
            radius_m: 0.3,
            half_width_m: 0.12,
        };
        let (all, below) = (w.xy_bounds(), w.xy_bounds_below(0.0));
        assert!(
            below.x_max - below.x_min < all.x_max - all.x_min,
            "{axis:?} {cz}"
        );
        let n = 400;
        for i in 0..=n {
            for j in 0..=n {
                let x = all.x_min + (all.x_max - all.x_min) * i as f64 / n as f64;
                let y = all.y_min + (all.y_max - all.y_min) * j as f64 / n as f64;
                if w.bottom_z(x, y).is_some_and(|z| z < 0.0) {
                    assert!(
                        x >= below.x_min
                            && x <= below.x_max
                            && y >= below.y_min
                            && y <= below.y_max,
                        "{axis:?} cz {cz}: ({x:.4}, {y:.4}) below the surface, outside {below:?}"
                    );
                }
            }
        }
    }
    let high = Cylinder {
        center: Point3::new(0.0, 0.0, 0.31),
        axis: Vector3::y(),
        radius_m: 0.3,
        half_width_m: 0.1,
    };
    let b = high.xy_bounds_below(0.0);
    assert!(b.x_min > b.x_max && b.y_min > b.y_max);
}

/// The load by branch, against Bekker's law and the elastic unloading line by hand: a plate
/// pressed to 20 mm loads every node on its virgin branch; lifted by 0.1 mm every node is on its
/// unloading line at `p_m − K_e·Δz`, and the memory's excess is `K_e·Δz·A`.
#[test]
fn branch_loads_split_virgin_from_unloaded_nodes() {
    let p = patch("sandy_loam_lll_15", 1.0, 1.0, 0.05);
    let mut grid = SoilGrid::new(&p).unwrap();
    let bounds = XyBounds {
        x_min: -0.2,
        x_max: 0.2,
        y_min: -0.2,
        y_max: 0.2,
    };
    let rest = RigidMotion::at_rest(Point3::origin());
    let press = |grid: &mut SoilGrid, z_m: f64| {
        let plate = FlatPlate { bounds, z_m };
        grid.step(
            1e-3,
            &[BodyQuery {
                shape: &plate,
                motion: rest,
            }],
        );
    };
    press(&mut grid, -0.020);
    let b = grid.branch_loads();
    let area = 0.4 * 0.4; // 64 cells of 0.05 m
    let b_m = grid.patches()[0].bekker_width_m;
    let p_m = p.soil.bekker_pressure_pa(b_m, 0.020);
    assert!((b.total_n / (p_m * area) - 1.0).abs() < 1e-9, "{b:?}");
    assert_eq!(b.unloading_n, 0.0);
    assert_eq!(b.memory_excess_n, 0.0);

    press(&mut grid, -0.0199);
    let b = grid.branch_loads();
    let ke = p.soil.unloading_stiffness_pa_per_m;
    let p_now = p_m - ke * 1e-4;
    assert!(p_now > 0.0);
    assert!((b.total_n / (p_now * area) - 1.0).abs() < 1e-9, "{b:?}");
    assert!((b.unloading_n / b.total_n - 1.0).abs() < 1e-12);
    assert!(
        (b.memory_excess_n / (ke * 1e-4 * area) - 1.0).abs() < 1e-9,
        "{b:?}"
    );
}
