//! Same seed, same data set and same model, bit for bit, whatever the thread count.

use crate::common;

use rapier_dlo::collect::collect;
use rapier_dlo::learn::train::{train, with_threads};
use rapier_dlo::scene::Count;
use rapier_dlo::sim::RunOptions;

#[test]
fn dataset_and_model_do_not_depend_on_thread_count() {
    let mut scene = common::learning_scene();
    scene.collect.episode_seconds = rapier_dlo::scene::Positive::new(20.0).unwrap();
    scene.training.epochs = Count::new(5).unwrap();
    let run = |threads: usize| {
        let mut scene = scene.clone();
        scene.training.threads = Some(Count::new(threads).unwrap());
        let data = with_threads(Some(threads), || {
            collect(&scene, 1.0, &RunOptions::default())
        })
        .unwrap()
        .unwrap();
        let (model, _) = train(&[&data], &scene.training, &()).unwrap();
        (data, model)
    };
    let (data1, model1) = run(1);
    let (data2, model2) = run(2);
    assert_eq!(data1.meta.episodes, 3);
    assert_eq!(data1, data2);
    assert!(
        data1
            .x
            .iter()
            .zip(&data2.x)
            .all(|(a, b)| a.to_bits() == b.to_bits())
    );
    assert_eq!(model1, model2);
    assert!(
        model1
            .w
            .iter()
            .zip(&model2.w)
            .all(|(a, b)| a.to_bits() == b.to_bits())
    );

    let mut other = scene.clone();
    other.collect.seed += 1;
    let data3 = collect(&other, 1.0, &RunOptions::default()).unwrap();
    assert_ne!(
        data1.rdot, data3.rdot,
        "a different seed gives different data"
    );
}
