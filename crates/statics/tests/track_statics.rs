//! The statics with the track against closed forms worked out here, sharing no code with the module:
//! the limit of a massless, untensioned track; the vertical balance of the vehicle and of the loop;
//! a symmetric two-wheel vehicle whose end-wheel pull is `T·sin α` from the tangent geometry; the
//! idler's balance on its slide; given strand tensions.

use nalgebra::Vector3;
use tracksim_scene::{
    ArmDirection, Hull, RoadArm, RoadWheel, Scene, Side, Sprocket, Station, TensionerKind, Track,
    TrackWheel, Vehicle,
};
use tracksim_statics::track::{TensionSource, TrackEquilibrium, TrackSideStatics};
use tracksim_statics::{
    PerSideStrandTensions, StaticsError, StrandTensions, solve, solve_with_track,
    solve_with_track_tensions,
};
use tracksim_suspension::{STANDARD_GRAVITY_MPS2 as G, SpringUnit, TorsionBar};

const SCENES: [&str; 3] = [
    "paper-7wheel-torsion",
    "heavy-6wheel-hybrid",
    "m113-double-pin",
];

fn scene(name: &str) -> Scene {
    tracksim_scene::load(format!(
        "{}/../../scenes/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// Weight of hull, arms, wheels and both sides' sprocket, idler and rollers, N.
fn vehicle_weight(v: &Vehicle, t: &Track) -> f64 {
    let unsprung: f64 = v
        .stations
        .iter()
        .map(|s| s.arm.mass_kg + s.wheel.mass_kg)
        .sum();
    let gear = t.sprocket.mass_kg
        + t.idler.mass_kg
        + t.return_rollers.iter().map(|r| r.mass_kg).sum::<f64>();
    G * (v.hull.mass_kg + unsprung + 2.0 * gear)
}

/// Vertical force of the track on one side's sprocket, idler and rollers, N.
fn parts_vertical(s: &TrackSideStatics) -> f64 {
    s.sprocket.vertical_n + s.idler.vertical_n + s.rollers.iter().map(|r| r.vertical_n).sum::<f64>()
}

/// (a) A track without mass or tension only lifts the wheels by its thickness and puts the
/// sprocket's and rollers' weight on the hull: the loads are the bare statics of that vehicle,
/// built here by hand. Tolerance 1e-8: both solves stop at force and moment residuals of 1e-12 to
/// 1e-13 of the weight, and the loads follow the pose through the wheel rates.
#[test]
fn a_massless_untensioned_track_gives_the_bare_statics_on_its_thickness() {
    let sc = scene("paper-7wheel-torsion");
    let mut t = sc.track.clone().unwrap();
    t.shoe_mass_kg = 0.0;
    t.connector_mass_kg = 0.0;
    t.idler.mass_kg = 0.0;
    t.tensioner.kind = TensionerKind::Spring {
        preload_n: 0.0,
        stiffness_n_per_m: 0.0,
    };
    let eq = solve_with_track(&sc.vehicle, &t).unwrap();

    let mut v = sc.vehicle.clone();
    for st in &mut v.stations {
        st.wheel.radius_m += t.pad_thickness_m + t.rubber_pad_thickness_m;
    }
    let mut m = v.hull.mass_kg;
    let mut moment = v.hull.cg_m * m;
    for y in [t.centre_y_m, -t.centre_y_m] {
        let mut put = |mi: f64, x: f64, z: f64| {
            m += mi;
            moment += Vector3::new(x, y, z) * mi;
        };
        put(t.sprocket.mass_kg, t.sprocket.x_m, t.sprocket.z_m);
        for r in &t.return_rollers {
            put(r.mass_kg, r.x_m, r.z_m);
        }
    }
    v.hull.mass_kg = m;
    v.hull.cg_m = moment / m;
    let bare = solve(&v).unwrap();

    for (a, b) in eq.stations.iter().zip(&bare.stations) {
        assert!(
            rel(a.load_with_track_n, b.load_n) < 1e-8,
            "{:?}{}: {} vs {}",
            a.side,
            a.index,
            a.load_with_track_n,
            b.load_n
        );
        assert!(a.strand_force_n[0].abs() + a.strand_force_n[1].abs() < 1e-6);
    }
    for s in &eq.sides {
        assert!(s.top_strand_tension_n.abs() < 1e-6 && s.bottom_strand_tension_n.abs() < 1e-6);
    }
    assert!((eq.equilibrium.pose.clearance_m - bare.pose.clearance_m).abs() < 1e-9);
    assert!((eq.equilibrium.pose.pitch_rad - bare.pose.pitch_rad).abs() < 1e-9);
}

/// (b) The vehicle's vertical balance: the wheels' loads on the track plus the track's pull on
/// the sprockets, idlers and rollers carry the vehicle's weight (summed here from the scene); and
/// the ground carries the whole weight, loops included (shoes × link mass × g), as the wheels'
/// pushes through the shoes plus the ground runs. Tolerance 1e-9: the pose's force residual is at
/// most 1e-12 of the weight, the loop's weight is scaled onto the modelled path exactly.
#[test]
fn the_wheels_and_the_parts_carry_the_weight_and_the_ground_carries_all() {
    for name in SCENES {
        let sc = scene(name);
        let t = sc.track.clone().unwrap();
        let eq = solve_with_track(&sc.vehicle, &t).unwrap();
        let w_vehicle = vehicle_weight(&sc.vehicle, &t);
        let w_loops = 2.0 * t.shoes_per_side as f64 * (t.shoe_mass_kg + t.connector_mass_kg) * G;
        let wheels: f64 = eq.stations.iter().map(|s| s.load_with_track_n).sum();
        let parts: f64 = eq.sides.iter().map(parts_vertical).sum();
        assert!(
            rel(wheels + parts, w_vehicle) < 1e-9,
            "{name}: {wheels} + {parts} vs {w_vehicle}"
        );
        let pushes: f64 = eq.stations.iter().map(|s| s.ground_push_n).sum();
        let runs: f64 = eq.sides.iter().map(|s| s.ground_run_weight_n).sum();
        assert!(
            rel(pushes + runs, w_vehicle + w_loops) < 1e-9,
            "{name}: {pushes} + {runs} vs {}",
            w_vehicle + w_loops
        );
        assert!(rel(eq.equilibrium.weight_n, w_vehicle + w_loops) < 1e-12);
        // The tension only moves load between the parts and the wheels: with one tension round
        // the loop the track pushes the vehicle neither forwards nor backwards (1e-6 of the weight:
        // the strands' forces cancel pairwise to rounding).
        for s in &eq.sides {
            assert_eq!(s.tension_source, TensionSource::Tensioner);
            assert!(s.unbalanced_horizontal_n.abs() < 1e-6 * w_vehicle, "{name}");
        }
        // The loads exceed the bare statics (the track's weight and tension): every wheel.
        let bare = solve(&sc.vehicle).unwrap();
        for (a, b) in eq.stations.iter().zip(&bare.stations) {
            assert!(a.load_with_track_n > b.load_n, "{name} {}", a.index);
        }
    }
}

/// A symmetric vehicle with two stations a side (a leading arm in front, its mirror image behind),
/// idler and sprocket at the same height and pin radius, a massless track on a 20 kN tensioner
/// without rate.
fn two_wheel_vehicle() -> (Vehicle, Track) {
    let bar = TorsionBar {
        shear_modulus_pa: 80e9,
        diameter_m: 0.05,
        active_length_m: 0.818,
        free_angle_rad: 0.75,
    };
    let mut stations = Vec::new();
    for (side, y) in [(Side::Left, 1.2), (Side::Right, -1.2)] {
        for (index, x, direction) in [
            (1, 1.2, ArmDirection::Leading),
            (2, -1.2, ArmDirection::Trailing),
        ] {
            stations.push(Station {
                side,
                index,
                key: format!("vehicle.{}[{}]", side.name(), index - 1),
                pivot_m: Vector3::new(x, y * 0.85, 0.1),
                wheel_y_m: y,
                arm: RoadArm {
                    direction,
                    length_m: 0.5,
                    mass_kg: 50.0,
                    cg_from_pivot_m: 0.25,
                    inertia_kg_m2: 2.0,
                    bump_stop_rad: -1.0,
                    rebound_stop_rad: 1.3,
                },
                wheel: RoadWheel {
                    radius_m: 0.3,
                    width_m: 0.4,
                    mass_kg: 100.0,
                    inertia_axial_kg_m2: 5.0,
                    inertia_diametral_kg_m2: 3.0,
                    twin_gap_m: 0.1,
                },
                spring: SpringUnit::TorsionBar(bar),
                damper: None,
            });
        }
    }
    let vehicle = Vehicle {
        hull: Hull {
            mass_kg: 10_000.0,
            cg_m: Vector3::new(0.0, 0.0, 0.5),
            inertia_kg_m2: Vector3::new(1e4, 3e4, 3e4),
            size_m: Vector3::new(5.0, 2.5, 1.0),
            design_clearance_m: Some(0.45),
        },
        stations,
        rolling_resistance_coefficient: 0.0,
    };
    let (ls, pad) = (0.1, 0.06);
    let idler_r = 0.25;
    let wheel = TrackWheel {
        x_m: 2.3,
        z_m: 0.35,
        radius_m: idler_r,
        width_m: 0.3,
        twin_gap_m: 0.1,
        mass_kg: 0.0,
        inertia_axial_kg_m2: 1.0,
    };
    let track = Track {
        shoes_per_side: 76,
        pitch_m: 0.15,
        shoe_pin_spacing_m: ls,
        connector_pin_spacing_m: 0.05,
        width_m: 0.4,
        pad_length_m: 0.12,
        shoe_mass_kg: 0.0,
        shoe_inertia_kg_m2: Vector3::new(0.1, 0.1, 0.1),
        connector_mass_kg: 0.0,
        connector_inertia_kg_m2: Vector3::new(0.1, 0.1, 0.1),
        connector_radius_m: 0.02,
        connector_y_m: 0.15,
        pad_thickness_m: pad,
        rubber_pad_thickness_m: 0.0,
        guide_height_m: 0.05,
        guide_width_m: 0.04,
        guide_length_m: 0.05,
        tread_friction_coefficient: None,
        bushing_stiffness_nm_per_rad: None,
        centre_y_m: 1.2,
        // The sprocket's pin circle equals the idler's wrapped pin radius: a mirror image.
        sprocket: Sprocket {
            x_m: -2.3,
            z_m: 0.35,
            pitch_radius_m: (idler_r + 0.5 * pad).hypot(0.5 * ls),
            teeth: 10,
            mass_kg: 0.0,
            inertia_axial_kg_m2: 1.0,
        },
        idler: wheel,
        tensioner: tracksim_scene::Tensioner {
            kind: TensionerKind::Spring {
                preload_n: 20e3,
                stiffness_n_per_m: 0.0,
            },
            travel_m: 2.0,
            direction_rad: 0.0,
        },
        return_rollers: vec![],
        solver: Default::default(),
        settle: Default::default(),
        instrumented_pad: None,
    };
    (vehicle, track)
}

/// Circle centres and pin-line radii (hull x, z, r) of the front wheel, the idler, the sprocket
/// and the rear wheel at the solved arm angles and idler position.
fn two_wheel_circles(v: &Vehicle, t: &Track, eq: &TrackEquilibrium) -> [[f64; 3]; 4] {
    let hin = 0.5 * t.pad_thickness_m;
    let wheel = |i: usize| {
        let st = &v.stations[i];
        let beta = eq.equilibrium.stations[i].beta_rad;
        let d = st.arm.direction.sign();
        [
            st.pivot_m.x + d * st.arm.length_m * beta.cos(),
            st.pivot_m.z - st.arm.length_m * beta.sin(),
            st.wheel.radius_m + hin,
        ]
    };
    // A shoe tangent to the idler has its pins on this circle.
    let ri = (t.idler.radius_m + hin).hypot(0.5 * t.shoe_pin_spacing_m);
    let ext = eq.sides[0].tensioner_extension_m;
    [
        wheel(0),
        [t.idler.x_m + ext, t.idler.z_m, ri],
        [t.sprocket.x_m, t.sprocket.z_m, t.sprocket.pitch_radius_m],
        wheel(1),
    ]
}

/// The direction (hull x, z) of the straight run from circle `a` to circle `b` with both on its
/// left: unit t = (cos α, sin α), left normal n, and n·(c_b − c_a) = r_b − r_a.
fn run(a: [f64; 3], b: [f64; 3]) -> [f64; 2] {
    let (dx, dz) = (b[0] - a[0], b[1] - a[1]);
    let alpha = dz.atan2(dx) - ((b[2] - a[2]) / dx.hypot(dz)).asin();
    [alpha.cos(), alpha.sin()]
}

/// (c) On the (nearly) symmetric two-wheel vehicle with a massless track, by hand from the solved
/// arm angles and idler position: the idler's balance gives `T = P/(1 + cos α)` (top run level,
/// the strand to the front wheel at α in the hull frame); the front wheel's strand force is
/// `T·(u − e)` (u up the strand, e the ground's direction forwards), so it carries `T·sin α_w` (α_w
/// the strand's angle above the ground) more than it pushes onto the ground, the rear wheel its
/// mirror with the sprocket's strand; the wheels together carry the vehicle's weight plus what
/// the strands pull the idler and sprocket down with. The front arm's moment balance about its
/// pivot (bar torque, the track's force at the wheel centre, the weights) gives its load.
/// Tolerances 1e-9: the same closed forms, the tension solved to 1e-12.
#[test]
fn the_end_wheels_of_a_symmetric_vehicle_carry_t_sin_alpha() {
    let (v, t) = two_wheel_vehicle();
    let eq = solve_with_track(&v, &t).unwrap();
    let pose = eq.equilibrium.pose;
    // Only the idler's closure extension breaks the mirror symmetry.
    assert!(pose.pitch_rad.abs() < 1e-3, "{pose:?}");
    let [w1, idler, sprocket, w2] = two_wheel_circles(&v, &t, &eq);
    let u_front = run(w1, idler);
    let u_rear = run(sprocket, w2);
    let TensionerKind::Spring { preload_n, .. } = t.tensioner.kind else {
        unreachable!()
    };
    let tension = preload_n / (1.0 + u_front[0]);
    // World up and forwards in the hull frame.
    let rot = pose.rotation();
    let up3 = rot.transpose() * Vector3::z();
    let fw3 = rot.transpose() * Vector3::x();
    let (up, e) = ([up3.x, up3.z], [fw3.x, fw3.z]);
    let dot = |a: [f64; 2], b: [f64; 2]| a[0] * b[0] + a[1] * b[1];

    let s = &eq.sides[0];
    assert!(rel(s.idler_strand_tension_n[0], tension) < 1e-9, "{s:?}");
    assert!(rel(s.idler_strand_tension_n[1], tension) < 1e-9);
    assert!(rel(s.top_strand_tension_n, tension) < 1e-9);
    assert!(rel(s.bottom_strand_tension_n, tension) < 1e-9);
    let front = &eq.stations[0];
    let expect = [tension * (u_front[0] - e[0]), tension * (u_front[1] - e[1])];
    let rear = &eq.stations[1];
    let expect_rear = [tension * (e[0] - u_rear[0]), tension * (e[1] - u_rear[1])];
    for k in 0..2 {
        assert!(
            (front.strand_force_n[k] - expect[k]).abs() < 1e-9 * tension,
            "{:?} vs {expect:?}",
            front.strand_force_n
        );
        assert!((rear.strand_force_n[k] - expect_rear[k]).abs() < 1e-9 * tension);
    }
    let sin_front = dot(u_front, up);
    assert!(
        sin_front > 0.2,
        "the strand climbs to the idler: {sin_front}"
    );
    assert!(
        (front.load_with_track_n - front.ground_push_n - tension * sin_front).abs()
            < 1e-9 * tension
    );
    assert!(
        (rear.load_with_track_n - rear.ground_push_n + tension * dot(u_rear, up)).abs()
            < 1e-9 * tension
    );

    // The idler: pulled back along the top run and down the strand; the sprocket: forwards along
    // the top run and down its strand.
    let top = [-1.0, 0.0];
    let idler_down = -tension * dot([top[0] - u_front[0], top[1] - u_front[1]], up);
    let sprocket_down = -tension * dot([u_rear[0] - top[0], u_rear[1] - top[1]], up);
    let w = vehicle_weight(&v, &t);
    let wheels: f64 = eq.stations.iter().map(|s| s.load_with_track_n).sum();
    let expect_sum = w + 2.0 * (idler_down + sprocket_down);
    assert!(rel(wheels, expect_sum) < 1e-9, "{wheels} vs {expect_sum}");

    // The front (leading) arm about its pivot, in the hull frame, moments about +y
    // (r_z·F_x − r_x·F_z): the bar's k_t·(β₀ − β) turns a leading arm's wheel down, about +y; the
    // ground's push acts along world up.
    let st = &v.stations[0];
    let beta = eq.equilibrium.stations[0].beta_rad;
    let SpringUnit::TorsionBar(bar) = st.spring else {
        unreachable!()
    };
    let kt = bar.shear_modulus_pa * std::f64::consts::PI * bar.diameter_m.powi(4)
        / (32.0 * bar.active_length_m);
    let spring = kt * (bar.free_angle_rad - beta);
    let (b, la) = (st.arm.length_m, st.arm.cg_from_pivot_m);
    let rw = [b * beta.cos(), -b * beta.sin()];
    let ra = [la * beta.cos(), -la * beta.sin()];
    let m = |r: [f64; 2], f: [f64; 2]| r[1] * f[0] - r[0] * f[1];
    let weight = |mass: f64| [-mass * G * up[0], -mass * G * up[1]];
    let push = -(spring
        + m(rw, front.strand_force_n)
        + m(rw, weight(st.wheel.mass_kg))
        + m(ra, weight(st.arm.mass_kg)))
        / m(rw, up);
    assert!(
        rel(front.ground_push_n, push) < 1e-9,
        "{} vs {push}",
        front.ground_push_n
    );
    assert!(
        rel(
            front.load_with_track_n,
            push + dot(front.strand_force_n, up)
        ) < 1e-9
    );
}

/// (d) The idler's balance along its slide, from the returned strands: `T_a·u_a + T_b·u_b`
/// along the slide balances the tensioner's `preload − k·x` at the returned extension. What is
/// left is the weight of the idler and the chain wrapped on it along the slide: on these
/// horizontal slides `W·sin(pitch)`, bounded here by the idler's weight plus a full turn of chain
/// round it, times |sin pitch|.
#[test]
fn the_strands_balance_the_tensioner_along_the_slide() {
    for name in SCENES {
        let sc = scene(name);
        let t = sc.track.clone().unwrap();
        let eq = solve_with_track(&sc.vehicle, &t).unwrap();
        let TensionerKind::Spring {
            preload_n,
            stiffness_n_per_m,
        } = t.tensioner.kind
        else {
            unreachable!()
        };
        let pitch = eq.equilibrium.pose.pitch_rad;
        let chain_per_m = (t.shoe_mass_kg + t.connector_mass_kg) * G / t.pitch_m;
        let bound = (t.idler.mass_kg * G
            + chain_per_m * std::f64::consts::TAU * (t.idler.radius_m + t.pad_thickness_m))
            * pitch.sin().abs()
            + 1e-9 * preload_n;
        let s_dir = [
            t.tensioner.direction_rad.cos(),
            t.tensioner.direction_rad.sin(),
        ];
        for s in &eq.sides {
            let spring = preload_n - stiffness_n_per_m * s.tensioner_extension_m;
            assert!(rel(s.tensioner_force_n.unwrap(), spring) < 1e-12);
            let pull: f64 = (0..2)
                .map(|k| {
                    s.idler_strand_tension_n[k]
                        * (s.idler_strand_dir[k][0] * s_dir[0]
                            + s.idler_strand_dir[k][1] * s_dir[1])
                })
                .sum();
            assert!(
                (spring + pull).abs() <= bound,
                "{name}: spring {spring}, strands {pull}, bound {bound}"
            );
            for u in s.idler_strand_dir {
                assert!((u[0].hypot(u[1]) - 1.0).abs() < 1e-12);
            }
            // Round the frictionless idler `T − w·z` is constant: the two strands differ by the
            // chain's weight per length times their height difference, to 1 % of the tension (the
            // strands' pull is taken at their tangent points, a few cm apart in height from the
            // pin line's sag).
            assert!(
                (s.idler_strand_tension_n[0] - s.idler_strand_tension_n[1]).abs()
                    < chain_per_m * 2.0 * (t.idler.radius_m + t.pad_thickness_m)
                        + 0.01 * s.idler_strand_tension_n[0],
                "{name}: {:?}",
                s.idler_strand_tension_n
            );
        }
    }
}

/// Given the tensions the tensioner gives, the given-tension solve is the same vehicle; given
/// unequal ones, the sprocket's couple changes by `R·ΔT_top + R·ΔT_bottom` (the strands' pull at
/// the pin circle, tangential to it; 0.5 %: the top run leaves the sprocket along its sagging
/// tangent, a few hundredths of a radian off the circle's) and the strand tensions are reported as
/// given.
#[test]
fn given_tensions_reproduce_the_solved_ones_and_load_the_sprocket_brake() {
    let sc = scene("paper-7wheel-torsion");
    let t = sc.track.clone().unwrap();
    let own = solve_with_track(&sc.vehicle, &t).unwrap();
    let of = |s: &TrackSideStatics| StrandTensions {
        top_n: s.top_strand_tension_n,
        bottom_n: s.bottom_strand_tension_n,
    };
    let same = PerSideStrandTensions {
        left: of(&own.sides[0]),
        right: of(&own.sides[1]),
    };
    let again = solve_with_track_tensions(&sc.vehicle, &t, same).unwrap();
    for (a, b) in again.stations.iter().zip(&own.stations) {
        assert!(rel(a.load_with_track_n, b.load_with_track_n) < 1e-8);
    }
    for s in &again.sides {
        assert_eq!(s.tension_source, TensionSource::Given);
        assert!(rel(s.idler_balance_force_n, s.tensioner_force_n.unwrap()) < 1e-7);
    }

    let dt = 2000.0;
    let split = |s: StrandTensions| StrandTensions {
        top_n: s.top_n + dt,
        bottom_n: s.bottom_n - dt,
    };
    let given = PerSideStrandTensions {
        left: split(same.left),
        right: split(same.right),
    };
    let eq = solve_with_track_tensions(&sc.vehicle, &t, given).unwrap();
    let r = t.sprocket.pitch_radius_m;
    for (s, o) in eq.sides.iter().zip(&own.sides) {
        assert!((s.top_strand_tension_n - o.top_strand_tension_n - dt).abs() < 1e-6);
        assert!((s.bottom_strand_tension_n - o.bottom_strand_tension_n + dt).abs() < 1e-6);
        let change = s.sprocket_torque_nm - o.sprocket_torque_nm;
        assert!(
            rel(change.abs(), 2.0 * dt * r) < 5e-3,
            "{change} vs {}",
            2.0 * dt * r
        );
        // The ground must then hold the difference: the track pushes the vehicle along.
        assert!(s.unbalanced_horizontal_n.abs() > dt);
    }
}

/// A fixed tensioner does not set the tension: the tensioner solve says so and names the other;
/// with given tensions it solves, and reports no spring force.
#[test]
fn a_fixed_tensioner_needs_given_tensions() {
    let sc = scene("m113-double-pin");
    let mut t = sc.track.clone().unwrap();
    t.tensioner.kind = TensionerKind::Fixed;
    match solve_with_track(&sc.vehicle, &t) {
        Err(StaticsError::NoEquilibrium(why)) => {
            assert!(why.contains("solve_with_track_tensions"), "{why}")
        }
        other => panic!("{other:?}"),
    }
    let s = StrandTensions {
        top_n: 12e3,
        bottom_n: 11e3,
    };
    let eq =
        solve_with_track_tensions(&sc.vehicle, &t, PerSideStrandTensions { left: s, right: s })
            .unwrap();
    for side in &eq.sides {
        assert!(side.tensioner_force_n.is_none());
        assert!(side.idler_balance_force_n > 0.0);
    }
}
