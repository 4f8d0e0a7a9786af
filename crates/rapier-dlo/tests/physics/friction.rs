//! Friction against closed forms: the capstan equation over a fixed cylinder, the critical
//! angle of an incline, and the hanging length at which a rope slides off a table edge.
//!
//! Rapier has one friction coefficient (static and kinetic alike) and combines the two
//! colliders' by their average; the tests give the rope and the obstacle the same `mu`. The
//! force ratio is read while the rope slips slowly, which with one coefficient is the ratio at
//! the onset of slip.

use crate::common;

use rapier_dlo::scene::HeldEnd;
use rapier_dlo::sim::DloWorld;
use rapier3d::math::Vector;
use std::f32::consts::PI;

/// Mass per length of the test rope, kg/m.
const RHO: f32 = 0.5;
/// Height of the cylinder's axis, m.
const AXIS_Z: f32 = 0.3;
/// The cylinder's radius plus the rope's, and half a millimetre to start clear of it, m.
const WRAP: f32 = 0.03 + 0.004 + 0.0005;
const G: f32 = 9.81;

/// A soft 0.8 m rope (EI 1e-4 N m^2) draped over a horizontal cylinder (a capsule along y, radius 3 cm, axis at
/// 0.3 m) with friction `mu` on both, held at its first end by a gripper and hanging free at
/// the other. It starts wrapped by `wrap` radians: for pi, it rises from the gripper below the
/// cylinder's left side, over the top and down the right; for pi / 2, the gripper is level
/// with the top, to the left.
fn capstan_scene(mu: f32, wrap: f32) -> rapier_dlo::Scene {
    let (start, first) = if wrap > 0.75 * PI {
        ([-WRAP, 0.0, 0.12], 180.0_f32)
    } else {
        ([-0.2, 0.0, AXIS_Z + WRAP], 90.0)
    };
    let around = (0..=12)
        .map(|k| (first - k as f32 * first / 12.0).to_radians())
        .map(|a| format!("({}, 0, {})", WRAP * a.cos(), AXIS_Z + WRAP * a.sin()));
    let points: Vec<String> = around.chain([format!("({WRAP}, 0, 0)")]).collect();
    let [x, y, z] = start;
    common::inline_scene(&format!(
        "(
            dlo: (links: 40, length: 0.8, radius: 0.004, mass: LinearDensity({RHO}),
                  stiffness: Rigidities(bending: {ei}, twisting: {ei}),
                  damping_time: 0.05, friction: {mu}, fixed_end: ({x}, {y}, {z}),
                  shape: Polyline([{}])),
            gripper: None,
            near_gripper: (speed_limit: 0.2),
            obstacles: [Capsule(a: (0, -0.1, {AXIS_Z}), b: (0, 0.1, {AXIS_Z}), radius: 0.03,
                                friction: {mu})],
            control_rate_hz: 20,
            settle_seconds: 2,
        )",
        points.join(", "),
        ei = 1e-4,
    ))
}

