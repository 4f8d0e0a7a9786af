//! An extensible rod against closed forms: a rod hanging under its own weight stretches
//! `W L / 2 EA`, one pulled at its tip `F L / EA`, and released it vibrates along its axis at
//! the fixed-free rod's first longitudinal frequency `sqrt(EA / mu) / 4 L`.

use crate::common;

use rapier_dlo::Scene;
use rapier_dlo::scene::{
    Count, MultibodySolver, NonNegative, Positive, SpringIntegration, Stretch,
};
use rapier_dlo::sim::DloWorld;
use rapier3d::math::Vector;

const LENGTH: f32 = 0.5;
const MASS: f32 = 0.047;
/// Soft enough that the stretch is a millimetre or more, where f32 positions resolve it.
const AXIAL_RIGIDITY: f32 = 100.0;

/// A rod clamped at (0, 0, 0.8) hanging straight down, no gripper, gravity `g` along -z.
fn hanging_rod(links: usize, damping_time: f32, g: f32) -> Scene {
    let mut scene = common::inline_scene(&format!(
        "(
            physics: (dt: 0.016666668, gravity: (0.0, 0.0, {})),
            dlo: (
                links: {links}, length: {LENGTH}, radius: 0.002, mass: Total({MASS}),
                stiffness: Rigidities(bending: 0.01, twisting: 0.008),
                stretch: AxialRigidity({AXIAL_RIGIDITY}),
                damping_time: {damping_time},
                fixed_end: (0.0, 0.0, 0.8), direction: (0.0, 0.0, -1.0), shape: Straight,
            ),
            gripper: None,
            settle_seconds: 3.0,
            duration: 0.0,
        )",
        -g
    ));
    scene.dlo.links = Count::new(links).unwrap();
    scene
}

fn tip(world: &DloWorld) -> Vector {
    world.dlo().point_at(&world.physics.bodies, LENGTH)
}

/// How far below its rest length the tip of the settled rod hangs, m.
fn settled_stretch(world: &DloWorld) -> f32 {
    (0.8 - LENGTH) - tip(world).z
}

#[test]
fn a_hanging_rod_stretches_by_its_weight_over_twice_its_axial_rigidity() {
    let expected = MASS * 9.81 * LENGTH / (2.0 * AXIAL_RIGIDITY);
    for (links, solver) in [
        (20, MultibodySolver::Articulated),
        (20, MultibodySolver::Dense),
        (50, MultibodySolver::Articulated),
    ] {
        let mut scene = hanging_rod(links, 0.02, 9.81);
        scene.physics.multibody_solver = solver;
        let world = DloWorld::new(&scene).unwrap_or_else(|e| panic!("{e}"));
        let stretch = settled_stretch(&world);
        let err = (stretch - expected).abs() / expected;
        println!(
            "{links} links, {solver:?}: {:.4} mm, W L / 2 EA = {:.4} mm ({:+.3}%); joints' sum {:.4} mm",
            1e3 * stretch,
            1e3 * expected,
            100.0 * (stretch / expected - 1.0),
            1e3 * world.dlo().elongation(&world.physics.bodies)
        );
        assert!(err < 0.01, "{stretch} m against {expected} m");
        // The stretch is modelled: the joints' lateral gaps stay closed.
        assert!(world.max_joint_gap() < 1e-6, "{}", world.max_joint_gap());
    }
}

#[test]
fn a_tip_load_stretches_the_rod_by_f_l_over_ea() {
    // No gravity; a 2 N pull on the last link along the rod. The last half link is rigid, so a
    // rod of N links stretches F (L - l/2) / EA: 0.5% short of the continuum at 100 links.
    let force = 2.0;
    let expected = force * LENGTH / AXIAL_RIGIDITY;
    let mut world = DloWorld::new(&hanging_rod(100, 0.02, 0.0)).unwrap_or_else(|e| panic!("{e}"));
    let last = *world.dlo().links().last().unwrap();
    world.physics.bodies[last].add_force(Vector::new(0.0, 0.0, -force), true);
    for _ in 0..180 {
        world.step_physics().unwrap();
    }
    let stretch = settled_stretch(&world);
    let err = (stretch - expected).abs() / expected;
    println!(
        "tip load {force} N: {:.4} mm, F L / EA = {:.4} mm ({:+.3}%)",
        1e3 * stretch,
        1e3 * expected,
        100.0 * (stretch / expected - 1.0)
    );
    assert!(err < 0.01, "{stretch} m against {expected} m");
}

