//! A taut rope is a state, not a failure: a gripper pulled past the rope's length stalls at its
//! force limit or where its grasp slips, and follows its command again once it eases off; the
//! wrench it reads is the load it holds.

use crate::common;

use rapier_dlo::Scene;
use rapier_dlo::scene::{Count, InvariantSpec, NonNegative, Positive, Stretch, TautGuardSpec};
use rapier_dlo::sim::DloWorld;
use rapier3d::math::Vector as Vec3;

/// Task 1's rope with the workspace removed, so nothing but the rope stops the gripper.
fn unbounded_task1(stretch: Stretch) -> Scene {
    let mut scene = common::shipped_scene("task1_fixed_target.ron");
    scene.dlo.stretch = stretch;
    scene.gripper.as_mut().unwrap().workspace = None;
    scene
}

#[test]
fn pulled_past_its_length_the_gripper_stalls_instead_of_breaking_the_rope() {
    let weld_tolerance = InvariantSpec::default().weld_gap.get();
    for stretch in [Stretch::Inextensible, Stretch::Section] {
        let mut world = DloWorld::new(&unbounded_task1(stretch)).unwrap_or_else(|e| panic!("{e}"));
        // 4 s away from the clamp at full speed: 40 cm past a rope whose chord is 2 cm short.
        let mut widest: f32 = 0.0;
        let mut at_2s = None;
        // Over the last 2 s, the control periods in which the gripper pulled out faster than
        // 1 cm/s, and those it ended stalled.
        let (mut pulling, mut stalled_periods) = (0, 0);
        for k in 0..40 {
            world
                .step_command(&[0.1, 0.0, 0.0])
                .unwrap_or_else(|e| panic!("{stretch:?}, control step {k}: {e}"));
            widest = widest.max(world.gripper_gap());
            if k == 19 {
                at_2s = world.gripper_position();
            }
            if k >= 20 {
                pulling += usize::from(world.achieved_command()[0] > 0.01);
                stalled_periods += usize::from(world.gripper_loads()[0].stalled);
            }
        }
        // Over the last 2 s, 20 cm of commanded pull: the gripper holds (or gives way).
        let travel = world.gripper_position().unwrap().x - at_2s.unwrap().x;
        let stalled = world.time_at_limit()[0];
        let achieved = world.achieved_command()[0];
        println!(
            "{stretch:?}: stalled {stalled:.2} s of 4, weld gap at most {:.2} mm, tension {:.1} N, \
             achieved {achieved:.3} m/s, {:.2} mm in the last 2 s, pulling out in {pulling} of \
             its 20 control periods",
            1e3 * widest,
            world.gripper_loads()[0].force.length(),
            1e3 * travel
        );
        assert!(stalled > 3.0, "{stretch:?}: stalled only {stalled} s");
        assert!(widest < weld_tolerance, "{stretch:?}: {widest} m");
        // The pull is not followed: the gripper holds or gives way.
        assert!(
            travel < 0.005,
            "{stretch:?}: pulled {travel} m in the last 2 s"
        );
        // A grasp that slipped gives way until the weld has relaxed, then pulls again for a
        // control period and slips again: a probe every second or so, never a follow.
        assert!(
            pulling <= 4 && stalled_periods >= 16,
            "{stretch:?}: pulled out in {pulling} of the last 20 control periods, \
             stalled at the end of {stalled_periods}"
        );

        // Eased off, it follows its command again, exactly.
        for _ in 0..20 {
            world.step_command(&[-0.05, 0.02, 0.0]).unwrap();
        }
        assert!(!world.gripper_loads()[0].stalled);
        let achieved = world.achieved_command();
        assert!((achieved[0] + 0.05).abs() < 1e-4 && (achieved[1] - 0.02).abs() < 1e-4);
    }
}

