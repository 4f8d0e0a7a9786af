//! The ends a rod can have besides a clamp and a gripper: a constant load on a free end, and a
//! pinned end that holds its point and lets the rod turn about it.

use crate::common;

use rapier_dlo::sim::DloWorld;

/// The cosseratbench cantilever: 1 m, radius 2 cm, E = 1 MPa (EI = 0.1257 N m²), 1.257 kg,
/// no gravity, 7.5 mN down at the tip. Damped (1.5 s) so it settles in 20 s: its first
/// mode is 1.1 rad/s. Past 25 links its links are shorter than it is thick (self-collision
/// on: links within a hairpin of each other must not push each other apart), and past 50 the
/// radius shrinks to a link's length, the shortest a link may be.
fn loaded_cantilever(links: usize) -> DloWorld {
    let radius = 0.02f32.min(1.0 / links as f32);
    let scene = common::inline_scene(&format!(
        "(
            physics: (gravity: (0, 0, 0)),
            dlo: (links: {links}, length: 1.0, radius: {radius}, mass: Total(1.2566),
                  stiffness: Rigidities(bending: 0.125664, twisting: 0.0942),
                  damping_time: 1.5, fixed_end: (0, 0, 0), direction: (1, 0, 0),
                  shape: Straight),
            gripper: None,
            loads: [(at: Far, force: (0, 0, -0.0075))],
            settle_seconds: 20,
        )"
    ));
    DloWorld::new(&scene).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn a_tip_load_bends_a_cantilever_by_f_l_cubed_over_three_ei() {
    let reference = 0.0075 / (3.0 * 0.125664);
    for links in [20, 40, 100] {
        let world = loaded_cantilever(links);
        let drop = -world.dlo().point_at(&world.physics.bodies, 1.0).z as f64;
        let err = (drop - reference).abs() / reference;
        println!(
            "{links} links: tip drop {:.4} mm, F L^3 / 3 EI = {:.4} mm ({:+.3}%)",
            1e3 * drop,
            1e3 * reference,
            100.0 * (drop / reference - 1.0)
        );
        assert!(err < 0.002, "{drop} m against {reference} m");
    }
}

/// A soft cable of 1 m pinned at the top, released 5 cm aside: its tip's upward crossings of
/// the mean, s.
fn pinned_cable_crossings(links: usize, springs: &str, seconds: f32) -> (Vec<f32>, Vec<f32>) {
    let dt = 0.001;
    let scene = common::inline_scene(&format!(
        "(
            physics: (dt: {dt}, spring_integration: {springs}),
            dlo: (links: {links}, length: 1.0, radius: 0.002, mass: Total(0.0126),
                  stiffness: Rigidities(bending: 1e-7, twisting: 1e-7), damping_time: 0.0,
                  near_end: Pinned, fixed_end: (0, 0, 1.5), direction: (0.05, 0, -1),
                  shape: Straight),
            gripper: None, settle_seconds: 0, control_rate_hz: 100,
        )"
    ));
    let mut world = DloWorld::new(&scene).unwrap_or_else(|e| panic!("{e}"));
    let mut x = Vec::new();
    for _ in 0..(seconds / dt) as usize {
        world.step_physics().unwrap();
        x.push(world.dlo().point_at(&world.physics.bodies, 1.0).x);
    }
    let mean = x.iter().sum::<f32>() / x.len() as f32;
    let crossings = (1..x.len())
        .filter(|&i| x[i - 1] < mean && x[i] >= mean)
        .map(|i| i as f32 * dt)
        .collect();
    (crossings, x)
}

#[test]
fn a_cable_pinned_at_the_top_swings_at_the_hanging_chains_frequency() {
    // Bernoulli's hanging chain: omega = (j_01 / 2) sqrt(g / L), j_01 = 2.4048.
    let reference = 2.0 * std::f32::consts::PI / (1.2024 * 9.81f32.sqrt());
    let (crossings, x) = pinned_cable_crossings(20, "SecondOrder", 10.0);
    let cycles = crossings.len() - 1;
    let period = (crossings[cycles] - crossings[0]) / cycles as f32;
    let swing = |part: &[f32]| part.iter().fold(0.0f32, |a, &v| a.max(v.abs()));
    let (first, last) = (swing(&x[..2000]), swing(&x[x.len() - 2000..]));
    println!(
        "pinned cable: period {period:.4} s over {cycles} cycles, Bernoulli {reference:.4} s \
         ({:+.3}%); tip swing {:.2} -> {:.2} mm",
        100.0 * (period / reference - 1.0),
        1e3 * first,
        1e3 * last
    );
    assert!((period / reference - 1.0).abs() < 0.003, "{period} s");
    // The pin holds no moment: the cable swings about it with nothing to stop it.
    assert!(last > 0.9 * first, "{first} -> {last}");
}
