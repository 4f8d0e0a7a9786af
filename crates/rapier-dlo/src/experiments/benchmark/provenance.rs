//! Where a benchmark's outputs came from: the code revision, the shard, the seeds and every
//! setting that decides the run list and the runs. `runs.csv` and `summary.json` carry it, and
//! [`super::merge`] refuses shards whose revisions or settings differ, naming the difference.

use super::{BenchmarkSpec, Shard};
use crate::common::hash::fnv1a;
use crate::learn::rbfn::Rbfn;
use crate::scene::Scene;
use serde::{Deserialize, Serialize};

/// `seed` for model draw `draw`: draw 0 keeps it, so one draw is the benchmark as it ran
/// before draws existed; the others derive their own from it.
pub(super) fn draw_seed(seed: u64, draw: usize) -> u64 {
    if draw == 0 {
        seed
    } else {
        crate::common::rng::derive_seed(seed, draw as u64)
    }
}

/// The collection and training seeds of one model draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct DrawSeeds {
    /// `collect.seed` of the draw's data.
    pub collect: u64,
    /// `training.seed` of the draw's networks.
    pub training: u64,
}

impl DrawSeeds {
    /// Draw `draw` of `scene`: draw 0 is the scene's own seeds (so one draw is the benchmark as
    /// it ran before draws existed), the others derived from them.
    pub fn of(scene: &Scene, draw: usize) -> DrawSeeds {
        DrawSeeds {
            collect: draw_seed(scene.collect.seed, draw),
            training: draw_seed(scene.training.seed, draw),
        }
    }

    /// `scene` with these seeds.
    pub fn apply(&self, scene: &Scene) -> Scene {
        let mut scene = scene.clone();
        scene.collect.seed = self.collect;
        scene.training.seed = self.training;
        scene
    }
}

/// An offline model the runs deployed, given or trained: its draw, the minutes of data it
/// stands for, its kind, and a fingerprint of its contents. Two runs with the same models
/// have the same fingerprints, wherever the models were trained.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelFingerprint {
    /// The model draw.
    pub draw: usize,
    /// Minutes of data.
    pub minutes: f64,
    /// Its input representation and prior.
    pub kind: String,
    /// FNV-1a of the model's JSON, 16 hex digits.
    pub fingerprint: String,
}

/// Everything that decides a benchmark's runs, as recorded in its outputs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Settings {
    /// FNV-1a of the base scene's whole description, 16 hex digits.
    pub scene: String,
    /// The variants, in output order.
    pub variants: Vec<String>,
    /// The controllers, in output order.
    pub controllers: Vec<String>,
    /// Model draws per data budget.
    pub seeds: usize,
    /// The seeds of each draw.
    pub draw_seeds: Vec<DrawSeeds>,
    /// Seed of the targets and the camera noise.
    pub seed: u64,
    /// Fixed targets per variant.
    pub targets: usize,
    /// Candidates the targets are the nearest of, if any.
    pub nearest_of: Option<usize>,
    /// Paths per path variant.
    pub paths: usize,
    /// The variants with paths.
    pub path_variants: Vec<String>,
    /// Seconds a fixed-target run may take.
    pub time_limit_s: f64,
    /// Distance that counts as reached, m.
    pub tolerance_m: f64,
    /// Control periods between the oracle's Jacobians.
    pub oracle_refresh: usize,
    /// The models deployed, by draw, minutes and kind.
    pub models: Vec<ModelFingerprint>,
}