/// The capstan equation for a heavy rope slipping over a cylinder of radius `r` towards the
/// load: from the hold side's departure at angle `from` (radians from the horizontal, on the
/// cylinder's circle, decreasing towards the load side's departure at 0), the tension obeys
/// `dT/dpsi = mu (T + w r sin phi) - w r cos phi` with `phi = from - psi` (the friction of the
/// normal force the tension and the weight press on the cylinder, and the weight along the
/// rope). Linear in the hold tension: returns `(a, b)` with `T_load = a T_hold + b`. For a
/// weightless rope `a = exp(mu from)`, `b = 0`: the textbook capstan.
fn heavy_capstan(mu: f32, from: f32, w: f32, r: f32) -> (f64, f64) {
    let (mu, from, w, r) = (mu as f64, from as f64, w as f64, r as f64);
    let integrate = |t0: f64| {
        let n = 2000;
        let h = from / n as f64;
        let f = |psi: f64, t: f64| {
            let phi = from - psi;
            mu * (t + w * r * phi.sin()) - w * r * phi.cos()
        };
        let mut t = t0;
        for i in 0..n {
            let psi = i as f64 * h;
            let k1 = f(psi, t);
            let k2 = f(psi + 0.5 * h, t + 0.5 * h * k1);
            let k3 = f(psi + 0.5 * h, t + 0.5 * h * k2);
            let k4 = f(psi + h, t + h * k3);
            t += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
        t
    };
    let b = integrate(0.0);
    (integrate(1.0) - b, b)
}

#[test]
fn the_heavy_capstan_is_the_textbook_one_for_a_weightless_rope() {
    let (a, b) = heavy_capstan(0.3, PI, 0.0, 0.03);
    // (Within the f32 rounding of its inputs.)
    assert!((a / (0.3 * std::f64::consts::PI).exp() - 1.0).abs() < 1e-6 && b.abs() < 1e-12);
    // The weight over the top presses on the cylinder: more friction, a lower hold.
    let (heavy_a, heavy_b) = heavy_capstan(0.3, PI, 2.0, 0.03);
    assert!((1.0 - heavy_b) / heavy_a < 1.0 / a, "{heavy_a} {heavy_b}");
}

/// What one slipping run measured: the hold and load tensions where the rope leaves the
/// cylinder, averaged over the slip, and the angle the hold side leaves at.
struct Slip {
    hold: f32,
    load: f32,
    from: f32,
}

/// Drapes the rope, holds it for a second, then pays it out towards the load at 1 cm/s (up
/// for a wrap of pi, towards the cylinder for pi / 2) and averages the tensions over 5 s of
/// steady slip, from 2 s after the gripper starts.
fn slip(mu: f32, wrap: f32) -> Slip {
    let mut world = DloWorld::new(&capstan_scene(mu, wrap)).unwrap();
    let w = RHO * G;
    let vertical_hold = wrap > 0.75 * PI;
    let pay_out = if vertical_hold {
        [0.0, 0.0, 0.01]
    } else {
        [0.01, 0.0, 0.0]
    };
    let (mut hold, mut load, mut from, mut samples) = (0.0, 0.0, 0.0, 0);
    let period = world.control_period();
    for k in 0..(8.0 / period).round() as usize {
        let command = if (k as f32) * period < 1.0 {
            [0.0; 3]
        } else {
            pay_out
        };
        world.step_command(&command).unwrap();
        if (k as f32) * period < 3.0 {
            continue;
        }
        let dlo = world.dlo();
        let bodies = &world.physics.bodies;
        let force = dlo
            .gripper_force(
                bodies,
                &world.physics.impulse_joints,
                HeldEnd::Near,
                world.integration_parameters(),
            )
            .unwrap();
        let grip = dlo.gripper_pose(bodies, HeldEnd::Near).unwrap().translation;
        let end = *world.features().last().unwrap();
        // The hold side hangs straight down from the cylinder's left side (wrap pi), or sags
        // from its top to the gripper level with it (wrap pi / 2): the gripper carries part of
        // that span's weight, the cylinder the rest, so the rope leaves it a little past the
        // top, pulled along the sagging span's end.
        let (t_hold, leaves) = if vertical_hold {
            (-force.z + w * (AXIS_Z - grip.z), PI)
        } else {
            let span = w * (-grip.x);
            let vertical = span - force.z;
            (force.x.hypot(vertical), 0.5 * PI + vertical.atan2(-force.x))
        };
        hold += t_hold;
        load += w * (AXIS_Z - end.z);
        from += leaves;
        samples += 1;
    }
    let n = samples as f32;
    Slip {
        hold: hold / n,
        load: load / n,
        from: from / n,
    }
}

/// The friction coefficient with which the heavy rope's capstan gives the measured hold
/// tension: Rapier's friction as the rope feels it (bisection; the hold tension falls as `mu`
/// grows).
fn effective_mu(slip: &Slip) -> f32 {
    bisect((0.0, 2.0), 1e-5, |mu| capstan_hold(mu, slip) > slip.hold)
}

/// The hold tension the heavy rope's capstan asks for at the load and departure `slip` measured.
fn capstan_hold(mu: f32, slip: &Slip) -> f32 {
    let (a, b) = heavy_capstan(mu, slip.from, RHO * G, WRAP - 0.0005);
    ((slip.load as f64 - b) / a) as f32
}

/// The point in `(low, high)` where `low_side` turns false, to `tolerance`, by bisection
/// (`low_side` must hold at `low` and not at `high`).
fn bisect((mut low, mut high): (f32, f32), tolerance: f32, low_side: impl Fn(f32) -> bool) -> f32 {
    assert!(
        low_side(low) && !low_side(high),
        "no change in ({low}, {high})"
    );
    while high - low > tolerance {
        let mid = 0.5 * (low + high);
        if low_side(mid) {
            low = mid;
        } else {
            high = mid;
        }
    }
    0.5 * (low + high)
}

/// The holding force at slip against the capstan equation, for wraps of pi and pi / 2 and
/// friction 0.2 and 0.4. The reference is the capstan of a heavy rope ([`heavy_capstan`]): the
/// rope's weight on the cylinder is 10-20% of the tensions, which the textbook `exp(-mu theta)`
/// leaves out (the docs give both). Measured, the rope slips as if its friction were within a
/// few percent of `mu`, mostly weaker (today 0.204 and 0.189 for 0.2, 0.377 and 0.358 for
/// 0.4; when this test was written 0.188, 0.175, 0.359 and 0.342): the tolerance is that the
/// effective coefficient lies within 20% below `mu` and 5% above it. (It was 2% above until
/// the rope's initial turns below 7e-4 rad stopped being dropped, which laid the wrapped
/// rope a little differently and moved the first case from just under 0.204 to 0.2042.)
#[test]
fn a_rope_slips_over_a_cylinder_as_the_capstan_equation_says() {
    for mu in [0.2_f32, 0.4] {
        for wrap in [PI, 0.5 * PI] {
            let s = slip(mu, wrap);
            let expected_hold = capstan_hold(mu, &s);
            let felt = effective_mu(&s);
            println!(
                "mu {mu}, wrap {:.0} deg (leaves at {:.1} deg): hold / load {:.3}, heavy \
                 capstan {:.3} ({:+.1}%), exp(-mu theta) {:.3}; effective mu {felt:.3}",
                wrap.to_degrees(),
                s.from.to_degrees(),
                s.hold / s.load,
                expected_hold / s.load,
                100.0 * (s.hold - expected_hold) / expected_hold,
                (-mu * wrap).exp()
            );
            assert!(
                (0.8 * mu..=1.05 * mu).contains(&felt),
                "mu {mu}, wrap {wrap}: the rope slipped as if mu were {felt} (hold {} N, \
                 load {} N)",
                s.hold,
                s.load
            );
        }
    }
}

/// A rope lying straight down an incline of `degrees` with friction `mu` on both: a table
/// turned by that angle about y, sloping down towards +x, under upright gravity. Returns how
/// far the rope's middle moved down the slope in 2 s.
fn slide_down(mu: f32, degrees: f32) -> f32 {
    let a = degrees.to_radians();
    let r = 0.005;
    let down = Vector::new(a.cos(), 0.0, -a.sin());
    let normal = Vector::new(a.sin(), 0.0, a.cos());
    let start = -0.25 * down + r * normal;
    let scene = common::inline_scene(&format!(
        "(
            dlo: (links: 20, length: 0.5, radius: {r}, friction: {mu}, near_end: Free,
                  fixed_end: ({}, 0, {}), direction: ({}, 0, {}), shape: Straight),
            gripper: None,
            obstacles: [Table(center: (0, 0), top: 0, size: (3, 1), thickness: 0.05,
                              friction: {mu}, rotation: (axis: (0, 1, 0), degrees: {degrees}))],
            control_rate_hz: 20,
            settle_seconds: 0,
        )",
        start.x, start.z, down.x, down.z
    ));
    let mut world = DloWorld::new(&scene).unwrap();
    let middle = |w: &DloWorld| w.features()[w.features().len() / 2].dot(down);
    let start = middle(&world);
    for _ in 0..40 {
        world.step_command(&[]).unwrap();
    }
    middle(&world) - start
}