#[test]
fn a_released_rod_vibrates_at_the_first_longitudinal_frequency() {
    // Stretched by its weight at the default step, then released without gravity or
    // damping at a fine step: the tip oscillates about the rest length.
    let mut world = DloWorld::new(&hanging_rod(20, 0.0, 9.81)).unwrap_or_else(|e| panic!("{e}"));
    let dt = 1e-4;
    world.physics.gravity = Vector::ZERO;
    world.physics.integration_parameters.dt = dt;
    let rest = 0.8 - LENGTH;
    let mut upward_crossings = Vec::new();
    let mut below = tip(&world).z - rest;
    for step in 1..=3000 {
        world.step_physics().unwrap();
        let offset = tip(&world).z - rest;
        if below < 0.0 && offset >= 0.0 {
            // Linear interpolation between the two samples.
            let t = (step as f32 - offset / (offset - below)) * dt;
            upward_crossings.push(t);
        }
        below = offset;
    }
    assert!(upward_crossings.len() >= 3, "{upward_crossings:?}");
    let periods = upward_crossings.len() - 1;
    let period = (upward_crossings[periods] - upward_crossings[0]) / periods as f32;
    let mu = MASS / LENGTH;
    let expected = (AXIAL_RIGIDITY / mu).sqrt() / (4.0 * LENGTH);
    let err = (1.0 / period - expected).abs() / expected;
    println!(
        "axial vibration: {:.3} Hz, sqrt(EA / mu) / 4L = {expected:.3} Hz ({:+.2}%) over {periods} periods",
        1.0 / period,
        100.0 * (1.0 / period / expected - 1.0)
    );
    assert!(err < 0.02, "{} Hz against {expected} Hz", 1.0 / period);
}

#[test]
fn a_section_rope_stretches_as_a_solid_rod_of_its_bending_material() {
    // E A = 4 EI / r^2: 0.01 N m^2 over a 2 mm radius is 10 kN.
    let mut scene = hanging_rod(20, 0.02, 9.81);
    scene.dlo.stretch = Stretch::Section;
    let world = DloWorld::new(&scene).unwrap_or_else(|e| panic!("{e}"));
    let c = world.dlo().constants();
    assert!((c.axial_rigidity.unwrap() - 1.0e4).abs() < 1.0);
    let expected = MASS * 9.81 * LENGTH / (2.0 * 1.0e4);
    let stretch = world.dlo().elongation(&world.physics.bodies);
    println!(
        "section rope: {:.3} um, W L / 2 EA = {:.3} um",
        1e6 * stretch,
        1e6 * expected
    );
    // Micrometres at 0.3-0.8 m are a few f32 steps per joint: 10%, not 1%.
    assert!((stretch - expected).abs() < 0.1 * expected, "{stretch}");
}

/// The amplitude of the first longitudinal mode in `samples` (one every `dt`) over two periods
/// of `omega` at their start and at their end, by least squares on `a cos + b sin + c`: the
/// higher modes riding on it beat against it and would move a peak-to-peak reading.
fn first_mode_swing(samples: &[f32], dt: f32, omega: f32) -> (f32, f32) {
    let window = (2.0 * 2.0 * std::f32::consts::PI / omega / dt).round() as usize;
    let fit = |from: usize| {
        let (mut normal, mut rhs) = (
            nalgebra::Matrix3::<f64>::zeros(),
            nalgebra::Vector3::zeros(),
        );
        for (i, &x) in samples[from..from + window].iter().enumerate() {
            let t = ((from + i) as f32 * dt * omega) as f64;
            let basis = nalgebra::Vector3::new(t.cos(), t.sin(), 1.0);
            normal += basis * basis.transpose();
            rhs += basis * x as f64;
        }
        let c = normal.lu().solve(&rhs).expect("a full-rank fit");
        c[0].hypot(c[1]) as f32
    };
    (fit(0), fit(samples.len() - window))
}

