//! Diagnostic: what keeps a tracked vehicle from resting. Steps a scene from the analytic pose and
//! prints, every `EVERY` s, the largest speed per body kind and the fastest bodies. `WATCH=a,b`
//! (from `FROM` s) prints those bodies every step: position, roll/pitch/yaw, velocities, over soil
//! their loaded area and vertical soil force, their solver contacts, and with `ROWS=dx` the loaded
//! node rows within `dx` of a watched shoe (x, nodes, force, sinkage range). `CONTACTS=a,b` prints
//! those bodies' contact forces per partner at the end, with `MANIFOLDS=1` each manifold's normal
//! and its points' distance and force.
//! `cargo run --release -p tracksim-sim --example rest_probe -- scenes/paper-7wheel-torsion.toml 4`

use std::collections::BTreeMap;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = args
        .get(1)
        .map(String::as_str)
        .unwrap_or("scenes/paper-7wheel-torsion.toml");
    let max: f64 = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(3.0);
    let scene = tracksim_scene::load(path).unwrap_or_else(|e| panic!("{e}"));
    let mut opts = tracksim_sim::SimOptions {
        initial_pose: Some(tracksim_scene::InitialPose::Statics),
        ..Default::default()
    };
    if let Ok(v) = std::env::var("TRACKD") {
        let v: f64 = v.parse().unwrap();
        opts.aids.track_linear_damping_per_s = v;
        opts.aids.track_angular_damping_per_s = v;
    }
    if let Ok(v) = std::env::var("ARMZ") {
        opts.aids.arm_damping_ratio = v.parse().unwrap();
    }
    let every: f64 = std::env::var("EVERY")
        .ok()
        .map(|v| v.parse().unwrap())
        .unwrap_or(0.5);
    let mut sim = tracksim_sim::Simulation::new(&scene, &opts).unwrap_or_else(|e| panic!("{e}"));
    // Map world bodies to names by their pose.
    let names: Vec<(String, rapier3d_f64::prelude::RigidBodyHandle)> = sim
        .bodies()
        .map(|b| {
            let p = b.pose.translation.vector;
            let h = sim
                .world()
                .bodies
                .iter()
                .min_by(|a, c| {
                    let da = (a.1.translation() - rapier3d_f64::math::Vector::new(p.x, p.y, p.z))
                        .length();
                    let dc = (c.1.translation() - rapier3d_f64::math::Vector::new(p.x, p.y, p.z))
                        .length();
                    da.partial_cmp(&dc).unwrap()
                })
                .unwrap()
                .0;
            (b.name.to_string(), h)
        })
        .collect();
    let start: Vec<_> = names
        .iter()
        .map(|(_, h)| sim.world().bodies[*h].translation())
        .collect();
    let wall = Instant::now();
    let mut next = every;
    while sim.time_s() < max {
        sim.step().unwrap_or_else(|e| panic!("{e}"));
        if let Ok(w) = std::env::var("WATCH") {
            let from: f64 = std::env::var("FROM")
                .map(|v| v.parse().unwrap())
                .unwrap_or(0.0);
            if sim.time_s() >= from {
                let mut line = format!("{:.4}", sim.time_s());
                for name in w.split(',') {
                    let h = names.iter().find(|(n, _)| n == name).unwrap().1;
                    let b = &sim.world().bodies[h];
                    line += &format!(
                        " {name} x{:.4} y{:.6} z{:.6} vz{:+.2e} vx{:+.2e} vy{:+.2e} wy{:+.2e} rpy{:+.4?}",
                        b.translation().x,
                        b.translation().y,
                        b.translation().z,
                        b.linvel().z,
                        b.linvel().x,
                        b.linvel().y,
                        b.angvel().y,
                        {
                            // Roll, pitch and yaw, degrees: R = Rz(yaw)·Ry(pitch)·Rx(roll), as
                            // the hull's sensors read them.
                            let (yaw, pitch, roll) = b
                                .rotation()
                                .to_euler(rapier3d_f64::parry::glamx::EulerRot::ZYX);
                            [roll.to_degrees(), pitch.to_degrees(), yaw.to_degrees()]
                        }
                    );
                    if let Some(soil) = sim.soil()
                        && let Some((_, st)) = soil.body_states().find(|(n, _)| *n == name)
                    {
                        line += &format!(" A{:.4} fz{:.0}", st.contact_area_m2, st.force_n[2]);
                    }
                    let contacts: usize = sim
                        .world()
                        .narrow_phase
                        .contact_pairs()
                        .filter(|p| {
                            let c1 = sim.world().colliders[p.collider1].parent();
                            let c2 = sim.world().colliders[p.collider2].parent();
                            (c1 == Some(h) || c2 == Some(h)) && p.has_any_active_contact()
                        })
                        .map(|p| {
                            p.manifolds()
                                .iter()
                                .map(|m| m.data.solver_contacts.len())
                                .sum::<usize>()
                        })
                        .sum();
                    line += &format!(" c{contacts}");
                    if let Ok(r) = std::env::var("ROWS")
                        && name.starts_with("shoe")
                        && let Some(soil) = sim.soil()
                    {
                        // Node rows (x, summed force, min/max sinkage) under this shoe's x range.
                        let x0: f64 = r.parse().unwrap();
                        let mut rows: BTreeMap<i64, (f64, f64, f64, usize)> = BTreeMap::new();
                        for nc in soil.grids()[0].node_contacts() {
                            let (x, y) = (nc.point.x, nc.point.y);
                            if y < 0.0 && (x - b.translation().x).abs() < x0 {
                                let e = rows
                                    .entry((x * 1000.0).round() as i64)
                                    .or_insert((0.0, 1.0, 0.0, 0));
                                e.0 += nc.force.z;
                                e.1 = e.1.min(nc.sinkage_m);
                                e.2 = e.2.max(nc.sinkage_m);
                                e.3 += 1;
                            }
                        }
                        for (x, (f, a, m, n)) in rows {
                            line += &format!(" [{x} {n} {f:.0}N {:.2}-{:.2}mm]", a * 1e3, m * 1e3);
                        }
                    }
                }
                println!("{line}");
            }
        }
        if sim.time_s() + 1e-9 >= next {
            next += every;
            let mut per_kind: BTreeMap<String, (f64, String, f64)> = BTreeMap::new();
            for (i, (n, h)) in names.iter().enumerate() {
                let b = &sim.world().bodies[*h];
                let v = b.linvel().length();
                let d = (b.translation() - start[i]).length();
                let kind: String = n.split('_').next().unwrap().to_string();
                let e = per_kind.entry(kind).or_insert((0.0, String::new(), 0.0));
                if v > e.0 {
                    e.0 = v;
                    e.1 = n.clone();
                }
                e.2 = f64::max(e.2, d);
            }
            let s: Vec<String> = per_kind
                .iter()
                .map(|(k, (v, n, d))| format!("{k} {v:.1e} ({n}) d{:.2}mm", 1e3 * d))
                .collect();
            let mut all: Vec<(f64, String)> = names
                .iter()
                .map(|(n, h)| {
                    let b = &sim.world().bodies[*h];
                    let v = b.linvel();
                    let t = b.translation();
                    (
                        v.length(),
                        format!(
                            "{n} v({:+.1e},{:+.1e},{:+.1e}) w({:+.1e}) at x{:+.2} z{:.3}",
                            v.x,
                            v.y,
                            v.z,
                            b.angvel().y,
                            t.x,
                            t.z
                        ),
                    )
                })
                .collect();
            all.sort_by(|a, b| b.0.partial_cmp(&a.0).unwrap());
            if std::env::var("TOP").is_ok() {
                for (_, s) in all.iter().take(8) {
                    println!("    {s}");
                }
            }
            println!(
                "t {:.2} gap {:.3} mm pen {:.2} | {}",
                sim.time_s(),
                1e3 * sim.max_pin_gap_m().unwrap_or(0.0),
                1e3 * sim.max_penetration_m(),
                s.join(" | ")
            );
        }
    }
    print_contacts(&sim, &names);
    println!(
        "{:.2} s wall for {:.2} s sim",
        wall.elapsed().as_secs_f64(),
        sim.time_s()
    );
}