/// The angle, in degrees, between the steepest incline the rope stays on (moving less than
/// 1 cm in 2 s: it settles by a millimetre or two) and the gentlest it slides down, by
/// bisection between `atan(mu)` -/+ 5 degrees to 0.01 degrees.
fn critical_incline(mu: f32) -> f32 {
    let guess = mu.atan().to_degrees();
    bisect((guess - 5.0, guess + 5.0), 0.01, |degrees| {
        slide_down(mu, degrees) < 0.01
    })
}

/// A rope on an incline stays below `atan(mu)` and slides above it: the critical angle within
/// 0.5 degrees (measured: 0.02-0.03 degrees above it: Rapier's friction coefficient as set).
#[test]
fn a_rope_slides_down_an_incline_steeper_than_atan_mu() {
    for mu in [0.2_f32, 0.4] {
        let critical = critical_incline(mu);
        let expected = mu.atan().to_degrees();
        println!("mu {mu}: slides from {critical:.2} deg, atan(mu) = {expected:.2} deg");
        assert!(
            (critical - expected).abs() < 0.5,
            "mu {mu}: the rope slides from {critical} degrees, atan(mu) is {expected}"
        );
    }
}

/// A rope of 0.5 m lying straight on a table towards its edge (at x = 0), `hanging` m of it
/// past the edge: 3 cm straight on, then down. Whether its near end (on the table) moves 1 cm
/// within 3 s (it settles by a millimetre or two; one that slides is stopped there, before it
/// falls off).
fn slides_off_the_edge(mu: f32, hanging: f32) -> bool {
    let length = 0.5;
    let r = 0.005;
    let scene = common::inline_scene(&format!(
        "(
            dlo: (links: 20, length: {length}, radius: {r}, friction: {mu}, near_end: Free,
                  stiffness: Rigidities(bending: 0.0001, twisting: 0.0001),
                  fixed_end: ({}, 0, {r}),
                  shape: Polyline([(0.03, 0, {r}), (0.03, 0, -1)])),
            gripper: None,
            obstacles: [Table(center: (-0.5, 0), top: 0, size: (1, 1), thickness: 0.5,
                              friction: {mu})],
            control_rate_hz: 20,
            settle_seconds: 0,
        )",
        -(length - hanging)
    ));
    let mut world = DloWorld::new(&scene).unwrap();
    let start = world.features()[0];
    (0..60).any(|_| {
        world.step_command(&[]).unwrap();
        (world.features()[0] - start).length() > 0.01
    })
}

