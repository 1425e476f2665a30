//! Diagnostic: solver contacts by pair of body kinds after 1 s of settling (scene from the first
//! argument). `cargo run --release -p tracksim-sim --example contact_probe -- scenes/paper-7wheel-torsion.toml`
use std::collections::BTreeMap;
fn main() {
    let path = std::env::args()
        .nth(1)
        .unwrap_or("scenes/paper-7wheel-torsion.toml".into());
    let scene = tracksim_scene::load(&path).unwrap();
    let mut sim = tracksim_sim::Simulation::new(&scene, &Default::default()).unwrap();
    for _ in 0..240 {
        sim.step().unwrap();
    }
    let kinds: Vec<(String, rapier3d_f64::math::Vector)> = sim
        .bodies()
        .map(|b| {
            let k = b
                .name
                .trim_end_matches(|c: char| c.is_ascii_digit())
                .trim_end_matches(['_', 'L', 'R'])
                .to_string();
            let p = b.pose.translation.vector;
            (k, rapier3d_f64::math::Vector::new(p.x, p.y, p.z))
        })
        .collect();
    let w = sim.world();
    let kind_of = |h: rapier3d_f64::prelude::RigidBodyHandle| -> String {
        if w.bodies[h].is_fixed() {
            return "ground".into();
        }
        let t = w.bodies[h].translation();
        kinds
            .iter()
            .min_by(|a, b| (a.1 - t).length().partial_cmp(&(b.1 - t).length()).unwrap())
            .unwrap()
            .0
            .clone()
    };
    let mut count: BTreeMap<(String, String), (usize, usize, usize)> = BTreeMap::new();
    for pair in w.narrow_phase.contact_pairs() {
        let (c1, c2) = (&w.colliders[pair.collider1], &w.colliders[pair.collider2]);
        let (k1, k2) = (kind_of(c1.parent().unwrap()), kind_of(c2.parent().unwrap()));
        let key = if k1 < k2 { (k1, k2) } else { (k2, k1) };
        let e = count.entry(key).or_default();
        e.0 += 1;
        for m in pair.manifolds() {
            e.1 += m.points.len();
            e.2 += m.data.solver_contacts.len();
        }
    }
    println!("pair: pairs, manifold points, solver contacts");
    for (k, v) in &count {
        println!("{:?}: {:?}", k, v);
    }
}
