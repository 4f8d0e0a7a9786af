//! The routing task: a cable on a board is routed around two pegs in an S by the adaptive
//! controller following a path planned by demonstration.

use crate::common;

use rapier_dlo::experiments::tasks::run_both;
use rapier_dlo::scene::Side;
use rapier_dlo::sim::RunOptions;

/// With the scene's own model (5 minutes of data), the run with the online update keeps its
/// physics and lays the cable around both pegs on the wanted sides; both runs report where
/// the cable is against each peg. (Over five model draws the update routed the cable in all 5,
/// the offline model in 3; the offline model's routed runs end closer to the path's end, so
/// this test no longer claims the update does: docs/studies.md.)
#[test]
fn the_update_routes_the_cable_around_both_pegs() {
    let (scene, model) = common::task_with_model("task_routing.ron", 5.0, 25.0);
    let [online, offline] = run_both(&scene, &model, &RunOptions::default()).unwrap();
    for run in [&online, &offline] {
        println!("{}", serde_json::to_string(&run.summary).unwrap());
        assert_eq!(run.summary.route.len(), 2);
        assert!(run.summary.routed.is_some());
    }
    let s = &online.summary;
    assert!(s.blow_up.is_none(), "{:?}", s.blow_up);
    let wanted: Vec<(usize, Side)> = s.route.iter().map(|p| (p.obstacle, p.wanted)).collect();
    assert_eq!(wanted, [(1, Side::Left), (2, Side::Right)]);
    assert_eq!(s.routed, Some(true), "{:?}", s.route);
    assert!(s.succeeded(), "{:?}", s.ended);
}
