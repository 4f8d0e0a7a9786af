//! Data collection never keeps an episode whose physics broke: it is dropped whole, listed in
//! the data set's sidecar, and the rest of the data is kept.

use crate::common;

use rapier_dlo::collect::collect;
use rapier_dlo::learn::Dataset;
use rapier_dlo::scene::{Aabb, Positive};
use rapier_dlo_experiments::RunOptions;

#[test]
fn episodes_that_pull_the_rope_apart_are_dropped_and_listed() {
    let mut scene = common::shipped_scene("free_motion.ron");
    // Targets up to 0.75 m from the fixed end of a 0.5 m rope: some episodes pull it taut and
    // open the gripper weld, which the invariant monitor refuses.
    scene.collect.workspace = Aabb {
        min: [0.25, -0.1, 0.2],
        max: [0.75, 0.1, 0.4],
    };
    scene.gripper.as_mut().unwrap().workspace = None;
    scene.collect.speed_limit = Positive::new(0.1).unwrap();
    scene.collect.episode_seconds = Positive::new(6.0).unwrap();
    let data = collect(&scene, 1.0, &RunOptions::default()).unwrap();

    let meta = &data.meta;
    assert_eq!(meta.episodes, 10);
    let dropped: Vec<usize> = meta.dropped_episodes.iter().map(|d| d.episode).collect();
    assert!(
        !dropped.is_empty() && dropped.len() < meta.episodes,
        "dropped {dropped:?} of {}",
        meta.episodes
    );
    for d in &meta.dropped_episodes {
        assert!(d.reason.contains("invariants.weld_gap"), "{}", d.reason);
    }
    // The kept rows are exactly the whole episodes that were not dropped.
    assert_eq!(data.len(), (meta.episodes - dropped.len()) * 60);
    assert!(
        data.episode
            .iter()
            .all(|e| !dropped.contains(&(*e as usize)))
    );

    // The sidecar says so.
    let dir = common::tempdir("dropped");
    data.save(&dir.join("d.csv")).unwrap();
    assert_eq!(
        Dataset::load(&dir.join("d.csv"))
            .unwrap()
            .meta
            .dropped_episodes,
        meta.dropped_episodes
    );
}
