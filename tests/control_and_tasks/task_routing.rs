//! The routing task: a cable on a board is routed around two pegs in an S by the adaptive
//! controller following a path planned by demonstration.

use crate::common;

use rapier_dlo::scene::Side;
use rapier_dlo_experiments::RunOptions;
use rapier_dlo_experiments::tasks::run_both;

/// With the scene's own model (5 minutes of data), the run with the online update keeps its
/// physics, lays the cable around the first peg on the wanted side and ends closer to the
/// path's end than the run without the update; both runs report where the cable is against
/// each peg. (Over five model draws the update routed around both pegs in 4, the offline
/// model in none: docs/studies.md.)
#[test]
fn the_update_routes_the_cable_around_the_first_peg_and_ends_closer() {
    let (scene, model) = common::task_with_model("task_routing.ron", 5.0, 25.0);
    let [online, offline] = run_both(&scene, &model, &RunOptions::default()).unwrap();
    for run in [&online, &offline] {
        println!("{}", serde_json::to_string(&run.summary).unwrap());
        assert_eq!(run.summary.route.len(), 2);
        assert!(run.summary.routed.is_some());
    }
    let s = &online.summary;
    assert!(s.blow_up.is_none(), "{:?}", s.blow_up);
    let first = s.route[0];
    assert_eq!((first.obstacle, first.wanted), (1, Side::Left));
    assert!(first.routed, "{first:?}");
    assert!(
        s.final_error_m < offline.summary.final_error_m,
        "with the update {:.4} m from the end, without {:.4} m",
        s.final_error_m,
        offline.summary.final_error_m
    );
}