#[test]
fn second_order_springs_keep_the_axial_vibration_of_a_rod_released_unstretched() {
    // Released unstretched under its weight with no damping, the rod swings along its axis
    // about its static stretch for ever. At dt 1 ms (omega h = 0.1) the backward-Euler step
    // loses a quarter of the swing per cycle.
    let dt = 0.001;
    let omega =
        2.0 * std::f32::consts::PI * (AXIAL_RIGIDITY / (MASS / LENGTH)).sqrt() / (4.0 * LENGTH);
    let swing = |springs: SpringIntegration| {
        let mut scene = hanging_rod(20, 0.0, 9.81);
        scene.settle_seconds = NonNegative::new(0.0).unwrap();
        scene.physics.dt = Positive::new(dt).unwrap();
        scene.physics.spring_integration = springs;
        let mut world = DloWorld::new(&scene).unwrap_or_else(|e| panic!("{e}"));
        let mut stretch = Vec::new();
        for _ in 0..2000 {
            world.step_physics().unwrap();
            stretch.push((0.8 - LENGTH) - tip(&world).z);
        }
        first_mode_swing(&stretch, dt, omega)
    };
    let (first, last) = swing(SpringIntegration::SecondOrder);
    let (first_be, last_be) = swing(SpringIntegration::BackwardEuler);
    println!(
        "first longitudinal mode over 2 s (32 cycles): SecondOrder {:.4} -> {:.4} mm ({:+.2}%); BackwardEuler {:.4} -> {:.4} mm",
        1e3 * first,
        1e3 * last,
        100.0 * (last / first - 1.0),
        1e3 * first_be,
        1e3 * last_be
    );
    assert!((last / first - 1.0).abs() < 0.01, "{first} -> {last}");
    assert!(last_be / first_be < 0.01, "{first_be} -> {last_be}");
}

#[test]
fn velocity_damping_damps_the_axial_vibration_at_half_its_rate() {
    // The undamped swing of the test above, with `dlo.velocity_damping` c: damping in
    // proportion to mass takes every mode down as exp(-c t / 2), whatever its frequency.
    let (dt, c) = (0.001, 1.0);
    let omega =
        2.0 * std::f32::consts::PI * (AXIAL_RIGIDITY / (MASS / LENGTH)).sqrt() / (4.0 * LENGTH);
    let mut scene = hanging_rod(20, 0.0, 9.81);
    scene.settle_seconds = NonNegative::new(0.0).unwrap();
    scene.physics.dt = Positive::new(dt).unwrap();
    scene.physics.spring_integration = SpringIntegration::SecondOrder;
    scene.dlo.velocity_damping = NonNegative::new(c).unwrap();
    let mut world = DloWorld::new(&scene).unwrap_or_else(|e| panic!("{e}"));
    let mut stretch = Vec::new();
    for _ in 0..2000 {
        world.step_physics().unwrap();
        stretch.push((0.8 - LENGTH) - tip(&world).z);
    }
    let (first, last) = first_mode_swing(&stretch, dt, omega);
    // The two fits' windows are two periods long, at the run's start and end.
    let window = 2.0 * 2.0 * std::f32::consts::PI / omega;
    let expected = (-0.5 * c * (2000.0 * dt - window)).exp();
    println!(
        "velocity damping {c}/s: the swing kept {:.4} of itself, exp(-c t / 2) = {expected:.4}",
        last / first
    );
    assert!(
        (last / first / expected - 1.0).abs() < 0.02,
        "{first} -> {last}, against {expected}"
    );
}

