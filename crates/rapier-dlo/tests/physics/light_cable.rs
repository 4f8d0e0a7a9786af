//! A long, light cable lying over a drum holds still with the articulated solver. Its links
//! weigh 38 mg each and carry a chain of up to 3.8 g: the recursion's rounding once grew about
//! twofold per joint towards the root, and this cable blew up within ten steps (the factorised
//! mass had negative eigenvalues) where the dense solver held it.

use rapier_dlo::Scene;
use rapier_dlo::sim::DloWorld;

const DRUM: f32 = 0.05;
const RADIUS: f32 = 0.001;

/// 100 links of 1 mm cord (E 0.3 MPa, 1000 kg/m³) over a horizontal drum (axis y, friction
/// 0.6): 0.15 m hanging on the −x side, 0.9 m on the +x side, which friction holds (the
/// capstan ratio `e^(0.6 π)` is 6.6; this is 6).
fn cable_over_a_drum() -> Scene {
    let wrap = DRUM + RADIUS;
    let (short, long) = (0.15_f32, 0.9_f32);
    let mut points = Vec::new();
    // Up the short side, over the top (a hair outside the drum), down the long side.
    points.push((-wrap, 0.0));
    for i in 1..=24 {
        let phi = std::f32::consts::PI * i as f32 / 24.0;
        let r = wrap * 1.002;
        points.push((-r * phi.cos(), r * phi.sin()));
    }
    points.push((wrap, -long));
    let length = short + std::f32::consts::PI * wrap + long;
    let polyline: Vec<String> = points
        .iter()
        .map(|(x, z)| format!("({x}, 0.0, {z})"))
        .collect();
    let area = std::f32::consts::PI * RADIUS * RADIUS;
    let second_moment = std::f32::consts::PI * RADIUS.powi(4) / 4.0;
    let text = format!(
        "(
            physics: (dt: 0.0033333333, substeps: 1, joint_iterations: 16,
                      multibody_solver: Articulated, self_collision: false,
                      gravity: (0.0, 0.0, -9.81)),
            dlo: (links: 100, length: {length}, radius: {RADIUS},
                  mass: Total({mass}),
                  stiffness: Rigidities(bending: {bending}, twisting: {twisting}),
                  stretch: AxialRigidity({axial}), damping_time: 0.5, friction: 0.6,
                  fixed_end: ({x0}, 0.0, {z0}), near_end: Free, direction: (0.0, 0.0, 1.0),
                  shape: Polyline([{polyline}])),
            obstacles: [Cylinder(center: (0.0, -0.05), base: 0.0, radius: {DRUM}, height: 0.1,
                                 friction: 0.6,
                                 rotation: (axis: (-1.0, 0.0, 0.0), degrees: 90.0))],
            gripper: None,
            control_rate_hz: 300.0, settle_seconds: 0.0, duration: 1.0,
        )",
        mass = 1000.0 * area * length,
        bending = 3e5 * second_moment,
        twisting = 1e5 * 2.0 * second_moment,
        axial = 3e5 * area,
        x0 = -wrap,
        z0 = -short,
        polyline = polyline.join(", "),
    );
    Scene::from_ron_str("cable_over_a_drum.ron", &text).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn a_light_cable_over_a_drum_holds_with_the_articulated_solver() {
    let scene = cable_over_a_drum();
    let mut world = DloWorld::new(&scene).unwrap();
    let start = world.link_poses();
    for step in 0..150 {
        world
            .step_physics()
            .unwrap_or_else(|e| panic!("step {step}: {e}"));
    }
    let poses = world.link_poses();
    // The light end (the root, link 0) has barely moved: friction holds the cable.
    let moved = (0..3)
        .map(|i| (poses[i] - start[i]).powi(2))
        .sum::<f32>()
        .sqrt();
    assert!(moved < 5e-3, "the light end moved {moved} m");
    // Lying on the drum, not sunk into it: every link centre above the axis is outside it.
    for link in poses.chunks(7) {
        let (x, z) = (link[0], link[2]);
        if z > 0.0 {
            let from_axis = x.hypot(z);
            assert!(
                from_axis > DRUM + RADIUS - 5e-4,
                "a link centre {from_axis} m from the drum's axis"
            );
        }
    }
}
