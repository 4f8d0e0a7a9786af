//! Data collection keeps the episodes where the rope goes taut (the gripper stalls; the samples
//! record what it did) and never keeps an episode whose physics broke: that one is dropped
//! whole, listed in the data set's sidecar, and the rest of the data is kept.

use crate::common;

use rapier_dlo::Scene;
use rapier_dlo::collect::collect;
use rapier_dlo::learn::Dataset;
use rapier_dlo::scene::{Aabb, Positive};
use rapier_dlo::sim::RunOptions;

/// Targets up to 0.75 m from the fixed end of a 0.5 m rope: some episodes pull it taut.
fn overreaching_collection() -> Scene {
    let mut scene = common::shipped_scene("free_motion.ron");
    scene.collect.workspace = Aabb {
        min: [0.25, -0.1, 0.2],
        max: [0.75, 0.1, 0.4],
    };
    scene.gripper.as_mut().unwrap().workspace = None;
    scene.collect.speed_limit = Positive::new(0.1).unwrap();
    scene.collect.episode_seconds = Positive::new(6.0).unwrap();
    scene
}

#[test]
fn episodes_that_pull_the_rope_taut_are_kept_and_counted() {
    let data = collect(&overreaching_collection(), 1.0, &RunOptions::default()).unwrap();
    let meta = &data.meta;
    println!("{} of {} samples taut", meta.taut_samples, data.len());
    assert!(
        meta.dropped_episodes.is_empty(),
        "{:?}",
        meta.dropped_episodes
    );
    assert_eq!(data.len(), meta.episodes * 60);
    assert!(
        meta.taut_samples > 0 && meta.taut_samples < data.len(),
        "{} taut samples",
        meta.taut_samples
    );
    // A stalled gripper records the motion it achieved: never faster than its speed limit
    // (0.1 m/s), however it yields.
    for v in data.rdot.chunks(3) {
        assert!(
            v.iter().map(|c| c * c).sum::<f32>().sqrt() < 0.1 + 1e-4,
            "{v:?}"
        );
    }
    let dir = common::tempdir("taut");
    data.save(&dir.join("d.csv")).unwrap();
    let loaded = Dataset::load(&dir.join("d.csv")).unwrap();
    assert_eq!(loaded.meta.taut_samples, meta.taut_samples);
}

#[test]
fn episodes_whose_physics_breaks_are_dropped_and_listed() {
    // The same episodes with links allowed only 0.15 m/s: where a taut rope whips faster, the
    // invariant monitor stops the episode and collection leaves it out.
    let mut scene = overreaching_collection();
    scene.invariants.link_speed = Positive::new(0.15).unwrap();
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
        assert!(d.reason.contains("invariants.link_speed"), "{}", d.reason);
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
