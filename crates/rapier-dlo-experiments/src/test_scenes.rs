//! Scenes shared by the unit tests of the figures.

use rapier_dlo::scene::Scene;

/// One obstacle of every kind, one of them turned and one moving (the fixture the library's
/// picture tests draw too).
pub(crate) fn every_obstacle_kind() -> Scene {
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../rapier-dlo/tests/fixtures/every_obstacle_kind.ron"
    );
    Scene::load(file).expect("a valid scene")
}
