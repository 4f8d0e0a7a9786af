//! One definition of a task: the harness's task run, the benchmark's run and the episode of
//! the gymnasium environments judge the same scene, model and goal with the same verdict and
//! the same error trace, because all three are loops around the library's task runtime.

use crate::common;

use glam::Vec3;
use rapier_dlo::control::{AdaptiveController, Controller};
use rapier_dlo::episode::Episode;
use rapier_dlo::experiments::benchmark::{
    ControllerKind, Goalpost, RunLimits, RunPlan, Variant, run_one_traced,
};
use rapier_dlo::experiments::tasks::{adaptive_params, run_task};
use rapier_dlo::scene::TaskKind;
use rapier_dlo::sim::RunOptions;
use rapier_dlo::task::{TaskEnd, TraceRow};

/// Steps an episode with `controller` to its end, as an agent steps the environment; returns
/// the task's trace and end.
fn episode_trace(
    episode: &mut Episode,
    controller: &mut dyn Controller,
) -> (Vec<TraceRow>, Option<TaskEnd>) {
    let world = episode.world();
    let mut command = vec![0.0f32; world.command().len()];
    let mut last = command.clone();
    loop {
        let world = episode.world();
        let obs = world.observation(world.time(), &last);
        let objective = episode.task().objective().expect("a goal").clone();
        controller.pursue(&obs, &objective, &mut command).unwrap();
        let outcome = episode.step(&command).unwrap();
        last.copy_from_slice(episode.world().command());
        if outcome.terminated || outcome.truncated {
            assert_eq!(outcome.success, episode.task().succeeded());
            break;
        }
    }
    (
        episode.task().trace().to_vec(),
        episode.task().end().cloned(),
    )
}

#[test]
fn task_run_benchmark_run_and_episode_agree_on_task_1() {
    let (scene, model) = common::task_with_model("task1_fixed_target.ron", 3.0, 30.0);
    let spec = scene.task.as_ref().unwrap();
    let TaskKind::FixedTarget { feature, position } = spec.kind.clone() else {
        panic!("task 1 is a fixed target");
    };
    let params = adaptive_params(&scene, true).unwrap();

    let mut controller = AdaptiveController::new(model.clone(), params.clone());
    let cli = run_task(&scene, &mut controller, true, &RunOptions::default()).unwrap();

    let variant = Variant {
        feature,
        ..Variant::named("nominal").unwrap()
    };
    let goal = Goalpost::Point(Vec3::from(position));
    let plan = RunPlan {
        index: 0,
        kind: ControllerKind::Adaptive,
        goal: &goal,
        seed: 0,
    };
    let limits = RunLimits {
        time_limit_s: spec.duration.get() as f64,
        tolerance_m: spec.tolerance.get() as f64,
        oracle_refresh: 1,
    };
    let (record, bench) = run_one_traced(plan, &limits, &variant, &scene, Some(&model)).unwrap();

    let mut controller = AdaptiveController::new(model, params);
    let mut episode = Episode::of_scene(&scene).unwrap();
    let (env_trace, env_end) = episode_trace(&mut episode, &mut controller);

    // The same verdict: reached, at the same moment.
    assert_eq!(env_end, Some(TaskEnd::Succeeded));
    assert_eq!(bench.end(), Some(&TaskEnd::Succeeded));
    assert!(cli.summary.succeeded() && record.success);
    let ended = cli.summary.ended.clone().expect("the task ended");
    assert_eq!(ended, (TaskEnd::Succeeded, env_trace.last().unwrap().t));
    assert_eq!(record.time_to_goal_s, cli.summary.time_to_goal_s);
    // The same trace, step for step, bit for bit; the harness's run goes on after the verdict
    // to the task's duration.
    assert!(
        env_trace.len() > 20,
        "reached after {} steps",
        env_trace.len()
    );
    assert_eq!(bench.trace(), env_trace.as_slice());
    assert!(cli.trace.len() > env_trace.len());
    assert_eq!(&cli.trace[..env_trace.len()], env_trace.as_slice());
}