#[test]
fn the_force_limit_holds_the_tension_of_a_stretching_rope() {
    // A stretchy rope (E A = 200 N) held by a weld solved to convergence (64 iterations), so
    // the arm's 3 N limit, not the grasp, is what stops it.
    let limit = 3.0;
    let mut scene = unbounded_task1(Stretch::AxialRigidity(Positive::new(200.0).unwrap()));
    scene.physics.joint_iterations = Count::new(64).unwrap();
    scene.gripper.as_mut().unwrap().max_force = Some(Positive::new(limit).unwrap());
    let mut world = DloWorld::new(&scene).unwrap_or_else(|e| panic!("{e}"));
    let mut tensions = Vec::new();
    for _ in 0..30 {
        world.step_command(&[0.1, 0.0, 0.0]).unwrap();
        tensions.push(world.gripper_loads()[0].force.length());
    }
    let peak = tensions.iter().copied().fold(0.0, f32::max);
    let last = *tensions.last().unwrap();
    let stretch = world.dlo().elongation(&world.physics.bodies);
    println!(
        "limit {limit} N: tension peaks at {peak:.2} N, ends at {last:.2} N, the rope {:.1} mm longer, weld gap {:.2} mm",
        1e3 * stretch,
        1e3 * world.gripper_gap()
    );
    assert!((last - limit).abs() < 0.1 * limit, "{last} N");
    // One physics step of overshoot at most: E A / L times the speed times dt is 0.7 N.
    assert!(peak < limit + 1.0, "{peak} N");
    // The stretch carries the load, the grasp does not slip.
    assert!(world.gripper_gap() < 0.5 * InvariantSpec::default().weld_gap.get());
    assert!(stretch > 0.5 * limit * 0.5 / 200.0, "{stretch} m");
}

#[test]
fn the_gripper_reads_the_weight_it_holds() {
    // A rope hanging from the gripper, its lower end free: the tension at the gripper is the
    // rope's weight, pointing up (the gripper pulls the rope up). A free end carries the
    // multibody's root, one more link's mass: 21 links' worth.
    let scene = common::inline_scene(
        "(
            dlo: (
                links: 20, length: 0.5, radius: 0.005, mass: Total(0.047), near_end: Free,
                fixed_end: (0.0, 0.0, 0.1), direction: (0.0, 0.0, 1.0), shape: Straight,
            ),
            gripper: (),
            settle_seconds: 3.0,
        )",
    );
    let world = DloWorld::new(&scene).unwrap_or_else(|e| panic!("{e}"));
    let weight = 0.047 * 21.0 / 20.0 * 9.81;
    let force = world.gripper_loads()[0].force;
    let wrench = world.gripper_wrenches();
    println!("hanging rope: gripper force {force:?} N, weight {weight:.4} N");
    assert!((force.z - weight).abs() < 0.02 * weight, "{force:?}");
    assert!(force.x.abs() < 1e-3 && force.y.abs() < 1e-3, "{force:?}");
    assert_eq!(wrench[..3], force.to_array()[..]);
    assert!(!world.gripper_loads()[0].stalled);
}

#[test]
fn the_guard_stops_the_pull_before_the_rope_is_straight() {
    // The guard removes the pull once the chord from the clamp to the gripper is 98% of the
    // rope: the rope never goes taut, and the gripper never reaches its limits.
    let mut scene = unbounded_task1(Stretch::Inextensible);
    scene.gripper.as_mut().unwrap().taut_guard = Some(TautGuardSpec {
        tension: Positive::new(5.0).unwrap(),
        straightness_margin: NonNegative::new(0.02).unwrap(),
    });
    let mut world = DloWorld::new(&scene).unwrap_or_else(|e| panic!("{e}"));
    let mut tension: f32 = 0.0;
    for _ in 0..40 {
        world.step_command(&[0.1, 0.0, 0.0]).unwrap();
        tension = tension.max(world.gripper_loads()[0].force.length());
    }
    let chord = world.gripper_position().unwrap() - Vec3::from(scene.dlo.fixed_end);
    println!(
        "guarded: chord {:.4} m of 0.5, tension at most {tension:.2} N, stalled {:.2} s, applied {:?}",
        chord.length(),
        world.time_at_limit()[0],
        world.command()
    );
    assert!(chord.length() < 0.5 && chord.length() > 0.98 * 0.5 - 0.01);
    assert_eq!(world.time_at_limit()[0], 0.0);
    assert!(world.command()[0].abs() < 1e-3, "{:?}", world.command());
    assert!(tension < 5.0, "{tension} N");
}