/// Contact forces on chosen bodies (`CONTACTS=connector_L44,…`): per partner, world x, y and z, N.
fn print_contacts(
    sim: &tracksim_sim::Simulation,
    names: &[(String, rapier3d_f64::prelude::RigidBodyHandle)],
) {
    if let Ok(w) = std::env::var("CONTACTS") {
        let world = sim.world();
        let dt = sim.dt_s();
        for name in w.split(',') {
            let h = names.iter().find(|(n, _)| n == name).unwrap().1;
            let mut line = format!("{name}:");
            for c in world.bodies[h].colliders() {
                for pair in world.contact_pairs_with(*c) {
                    let f = pair.total_impulse() / dt;
                    // The impulse acts on collider2: on this body's side, flip if it is collider1.
                    let f = if pair.collider2 == *c { f } else { -f };
                    if f.length() < 1.0 {
                        continue;
                    }
                    let other = if pair.collider1 == *c {
                        pair.collider2
                    } else {
                        pair.collider1
                    };
                    let ob = world.colliders[other].parent().unwrap();
                    let on = names
                        .iter()
                        .find(|(_, h)| *h == ob)
                        .map(|(n, _)| n.as_str())
                        .unwrap_or("ground");
                    line += &format!(" {on} ({:+.0}, {:+.1}, {:+.0})", f.x, f.y, f.z);
                    if std::env::var("MANIFOLDS").is_ok() {
                        for m in pair.manifolds() {
                            let n = m.data.normal;
                            let d: Vec<String> = m
                                .points
                                .iter()
                                .map(|p| format!("{:.4}@{:.0}", p.dist, p.data.impulse / dt))
                                .collect();
                            line += &format!(
                                " [n({:+.2},{:+.2},{:+.2}) {}]",
                                n.x,
                                n.y,
                                n.z,
                                d.join(" ")
                            );
                        }
                    }
                }
            }
            println!("{line}");
        }
    }
}