/// The hanging length, in m, from which the rope slides off, by bisection between 5 and 30 cm
/// to 2 mm.
fn critical_overhang(mu: f32) -> f32 {
    bisect((0.05, 0.3), 0.002, |hanging| {
        !slides_off_the_edge(mu, hanging)
    })
}

/// A rope lying across a table edge slides off once the hanging part outweighs the friction on
/// the rest. The static balance `h = mu (L - h + m_root / rho)` (the free end's root body
/// carries a link's mass, `m_root / rho` = 2.5 cm of rope) leaves out the friction at the edge,
/// where the rope turns by 90 degrees; the capstan there, `h exp(-mu pi / 2) = mu (L - h + ...)`,
/// is the most the edge can add. The critical length lies between the two (within 2% of the
/// span); measured: at the capstan's for `mu` 0.2, 48% of the way from the balance to it for
/// 0.4.
#[test]
fn a_rope_slides_off_a_table_edge_when_its_hanging_part_outweighs_the_friction() {
    let length = 0.5;
    let root = 0.5 / 20.0;
    for mu in [0.2_f32, 0.4] {
        let critical = critical_overhang(mu);
        let balance = mu * (length + root) / (1.0 + mu);
        let capstan = mu * (length + root) / ((-mu * 0.5 * PI).exp() + mu);
        println!(
            "mu {mu}: slides from {:.1} cm hanging; static balance {:.1} cm, with the edge's \
             capstan {:.1} cm",
            critical * 100.0,
            balance * 100.0,
            capstan * 100.0
        );
        let slack = 0.02 * (capstan - balance) + 0.002;
        assert!(
            (balance - slack..=capstan + slack).contains(&critical),
            "mu {mu}: slides from {critical} m hanging, outside [{balance}, {capstan}]"
        );
    }
}