#[test]
fn a_six_dof_gripper_stalls_at_its_torque_limit() {
    // The dual-arm rope twisted by its far gripper about the rope's chord at 0.3 rad/s: the
    // twist's torque grows until the 0.01 N m limit, where the rotation stalls.
    let limit = 0.01;
    let mut scene = common::shipped_scene("dual_arm_shape.ron");
    let far = scene.gripper.as_mut().unwrap();
    far.max_torque = Some(Positive::new(limit).unwrap());
    let mut world = DloWorld::new(&scene).unwrap_or_else(|e| panic!("{e}"));
    let poses = world.gripper_poses();
    let chord = (Vec3::new(poses[7], poses[8], poses[9]) - Vec3::new(poses[0], poses[1], poses[2]))
        .normalize();
    let twist = [0.0, 0.0, 0.0, 0.3 * chord.x, 0.3 * chord.y, 0.3 * chord.z];
    let mut torques = Vec::new();
    for _ in 0..100 {
        world.step_command(&[[0.0; 6], twist].concat()).unwrap();
        torques.push(world.gripper_loads()[1].torque.length());
    }
    let last = *torques.last().unwrap();
    let turned = world.achieved_command()[9..12]
        .iter()
        .map(|w| w * w)
        .sum::<f32>()
        .sqrt();
    println!(
        "twisted: torque {:.4} N m at 2 s, {:.4} at 5 s, {last:.4} at 10 s; turning at {turned:.3} rad/s; stalled {:.1} s",
        torques[19],
        torques[49],
        world.time_at_limit()[1]
    );
    assert!((last - limit).abs() < 0.2 * limit, "{last} N m");
    assert!(turned < 0.03, "still turning at {turned} rad/s");
    assert!(world.time_at_limit()[1] > 1.0);
}

#[test]
fn two_arms_pulling_and_turning_a_taut_rope_stall_instead_of_breaking_it() {
    // The dual-arm rope pulled apart at full speed to the ends of the workspaces (0.65 m apart,
    // 0.5 m of rope) while both grippers turn against each other at full angular speed. The
    // rope goes taut within 1 s; a grasp that slips past half the weld tolerances stops its
    // gripper, so the run goes on with every weld holding.
    let tolerances = InvariantSpec::default();
    let mut world = DloWorld::new(&common::shipped_scene("dual_arm_shape.ron"))
        .unwrap_or_else(|e| panic!("{e}"));
    let turn = 0.3 / 2f32.sqrt();
    let command = [
        -0.05, 0.0, 0.0, 0.3, 0.0, 0.0, 0.05, 0.0, 0.0, 0.0, -turn, turn,
    ];
    for k in 0..100 {
        world
            .step_command(&command)
            .unwrap_or_else(|e| panic!("control step {k}: {e}"));
    }
    let stalled = world.time_at_limit();
    let widest = world.invariants().run_maxima();
    println!(
        "pulled and turned for 10 s: stalled {:.1} s and {:.1} s, weld gap at most {:.2} mm and {:.2} deg, tensions {:.1} N and {:.1} N",
        stalled[0],
        stalled[1],
        1e3 * widest.weld_gap_m,
        widest.weld_angle_deg,
        world.gripper_loads()[0].force.length(),
        world.gripper_loads()[1].force.length(),
    );
    assert!(stalled[0] > 1.0 && stalled[1] > 1.0, "{stalled:?}");
    // Within the half of the tolerances a slip may take, or just past it: nowhere near a
    // weld giving way.
    assert!(
        widest.weld_gap_m < 0.75 * tolerances.weld_gap.get(),
        "{widest:?}"
    );
    assert!(
        widest.weld_angle_deg < 0.75 * tolerances.weld_angle_deg.get(),
        "{widest:?}"
    );
}