impl Settings {
    /// The settings of `spec`, which deployed `models` (draw, minutes, network).
    pub fn of(spec: &BenchmarkSpec, models: &[(usize, f64, &Rbfn)]) -> Settings {
        let scene = ron::to_string(&spec.scene).expect("a scene serialises");
        let hex = |text: &str| format!("{:016x}", fnv1a(text.as_bytes()));
        Settings {
            scene: hex(&scene),
            variants: spec.variants.iter().map(|v| v.name.to_string()).collect(),
            controllers: spec.controllers.iter().map(|c| c.name().into()).collect(),
            seeds: spec.seeds,
            draw_seeds: (0..spec.seeds)
                .map(|d| DrawSeeds::of(&spec.scene, d))
                .collect(),
            seed: spec.seed,
            targets: spec.targets,
            nearest_of: spec.nearest_of,
            paths: spec.paths,
            path_variants: spec.path_variants.clone(),
            time_limit_s: spec.time_limit_s,
            tolerance_m: spec.tolerance_m,
            oracle_refresh: spec.oracle_refresh,
            models: models
                .iter()
                .map(|(draw, minutes, model)| ModelFingerprint {
                    draw: *draw,
                    minutes: *minutes,
                    kind: format!("{:?}/{:?}", model.input, model.prior.kind()),
                    fingerprint: hex(&serde_json::to_string(model).expect("a model serialises")),
                })
                .collect(),
        }
    }
}

/// Where one set of runs came from: the code, the slice of the run list, the settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunInfo {
    /// The code revision ([`BenchmarkSpec::revision`]).
    pub revision: String,
    /// The slice of the run list these runs are (1/1 for a whole or merged run).
    pub shard: Shard,
    /// The settings.
    pub settings: Settings,
}

impl RunInfo {
    /// The runs of `spec`'s slice `shard` with `models` (draw, minutes, network), built from
    /// this code.
    pub fn of(spec: &BenchmarkSpec, shard: Shard, models: &[(usize, f64, &Rbfn)]) -> RunInfo {
        RunInfo {
            revision: spec.revision.clone(),
            shard,
            settings: Settings::of(spec, models),
        }
    }

    /// Why runs described by `other` cannot be merged with these: the revision, the number of
    /// shards, or the first setting that differs, with both values; `None` if they can.
    pub fn mismatch(&self, other: &RunInfo) -> Option<String> {
        if self.revision != other.revision {
            return Some(format!(
                "revision `{}` against `{}`",
                other.revision, self.revision
            ));
        }
        if self.shard.count != other.shard.count {
            return Some(format!(
                "a run list cut in {} shards against {}",
                other.shard.count, self.shard.count
            ));
        }
        let (mine, theirs) = (
            serde_json::to_value(&self.settings).expect("settings serialise"),
            serde_json::to_value(&other.settings).expect("settings serialise"),
        );
        let (Some(mine), Some(theirs)) = (mine.as_object(), theirs.as_object()) else {
            return None;
        };
        mine.iter().find_map(|(key, value)| {
            let other_value = theirs.get(key).unwrap_or(&serde_json::Value::Null);
            (other_value != value)
                .then(|| format!("setting `{key}`: {other_value} against {value}"))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn info() -> RunInfo {
        RunInfo::of(&BenchmarkSpec::quick(Scene::default()), Shard::ALL, &[])
    }

    #[test]
    fn a_difference_is_named_with_both_values() {
        let a = info();
        assert_eq!(a.mismatch(&a.clone()), None);
        let mut b = a.clone();
        b.settings.targets = 30;
        assert_eq!(
            a.mismatch(&b).as_deref(),
            Some("setting `targets`: 30 against 8")
        );
        let mut c = a.clone();
        c.revision = "0123abc".into();
        assert!(a.mismatch(&c).unwrap().contains("revision `0123abc`"));
        let mut d = a.clone();
        d.shard = Shard { index: 1, count: 4 };
        assert!(a.mismatch(&d).unwrap().contains("4 shards"));
    }

    #[test]
    fn draw_zero_keeps_the_scene_seeds_and_the_others_differ() {
        let scene = Scene::default();
        let zero = DrawSeeds::of(&scene, 0);
        assert_eq!(zero.collect, scene.collect.seed);
        assert_eq!(zero.training, scene.training.seed);
        let one = DrawSeeds::of(&scene, 1);
        assert_ne!(one, zero);
        assert_ne!(one, DrawSeeds::of(&scene, 2));
        assert_eq!(one.apply(&scene).collect.seed, one.collect);
    }
}
