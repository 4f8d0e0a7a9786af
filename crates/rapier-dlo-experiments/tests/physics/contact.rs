//! The rope lies on the table and cannot pass through the cylinder.

use crate::common;

use rapier_dlo::scene::Obstacle;
use rapier_dlo::sim::DloWorld;

#[test]
fn rope_rests_on_table_and_wraps_but_never_enters_cylinder() {
    let scene = common::shipped_scene("obstacles.ron");
    let radius = scene.dlo.radius.get();
    let (table_top, cyl_center, cyl_radius) = match (&scene.obstacles[0], &scene.obstacles[1]) {
        (Obstacle::Table { top, .. }, Obstacle::Cylinder { center, radius, .. }) => {
            (*top, *center, radius.get())
        }
        other => panic!("unexpected obstacles {other:?}"),
    };
    let world = DloWorld::new(&scene).unwrap();
    let links = world.dlo().links().to_vec();
    drop(world);

    let mut lowest = f32::MAX;
    let mut closest_to_axis = f32::MAX;
    let mut in_contact_steps = 0;
    rapier_dlo_experiments::scripted::run_scripted(&scene, &Default::default(), |w| {
        // Link centres and feature points both: nothing may sink into either obstacle.
        let points = links
            .iter()
            .map(|h| w.physics.bodies[*h].translation())
            .chain(w.features().iter().copied());
        let mut touching = false;
        for p in points {
            lowest = lowest.min(p.z);
            let d = ((p.x - cyl_center[0]).powi(2) + (p.y - cyl_center[1]).powi(2)).sqrt();
            closest_to_axis = closest_to_axis.min(d);
            touching |= d < cyl_radius + radius + 1e-3;
        }
        in_contact_steps += touching as usize;
    })
    .unwrap();
    assert!(
        lowest >= table_top + radius - 1e-3,
        "rope centre line {lowest} m sinks below the table top {table_top} + radius {radius} by more than 1 mm"
    );
    assert!(
        closest_to_axis >= cyl_radius + radius - 1e-3,
        "rope centre line came {closest_to_axis} m from the cylinder axis (cylinder {cyl_radius} + rope {radius})"
    );
    assert!(
        in_contact_steps > 20,
        "the script should press the rope on the cylinder ({in_contact_steps} steps)"
    );
}