#[test]
fn a_rod_laid_stretched_as_it_hangs_starts_in_equilibrium() {
    // `dlo.rest_arc_length`: the polyline through the hanging rod's material points, each at
    // its rest arc length, stretched by the weight below it (strain w (L - s) / EA). Released
    // there without damping, the rod barely moves; laid unstretched, it swings 1.15 mm.
    let (links, dt) = (20, 0.001);
    let w = MASS * 9.81 / LENGTH;
    let depth = |s: f32| s + w * (LENGTH * s - 0.5 * s * s) / AXIAL_RIGIDITY;
    let points: Vec<String> = (1..=links)
        .map(|k| {
            format!(
                "(0.0, 0.0, {})",
                0.8 - depth(k as f32 * LENGTH / links as f32)
            )
        })
        .collect();
    let rest: Vec<String> = (1..=links)
        .map(|k| format!("{}", k as f32 * LENGTH / links as f32))
        .collect();
    let mut scene = hanging_rod(links, 0.0, 9.81);
    scene.settle_seconds = NonNegative::new(0.0).unwrap();
    scene.physics.dt = Positive::new(dt).unwrap();
    scene.physics.spring_integration = SpringIntegration::SecondOrder;
    let text = format!(
        "(
            dlo: (radius: 0.002, stretch: AxialRigidity({AXIAL_RIGIDITY}), fixed_end: (0.0, 0.0, 0.8),
                  direction: (0.0, 0.0, -1.0), shape: Polyline([{}]), rest_arc_length: [{}]),
            gripper: None,
        )",
        points.join(", "),
        rest.join(", ")
    );
    let laid = rapier_dlo::Scene::from_ron_str("laid.ron", &text).unwrap_or_else(|e| panic!("{e}"));
    scene.dlo.shape = laid.dlo.shape;
    scene.dlo.rest_arc_length = laid.dlo.rest_arc_length;
    let mut world = DloWorld::new(&scene).unwrap_or_else(|e| panic!("{e}"));
    let expected = MASS * 9.81 * LENGTH / (2.0 * AXIAL_RIGIDITY);
    let start = settled_stretch(&world);
    let mut stretch = Vec::new();
    for _ in 0..1000 {
        world.step_physics().unwrap();
        stretch.push(settled_stretch(&world));
    }
    let (lo, hi) = stretch
        .iter()
        .fold((f32::MAX, f32::MIN), |(lo, hi), &s| (lo.min(s), hi.max(s)));
    println!(
        "laid stretched: starts {:.4} mm (W L / 2 EA = {:.4} mm), then {:.4}..{:.4} mm over 1 s",
        1e3 * start,
        1e3 * expected,
        1e3 * lo,
        1e3 * hi
    );
    assert!(
        (start - expected).abs() / expected < 0.01,
        "{start} vs {expected}"
    );
    assert!(hi - lo < 0.05 * expected, "swings {} m", hi - lo);
}

#[test]
fn a_rope_laid_stretched_around_a_curve_starts_on_it() {
    // A quarter circle of radius 0.2 m, 20 links, each span 2% longer than its link: every
    // joint, halfway across its stretch, starts on its polyline point. A joint slides along
    // its parent's axis, so links laid along their chords with the stretch between centres
    // drifted inwards (0.9 mm over a half-turn of a 50-link cable at 1.3%).
    let (links, radius, strain) = (20, 0.2_f32, 0.02_f32);
    let link = LENGTH / links as f32;
    let point = |k: usize| {
        let turn = (1.0 + strain) * k as f32 * link / radius;
        Vector::new(radius * turn.sin(), 0.0, 0.8 - radius * (1.0 - turn.cos()))
    };
    let polyline: Vec<String> = (1..=links)
        .map(|k| {
            let p = point(k);
            format!("({}, {}, {})", p.x, p.y, p.z)
        })
        .collect();
    let rest: Vec<String> = (1..=links)
        .map(|k| format!("{}", k as f32 * link))
        .collect();
    let text = format!(
        "(
            dlo: (radius: 0.002, stretch: AxialRigidity({AXIAL_RIGIDITY}), fixed_end: (0.0, 0.0, 0.8),
                  direction: (1.0, 0.0, 0.0), shape: Polyline([{}]), rest_arc_length: [{}]),
            gripper: None,
        )",
        polyline.join(", "),
        rest.join(", ")
    );
    let laid = Scene::from_ron_str("curve.ron", &text).unwrap_or_else(|e| panic!("{e}"));
    let mut scene = hanging_rod(links, 0.0, 0.0);
    scene.settle_seconds = NonNegative::new(0.0).unwrap();
    scene.dlo.fixed_end = laid.dlo.fixed_end;
    scene.dlo.direction = laid.dlo.direction;
    scene.dlo.shape = laid.dlo.shape;
    scene.dlo.rest_arc_length = laid.dlo.rest_arc_length;
    let world = DloWorld::new(&scene).unwrap_or_else(|e| panic!("{e}"));
    let poses = world.link_poses();
    let ends = |k: usize| {
        let p = &poses[7 * k..7 * k + 7];
        let rotation = rapier3d::math::Rotation::from_xyzw(p[3], p[4], p[5], p[6]);
        let axis = rotation * Vector::X * (0.5 * link);
        let centre = Vector::new(p[0], p[1], p[2]);
        (centre - axis, centre + axis)
    };
    let mut worst: f32 = 0.0;
    for k in 1..links {
        let midpoint = 0.5 * (ends(k - 1).1 + ends(k).0);
        worst = worst.max(midpoint.distance(point(k)));
    }
    assert!(worst < 5e-6, "a joint starts {worst} m off its point");
}
